# apps: ba_solve, ba_compare, bal_tool. The only part of se3ba that needs gflags and nlohmann_json.
# The code they share (flags, solve + trace, report, covariance, comparison, subprocess) is a
# private static library, se3ba_apps, which the apps tests link too; it is not installed.
include(GNUInstallDirs)
find_package(gflags REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(_mains ba_solve ba_compare bal_tool)
file(GLOB _lib_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(_m ${_mains})
  list(REMOVE_ITEM _lib_src ${CMAKE_CURRENT_SOURCE_DIR}/${_m}.cc)
endforeach()
add_library(se3ba_apps STATIC ${_lib_src})
target_include_directories(se3ba_apps PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(se3ba_apps
  PUBLIC se3ba::problems Ceres::ceres gflags nlohmann_json::nlohmann_json
  PRIVATE se3ba_warnings)

foreach(_m ${_mains})
  add_executable(${_m} ${_m}.cc)
  target_link_libraries(${_m} PRIVATE se3ba_apps se3ba_warnings)
endforeach()
if(SE3BA_INSTALL)
  install(TARGETS ${_mains} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
