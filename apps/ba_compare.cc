// ba_compare: solves one BAL scene or COLMAP sparse model with several camera-pose
// parameterizations from the identical start with identical solver options, and writes
// trace.csv, summary.md, report.json and the plots cost_vs_iteration.svg and cost_vs_time.svg
// (gnuplot) into --out_dir.
#include <gflags/gflags.h>

#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "apps/app_common.h"
#include "apps/colmap_app.h"
#include "apps/colmap_flags.h"
#include "apps/compare.h"
#include "apps/perturb_flags.h"
#include "apps/process.h"
#include "apps/solve_run.h"
#include "apps/solver_flags.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/generator.h"

DEFINE_string(input, "",
              "BAL scene (.txt, or .txt.bz2), or a COLMAP sparse model folder (see "
              "--input_format, --refine_*, --fix_images, --gauge).");
DEFINE_string(parameterizations,
              "ypr,quat,quat_manifold,se3,se3_quat,se3_decoupled,se3_chart,angle_axis_autodiff",
              "Comma-separated parameterizations to run, in this order (default: all of them; "
              "with --update=right the default skips se3_chart, which has no update side).");
DECLARE_string(update);  // solver_flags.cc
DECLARE_string(gauge);   // colmap_flags.cc
DECLARE_bool(refine_focal_length);
DECLARE_bool(refine_principal_point);
DECLARE_bool(refine_extra_params);
DEFINE_string(out_dir, "",
              "Directory for trace.csv, summary.md, report.json and the plots "
              "(created if missing).");
DEFINE_string(gnuplot, "gnuplot", "gnuplot executable (name in PATH or path); empty: no plots.");
DEFINE_bool(progress, false, "Print Ceres' per-iteration progress lines of every run.");

namespace se3ba {
namespace {

constexpr char kUsage[] =
    "solves one BAL scene or COLMAP model with several parameterizations and compares their\n"
    "convergence.\n"
    "  ba_compare --input=scene.txt|sparse/0 --out_dir=DIR [--parameterizations=ypr,quat,...]\n"
    "             [solver flags as ba_solve] [--rotation_sigma=... (perturbed start)]\n"
    "             [COLMAP input: --input_format --refine_* --fix_images --gauge as ba_solve]\n"
    "Writes DIR/trace.csv, DIR/summary.md, DIR/report.json, DIR/cost_vs_iteration.svg and\n"
    "DIR/cost_vs_time.svg (the plots need gnuplot; without it the tool says so and writes the\n"
    "rest). Exit status: 0 done; 2 bad input; 3 every run failed; 4 I/O error; 5 interrupted "
    "(SIGINT, SIGTERM,\n"
    "SIGHUP); 6 out of memory. --input=- reads a BAL file from standard input.";

std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

int run() {
  if (FLAGS_input.empty()) {
    throw UsageError("--input is required (a BAL .txt or .txt.bz2 file, or a COLMAP model folder)");
  }
  const bool colmap = is_colmap_input(FLAGS_input);
  check_colmap_flag_values();
  if (FLAGS_out_dir.empty()) throw UsageError("--out_dir is required");
  if (FLAGS_out_dir == "-") {
    throw UsageError(
        "--out_dir=-: ba_compare writes a folder of files; standard output cannot "
        "hold them (give a folder)");
  }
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
  for (Parameterization p : parameterizations) {
    builds.push_back(build_options_from_flags(p));
    if (!colmap) apply_colmap_flags_to_bal(&builds.back());
  }
  ceres::Solver::Options solver = solver_options_from_flags();
  solver.minimizer_progress_to_stdout = FLAGS_progress;
  const PerturbOptions perturb = perturb_options_from_flags();
  install_stop_signal_handlers();

  // The start: a BAL scene, or a COLMAP model as a BaScene (each build with COLMAP's options).
  BalScene scene;
  std::optional<ColmapInput> colmap_input;
  BaScene colmap_scene;
  if (colmap) {
    colmap_input = read_colmap_input(FLAGS_input, colmap_input_format_from_flags());
    std::cout << "ba_compare: " << FLAGS_input << ": read the COLMAP "
              << describe_colmap_format(colmap_input->format, colmap_input->model.has_rigs)
              << " model\n";
    colmap_scene = colmap_input_scene(*colmap_input);
    if (perturbs(perturb)) perturb_ba_scene(&colmap_scene, perturb);
    warn_if_unprojectable("ba_compare", FLAGS_input, colmap_input->model, colmap_scene,
                          "every run will fail");
    for (BuildOptions& build : builds)
      apply_colmap_flags(colmap_input->model, colmap_scene, &build);
  } else {
    scene = read_bal(FLAGS_input, make_read_progress(FLAGS_input));
    validate_scene(scene, FLAGS_input);
    if (perturbs(perturb)) perturb_scene(&scene, perturb);
  }
  const int num_images = colmap ? colmap_scene.num_images() : scene.num_cameras();
  const int num_points = colmap ? colmap_scene.num_points() : scene.num_points();
  const int num_observations = colmap ? colmap_scene.num_observations() : scene.num_observations();
  // --linear_solver=auto and --sparse_linear_algebra_library=auto need the shape.
  if (colmap) {
    const PoseBlockShape shape = pose_block_shape(colmap_scene);
    solver = solver_options_from_flags(shape.num_pose_blocks, &shape.observations);
  } else {
    solver = solver_options_from_flags(num_images, &scene.observations);
  }
  if (colmap) apply_colmap_solver_defaults(&solver);
  solver.minimizer_progress_to_stdout = FLAGS_progress;
  std::error_code ec;
  std::filesystem::create_directories(FLAGS_out_dir, ec);
  if (ec || !std::filesystem::is_directory(FLAGS_out_dir)) {
    throw FileIoError("--out_dir=" + FLAGS_out_dir + ": cannot create the directory" +
                      (ec ? ": " + ec.message() : std::string()));
  }
  const std::string dir = FLAGS_out_dir + "/";

  const std::string counts =
      colmap ? std::to_string(colmap_input->model.cameras.size()) + " COLMAP cameras, " +
                   std::to_string(num_images) + " images" +
                   (colmap_scene.rigs.empty()
                        ? std::string()
                        : " in " + std::to_string(colmap_scene.rigs.T_rig_world.size()) +
                              " rig frames") +
                   ", " + std::to_string(num_points) + " points, " +
                   std::to_string(num_observations) + " observations"
             : std::to_string(num_images) + " cameras, " + std::to_string(num_points) +
                   " points, " + std::to_string(num_observations) + " observations";
  std::cout << "ba_compare: " << FLAGS_input << ": " << counts << "\n";
  std::vector<CompareRun> runs;
  bool interrupted = false;
  CameraBlock camera_block_used = builds.front().camera_block;
  for (const BuildOptions& build : builds) {
    BaProblem problem = colmap ? BaProblem(colmap_scene, build) : BaProblem(scene, build);
    if (runs.empty()) camera_block_used = problem.camera_block();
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
      "# ba_compare: " + FLAGS_input + "\n\n" + counts + "; convention " +
      to_string(builds.front().convention) + ", update " + update_side_name(builds.front().update) +
      "; linear solver " + ceres::LinearSolverTypeToString(solver.linear_solver_type) + ", " +
      ceres::TrustRegionStrategyTypeToString(solver.trust_region_strategy_type) + ", at most " +
      std::to_string(solver.max_num_iterations) + " iterations" +
      (perturbs(perturb)
           ? "; start perturbed (rotation_sigma " + number(perturb.rotation_sigma) +
                 " deg, translation_sigma " + number(perturb.translation_sigma) + ", point_sigma " +
                 number(perturb.point_sigma) + ", seed " + std::to_string(perturb.seed) + ")"
           : std::string("; start as in the file")) +
      (colmap ? "; COLMAP options: refine_focal_length " +
                    std::string(FLAGS_refine_focal_length ? "true" : "false") +
                    ", refine_principal_point " +
                    std::string(FLAGS_refine_principal_point ? "true" : "false") +
                    ", refine_extra_params " +
                    std::string(FLAGS_refine_extra_params ? "true" : "false") + ", gauge " +
                    FLAGS_gauge + (builds.front().fix_intrinsics ? ", intrinsics fixed" : "")
              : std::string(builds.front().fix_intrinsics ? "; intrinsics fixed"
                                                          : "; intrinsics free")) +
      (interrupted ? "\n\n**Interrupted by " + stop_signal_name() + ": later runs are missing.**"
                   : std::string());
  const std::string summary = summary_markdown(runs, heading);
  write_file_atomically(dir + "summary.md", [&](std::ostream& out) { out << summary; });

  nlohmann::json report = {
      {"tool", "ba_compare"},
      {"machine", machine_json()},
      {"input", colmap ? colmap_input_json(*colmap_input) : input_json(FLAGS_input, scene)},
      {"model", build_options_json(builds.front())},
      {"perturbation", perturb_options_json(perturb)},
      {"solver_options", solver_options_json(solver)},
      {"best_final_cost", finite_or_null(best_final_cost(runs))},
      {"interrupted", interrupted},
      {"runs", nlohmann::json::array()}};
  for (const CompareRun& run : runs) {
    nlohmann::json entry = solve_result_json(run.result);
    entry["parameterization"] = run.name;
    if (colmap) {
      const int residuals = run.result.summary.num_residuals_reduced;
      entry["colmap_cost_px"] = {
          {"initial", finite_or_null(colmap_cost_px(run.result.summary.initial_cost, residuals))},
          {"final", finite_or_null(colmap_cost_px(run.result.summary.final_cost, residuals))}};
    }
    report["runs"].push_back(entry);
  }
  if (colmap) {
    report["colmap"] = {
        {"format_read", to_string(colmap_input->format)},
        {"counts",
         {{"cameras", colmap_input->model.cameras.size()},
          {"images", colmap_input->model.images.size()},
          {"points", colmap_input->model.points3D.size()},
          {"observations", colmap_input->model.num_observations()},
          {"points2D", colmap_input->model.num_points2D()}}},
        {"options", colmap_options_json(colmap_input->model, builds.front(), camera_block_used)}};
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
