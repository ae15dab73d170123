# COLMAP as the oracle (label colmap): Debian's colmap 3.8 (scripts/install_deps.sh installs it),
# the tools built here, and ../shared/data/colmap when present.
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(_t ${_tests})
  get_filename_component(_name ${_t} NAME_WE)
  set(_exe colmap_${_name})
  add_executable(${_exe} ${_t})
  target_link_libraries(${_exe} PRIVATE se3ba_apps Ceres::ceres GTest::gmock GTest::gtest_main
    se3ba_warnings)
  target_include_directories(${_exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${_exe} PRIVATE
    SE3BA_BA_SOLVE="$<TARGET_FILE:ba_solve>"
    SE3BA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${_exe} ba_solve)
  gtest_discover_tests(${_exe} PROPERTIES LABELS colmap TIMEOUT 300 DISCOVERY_TIMEOUT 60)
endforeach()
