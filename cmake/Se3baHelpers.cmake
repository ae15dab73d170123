# Build helpers shared by every module.

# Two private interface targets, linked only inside se3ba's build (never exported, never PUBLIC):
#   se3ba_build_options: code-generation options of se3ba's own targets: -march=native
#     (SE3BA_MARCH_NATIVE), the sanitizers (SE3BA_SANITIZE) and Debug's NaN-initialized matrices.
#   se3ba_warnings: -Wall -Wextra -Wpedantic (SE3BA_WARNINGS); it links se3ba_build_options, so
#     every target that links se3ba_warnings (libraries, tests, apps, benchmarks) gets both.
add_library(se3ba_build_options INTERFACE)
if(SE3BA_MARCH_NATIVE)
  target_compile_options(se3ba_build_options INTERFACE -march=native)
endif()
if(SE3BA_SANITIZE)
  target_compile_options(se3ba_build_options INTERFACE
    -fsanitize=${SE3BA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(se3ba_build_options INTERFACE -fsanitize=${SE3BA_SANITIZE})
  if(SE3BA_SANITIZE MATCHES "address")
    # Under ASan (__SANITIZE_ADDRESS__) Eigen stops trusting glibc's 16-byte-aligned malloc and
    # frees through its own handmade_aligned_free; Ceres, built without ASan, allocates Eigen
    # matrices with plain malloc (e.g. GradientChecker::ProbeResults), and freeing those here is a
    # heap-buffer-overflow. Keep Ceres' convention (glibc x86-64 malloc is 16-byte aligned).
    target_compile_definitions(se3ba_build_options INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()
target_compile_definitions(se3ba_build_options INTERFACE
  $<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN>)

add_library(se3ba_warnings INTERFACE)
if(SE3BA_WARNINGS)
  target_compile_options(se3ba_warnings INTERFACE -Wall -Wextra -Wpedantic)
endif()
target_link_libraries(se3ba_warnings INTERFACE se3ba_build_options)

# se3ba_module(NAME <name> EXPORT_NAME <name> DEPS <public deps...> PRIVATE_DEPS <deps...>)
# A library se3ba::<EXPORT_NAME> from <module>/src/*.cc with public headers in <module>/include.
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
  # Static libraries that can go into a shared one, unless the parent project decides.
  if(NOT DEFINED CMAKE_POSITION_INDEPENDENT_CODE)
    set_target_properties(${M_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
endfunction()

# se3ba_tests(LABEL <label> LIBS <libs...> [DEFINITIONS <defs...>] [DEPENDS <targets...>]
#             [TIMEOUT <seconds>] [UNDISCOVERED <stems...>])
# One gtest executable <label>_<stem> per tests/<dir>/<stem>.cc (*_test.cc), its tests registered
# with ctest under LABEL (each with TIMEOUT, if given); DEFINITIONS are added to its compile
# definitions, DEPENDS are built before it. An UNDISCOVERED stem is built but not registered:
# the caller adds its ctest test.
function(se3ba_tests)
  cmake_parse_arguments(T "" "LABEL;TIMEOUT" "LIBS;DEFINITIONS;DEPENDS;UNDISCOVERED" ${ARGN})
  set(_properties LABELS ${T_LABEL})
  if(T_TIMEOUT)
    list(APPEND _properties TIMEOUT ${T_TIMEOUT})
  endif()
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(_t ${_tests})
    get_filename_component(_name ${_t} NAME_WE)
    set(_exe ${T_LABEL}_${_name})
    add_executable(${_exe} ${_t})
    target_link_libraries(${_exe} PRIVATE ${T_LIBS} Ceres::ceres GTest::gmock GTest::gtest_main se3ba_warnings)
    target_include_directories(${_exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(${_exe} PRIVATE ${T_DEFINITIONS}
      SE3BA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      SE3BA_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
      SE3BA_SHARED_BAL_DIR="${SE3BA_TEST_DATA_DIR}/bal"
      SE3BA_BINARY_DIR="${PROJECT_BINARY_DIR}")
    if(T_DEPENDS)
      add_dependencies(${_exe} ${T_DEPENDS})
    endif()
    if(NOT _name IN_LIST T_UNDISCOVERED)
      gtest_discover_tests(${_exe} PROPERTIES ${_properties} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endfunction()
