# Build helpers shared by every module.

# Warnings and build options on a private interface target: never leaked PUBLIC.
add_library(se3ba_warnings INTERFACE)
target_compile_options(se3ba_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(SE3BA_MARCH_NATIVE)
  target_compile_options(se3ba_warnings INTERFACE -march=native)
endif()
if(SE3BA_SANITIZE)
  target_compile_options(se3ba_warnings INTERFACE -fsanitize=${SE3BA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(se3ba_warnings INTERFACE -fsanitize=${SE3BA_SANITIZE})
  if(SE3BA_SANITIZE MATCHES "address")
    # Under ASan (__SANITIZE_ADDRESS__) Eigen stops trusting glibc's 16-byte-aligned malloc and
    # frees through its own handmade_aligned_free; Ceres, built without ASan, allocates Eigen
    # matrices with plain malloc (e.g. GradientChecker::ProbeResults), and freeing those here is a
    # heap-buffer-overflow. Keep Ceres' convention (glibc x86-64 malloc is 16-byte aligned).
    target_compile_definitions(se3ba_warnings INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()
target_compile_definitions(se3ba_warnings INTERFACE $<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN>)

# se3ba_module(NAME <name> ALIAS <alias> DEPS <public deps...>)
# A library from <module>/src/*.cc with public headers in <module>/include.
function(se3ba_module)
  cmake_parse_arguments(M "" "NAME;EXPORT_NAME" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
  add_library(${M_NAME} ${_src})
  add_library(se3ba::${M_EXPORT_NAME} ALIAS ${M_NAME})
  set_target_properties(${M_NAME} PROPERTIES EXPORT_NAME ${M_EXPORT_NAME} OUTPUT_NAME se3ba_${M_EXPORT_NAME})
  target_include_directories(${M_NAME} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_compile_features(${M_NAME} PUBLIC cxx_std_17)
  target_link_libraries(${M_NAME} PUBLIC ${M_DEPS} PRIVATE $<BUILD_INTERFACE:se3ba_warnings> ${M_PRIVATE_DEPS})
endfunction()

# se3ba_tests(LABEL <label> LIBS <libs...>)
# One gtest executable per tests/<dir>/*_test.cc, registered with ctest under LABEL.
function(se3ba_tests)
  cmake_parse_arguments(T "" "LABEL" "LIBS" ${ARGN})
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(_t ${_tests})
    get_filename_component(_name ${_t} NAME_WE)
    set(_exe ${T_LABEL}_${_name})
    add_executable(${_exe} ${_t})
    target_link_libraries(${_exe} PRIVATE ${T_LIBS} Ceres::ceres GTest::gmock GTest::gtest_main se3ba_warnings)
    target_include_directories(${_exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(${_exe} PRIVATE
      SE3BA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      SE3BA_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
      SE3BA_SHARED_BAL_DIR="${PROJECT_SOURCE_DIR}/../shared/data/bal"
      SE3BA_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${_exe} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()
