# A project that embeds se3ba the way a user's existing Ceres project would.
# Mode 1 (default): find_package(se3ba) against an installed tree (CMAKE_PREFIX_PATH).
# Mode 2: -DSE3BA_SOURCE_DIR=<checkout> uses add_subdirectory instead.
cmake_minimum_required(VERSION 3.16)
project(se3ba_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

if(SE3BA_SOURCE_DIR)
  set(SE3BA_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(SE3BA_BUILD_APPS OFF CACHE BOOL "" FORCE)
  set(SE3BA_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  add_subdirectory(${SE3BA_SOURCE_DIR} se3ba)
else()
  find_package(se3ba REQUIRED)
endif()

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE se3ba::problems)
