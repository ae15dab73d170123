cmake_minimum_required(VERSION 3.16)
project(se3ba VERSION 0.1.0 LANGUAGES CXX)

# Top project or embedded (add_subdirectory / FetchContent)? Embedded, se3ba leaves the parent's
# build type, flags and cache alone and builds only its libraries.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SE3BA_IS_TOP_PROJECT ON)
else()
  set(SE3BA_IS_TOP_PROJECT OFF)
endif()

if(SE3BA_IS_TOP_PROJECT)
  # A plain `cmake` build is a fast one: Release when no build type is given (the empty entry
  # project() creates is replaced, a user's value never).
  get_property(_se3ba_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(NOT _se3ba_multi_config AND NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING
      "Build type: Debug, Release, RelWithDebInfo, MinSizeRel (default Release)" FORCE)
  endif()
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

option(SE3BA_BUILD_TESTS "Build the test suite (default: ON when se3ba is the top project)"
  ${SE3BA_IS_TOP_PROJECT})
option(SE3BA_BUILD_APPS "Build ba_solve, ba_compare, bal_tool (default: ON when top project)"
  ${SE3BA_IS_TOP_PROJECT})
option(SE3BA_BUILD_BENCH "Build the benchmarks (default: ON when se3ba is the top project)"
  ${SE3BA_IS_TOP_PROJECT})
option(SE3BA_INSTALL "Generate se3ba's install rules (default: ON when se3ba is the top project)"
  ${SE3BA_IS_TOP_PROJECT})
option(SE3BA_WARNINGS "-Wall -Wextra -Wpedantic on se3ba's own targets (default: ON when top)"
  ${SE3BA_IS_TOP_PROJECT})
option(SE3BA_MARCH_NATIVE
  "Compile se3ba's targets with -march=native: this machine only; `cmake --install` refuses \
such a build, since code built without it would disagree with the library on Eigen's alignment"
  OFF)
set(SE3BA_SANITIZE "" CACHE STRING "Sanitizers for se3ba's own targets, e.g. address,undefined")

if(SE3BA_MARCH_NATIVE)
  if(NOT SE3BA_IS_TOP_PROJECT)
    message(WARNING "SE3BA_MARCH_NATIVE=ON while se3ba is embedded: every target of the parent "
      "project that uses se3ba's headers must be compiled with -march=native too, or Eigen's "
      "alignment differs across the link")
  endif()
  if(SE3BA_INSTALL)
    # First install rule, before anything is copied.
    install(CODE "message(FATAL_ERROR \"se3ba was configured with SE3BA_MARCH_NATIVE=ON: an \
installed se3ba must not carry -march=native (consumers built without it would disagree on \
Eigen's alignment). Reconfigure with -DSE3BA_MARCH_NATIVE=OFF to install.\")")
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Se3baHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(ceres_manifolds)
add_subdirectory(problems)
if(SE3BA_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SE3BA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SE3BA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(SE3BA_INSTALL)
  include(Se3baInstall)
endif()
