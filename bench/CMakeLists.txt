# Benchmarks: never part of the default ctest run.
find_package(benchmark REQUIRED)
add_library(se3ba_bench_common STATIC bench_alloc.cc)
target_link_libraries(se3ba_bench_common PUBLIC se3ba::problems benchmark::benchmark PRIVATE se3ba_warnings)
target_compile_definitions(se3ba_bench_common PUBLIC
  SE3BA_SHARED_BAL_DIR="${PROJECT_SOURCE_DIR}/../shared/data/bal")
foreach(_b bench_costs bench_manifolds bench_core bench_io)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_b}.cc)
    add_executable(${_b} ${_b}.cc)
    # The allocator lives in an object linked first so it replaces the global operator new.
    target_link_libraries(${_b} PRIVATE se3ba_bench_common se3ba_warnings)
  endif()
endforeach()

if(TARGET se3ba_apps)
  add_executable(bench_solve bench_solve.cc)
  target_link_libraries(bench_solve PRIVATE se3ba_apps se3ba_warnings)
  # The camera block's layout against Ceres' Schur solvers, on synthetic residuals.
  add_executable(bench_schur_blocks bench_schur_blocks.cc)
  target_link_libraries(bench_schur_blocks PRIVATE Ceres::ceres gflags se3ba_warnings)
endif()
# The core-to-core latency probe (core_latency.h) that the scripts record beside two-thread runs.
find_package(Threads REQUIRED)
add_executable(core_latency core_latency.cc)
target_link_libraries(core_latency PRIVATE Threads::Threads se3ba_warnings)

# A smoke test of the runner (≈ 1 s, default label): a tiny generated scene, one repetition, the
# table printed with the baseline (built as Ceres' example builds it) and a candidate row whose
# time-to-1e-4 and 1e-6 columns are numbers.
if(TARGET bench_solve AND SE3BA_BUILD_TESTS)
  add_test(NAME bench_solve_smoke
           COMMAND bench_solve --bench_generate_layout=trajectory --bench_generate_cameras=8
                   --bench_generate_points=300 --bench_reps=1 --bench_threads=1
                   --bench_parameterizations=se3_chart --bench_iterations=30
                   --bench_function_tolerance=0)
  set_tests_properties(bench_solve_smoke PROPERTIES LABELS apps TIMEOUT 120
    PASS_REGULAR_EXPRESSION
    "angle_axis_autodiff \\(Ceres example options\\) \\| [0-9.]+ \\| 1\\.000 .*\n\\| se3_chart \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9]+ \\| [0-9.]+ \\| [0-9.]+ \\| [0-9]+ \\|")
  # A candidate with a pivot, a linear solver, a preconditioner, postordering and a point layout
  # of its own, and no baseline (ratios nan).
  add_test(NAME bench_solve_candidate_settings
           COMMAND bench_solve --bench_generate_layout=ring --bench_generate_cameras=6
                   --bench_generate_points=200 --bench_reps=1 --bench_threads=1 --bench_best_cost=-1
                   --bench_baseline=false --bench_iterations=5
                   --bench_parameterizations=se3_chart@world_origin/linear_solver=iterative_schur/preconditioner=schur_jacobi/use_postordering/point_threads=2)
  set_tests_properties(bench_solve_candidate_settings PROPERTIES LABELS apps TIMEOUT 120
    PASS_REGULAR_EXPRESSION
    "\\| se3_chart@world_origin/linear_solver=iterative_schur/preconditioner=schur_jacobi/use_postordering/point_threads=2 \\| [0-9.]+ \\| nan \\|")
  # Three layouts of one tiny problem and the Schur structure Ceres picked for each (the runner
  # fails if their final costs differ: the padded columns change nothing the residuals see).
  add_test(NAME bench_schur_blocks_smoke
           COMMAND bench_schur_blocks --cameras=6 --points=200 --observations=4 --iterations=3
                   --reps=1)
  set_tests_properties(bench_schur_blocks_smoke PROPERTIES LABELS apps TIMEOUT 120
    PASS_REGULAR_EXPRESSION
    "\\| 16 \\| 2,3,d \\| [0-9.]+ \\| 1\\.000 \\|.*\n\\| 9\\+9 \\| 2,3,9 \\| [0-9.]+ \\| [0-9.]+ \\|.*\n\\| 6\\+6\\+6 \\| 2,3,6 \\| [0-9.]+ \\| [0-9.]+ \\|")
  # compare_colmap.py against colmap bundle_adjuster on a small FULL_OPENCV model with a camera
  # per image (many rejected steps): one row of the table. The script itself checks that the
  # final cost it reads from COLMAP's iteration lines is the one COLMAP's report prints.
  find_program(SE3BA_COLMAP colmap)
  find_package(Python3 COMPONENTS Interpreter)
  if(SE3BA_COLMAP AND Python3_Interpreter_FOUND AND TARGET bal_tool AND TARGET ba_solve)
    set(_smoke ${CMAKE_CURRENT_BINARY_DIR}/compare_colmap_smoke)
    add_test(NAME compare_colmap_smoke
             COMMAND bash -c "rm -rf '${_smoke}' && mkdir -p '${_smoke}' && '$<TARGET_FILE:bal_tool>' generate --format=colmap --camera_model=full_opencv --layout=ring --num_cameras=8 --num_points=300 --seed=7 --shared_camera=false --output='${_smoke}/full_opencv' > /dev/null && '${Python3_EXECUTABLE}' '${CMAKE_CURRENT_SOURCE_DIR}/compare_colmap.py' --ba_solve '$<TARGET_FILE:ba_solve>' --one_core --reps 1 '${_smoke}/full_opencv'")
    set_tests_properties(compare_colmap_smoke PROPERTIES LABELS colmap TIMEOUT 300
      PASS_REGULAR_EXPRESSION "\\| full_opencv \\| as given \\| [0-9.]+ / [0-9.]+ \\| [0-9.]+ \\| ")
  endif()
  # The I/O benchmarks run (statue40's size only, one short repetition) and report their rates.
  add_test(NAME bench_io_smoke
           COMMAND bench_io --benchmark_filter=/40$ --benchmark_min_time=0.01)
  set_tests_properties(bench_io_smoke PROPERTIES LABELS apps TIMEOUT 120
    PASS_REGULAR_EXPRESSION "BM_ReadColmap/binary/40 .*bytes_per_second=.*\n(.*\n)*BM_WriteBal/40 .*bytes_per_second=")
  # The probe prints a round trip in ns and the parallel compute fraction, or says why it cannot
  # (one CPU): free, and pinned to one CPU.
  add_test(NAME core_latency_probe COMMAND core_latency)
  set_tests_properties(core_latency_probe PROPERTIES LABELS apps TIMEOUT 60
    PASS_REGULAR_EXPRESSION "^core-to-core round trip (\\(CPUs [0-9]+ and [0-9]+\\): [0-9]+\\.[0-9] ns. parallel compute [0-9]+\\.[0-9][0-9]|: n/a \\(this process may run on one CPU only\\))\n$")
  add_test(NAME core_latency_probe_one_cpu COMMAND taskset -c 0 $<TARGET_FILE:core_latency>)
  set_tests_properties(core_latency_probe_one_cpu PROPERTIES LABELS apps TIMEOUT 60
    PASS_REGULAR_EXPRESSION "^core-to-core round trip: n/a \\(this process may run on one CPU only\\)\n$")
endif()
