# Installs headers, libraries, apps and the CMake package se3ba with one component per library:
#   find_package(se3ba [COMPONENTS core io ceres problems])   (default: all four)
# Each component is its own export set and targets file, so se3baConfig.cmake loads (and finds the
# dependencies of) only the requested components and the ones they need.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_se3ba_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/se3ba)
foreach(_c core io ceres problems)
  install(TARGETS se3ba_${_c}
    EXPORT se3ba_${_c}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # se3ba_warnings and se3ba_build_options are BUILD_INTERFACE only; nothing of them is exported.
  install(EXPORT se3ba_${_c} NAMESPACE se3ba:: FILE se3ba_${_c}-targets.cmake
    DESTINATION ${_se3ba_cmake_dir})
endforeach()
foreach(_m core io ceres_manifolds problems)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_m}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

# libbz2 is a private dependency of se3ba::io; a static se3ba_io still needs it at the consumer's
# link ($<LINK_ONLY:BZip2::BZip2> in its exported interface), a shared one does not.
get_target_property(_se3ba_io_type se3ba_io TYPE)
if(_se3ba_io_type STREQUAL "STATIC_LIBRARY")
  set(SE3BA_IO_NEEDS_BZIP2 TRUE)
else()
  set(SE3BA_IO_NEEDS_BZIP2 FALSE)
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/se3baConfig.cmake.in
  ${PROJECT_BINARY_DIR}/se3baConfig.cmake
  INSTALL_DESTINATION ${_se3ba_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/se3baConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/se3baConfig.cmake ${PROJECT_BINARY_DIR}/se3baConfigVersion.cmake
  DESTINATION ${_se3ba_cmake_dir})
