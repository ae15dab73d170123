# Benchmarks (issue 6): never part of the default ctest run.
find_package(benchmark REQUIRED)
add_library(se3ba_bench_common STATIC bench_alloc.cc)
target_link_libraries(se3ba_bench_common PUBLIC se3ba::problems benchmark::benchmark PRIVATE se3ba_warnings)
target_compile_definitions(se3ba_bench_common PUBLIC
  SE3BA_SHARED_BAL_DIR="${PROJECT_SOURCE_DIR}/../shared/data/bal")
foreach(_b bench_costs bench_manifolds bench_core)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_b}.cc)
    add_executable(${_b} ${_b}.cc)
    # The allocator lives in an object linked first so it replaces the global operator new.
    target_link_libraries(${_b} PRIVATE se3ba_bench_common se3ba_warnings)
  endif()
endforeach()

if(TARGET se3ba_apps)
  add_executable(bench_solve bench_solve.cc)
  target_link_libraries(bench_solve PRIVATE se3ba_apps se3ba_warnings)
endif()
