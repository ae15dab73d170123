// ba_solve: solves a BAL scene with one camera-pose parameterization and writes the solution,
// a JSON report, a per-iteration trace, PLY views and camera covariances on request.
#include <gflags/gflags.h>

#include <iostream>

#include "apps/app_common.h"
#include "apps/covariance.h"
#include "apps/perturb_flags.h"
#include "apps/solve_run.h"
#include "apps/solver_flags.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/generator.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/stats.h"

DEFINE_string(input, "", "BAL scene to solve (.txt, or .txt.bz2).");
DEFINE_string(parameterization, "se3_chart",
              "se3, se3_quat, se3_decoupled, se3_chart, quat, quat_manifold, ypr or "
              "angle_axis_autodiff");
DEFINE_string(output, "", "Write the solved scene here (BAL; .bz2 compresses).");
DEFINE_string(initial_ply, "", "Write the (perturbed) start as PLY here.");
DEFINE_string(final_ply, "", "Write the solution as PLY here.");
DEFINE_string(report, "", "Write every figure of the run as JSON here.");
DEFINE_string(trace, "", "Write one CSV row per iteration here.");
DEFINE_string(covariance, "", "Estimate camera pose covariances and write them as JSON here.");
DEFINE_string(covariance_gauge, "fix_first_camera",
              "fix_first_camera (hold the first camera and one point coordinate: the scale) or "
              "null_space (pseudo-inverse, DENSE_SVD with null_space_rank = 7; small problems)");
DEFINE_double(covariance_pixel_sigma, 1.0,
              "Observation noise std in pixels (scales the "
              "covariances by its square).");
DEFINE_string(covariance_cameras, "", "Comma-separated camera indices to report (default all).");
DEFINE_int32(covariance_max_cameras, 100, "Report at most this many cameras (the first ones).");
DEFINE_int32(covariance_max_dense_parameters, 2000,
             "null_space refuses problems with more free tangent parameters.");
DEFINE_bool(full_report, false, "Print Ceres' full report after the solve.");
DEFINE_bool(progress, true, "Print Ceres' per-iteration progress line and the read progress.");
DEFINE_int32(debug_raise_sigint_at_iteration, -1, "Test hook: raise SIGINT at this iteration.");

namespace se3ba {
namespace {

constexpr char kUsage[] =
    "solves a BAL bundle-adjustment problem.\n"
    "  ba_solve --input=scene.txt[.bz2] [--parameterization=se3] [--output=solved.txt]\n"
    "           [--report=report.json] [--trace=trace.csv] [--covariance=cameras.json] ...\n"
    "Exit status: 0 converged or stopped at a limit with a usable solution; 2 bad input (flag,\n"
    "flag value, malformed scene); 3 solver or covariance failure; 4 I/O error; 5 interrupted\n"
    "(SIGINT: the solve stops after the current iteration, outputs hold the last accepted\n"
    "iterate; a second Ctrl-C kills at once).";

CovarianceOptions covariance_options_from_flags(int num_threads) {
  CovarianceFlags flags;
  flags.gauge = FLAGS_covariance_gauge;
  flags.pixel_sigma = FLAGS_covariance_pixel_sigma;
  flags.cameras = FLAGS_covariance_cameras;
  flags.max_cameras = FLAGS_covariance_max_cameras;
  flags.max_dense_parameters = FLAGS_covariance_max_dense_parameters;
  return se3ba::covariance_options_from_flags(flags, num_threads);
}

int run() {
  // Every flag is checked before the (possibly long) read.
  if (FLAGS_input.empty()) throw UsageError("--input is required (a BAL .txt or .txt.bz2 file)");
  const Parameterization parameterization = parse_parameterization_flag(FLAGS_parameterization);
  const BuildOptions build = build_options_from_flags(parameterization);
  ceres::Solver::Options solver = solver_options_from_flags();
  const PerturbOptions perturb = perturb_options_from_flags();
  CovarianceOptions cov_options;
  if (!FLAGS_covariance.empty()) cov_options = covariance_options_from_flags(solver.num_threads);
  for (const auto& [flag, path] : {std::pair<std::string, std::string>{"output", FLAGS_output},
                                   {"initial_ply", FLAGS_initial_ply},
                                   {"final_ply", FLAGS_final_ply},
                                   {"report", FLAGS_report},
                                   {"trace", FLAGS_trace},
                                   {"covariance", FLAGS_covariance}}) {
    check_not_same_file(FLAGS_input, path, flag);
    check_output_writable(path, flag);
  }
  install_sigint_handler();

  BalScene scene = read_bal(FLAGS_input, FLAGS_progress ? make_read_progress(FLAGS_input)
                                                        : std::function<void(double)>{});
  validate_scene(scene, FLAGS_input);
  solver = solver_options_from_flags(scene.num_cameras());  // --linear_solver=auto needs the shape
  if (const int behind = compute_stats(scene).num_behind_camera; behind > 0) {
    std::cerr << "ba_solve: warning: " << FLAGS_input << ": " << behind << " of "
              << scene.num_observations()
              << " observations are behind their camera (P_z >= 0) at the start\n";
  }
  if (perturbs(perturb)) perturb_scene(&scene, perturb);
  if (sigint_received()) {
    std::cerr << "ba_solve: interrupted by SIGINT before solving\n";
    return kExitInterrupted;
  }
  BaProblem problem(scene, build);
  if (!FLAGS_covariance.empty()) check_covariance_flags_feasible(&problem, cov_options);
  if (!FLAGS_initial_ply.empty()) write_ply(FLAGS_initial_ply, scene);

  std::cout << "ba_solve: " << FLAGS_input << ": " << scene.num_cameras() << " cameras, "
            << scene.num_points() << " points, " << scene.num_observations() << " observations; "
            << to_string(build.parameterization) << ", " << to_string(build.convention) << ", "
            << update_side_name(build.update) << "\n";
  solver.minimizer_progress_to_stdout = FLAGS_progress;
  const SolveResult result = solve_problem(&problem, solver, FLAGS_debug_raise_sigint_at_iteration);
  if (FLAGS_full_report) std::cout << result.summary.FullReport() << "\n";
  std::cout << human_summary(result);
  int exit_code = solve_exit_code(result);
  const BalScene solved = problem.to_scene();
  if (exit_code != kExitSolverFailure) {
    // A solve that flips a camera (f <= 0: the camera turned by π about its axis) is not a usable
    // BAL solution; writing it would give a file read_bal rejects.
    for (int c = 0; c < solved.num_cameras(); ++c) {
      const double f = solved.cameras[static_cast<std::size_t>(c)].f;
      if (!(f > 0.0)) {
        std::cerr << "ba_solve: " << FLAGS_input << ": the solve drove the focal length of camera "
                  << c << " to " << f << " (expected > 0): no usable solution; nothing written\n";
        exit_code = kExitSolverFailure;
        break;
      }
    }
  }

  nlohmann::json outputs = nlohmann::json::object();
  nlohmann::json covariance_status = nullptr;
  if (exit_code != kExitSolverFailure) {
    if (!FLAGS_output.empty()) {
      write_bal(FLAGS_output, solved);
      outputs["output"] = FLAGS_output;
    }
    if (!FLAGS_final_ply.empty()) {
      write_ply(FLAGS_final_ply, solved);
      outputs["final_ply"] = FLAGS_final_ply;
    }
    if (!FLAGS_covariance.empty() && exit_code == kExitOk) {
      try {
        const CovarianceResult cov =
            estimate_camera_covariances_for_flags(solved, build, cov_options);
        nlohmann::json json = covariance_json(cov, build);
        json["input"] = FLAGS_input;
        write_json_file(FLAGS_covariance, json);
        outputs["covariance"] = FLAGS_covariance;
        covariance_status = {{"ok", true},
                             {"gauge", to_string(cov.options.gauge)},
                             {"num_cameras_reported", static_cast<int>(cov.cameras.size())},
                             {"restricted", cov.restricted},
                             {"restriction_note", cov.restriction_note}};
        std::cout << "  covariance: " << cov.cameras.size() << " camera(s), gauge "
                  << to_string(cov.options.gauge) << " -> " << FLAGS_covariance << "\n";
        if (cov.restricted) std::cerr << "ba_solve: covariance " << cov.restriction_note << "\n";
      } catch (const CovarianceError& e) {
        std::cerr << "ba_solve: " << e.what() << "\n";
        covariance_status = {{"ok", false}, {"error", e.what()}};
        exit_code = kExitSolverFailure;
      }
    }
  } else {
    std::cerr << "ba_solve: the solver failed (" << result.summary.message
              << "); no solution written\n";
  }
  if (!FLAGS_initial_ply.empty()) outputs["initial_ply"] = FLAGS_initial_ply;
  if (!FLAGS_trace.empty()) {
    write_trace_csv(FLAGS_trace, {{"", &result.trace}});
    outputs["trace"] = FLAGS_trace;
  }
  if (!FLAGS_report.empty()) {
    nlohmann::json report = {{"tool", "ba_solve"},
                             {"machine", machine_json()},
                             {"input", input_json(FLAGS_input, scene)},
                             {"model", build_options_json(build)},
                             {"parameterization", to_string(build.parameterization)},
                             {"perturbation", perturb_options_json(perturb)},
                             {"solver_options", solver_options_json(solver)},
                             {"covariance", covariance_status},
                             {"outputs", outputs},
                             {"exit_code", exit_code}};
    report.update(solve_result_json(result));
    write_json_file(FLAGS_report, report);
  }
  return exit_code;
}

}  // namespace
}  // namespace se3ba

int main(int argc, char** argv) {
  se3ba::init_tool(se3ba::kUsage, &argc, &argv);
  return se3ba::run_tool("ba_solve", se3ba::run);
}
