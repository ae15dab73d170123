// The apps' shared library: flag parsing into Ceres and build options, list splitting, the
// same-file guard, machine description, trace CSV, JSON writing, the comparison's analysis and
// gnuplot script, and the subprocess runner.
#include <gflags/gflags.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "apps/app_common.h"
#include "apps/compare.h"
#include "apps/perturb_flags.h"
#include "apps/process.h"
#include "apps/solve_run.h"
#include "apps/solver_flags.h"
#include "common/files.h"
#include "common/json.h"

DECLARE_string(linear_solver);
DECLARE_string(preconditioner);
DECLARE_string(sparse_linear_algebra_library);
DECLARE_int32(num_iterations);
DECLARE_int32(num_threads);
DECLARE_string(convention);
DECLARE_string(update);
DECLARE_string(loss);
DECLARE_double(loss_scale);
DECLARE_double(rotation_sigma);

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kScratchPrefix[] = "se3ba_apps_lib_";

TEST(SolverFlagsTest, DefaultLinearSolverIsChosenByTheNumberOfCameras) {
  gflags::FlagSaver saver;
  EXPECT_EQ(FLAGS_linear_solver, "auto");
  EXPECT_EQ(solver_options_from_flags(49).linear_solver_type, ceres::DENSE_SCHUR);
  EXPECT_EQ(solver_options_from_flags(kDenseSchurMaxCameras).linear_solver_type,
            ceres::DENSE_SCHUR);
  EXPECT_EQ(solver_options_from_flags(kDenseSchurMaxCameras + 1).linear_solver_type,
            ceres::SPARSE_SCHUR);
  EXPECT_EQ(solver_options_from_flags().linear_solver_type, ceres::SPARSE_SCHUR);  // unknown
  FLAGS_linear_solver = "sparse_schur";  // an explicit choice wins
  EXPECT_EQ(solver_options_from_flags(49).linear_solver_type, ceres::SPARSE_SCHUR);
}

// A sequence (cameras i and i + 1 see ten points) factors without fill; ten points seen by all
// make the reduced camera system dense.
std::vector<BalObservation> sequence_or_clique(int num_cameras, bool clique) {
  std::vector<BalObservation> observations;
  for (int i = 0; i < num_cameras; ++i) {
    for (int j = 0; j < 10; ++j) {
      for (int k = 0; k < 2; ++k) {
        BalObservation o;
        o.camera = clique ? i : std::min(i + k, num_cameras - 1);
        o.point = clique ? j : 10 * i + j;
        observations.push_back(o);
      }
    }
  }
  return observations;
}

TEST(SolverFlagsTest, DefaultSparseLibraryIsChosenByTheReducedCameraSystem) {
  gflags::FlagSaver saver;
  EXPECT_EQ(FLAGS_sparse_linear_algebra_library, "auto");
  const int n = kDenseSchurMaxCameras + 50;  // sparse_schur by --linear_solver=auto
  const std::vector<BalObservation> sequence = sequence_or_clique(n, false);
  const std::vector<BalObservation> clique = sequence_or_clique(n, true);
  EXPECT_EQ(solver_options_from_flags(n, &sequence).sparse_linear_algebra_library_type,
            ceres::EIGEN_SPARSE);
  EXPECT_EQ(solver_options_from_flags(n, &clique).sparse_linear_algebra_library_type,
            ceres::SUITE_SPARSE);
  EXPECT_EQ(solver_options_from_flags(n).sparse_linear_algebra_library_type,
            ceres::SUITE_SPARSE);  // no observations
  EXPECT_EQ(
      solver_options_json(solver_options_from_flags(n, &sequence))["sparse_linear_algebra_library"],
      "EIGEN_SPARSE");
  FLAGS_linear_solver = "iterative_schur";  // only sparse_schur is chosen for
  EXPECT_EQ(solver_options_from_flags(n, &sequence).sparse_linear_algebra_library_type,
            ceres::SUITE_SPARSE);
  FLAGS_linear_solver = "sparse_schur";
  FLAGS_sparse_linear_algebra_library = "suite_sparse";  // an explicit choice wins
  EXPECT_EQ(solver_options_from_flags(n, &sequence).sparse_linear_algebra_library_type,
            ceres::SUITE_SPARSE);
  FLAGS_sparse_linear_algebra_library = "blas";
  try {
    solver_options_from_flags(n, &sequence);
    FAIL() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--sparse_linear_algebra_library"));
    EXPECT_THAT(e.what(), HasSubstr("auto, suite_sparse"));
  }
}

TEST(SolverFlagsTest, DefaultsWithoutAShapeAreSparseSchurJacobiLevenbergMarquardt) {
  gflags::FlagSaver saver;
  const ceres::Solver::Options options = solver_options_from_flags();
  EXPECT_EQ(options.linear_solver_type, ceres::SPARSE_SCHUR);  // auto, shape unknown
  EXPECT_EQ(options.preconditioner_type, ceres::JACOBI);
  EXPECT_EQ(options.trust_region_strategy_type, ceres::LEVENBERG_MARQUARDT);
  EXPECT_EQ(options.max_num_iterations, 50);
  EXPECT_EQ(options.num_threads, 1);
  const nlohmann::json json = solver_options_json(options);
  EXPECT_EQ(json["linear_solver"], "SPARSE_SCHUR");
  EXPECT_EQ(json["num_iterations"], 50);
}

TEST(SolverFlagsTest, ParsesValuesCaseInsensitivelyAndRejectsUnknownOnes) {
  gflags::FlagSaver saver;
  FLAGS_linear_solver = "Dense_Schur";
  FLAGS_num_iterations = 7;
  EXPECT_EQ(solver_options_from_flags().linear_solver_type, ceres::DENSE_SCHUR);
  EXPECT_EQ(solver_options_from_flags().max_num_iterations, 7);
  FLAGS_linear_solver = "quantum";
  try {
    solver_options_from_flags();
    FAIL() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--linear_solver=quantum"));
    EXPECT_THAT(e.what(), HasSubstr("sparse_schur"));
  }
  FLAGS_linear_solver = "sparse_schur";
  FLAGS_num_threads = 0;
  EXPECT_THROW(solver_options_from_flags(), UsageError);
}

TEST(SolverFlagsTest, BuildOptionsFromFlags) {
  gflags::FlagSaver saver;
  FLAGS_convention = "camera-pose";
  FLAGS_update = "right";
  FLAGS_loss = "cauchy";
  FLAGS_loss_scale = 3;
  FLAGS_num_threads = 3;
  const BuildOptions options = build_options_from_flags(Parameterization::kSE3Quat);
  EXPECT_EQ(options.parameterization, Parameterization::kSE3Quat);
  EXPECT_EQ(options.num_threads, 3) << "the points laid out for the solve's threads";
  EXPECT_EQ(options.convention, Convention::kCameraPose);
  EXPECT_EQ(options.update, UpdateSide::kRight);
  EXPECT_EQ(options.loss, "cauchy");
  const nlohmann::json json = build_options_json(options);
  EXPECT_EQ(json["parameterization"], "se3_quat");
  EXPECT_EQ(json["convention"], "camera-pose");
  EXPECT_EQ(json["update"], "right");
  FLAGS_loss = "l0";
  EXPECT_THROW(build_options_from_flags(Parameterization::kSE3), UsageError);
  FLAGS_loss = "none";
  FLAGS_loss_scale = -1;
  EXPECT_THROW(build_options_from_flags(Parameterization::kSE3), UsageError);
}

TEST(SolverFlagsTest, ParameterizationAndUpdateSideNames) {
  EXPECT_EQ(parse_parameterization_flag("ypr"), Parameterization::kYPR);
  try {
    parse_parameterization_flag("euler", "parameterizations");
    FAIL() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--parameterizations=euler"));
  }
  EXPECT_EQ(parse_update_side("left"), UpdateSide::kLeft);
  EXPECT_EQ(update_side_name(UpdateSide::kRight), "right");
  EXPECT_THROW(parse_update_side("up"), UsageError);
}

TEST(PerturbFlagsTest, SigmasAndSeed) {
  gflags::FlagSaver saver;
  EXPECT_FALSE(perturbs(perturb_options_from_flags()));
  FLAGS_rotation_sigma = 0.5;
  const PerturbOptions options = perturb_options_from_flags();
  EXPECT_TRUE(perturbs(options));
  EXPECT_EQ(perturb_options_json(options)["rotation_sigma_deg"], 0.5);
  FLAGS_rotation_sigma = -1;
  EXPECT_THROW(perturb_options_from_flags(), UsageError);
}

TEST(AppCommonTest, SplitListTrimsAndDropsEmptyItems) {
  EXPECT_EQ(split_list(" a, b,,c "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_TRUE(split_list("").empty());
}

TEST(AppCommonTest, SameFileGuardComparesCanonicalPaths) {
  const testing::ScratchDir dir(kScratchPrefix);
  { std::ofstream(dir.path("in.txt")) << "x"; }
  EXPECT_THROW(check_not_same_file(dir.path("in.txt"), dir.path("./in.txt"), "output"), UsageError);
  EXPECT_NO_THROW(check_not_same_file(dir.path("in.txt"), dir.path("out.txt"), "output"));
  EXPECT_NO_THROW(check_not_same_file(dir.path("in.txt"), "", "output"));
}

TEST(AppCommonTest, MachineDescription) {
  EXPECT_GE(num_cores(), 1);
  EXPECT_FALSE(cpu_model().empty());
  const nlohmann::json json = machine_json();
  EXPECT_EQ(json["num_cores"], num_cores());
  EXPECT_TRUE(json.contains("se3ba_version"));
  EXPECT_TRUE(json.contains("se3ba_commit"));
  EXPECT_TRUE(json["transparent_huge_pages"].is_string());
  EXPECT_EQ(json["malloc_huge_pages"], malloc_uses_huge_pages());
}

TEST(AppCommonTest, InputDescriptionNamesThePathAndTheSizes) {
  BalScene scene;
  scene.cameras.resize(2);
  scene.points.resize(3);
  scene.observations.resize(5);
  const nlohmann::json json = input_json("scene.txt", scene);
  EXPECT_EQ(json["path"], "scene.txt");
  EXPECT_EQ(json["num_cameras"], 2);
  EXPECT_EQ(json["num_points"], 3);
  EXPECT_EQ(json["num_observations"], 5);
}

TEST(AppCommonTest, RunToolMapsExceptionsToExitCodes) {
  EXPECT_EQ(run_tool("t", [] { return 7; }), 7);
  EXPECT_EQ(run_tool("t", []() -> int { throw FileIoError("x"); }), kExitIoError);
  EXPECT_EQ(run_tool("t", []() -> int { throw FileFormatError("x"); }), kExitBadInput);
  EXPECT_EQ(run_tool("t", []() -> int { throw UsageError("x"); }), kExitBadInput);
  EXPECT_EQ(run_tool("t", []() -> int { throw std::logic_error("x"); }), kExitInternalError);
}

TEST(AppCommonTest, ReadProgressOnlyForLargeFiles) {
  const testing::ScratchDir dir(kScratchPrefix);
  { std::ofstream(dir.path("f.txt")) << std::string(100, 'x'); }
  EXPECT_FALSE(make_read_progress(dir.path("f.txt")));
  EXPECT_TRUE(make_read_progress(dir.path("f.txt"), 10));
}

TEST(AppCommonTest, ReadProgressPrintsThePathOnceAndEachTenthOnce) {
  const testing::ScratchDir dir(kScratchPrefix);
  { std::ofstream(dir.path("f.txt")) << std::string(100, 'x'); }
  const auto progress = make_read_progress(dir.path("f.txt"), 10);
  ::testing::internal::CaptureStderr();
  for (const double fraction : {0.01, 0.02, 0.05, 0.25, 0.25, 0.6, 1.0}) progress(fraction);
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(printed,
            "reading " + dir.path("f.txt") + ": 10% 20% 30% 40% 50% 60% 70% 80% 90% 100%\n");
}

TEST(AppCommonTest, WriteJsonFileWritesNullForNonFinite) {
  const testing::ScratchDir dir(kScratchPrefix);
  write_json_file(dir.path("a.json"), {{"x", 1.5}, {"y", finite_or_null(std::nan(""))}});
  const nlohmann::json back = testing::read_json(dir.path("a.json"));
  EXPECT_EQ(back["x"], 1.5);
  EXPECT_TRUE(back["y"].is_null());
  EXPECT_THROW(write_json_file(dir.path("no/dir/a.json"), {}), FileIoError);
}

std::vector<TraceRow> make_trace(const std::vector<std::pair<double, bool>>& costs) {
  std::vector<TraceRow> trace;
  for (std::size_t i = 0; i < costs.size(); ++i) {
    TraceRow row;
    row.iteration = static_cast<int>(i);
    row.cost = costs[i].first;
    row.step_is_successful = costs[i].second;
    row.cumulative_time_s = 0.5 * i;
    trace.push_back(row);
  }
  return trace;
}

TEST(TraceTest, CsvHasOneRowPerIterationAndNoNonFiniteNumber) {
  const testing::ScratchDir dir(kScratchPrefix);
  std::vector<TraceRow> trace = make_trace({{10, false}, {5, true}});
  trace[1].trust_region_radius = std::numeric_limits<double>::infinity();
  write_trace_csv(dir.path("t.csv"), {{"a", &trace}, {"b", &trace}}, "run");
  const std::string csv = testing::read_bytes(dir.path("t.csv"));
  EXPECT_EQ(csv.rfind("run,iteration,cost,", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_THAT(csv, HasSubstr("b,1,5,"));
  EXPECT_THAT(csv, ::testing::Not(HasSubstr("inf")));
}

TEST(TraceTest, CallbackRecordsIterations) {
  TraceCallback callback;
  ceres::IterationSummary summary;
  summary.iteration = 3;
  summary.cost = 2.5;
  summary.step_is_successful = true;
  EXPECT_EQ(callback(summary), ceres::SOLVER_CONTINUE);
  ASSERT_EQ(callback.rows().size(), 1u);
  EXPECT_EQ(callback.rows()[0].iteration, 3);
  EXPECT_EQ(callback.rows()[0].cost, 2.5);
  EXPECT_FALSE(callback.interrupted());
}

TEST(SolveRunTest, RecentRelativeDecreaseFollowsTheCurrentIterate) {
  // Iteration 0 at 13, then 12, a rejected candidate at 50, 11, 10: over the last 3, (12 − 10) /
  // (3 · 10); over all 4, (13 − 10) / (4 · 10).
  const std::vector<TraceRow> s =
      make_trace({{13, false}, {12, true}, {50, false}, {11, true}, {10, true}});
  EXPECT_DOUBLE_EQ(recent_relative_decrease(s, 3), 2.0 / 30);
  EXPECT_DOUBLE_EQ(recent_relative_decrease(s, 4), 3.0 / 40);
  EXPECT_DOUBLE_EQ(recent_relative_decrease(s, 10), 3.0 / 40);
  // A last step rejected keeps the current cost: over the last 1, nothing fell.
  EXPECT_EQ(recent_relative_decrease(make_trace({{13, false}, {12, true}, {20, false}}), 1), 0.0);
  EXPECT_TRUE(std::isnan(recent_relative_decrease(make_trace({{13, false}}))));
  EXPECT_TRUE(std::isnan(recent_relative_decrease(make_trace({}))));
  EXPECT_TRUE(std::isnan(recent_relative_decrease(make_trace({{1, false}, {0, true}}))));
}

TEST(SolveRunTest, HumanSummarySaysHowFastAnUnconvergedCostStillFalls) {
  SolveResult result;
  result.trace = make_trace({{13, false}, {12, true}, {11, true}});
  result.summary.termination_type = ceres::NO_CONVERGENCE;
  EXPECT_THAT(human_summary(result),
              HasSubstr("not converged: over the last 2 iterations the cost fell by 0.091 of "
                        "itself per iteration"));
  result.summary.termination_type = ceres::CONVERGENCE;
  EXPECT_THAT(human_summary(result), Not(HasSubstr("not converged")));
  result.summary.termination_type = ceres::NO_CONVERGENCE;
  result.interrupted = true;  // a signal's stop is said as such
  EXPECT_THAT(human_summary(result), Not(HasSubstr("not converged")));
}

TEST(CompareTest, IterateCostsKeepTheAcceptedCostOverRejectedSteps) {
  const auto costs = iterate_costs(make_trace({{10, false}, {12, false}, {4, true}, {9, false}}));
  EXPECT_EQ(costs, (std::vector<double>{10, 10, 4, 4}));
}

TEST(CompareTest, FirstReachFindsTheFirstIterateWithinTheTolerance) {
  const auto trace = make_trace({{10, false}, {1.01, true}, {1.000001, true}, {1.0, true}});
  const Reach r2 = first_reach(trace, 1.0, 1e-2);
  EXPECT_TRUE(r2.reached);
  EXPECT_EQ(r2.iteration, 1);
  EXPECT_EQ(r2.time_s, 0.5);
  EXPECT_EQ(first_reach(trace, 1.0, 1e-5).iteration, 2);
  EXPECT_FALSE(first_reach(trace, 0.5, 1e-6).reached);
  EXPECT_FALSE(first_reach(trace, std::nan(""), 1e-6).reached);
}

CompareRun fake_run(const std::string& name, double final_cost, bool usable = true) {
  CompareRun run;
  run.name = name;
  run.result.trace = make_trace({{100, false}, {final_cost, true}});
  run.result.summary.initial_cost = 100;
  run.result.summary.final_cost = final_cost;
  run.result.summary.termination_type = usable ? ceres::CONVERGENCE : ceres::FAILURE;
  run.result.summary.num_successful_steps = 1;
  run.result.summary.num_unsuccessful_steps = 0;
  run.result.summary.total_time_in_seconds = 0.5;
  run.result.final_rms_px = 0.5;
  return run;
}

TEST(CompareTest, BestFinalCostIgnoresFailedRuns) {
  // Summary::IsSolutionUsable needs a non-FAILURE termination.
  const std::vector<CompareRun> runs = {fake_run("a", 2.0), fake_run("b", 1.0, false),
                                        fake_run("c", 1.5)};
  EXPECT_EQ(best_final_cost(runs), 1.5);
  EXPECT_TRUE(std::isnan(best_final_cost({})));
}

TEST(CompareTest, SummaryTableHasARowPerRun) {
  const std::string md =
      summary_markdown({fake_run("ypr", 2.0), fake_run("se3", 1.0)}, "# heading");
  EXPECT_EQ(md.rfind("# heading", 0), 0u);
  EXPECT_THAT(md, HasSubstr("| parameterization | final cost |"));
  EXPECT_THAT(md, HasSubstr("| ypr | 2.000000000e+00 |"));
  EXPECT_THAT(md, HasSubstr("| se3 | 1.000000000e+00 | 0.5000 | 1 | 1 |"));
}

TEST(CompareTest, GnuplotScriptPlotsEveryRunOnLogScales) {
  const std::string script =
      gnuplot_script({fake_run("ypr", 2.0), fake_run("se3", 1.0)}, "time", "t", "/x/out.svg");
  EXPECT_THAT(script, HasSubstr("set terminal svg"));
  EXPECT_THAT(script, HasSubstr("set output '/x/out.svg'"));
  EXPECT_THAT(script, HasSubstr("set logscale y"));
  EXPECT_THAT(script, HasSubstr("title 'ypr'"));
  EXPECT_THAT(script, HasSubstr("title 'se3'"));
  EXPECT_THAT(script, HasSubstr("wall time"));
}

TEST(CompareTest, RenderPlotWritesAnSvgWhenGnuplotIsThere) {
  if (find_executable("gnuplot").empty()) GTEST_SKIP() << "gnuplot not installed";
  const testing::ScratchDir dir(kScratchPrefix);
  render_plot("gnuplot", {fake_run("se3", 1.0)}, "iteration", "t", dir.path("p.svg"));
  EXPECT_THAT(testing::read_bytes(dir.path("p.svg")), HasSubstr("<svg"));
  EXPECT_THROW(render_plot("false", {fake_run("se3", 1.0)}, "iteration", "t", dir.path("q.svg")),
               FileIoError);
  EXPECT_FALSE(fs::exists(dir.path("q.svg")));
}

TEST(ProcessTest, RunsAndCapturesOutputAndStatus) {
  const ProcessResult ok = run_process({"sh", "-c", "echo out; echo err 1>&2; exit 3"});
  EXPECT_EQ(ok.exit_code, 3);
  EXPECT_THAT(ok.output, HasSubstr("out"));
  EXPECT_THAT(ok.output, HasSubstr("err"));
  EXPECT_EQ(run_process({"sh", "-c", "kill -INT $$"}).exit_code, 128 + SIGINT);
  EXPECT_EQ(run_process({"/nonexistent/program"}).exit_code, -1);
  EXPECT_FALSE(find_executable("sh").empty());
  EXPECT_TRUE(find_executable("se3ba-no-such-program").empty());
}

TEST(ProcessTest, KillsAtTheTimeoutAndInterruptsOnTheMarker) {
  ProcessOptions slow;
  slow.timeout_s = 0.2;
  const ProcessResult killed = run_process({"sleep", "30"}, slow);
  EXPECT_TRUE(killed.timed_out);
  EXPECT_EQ(killed.signal, SIGKILL);
  EXPECT_EQ(killed.exit_code, 128 + SIGKILL);
  ProcessOptions marked;
  marked.timeout_s = 30;
  marked.interrupt_after = "ready";
  const ProcessResult r = run_process(
      {"sh", "-c", "trap 'echo got it; exit 7' INT; echo ready; while :; do sleep 0.01; done"},
      marked);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.interrupts_sent, 1);
  EXPECT_EQ(r.exit_code, 7) << r.output;
  EXPECT_THAT(r.output, HasSubstr("got it"));
}

TEST(ProcessTest, ReturnsWhenTheChildExitsThoughItsOutputStaysOpen) {
  // The background sleep keeps the output pipe open for 10 s after sh has exited.
  const auto start = std::chrono::steady_clock::now();
  const ProcessResult r = run_process({"sh", "-c", "(sleep 10 &); echo done; exit 2"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 8.0);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output, "done\n");
}

TEST(ProcessTest, RunsAFunctionInAChild) {
  const ProcessResult r = run_in_child([] {
    std::printf("from the child\n");
    return 4;
  });
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_EQ(r.output, "from the child\n");
  EXPECT_GT(r.max_rss_kb, 0);
  const ProcessResult thrown = run_in_child([]() -> int { throw std::runtime_error("no"); });
  EXPECT_EQ(thrown.exit_code, kChildUncaught);
  EXPECT_THAT(thrown.output, HasSubstr("uncaught no"));
  if (terminal_available()) {  // a terminal's "\r\n" arrives as "\n"
    ProcessOptions terminal;
    terminal.terminal = true;
    EXPECT_EQ(run_process({"sh", "-c", "echo a; echo b"}, terminal).output, "a\nb\n");
  }
}

}  // namespace
}  // namespace se3ba
