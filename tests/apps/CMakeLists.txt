# apps tests (label apps): each tools_*_test.cc / *_test.cc here is a gtest executable
# apps_<stem>, linked with the apps' own library, and told where the built tools are. The tools
# are built first (add_dependencies).
# real_data_test.cc runs on ../shared/data/bal (skips when absent) under the label apps_real,
# registered as one ctest test with a timeout.
set(_tool_defs
  SE3BA_BA_SOLVE="$<TARGET_FILE:ba_solve>"
  SE3BA_BA_COMPARE="$<TARGET_FILE:ba_compare>"
  SE3BA_BAL_TOOL="$<TARGET_FILE:bal_tool>")
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(_t ${_tests})
  get_filename_component(_name ${_t} NAME_WE)
  set(_exe apps_${_name})
  add_executable(${_exe} ${_t})
  target_link_libraries(${_exe} PRIVATE se3ba_apps Ceres::ceres GTest::gmock GTest::gtest_main
    se3ba_warnings)
  target_include_directories(${_exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${_exe} PRIVATE ${_tool_defs}
    SE3BA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SE3BA_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    SE3BA_SHARED_BAL_DIR="${PROJECT_SOURCE_DIR}/../shared/data/bal"
    SE3BA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(${_exe} ba_solve ba_compare bal_tool)
  if(_name STREQUAL "real_data_test")
    add_test(NAME apps_real_data COMMAND ${_exe})
    set_tests_properties(apps_real_data PROPERTIES LABELS apps_real TIMEOUT 600)
  else()
    gtest_discover_tests(${_exe} PROPERTIES LABELS apps TIMEOUT 120 DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
