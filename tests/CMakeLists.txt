find_package(GTest REQUIRED)
# Real data some tests and benchmarks read when present (BAL problems in bal/, COLMAP models in
# colmap/); they skip cleanly without it.
set(SE3BA_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real data for the tests that read it (bal/, colmap/)")
include(GoogleTest)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(ceres)
add_subdirectory(problems)
if(SE3BA_BUILD_APPS)
  add_subdirectory(apps)
  add_subdirectory(colmap)
endif()

# Embedding (label consumer): install + find_package (all components; only se3ba::ceres without
# BZip2), add_subdirectory into a Debug parent, configure-only checks, README snippets. Registered
# only when se3ba is the top project: they configure and build separate projects from this tree.
if(SE3BA_IS_TOP_PROJECT)
  set(_consumer_dir ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
  set(_consumer_tests consumer_add_subdirectory consumer_configure_checks)
  # The install tests need the whole install (apps included); an SE3BA_MARCH_NATIVE=ON build
  # refuses to install (consumer_configure_checks tests that).
  if(SE3BA_INSTALL AND SE3BA_BUILD_APPS AND NOT SE3BA_MARCH_NATIVE)
    list(APPEND _consumer_tests consumer_find_package consumer_ceres_only)
  endif()
  foreach(_test ${_consumer_tests})
    string(REPLACE "consumer_" "" _mode ${_test})
    if(_mode STREQUAL "find_package")
      set(_mode install)
    elseif(_mode STREQUAL "add_subdirectory")
      set(_mode subdirectory)
    endif()
    add_test(NAME ${_test} COMMAND ${CMAKE_COMMAND}
      -DMODE=${_mode} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${PROJECT_BINARY_DIR}/${_test} -DCONSUMER_DIR=${_consumer_dir}
      -P ${_consumer_dir}/run_consumer_test.cmake)
  endforeach()
  add_test(NAME readme_snippets COMMAND ${CMAKE_COMMAND}
    -DSOURCE=${_consumer_dir}/main.cc -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -P ${_consumer_dir}/check_readme_snippets.cmake)
  set_tests_properties(${_consumer_tests} readme_snippets PROPERTIES LABELS consumer TIMEOUT 900)
  # The consumer builds each compile se3ba or its headers with -j2; run them one at a time.
  # consumer_add_subdirectory compiles all of se3ba's libraries (a few minutes on two idle cores).
  set_tests_properties(${_consumer_tests} PROPERTIES RUN_SERIAL TRUE)
  set_tests_properties(consumer_add_subdirectory PROPERTIES TIMEOUT 1800)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/robustness/CMakeLists.txt)
  add_subdirectory(robustness)
endif()
