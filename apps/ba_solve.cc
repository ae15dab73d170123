// ba_solve: solves a BAL scene or a COLMAP sparse model with one camera-pose parameterization and
// writes the solution, a JSON report, a per-iteration trace, PLY views and camera covariances on
// request.
#include <gflags/gflags.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>

#include "apps/app_common.h"
#include "apps/colmap_app.h"
#include "apps/colmap_flags.h"
#include "apps/covariance.h"
#include "apps/perturb_flags.h"
#include "apps/solve_run.h"
#include "apps/solver_flags.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/colmap_scene.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/stats.h"

DEFINE_string(input, "",
              "BAL scene to solve (.txt, or .txt.bz2), or a COLMAP sparse model folder "
              "(cameras, images, points3D as .bin or .txt; see --input_format).");
DEFINE_string(parameterization, "se3_chart",
              "se3, se3_quat, se3_decoupled, se3_chart, quat, quat_manifold, ypr or "
              "angle_axis_autodiff");
DEFINE_string(output, "",
              "Write the solved scene here: BAL input a BAL file (.bz2 compresses); COLMAP input "
              "a COLMAP model into this folder (empty or new; see --output_format).");
DEFINE_string(output_format, "",
              "COLMAP input: bin or txt, the format of --output (default: the input's).");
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
DEFINE_string(covariance_cameras, "",
              "Comma-separated camera indices to report (COLMAP input: image ids or names; "
              "default all).");
DEFINE_int32(covariance_max_cameras, 100, "Report at most this many cameras (the first ones).");
DEFINE_int32(covariance_max_dense_parameters, 2000,
             "null_space refuses problems with more free tangent parameters.");
DEFINE_bool(full_report, false, "Print Ceres' full report after the solve.");
DEFINE_bool(progress, true, "Print Ceres' per-iteration progress line and the read progress.");
DECLARE_string(gauge);  // colmap_flags.cc
DEFINE_int32(debug_raise_sigint_at_iteration, -1, "Test hook: raise SIGINT at this iteration.");

namespace se3ba {
namespace {

constexpr char kUsage[] =
    "solves a BAL bundle-adjustment problem or a COLMAP sparse model.\n"
    "  ba_solve --input=scene.txt[.bz2] [--parameterization=se3_chart] [--output=solved.txt]\n"
    "           [--report=report.json] [--trace=trace.csv] [--covariance=cameras.json] ...\n"
    "  ba_solve --input=sparse/0 [--input_format=bin|txt] [--output=DIR --output_format=bin|txt]\n"
    "           [--refine_focal_length=true --refine_principal_point=false\n"
    "            --refine_extra_params=true] [--fix_images=ID|NAME,...] [--gauge=colmap|none] ...\n"
    "A --input folder is a COLMAP model (COLMAP's bundle_adjuster defaults; --gauge=colmap: the\n"
    "first image's pose fixed, the second image's translation x held). --output=DIR must be an\n"
    "empty or new folder; it is written only after a usable solve.\n"
    "Exit status: 0 converged or stopped at a limit with a usable solution; 2 bad input (flag,\n"
    "flag value, malformed scene); 3 solver or covariance failure; 4 I/O error; 5 interrupted\n"
    "(SIGINT, SIGTERM or SIGHUP: the solve stops after the current iteration, outputs hold the\n"
    "last accepted iterate; a second signal kills at once); 6 out of memory.\n"
    "Outputs: a regular file (or a symlink to one) is replaced atomically; a device, FIFO or\n"
    "socket is written through; '-' is standard output (the log then goes to standard error).\n"
    "--input=- reads a BAL file from standard input.";

// The --covariance_* flags as options; `cameras` is --covariance_cameras as indices (COLMAP input
// passes "" and resolves its image ids and names once the model is read).
CovarianceOptions covariance_options_from_flags(int num_threads, const std::string& cameras) {
  CovarianceFlags flags;
  flags.gauge = FLAGS_covariance_gauge;
  flags.pixel_sigma = FLAGS_covariance_pixel_sigma;
  flags.cameras = cameras;
  flags.max_cameras = FLAGS_covariance_max_cameras;
  flags.max_dense_parameters = FLAGS_covariance_max_dense_parameters;
  return se3ba::covariance_options_from_flags(flags, num_threads);
}

// --covariance after a usable solve of `solved`: the estimate as the JSON to write (`annotate`
// adds to each camera's entry; null when the estimate failed) and the report's "covariance"
// entry. A numerical failure sets *exit_code to kExitSolverFailure. Called before any output is
// written, so a failed estimate leaves nothing but the trace and the report.
struct CovarianceOutput {
  nlohmann::json document;
  nlohmann::json status;
};

template <typename Scene>
CovarianceOutput estimate_covariance_output(
    const Scene& solved, const BuildOptions& build, const CovarianceOptions& options,
    const std::string& camera_frame, const std::function<void(int, nlohmann::json*)>& annotate,
    int* exit_code) {
  try {
    const CovarianceResult cov = estimate_camera_covariances_for_flags(solved, build, options);
    CovarianceOutput out;
    out.document = covariance_json(cov, build, camera_frame);
    out.document["input"] = FLAGS_input;
    if (annotate) {
      for (nlohmann::json& camera : out.document["cameras"]) {
        annotate(camera["camera"].get<int>(), &camera);
      }
    }
    std::cout << "  covariance: " << cov.cameras.size() << " camera(s), gauge "
              << to_string(cov.options.gauge) << " -> " << FLAGS_covariance << "\n";
    if (cov.restricted) std::cerr << "ba_solve: covariance " << cov.restriction_note << "\n";
    out.status = {{"ok", true},
                  {"gauge", to_string(cov.options.gauge)},
                  {"num_cameras_reported", static_cast<int>(cov.cameras.size())},
                  {"restricted", cov.restricted},
                  {"restriction_note", cov.restriction_note}};
    return out;
  } catch (const CovarianceError& e) {
    std::cerr << "ba_solve: " << e.what() << "; nothing written\n";
    *exit_code = kExitSolverFailure;
    return {nullptr, {{"ok", false}, {"error", e.what()}}};
  }
}

// The files a solve writes after it: the solution (`write_model`, --output), --final_ply and the
// covariance, none of them when the solve is unusable, then --trace whatever the outcome. Returns
// the report's "outputs" entry.
nlohmann::json write_solution_outputs(int exit_code, bool solution_usable,
                                      const SolveResult& result,
                                      const std::function<void()>& write_model,
                                      const std::function<void()>& write_final_ply,
                                      const CovarianceOutput& covariance) {
  nlohmann::json outputs = nlohmann::json::object();
  if (exit_code != kExitSolverFailure) {
    if (!FLAGS_output.empty()) {
      write_model();
      outputs["output"] = FLAGS_output;
    }
    if (!FLAGS_final_ply.empty()) {
      write_final_ply();
      outputs["final_ply"] = FLAGS_final_ply;
    }
    if (!covariance.document.is_null()) {
      write_json_file(FLAGS_covariance, covariance.document);
      outputs["covariance"] = FLAGS_covariance;
    }
  } else if (!solution_usable) {
    std::cerr << "ba_solve: the solver failed (" << result.summary.message
              << "); no solution written\n";
  }
  if (!FLAGS_initial_ply.empty()) outputs["initial_ply"] = FLAGS_initial_ply;
  if (!FLAGS_trace.empty()) {
    write_trace_csv(FLAGS_trace, {{"", &result.trace}});
    outputs["trace"] = FLAGS_trace;
  }
  return outputs;
}

// The --report document's keys common to BAL and COLMAP input, the solve's figures included.
nlohmann::json solve_report_json(nlohmann::json input, nlohmann::json model,
                                 const BuildOptions& build, const PerturbOptions& perturb,
                                 const ceres::Solver::Options& solver,
                                 const CovarianceOutput& covariance, nlohmann::json outputs,
                                 int exit_code, const SolveResult& result) {
  nlohmann::json report = {{"tool", "ba_solve"},
                           {"machine", machine_json()},
                           {"input", std::move(input)},
                           {"model", std::move(model)},
                           {"parameterization", to_string(build.parameterization)},
                           {"perturbation", perturb_options_json(perturb)},
                           {"solver_options", solver_options_json(solver)},
                           {"covariance", covariance.status},
                           {"outputs", std::move(outputs)},
                           {"exit_code", exit_code}};
  report.update(solve_result_json(result));
  return report;
}

// ba_solve on a COLMAP model folder.
int run_colmap();

int run() {
  // Every flag is checked before the (possibly long) read.
  if (FLAGS_input.empty()) {
    throw UsageError("--input is required (a BAL .txt or .txt.bz2 file, or a COLMAP model folder)");
  }
  if (is_colmap_input(FLAGS_input)) return run_colmap();
  const Parameterization parameterization = parse_parameterization_flag(FLAGS_parameterization);
  BuildOptions build = build_options_from_flags(parameterization);
  check_colmap_flag_values();
  apply_colmap_flags_to_bal(&build);
  if (!FLAGS_output_format.empty()) {
    throw UsageError(
        "--output_format applies to COLMAP input (a model folder); BAL output is "
        "chosen by the file name (use bal_tool convert for COLMAP output)");
  }
  ceres::Solver::Options solver = solver_options_from_flags();
  const PerturbOptions perturb = perturb_options_from_flags();
  CovarianceOptions cov_options;
  if (!FLAGS_covariance.empty()) {
    cov_options = covariance_options_from_flags(solver.num_threads, FLAGS_covariance_cameras);
  }
  check_outputs({FLAGS_input}, {{"output", FLAGS_output},
                                {"initial_ply", FLAGS_initial_ply},
                                {"final_ply", FLAGS_final_ply},
                                {"report", FLAGS_report},
                                {"trace", FLAGS_trace},
                                {"covariance", FLAGS_covariance}});
  install_stop_signal_handlers();

  BalScene scene = read_bal(FLAGS_input, FLAGS_progress ? make_read_progress(FLAGS_input)
                                                        : std::function<void(double)>{});
  validate_scene(scene, FLAGS_input);
  // --linear_solver=auto and --sparse_linear_algebra_library=auto need the shape.
  solver = solver_options_from_flags(scene.num_cameras(), &scene.observations);
  if (scene.num_observations() == 0) {
    std::cerr << "ba_solve: warning: " << FLAGS_input
              << ": no observations: nothing to solve; the scene is written as read\n";
  }
  if (const int behind = compute_stats(scene).num_behind_camera; behind > 0) {
    std::cerr << "ba_solve: warning: " << FLAGS_input << ": " << behind << " of "
              << scene.num_observations()
              << " observations are behind their camera (P_z >= 0) at the start\n";
  }
  if (perturbs(perturb)) perturb_scene(&scene, perturb);
  if (stop_signal_received()) {
    std::cerr << "ba_solve: interrupted by " << stop_signal_name() << " before solving\n";
    return kExitInterrupted;
  }
  BaProblem problem(scene, build);
  throw_if_allocation_failed();  // the reserve was spent reading or building: stop here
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

  CovarianceOutput covariance;
  const bool solution_usable = exit_code != kExitSolverFailure;
  if (exit_code == kExitOk && !FLAGS_covariance.empty()) {
    covariance =
        estimate_covariance_output(solved, build, cov_options, kBalCameraFrame, {}, &exit_code);
  }
  nlohmann::json outputs = write_solution_outputs(
      exit_code, solution_usable, result, [&] { write_bal(FLAGS_output, solved); },
      [&] { write_ply(FLAGS_final_ply, solved); }, covariance);
  if (!FLAGS_report.empty()) {
    write_json_file(
        FLAGS_report,
        solve_report_json(input_json(FLAGS_input, scene), build_options_json(build), build, perturb,
                          solver, covariance, std::move(outputs), exit_code, result));
  }
  return exit_code;
}

int run_colmap() {
  // se3_chart turns the cameras about the world origin here, COLMAP's own update
  // (apply_colmap_flags), so the iterates follow colmap bundle_adjuster's.
  BuildOptions build =
      build_options_from_flags(parse_parameterization_flag(FLAGS_parameterization));
  ceres::Solver::Options solver = solver_options_from_flags();
  const PerturbOptions perturb = perturb_options_from_flags();
  check_colmap_flag_values();
  const std::optional<ColmapFormat> input_format = colmap_input_format_from_flags();
  const std::optional<ColmapFormat> output_format =
      parse_colmap_format_flag(FLAGS_output_format, "output_format");
  CovarianceOptions cov_options;
  if (!FLAGS_covariance.empty()) {
    cov_options = covariance_options_from_flags(solver.num_threads, "");
  }
  if (FLAGS_output.empty() && output_format) throw UsageError("--output_format needs --output");
  if (!FLAGS_output.empty()) check_colmap_output_dir(FLAGS_output, "output");
  check_outputs({FLAGS_input}, {{"initial_ply", FLAGS_initial_ply},
                                {"final_ply", FLAGS_final_ply},
                                {"report", FLAGS_report},
                                {"trace", FLAGS_trace},
                                {"covariance", FLAGS_covariance}});
  install_stop_signal_handlers();

  const ColmapInput input = read_colmap_input(FLAGS_input, input_format);
  std::cout << "ba_solve: " << FLAGS_input << ": read the COLMAP "
            << describe_colmap_format(input.format, input.model.has_rigs) << " model\n";
  BaScene scene = colmap_input_scene(input);
  // --linear_solver=auto and --sparse_linear_algebra_library=auto need the shape.
  const PoseBlockShape shape = pose_block_shape(scene);
  solver = solver_options_from_flags(shape.num_pose_blocks, &shape.observations);
  apply_colmap_solver_defaults(&solver);
  if (scene.num_observations() == 0) {
    std::cerr << "ba_solve: warning: " << FLAGS_input
              << ": no keypoint has a 3D point: nothing to solve; the model is written as read\n";
  }
  if (const int behind = count_behind_camera(scene); behind > 0) {
    std::cerr << "ba_solve: warning: " << FLAGS_input << ": " << behind << " of "
              << scene.num_observations()
              << " observations are behind their camera (P_z <= 0) at the start\n";
  }
  if (perturbs(perturb)) perturb_ba_scene(&scene, perturb);
  warn_if_unprojectable("ba_solve", FLAGS_input, input.model, scene, "the solve will fail");
  if (stop_signal_received()) {
    std::cerr << "ba_solve: interrupted by " << stop_signal_name() << " before solving\n";
    return kExitInterrupted;
  }
  apply_colmap_flags(input.model, scene, &build);
  if (!FLAGS_covariance.empty() && !FLAGS_covariance_cameras.empty()) {
    try {
      cov_options.cameras = colmap_image_indices(input.model, split_list(FLAGS_covariance_cameras));
    } catch (const InputError& e) {
      throw UsageError("--covariance_cameras=" + FLAGS_covariance_cameras + ": " + e.what());
    }
  }
  BaProblem problem(scene, build);
  throw_if_allocation_failed();  // the reserve was spent reading or building: stop here
  if (!FLAGS_covariance.empty()) check_covariance_flags_feasible(&problem, cov_options);
  const ReprojectionErrorMeans initial_means = reprojection_error_means_px(problem, scene);
  if (!FLAGS_initial_ply.empty()) write_ply(FLAGS_initial_ply, camera_centers(scene), scene.points);

  std::cout << "ba_solve: " << FLAGS_input << ": " << input.model.cameras.size() << " cameras, "
            << scene.num_images() << " images"
            << (problem.has_rigs()
                    ? " in " + std::to_string(problem.num_frames()) + " rig frames (" +
                          std::to_string(problem.num_rig_sensors()) +
                          (problem.num_rig_sensors() == 1 ? " rig camera" : " rig cameras") +
                          " posed in their rig" + (build.fix_sensor_from_rig ? ", held" : "") + ")"
                    : std::string())
            << ", " << scene.num_points() << " points, " << scene.num_observations()
            << " observations; " << to_string(build.parameterization) << ", "
            << to_string(build.convention) << ", " << update_side_name(build.update) << "; gauge "
            << FLAGS_gauge << "\n";
  solver.minimizer_progress_to_stdout = FLAGS_progress;
  const SolveResult result = solve_problem(&problem, solver, FLAGS_debug_raise_sigint_at_iteration);
  if (FLAGS_full_report) std::cout << result.summary.FullReport() << "\n";
  std::cout << human_summary(result);
  const ReprojectionErrorMeans final_means = reprojection_error_means_px(problem, scene);
  const int num_residuals = result.summary.num_residuals_reduced;
  const double initial_cost_px = colmap_cost_px(result.summary.initial_cost, num_residuals);
  const double final_cost_px = colmap_cost_px(result.summary.final_cost, num_residuals);
  char line[384];
  std::snprintf(line, sizeof(line),
                "  COLMAP cost %.6g px -> %.6g px (sqrt(cost / %d residuals))   mean reprojection "
                "error %.4g px -> %.4g px (per point, as model_analyzer: %.4g px -> %.4g px)\n",
                initial_cost_px, final_cost_px, num_residuals, initial_means.per_observation_px,
                final_means.per_observation_px, initial_means.per_point_px,
                final_means.per_point_px);
  if (std::isfinite(initial_cost_px)) std::cout << line;  // a solve that failed at the start: none
  int exit_code = solve_exit_code(result);
  ColmapModel solved = input.model;
  update_colmap_model(problem, &solved);
  if (exit_code != kExitSolverFailure) {
    // A focal length driven to <= 0 is no usable camera (and not a valid COLMAP one).
    try {
      check_colmap_camera_params(solved);
    } catch (const InputError& e) {
      std::cerr << "ba_solve: " << FLAGS_input << ": the solve left " << e.what()
                << ": no usable solution; nothing written\n";
      exit_code = kExitSolverFailure;
    }
  }

  CovarianceOutput covariance;
  const ColmapFormat written_format = output_format.value_or(input.format);
  const bool solution_usable = exit_code != kExitSolverFailure;
  if (exit_code == kExitOk && !FLAGS_covariance.empty()) {
    const auto name_image = [&input](int index, nlohmann::json* camera) {
      const ColmapImage& image = input.model.images[static_cast<std::size_t>(index)];
      (*camera)["image_id"] = image.image_id;
      (*camera)["image_name"] = image.name;
      (*camera)["camera_id"] = image.camera_id;
    };
    covariance = estimate_covariance_output(problem.to_ba_scene(), build, cov_options,
                                            kColmapCameraFrame, name_image, &exit_code);
  }
  nlohmann::json outputs = write_solution_outputs(
      exit_code, solution_usable, result,
      [&] {
        write_colmap_output(FLAGS_output, solved, written_format);
        std::cout << "  written: COLMAP " << describe_colmap_format(written_format, solved.has_rigs)
                  << " model in " << FLAGS_output << "\n";
      },
      [&] {
        const BaScene final_scene = problem.to_ba_scene();
        write_ply(FLAGS_final_ply, camera_centers(final_scene), final_scene.points);
      },
      covariance);
  if (!FLAGS_report.empty()) {
    nlohmann::json model = build_options_json(build);
    std::string camera_models;
    for (const ColmapCamera& camera : input.model.cameras) {
      const std::string name = find_colmap_camera_model(camera.model_id)->name;
      if (camera_models.find(name) == std::string::npos) {
        camera_models += (camera_models.empty() ? "" : ",") + name;
      }
    }
    model["camera_model"] = camera_models;
    model["camera_block"] = to_string(problem.camera_block());
    nlohmann::json colmap = {
        {"format_read", to_string(input.format)},
        {"output_format", FLAGS_output.empty() ? nlohmann::json(nullptr)
                                               : nlohmann::json(to_string(written_format))},
        {"counts",
         {{"cameras", input.model.cameras.size()},
          {"images", input.model.images.size()},
          {"points", input.model.points3D.size()},
          {"observations", input.model.num_observations()},
          {"points2D", input.model.num_points2D()}}},
        {"options", colmap_options_json(input.model, build, problem.camera_block())},
        {"cameras", colmap_cameras_json(input.model, solved)},
        {"num_residuals", num_residuals},
        {"num_parameters", result.summary.num_effective_parameters_reduced},
        {"cost_px",
         {{"initial", finite_or_null(initial_cost_px)}, {"final", finite_or_null(final_cost_px)}}},
        {"rms_reprojection_error_px",
         {{"initial", finite_or_null(result.initial_rms_px)},
          {"final", finite_or_null(result.final_rms_px)}}},
        {"mean_reprojection_error_px",
         {{"initial", finite_or_null(initial_means.per_observation_px)},
          {"final", finite_or_null(final_means.per_observation_px)}}},
        {"mean_point_error_px",
         {{"initial", finite_or_null(initial_means.per_point_px)},
          {"final", finite_or_null(final_means.per_point_px)}}}};
    nlohmann::json report =
        solve_report_json(colmap_input_json(input), std::move(model), build, perturb, solver,
                          covariance, std::move(outputs), exit_code, result);
    report["colmap"] = std::move(colmap);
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
