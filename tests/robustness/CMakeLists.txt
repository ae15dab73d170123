# Robustness suite, ctest label `robustness`: the bad-input table through read_bal and
# ba_solve, numerical stress, results never lost (SIGINT, --output onto the input), bounded
# memory on absurd headers, COLMAP models mutated in structure through scene, problem and back,
# and the replay of the fuzz corpus (tests/fuzz) without libFuzzer.
# Tests that run ba_solve get its path as SE3BA_BA_SOLVE and skip when the apps are not built.
se3ba_tests(LABEL robustness LIBS se3ba::problems)

file(GLOB _robustness_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(_t ${_robustness_tests})
  get_filename_component(_name ${_t} NAME_WE)
  if(TARGET ba_solve AND TARGET se3ba_apps)
    target_link_libraries(robustness_${_name} PRIVATE se3ba_apps)
    target_compile_definitions(robustness_${_name} PRIVATE SE3BA_BA_SOLVE="$<TARGET_FILE:ba_solve>")
    add_dependencies(robustness_${_name} ba_solve)
  else()  # the child-process runner of the apps, without the apps
    target_sources(robustness_${_name} PRIVATE ${PROJECT_SOURCE_DIR}/apps/process.cc)
    target_include_directories(robustness_${_name} PRIVATE ${PROJECT_SOURCE_DIR})
  endif()
endforeach()

# Fuzz corpus replay: the libFuzzer entry points of tests/fuzz, driven by replay_main.cc over
# tests/fuzz/corpus/<target>/ (seeds and every past finding). FuzzedDataProvider.h ships with
# clang; without it the validate_scene replay is not built.
set(_fuzz_dir ${PROJECT_SOURCE_DIR}/tests/fuzz)
find_package(BZip2 REQUIRED)
file(GLOB _fdp_candidates /usr/lib/llvm-*/lib/clang/*/include/fuzzer/FuzzedDataProvider.h)
set(_fuzz_targets read_bal_txt read_bal_bz2 read_colmap_bin read_colmap_txt
  read_colmap_rigs_bin read_colmap_rigs_txt colmap_scene colmap_rig_scene bal_solve
  bal_covariance bal_colmap)
if(_fdp_candidates)
  list(GET _fdp_candidates 0 _fdp)
  configure_file(${_fdp} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_include/fuzzer/FuzzedDataProvider.h
    COPYONLY)
  list(APPEND _fuzz_targets validate_scene)
endif()
foreach(_f ${_fuzz_targets})
  set(_exe robustness_fuzz_replay_${_f})
  add_executable(${_exe} ${_fuzz_dir}/${_f}_fuzz.cc ${_fuzz_dir}/replay_main.cc)
  target_include_directories(${_exe} PRIVATE ${_fuzz_dir} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_include)
  target_link_libraries(${_exe} PRIVATE se3ba::problems BZip2::BZip2 se3ba_warnings)
  add_test(NAME robustness_fuzz_replay_${_f} COMMAND ${_exe} ${_fuzz_dir}/corpus/${_f})
  # As run_fuzzers.sh: Ceres logs every failed evaluation of a bad input; only FATAL matters.
  set_tests_properties(robustness_fuzz_replay_${_f} PROPERTIES LABELS robustness TIMEOUT 120
    ENVIRONMENT GLOG_minloglevel=3)
endforeach()
