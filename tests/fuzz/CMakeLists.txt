# libFuzzer targets for the BAL and COLMAP readers, the scene validator, and the paths from a BAL
# file or a COLMAP model through a solve and back, the covariance estimate, and the BAL ↔ COLMAP
# conversion.
# A standalone project, built by tests/fuzz/run_fuzzers.sh with clang and
# -fsanitize=fuzzer,address,undefined:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ && cmake --build build-fuzz
# It compiles only the sources the targets need (the readers, atomic output, PLY, stats; for
# colmap_scene, colmap_rig_scene, bal_solve and bal_covariance the core, manifolds and
# problems), instrumented for coverage and with ASan + UBSan.
# The same targets are also built without libFuzzer by tests/robustness/CMakeLists.txt
# (replay_main.cc) to replay the corpus in ctest.
cmake_minimum_required(VERSION 3.16)
project(se3ba_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(SE3BA_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(SE3BA_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers besides libFuzzer")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)  # camera_models.h uses ceres/rotation.h (header only)
find_package(BZip2 REQUIRED)

set(_flags -fsanitize=${SE3BA_FUZZ_SANITIZERS} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
add_library(se3ba_fuzz_problems STATIC
  ${SE3BA_ROOT}/io/src/bal_io.cc
  ${SE3BA_ROOT}/io/src/atomic_file.cc
  ${SE3BA_ROOT}/io/src/bzip2_stream.cc
  ${SE3BA_ROOT}/io/src/text_tokenizer.cc
  ${SE3BA_ROOT}/io/src/errors.cc
  ${SE3BA_ROOT}/io/src/colmap_model.cc
  ${SE3BA_ROOT}/io/src/colmap_binary.cc
  ${SE3BA_ROOT}/io/src/colmap_text.cc
  ${SE3BA_ROOT}/io/src/colmap_bal.cc
  ${SE3BA_ROOT}/io/src/ply.cc
  ${SE3BA_ROOT}/problems/src/stats.cc)
target_include_directories(se3ba_fuzz_problems PUBLIC
  ${SE3BA_ROOT}/core/include ${SE3BA_ROOT}/io/include ${SE3BA_ROOT}/problems/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(se3ba_fuzz_problems PUBLIC Eigen3::Eigen Ceres::ceres BZip2::BZip2)
target_compile_options(se3ba_fuzz_problems PUBLIC ${_flags} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(se3ba_fuzz_problems PUBLIC -fsanitize=${SE3BA_FUZZ_SANITIZERS})

# The colmap_scene, colmap_rig_scene, bal_solve and bal_covariance targets run the scene,
# problem and solve: the core, manifold and problems sources, instrumented the same way.
file(GLOB _solve_sources ${SE3BA_ROOT}/core/src/*.cc ${SE3BA_ROOT}/ceres_manifolds/src/*.cc
  ${SE3BA_ROOT}/problems/src/*.cc)
list(REMOVE_ITEM _solve_sources ${SE3BA_ROOT}/problems/src/stats.cc ${SE3BA_ROOT}/core/src/version.cc)
add_library(se3ba_fuzz_solve STATIC ${_solve_sources})
target_include_directories(se3ba_fuzz_solve PUBLIC ${SE3BA_ROOT}/ceres_manifolds/include)
target_link_libraries(se3ba_fuzz_solve PUBLIC se3ba_fuzz_problems)
target_compile_options(se3ba_fuzz_solve PRIVATE -fsanitize=fuzzer-no-link)

foreach(_target read_bal_txt read_bal_bz2 validate_scene read_colmap_bin read_colmap_txt
    read_colmap_rigs_bin read_colmap_rigs_txt colmap_scene colmap_rig_scene bal_solve bal_covariance bal_colmap)
  add_executable(fuzz_${_target} ${_target}_fuzz.cc)
  target_compile_options(fuzz_${_target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${_target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${_target} PRIVATE se3ba_fuzz_problems)
endforeach()
target_link_libraries(fuzz_colmap_scene PRIVATE se3ba_fuzz_solve)
target_link_libraries(fuzz_colmap_rig_scene PRIVATE se3ba_fuzz_solve)
target_link_libraries(fuzz_bal_solve PRIVATE se3ba_fuzz_solve)
target_link_libraries(fuzz_bal_covariance PRIVATE se3ba_fuzz_solve)
