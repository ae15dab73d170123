find_package(GTest REQUIRED)
include(GoogleTest)
add_subdirectory(core)
add_subdirectory(ceres)
add_subdirectory(problems)
if(SE3BA_BUILD_APPS)
  add_subdirectory(apps)
endif()

# Embedding (issue 8): install + find_package, add_subdirectory, README snippets.
add_test(NAME consumer_find_package COMMAND ${CMAKE_COMMAND}
  -DMODE=install -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer-install -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
add_test(NAME consumer_add_subdirectory COMMAND ${CMAKE_COMMAND}
  -DMODE=subdirectory -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer-subdir -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
add_test(NAME readme_snippets COMMAND ${CMAKE_COMMAND}
  -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer/main.cc -DREADME=${PROJECT_SOURCE_DIR}/README.md
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_readme_snippets.cmake)
set_tests_properties(consumer_find_package consumer_add_subdirectory readme_snippets
  PROPERTIES LABELS consumer TIMEOUT 900)
# The two consumer builds each compile se3ba's headers; run them one at a time.
set_tests_properties(consumer_find_package consumer_add_subdirectory PROPERTIES RUN_SERIAL TRUE)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/robustness/CMakeLists.txt)
  add_subdirectory(robustness)
endif()
