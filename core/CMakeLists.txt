se3ba_module(NAME se3ba_core EXPORT_NAME core DEPS Eigen3::Eigen)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/version.cc PROPERTIES COMPILE_DEFINITIONS
  "SE3BA_VERSION_STRING=\"${PROJECT_VERSION}\"")
# git_commit() is the commit at build time, not at configure time (cmake/se3ba_git_commit.cmake).
set(_git_commit_source ${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.cc)
add_custom_target(se3ba_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${_git_commit_source}
          -P ${PROJECT_SOURCE_DIR}/cmake/se3ba_git_commit.cmake
  BYPRODUCTS ${_git_commit_source}
  VERBATIM)
target_sources(se3ba_core PRIVATE ${_git_commit_source})
add_dependencies(se3ba_core se3ba_git_commit)
