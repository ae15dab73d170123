// ba_compare: solves one BAL scene with several camera-pose parameterizations from the identical
// start with identical solver options, and writes trace.csv, summary.md, report.json and the
// plots cost_vs_iteration.svg and cost_vs_time.svg (gnuplot) into --out_dir.
#include <gflags/gflags.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "apps/app_common.h"
#include "apps/compare.h"
#include "apps/perturb_flags.h"
#include "apps/process.h"
#include "apps/solve_run.h"
#include "apps/solver_flags.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/generator.h"

DEFINE_string(input, "", "BAL scene (.txt, or .txt.bz2).");
DEFINE_string(parameterizations,
              "ypr,quat,quat_manifold,se3,se3_quat,se3_decoupled,se3_chart,angle_axis_autodiff",
              "Comma-separated parameterizations to run, in this order (default: all of them; "
              "with --update=right the default skips se3_chart, which has no update side).");
DECLARE_string(update);  // solver_flags.cc
DEFINE_string(out_dir, "",
              "Directory for trace.csv, summary.md, report.json and the plots "
              "(created if missing).");
DEFINE_string(gnuplot, "gnuplot", "gnuplot executable (name in PATH or path); empty: no plots.");
DEFINE_bool(progress, false, "Print Ceres' per-iteration progress lines of every run.");

namespace se3ba {
namespace {

constexpr char kUsage[] =
    "solves one BAL scene with several parameterizations and compares their convergence.\n"
    "  ba_compare --input=scene.txt --out_dir=DIR [--parameterizations=ypr,quat,...]\n"
    "             [solver flags as ba_solve] [--rotation_sigma=... (perturbed start)]\n"
    "Writes DIR/trace.csv, DIR/summary.md, DIR/report.json, DIR/cost_vs_iteration.svg and\n"
    "DIR/cost_vs_time.svg (the plots need gnuplot; without it the tool says so and writes the\n"
    "rest). Exit status: 0 done; 2 bad input; 3 every run failed; 4 I/O error; 5 interrupted.";

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

int run() {
  if (FLAGS_input.empty()) throw UsageError("--input is required (a BAL .txt or .txt.bz2 file)");
  if (FLAGS_out_dir.empty()) throw UsageError("--out_dir is required");
  std::vector<Parameterization> parameterizations;
  // The default list leaves se3_chart out under --update=right (it has no update side).
  const bool skip_chart = gflags::GetCommandLineFlagInfoOrDie("parameterizations").is_default &&
                          parse_update_side(FLAGS_update) == UpdateSide::kRight;
  for (const std::string& name : split_list(FLAGS_parameterizations)) {
    const Parameterization p = parse_parameterization_flag(name, "parameterizations");
    if (skip_chart && p == Parameterization::kSE3Chart) {
      std::cout << "ba_compare: --update=right: se3_chart (no update side) is left out\n";
      continue;
    }
    parameterizations.push_back(p);
  }
  if (parameterizations.empty()) throw UsageError("--parameterizations names no parameterization");
  std::vector<BuildOptions> builds;
  for (Parameterization p : parameterizations) builds.push_back(build_options_from_flags(p));
  ceres::Solver::Options solver = solver_options_from_flags();
  solver.minimizer_progress_to_stdout = FLAGS_progress;
  const PerturbOptions perturb = perturb_options_from_flags();
  install_sigint_handler();

  BalScene scene = read_bal(FLAGS_input, make_read_progress(FLAGS_input));
  validate_scene(scene, FLAGS_input);
  solver = solver_options_from_flags(scene.num_cameras());  // --linear_solver=auto needs the shape
  solver.minimizer_progress_to_stdout = FLAGS_progress;
  if (perturbs(perturb)) perturb_scene(&scene, perturb);
  std::error_code ec;
  std::filesystem::create_directories(FLAGS_out_dir, ec);
  if (ec || !std::filesystem::is_directory(FLAGS_out_dir)) {
    throw FileIoError("--out_dir=" + FLAGS_out_dir + ": cannot create the directory" +
                      (ec ? ": " + ec.message() : std::string()));
  }
  const std::string dir = FLAGS_out_dir + "/";

  std::cout << "ba_compare: " << FLAGS_input << ": " << scene.num_cameras() << " cameras, "
            << scene.num_points() << " points, " << scene.num_observations() << " observations\n";
  std::vector<CompareRun> runs;
  bool interrupted = false;
  for (const BuildOptions& build : builds) {
    BaProblem problem(scene, build);
    CompareRun run{to_string(build.parameterization), solve_problem(&problem, solver)};
    std::cout << run.name << ":\n" << human_summary(run.result);
    interrupted = run.result.interrupted;
    runs.push_back(std::move(run));
    if (interrupted) break;
  }

  std::vector<LabelledTrace> traces;
  for (const CompareRun& run : runs) traces.push_back({run.name, &run.result.trace});
  write_trace_csv(dir + "trace.csv", traces, "parameterization");
  const std::string heading =
      "# ba_compare: " + FLAGS_input + "\n\n" + std::to_string(scene.num_cameras()) + " cameras, " +
      std::to_string(scene.num_points()) + " points, " + std::to_string(scene.num_observations()) +
      " observations; convention " + to_string(builds.front().convention) + ", update " +
      update_side_name(builds.front().update) + "; linear solver " +
      ceres::LinearSolverTypeToString(solver.linear_solver_type) + ", " +
      ceres::TrustRegionStrategyTypeToString(solver.trust_region_strategy_type) + ", at most " +
      std::to_string(solver.max_num_iterations) + " iterations" +
      (perturbs(perturb)
           ? "; start perturbed (rotation_sigma " + number(perturb.rotation_sigma) +
                 " deg, translation_sigma " + number(perturb.translation_sigma) + ", point_sigma " +
                 number(perturb.point_sigma) + ", seed " + std::to_string(perturb.seed) + ")"
           : std::string("; start as in the file")) +
      (builds.front().fix_intrinsics ? "; intrinsics fixed" : "; intrinsics free") +
      (interrupted ? "\n\n**Interrupted by SIGINT: later runs are missing.**" : "");
  const std::string summary = summary_markdown(runs, heading);
  write_file_atomically(dir + "summary.md", [&](std::ostream& out) { out << summary; });

  nlohmann::json report = {{"tool", "ba_compare"},
                           {"machine", machine_json()},
                           {"input", input_json(FLAGS_input, scene)},
                           {"model", build_options_json(builds.front())},
                           {"perturbation", perturb_options_json(perturb)},
                           {"solver_options", solver_options_json(solver)},
                           {"best_final_cost", finite_or_null(best_final_cost(runs))},
                           {"interrupted", interrupted},
                           {"runs", nlohmann::json::array()}};
  for (const CompareRun& run : runs) {
    nlohmann::json entry = solve_result_json(run.result);
    entry["parameterization"] = run.name;
    report["runs"].push_back(entry);
  }

  const std::string gnuplot = find_executable(FLAGS_gnuplot);
  nlohmann::json plots = nlohmann::json::array();
  if (gnuplot.empty()) {
    std::cerr << "ba_compare: gnuplot not found (--gnuplot=" << FLAGS_gnuplot
              << "); no plots written (install gnuplot-nox). trace.csv and summary.md are "
                 "written.\n";
  } else {
    const std::string title = std::filesystem::path(FLAGS_input).filename().string();
    render_plot(gnuplot, runs, "iteration", title + ": cost vs iteration",
                dir + "cost_vs_iteration.svg");
    render_plot(gnuplot, runs, "time", title + ": cost vs time", dir + "cost_vs_time.svg");
    plots = {dir + "cost_vs_iteration.svg", dir + "cost_vs_time.svg"};
  }
  report["plots"] = plots;
  write_json_file(dir + "report.json", report);
  std::cout << "\n" << summary << "\nwritten to " << FLAGS_out_dir << "\n";

  if (interrupted) return kExitInterrupted;
  for (const CompareRun& run : runs) {
    if (solution_usable(run.result)) return kExitOk;
  }
  return kExitSolverFailure;
}

}  // namespace
}  // namespace se3ba

int main(int argc, char** argv) {
  se3ba::init_tool(se3ba::kUsage, &argc, &argv);
  return se3ba::run_tool("ba_compare", se3ba::run);
}
