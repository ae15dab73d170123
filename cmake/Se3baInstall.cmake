# Installs headers, libraries, apps and the CMake package se3ba::{core,ceres,problems}.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS se3ba_core se3ba_ceres se3ba_problems
  EXPORT se3baTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(_m core ceres_manifolds problems)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_m}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
# se3ba_warnings is BUILD_INTERFACE only; nothing of it is exported.
install(EXPORT se3baTargets NAMESPACE se3ba:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/se3ba)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/se3baConfig.cmake.in
  ${PROJECT_BINARY_DIR}/se3baConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/se3ba)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/se3baConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/se3baConfig.cmake ${PROJECT_BINARY_DIR}/se3baConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/se3ba)
