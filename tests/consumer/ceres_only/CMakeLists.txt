# A project that uses se3ba's SE(3) manifolds only: find_package(se3ba COMPONENTS ceres) must load
# se3ba::ceres and se3ba::core and nothing else (no libbz2, no se3ba::io / se3ba::problems).
# -DSE3BA_CONSUMER_COMPONENTS=<list> asks for other components instead (the driver's negative
# check: `io` with BZip2 unavailable must fail).
cmake_minimum_required(VERSION 3.16)
project(se3ba_ceres_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

set(SE3BA_CONSUMER_COMPONENTS ceres CACHE STRING "Components asked of find_package(se3ba)")
find_package(se3ba REQUIRED COMPONENTS ${SE3BA_CONSUMER_COMPONENTS})

foreach(_t se3ba::ceres se3ba::core)
  if(NOT TARGET ${_t})
    message(FATAL_ERROR "find_package(se3ba COMPONENTS ceres) did not define ${_t}")
  endif()
endforeach()
foreach(_t se3ba::io se3ba::problems BZip2::BZip2)
  if(TARGET ${_t})
    message(FATAL_ERROR "find_package(se3ba COMPONENTS ceres) defined ${_t}")
  endif()
endforeach()

add_executable(ceres_consumer main.cc)
target_link_libraries(ceres_consumer PRIVATE se3ba::ceres)
