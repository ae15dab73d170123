# A project that embeds se3ba the way a user's existing Ceres project would.
# Mode 1 (default): find_package(se3ba) against an installed tree (CMAKE_PREFIX_PATH).
# Mode 2: -DSE3BA_SOURCE_DIR=<checkout> uses add_subdirectory instead, with se3ba's defaults for
#   an embedded project; configuring fails unless se3ba left the parent alone:
#   - the build type is still the parent's (-DSE3BA_CONSUMER_EXPECT_BUILD_TYPE=<type>, may be
#     empty), in the cache and in se3ba's directory, and se3ba's Release flags are the parent's;
#   - none of se3ba's tests, apps or benchmarks is a target.
# -DSE3BA_CONSUMER_CONFIGURE_ONLY=ON stops after these checks (no consumer target).
cmake_minimum_required(VERSION 3.16)
project(se3ba_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

if(SE3BA_SOURCE_DIR)
  add_subdirectory(${SE3BA_SOURCE_DIR} se3ba)

  if(DEFINED SE3BA_CONSUMER_EXPECT_BUILD_TYPE)
    get_property(_cached CACHE CMAKE_BUILD_TYPE PROPERTY VALUE)
    get_directory_property(_in_se3ba DIRECTORY ${SE3BA_SOURCE_DIR} DEFINITION CMAKE_BUILD_TYPE)
    foreach(_v CMAKE_BUILD_TYPE _cached _in_se3ba)
      if(NOT "${${_v}}" STREQUAL "${SE3BA_CONSUMER_EXPECT_BUILD_TYPE}")
        message(FATAL_ERROR "add_subdirectory(se3ba) changed the build type: ${_v} is "
          "'${${_v}}', the parent set '${SE3BA_CONSUMER_EXPECT_BUILD_TYPE}'")
      endif()
    endforeach()
  endif()
  foreach(_config RELEASE DEBUG)
    get_directory_property(_flags DIRECTORY ${SE3BA_SOURCE_DIR}
      DEFINITION CMAKE_CXX_FLAGS_${_config})
    if(NOT "${_flags}" STREQUAL "${CMAKE_CXX_FLAGS_${_config}}")
      message(FATAL_ERROR "se3ba set its own CMAKE_CXX_FLAGS_${_config}: '${_flags}' instead of "
        "the parent's '${CMAKE_CXX_FLAGS_${_config}}'")
    endif()
  endforeach()
  foreach(_t core_lie_test ceres_manifolds_test io_bal_io_test problems_costs_test ba_solve
             ba_compare bal_tool se3ba_apps bench_core bench_solve se3ba_bench_common)
    if(TARGET ${_t})
      message(FATAL_ERROR "add_subdirectory(se3ba) defined se3ba's target ${_t} in the parent")
    endif()
  endforeach()
  foreach(_t se3ba::core se3ba::io se3ba::ceres se3ba::problems)
    if(NOT TARGET ${_t})
      message(FATAL_ERROR "add_subdirectory(se3ba) did not define ${_t}")
    endif()
  endforeach()
  message(STATUS "se3ba embedded: build type '${CMAKE_BUILD_TYPE}' kept, no test/app/bench target")
else()
  find_package(se3ba REQUIRED)
endif()

if(NOT SE3BA_CONSUMER_CONFIGURE_ONLY)
  add_executable(consumer main.cc)
  target_link_libraries(consumer PRIVATE se3ba::problems)
endif()
