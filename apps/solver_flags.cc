#include "apps/solver_flags.h"

#include <gflags/gflags.h>

#include <algorithm>
#include <cmath>

#include "apps/app_common.h"
#include "se3ba/problems/reduced_camera_system.h"

// ---- Defaults: the one place they are set (a benchmark issue may retune them). ----
// "auto": dense_schur up to kDenseSchurMaxCameras cameras, sparse_schur above (bench/RESULTS.md).
DEFINE_string(linear_solver, "auto",
              "auto (dense_schur for at most 100 cameras, else sparse_schur), dense_qr, "
              "dense_normal_cholesky, sparse_normal_cholesky, dense_schur, sparse_schur, "
              "iterative_schur, cgnr");
DEFINE_string(preconditioner, "jacobi",
              "identity, jacobi, schur_jacobi, cluster_jacobi, cluster_tridiagonal "
              "(used by iterative linear solvers)");
DEFINE_double(eta, 0.1,
              "Solver::Options::eta, the iterative linear solvers' forcing sequence: "
              "iterative_schur and cgnr stop once the residual of the linear system is below "
              "eta times its right-hand side (smaller: a step nearer the exact one, more inner "
              "iterations)");
DEFINE_string(trust_region_strategy, "levenberg_marquardt", "levenberg_marquardt or dogleg");
DEFINE_string(dogleg, "traditional_dogleg", "traditional_dogleg or subspace_dogleg");
// "auto": choose_sparse_library_for_schur for sparse_schur, else suite_sparse (bench/RESULTS.md).
DEFINE_string(sparse_linear_algebra_library, "auto",
              "auto (sparse_schur: eigen_sparse when the reduced camera system's Cholesky factor "
              "is sparse, else suite_sparse; other solvers: suite_sparse), suite_sparse, "
              "eigen_sparse, accelerate_sparse or cx_sparse (as built into Ceres)");
DEFINE_string(dense_linear_algebra_library, "eigen",
              "eigen or lapack (as built into Ceres): the dense factorization of dense_schur, "
              "dense_qr and dense_normal_cholesky");
DEFINE_bool(jacobi_scaling, true,
            "Solver::Options::jacobi_scaling: scale the Jacobian's columns to unit norm before "
            "each linear solve (the LM step is the same in exact arithmetic)");
DEFINE_int32(num_iterations, 50,
             "Maximum number of solver iterations (COLMAP input: 100 unless given).");
DEFINE_int32(num_threads, 1, "Number of threads.");
DEFINE_double(max_solver_time, 1e32, "Maximum solve time in seconds.");
DEFINE_double(function_tolerance, 1e-6,
              "Solver::Options::function_tolerance (COLMAP input: 1e-8 unless given).");
DEFINE_double(gradient_tolerance, 1e-10, "Solver::Options::gradient_tolerance.");
DEFINE_double(parameter_tolerance, 1e-8, "Solver::Options::parameter_tolerance.");
DEFINE_bool(nonmonotonic_steps, false, "Trust-region algorithm can use nonmonotonic steps.");
DEFINE_bool(inner_iterations, false, "Use inner iterations (Ceres' non-linear refinement).");
DEFINE_double(initial_trust_region_radius, 1e4,
              "Solver::Options::initial_trust_region_radius (LM: 1 / the initial damping).");

DEFINE_string(convention, "world-to-camera",
              "world-to-camera (the camera block stores T_cam_world, as BAL does) or camera-pose "
              "(it stores the camera's pose T_world_cam)");
DEFINE_string(update, "left",
              "left (e^eps * x) or right (x * e^eps), for the manifold "
              "parameterizations");
DEFINE_string(chart_pivot, "auto",
              "se3_chart: the point each camera's rotation coordinates turn it about: "
              "point_centroid (of the points the camera observes), world_origin (the update of "
              "se3_decoupled, of Ceres' angle-axis camera and of COLMAP) or camera_centre; auto: "
              "point_centroid for BAL input, world_origin for COLMAP input. Changes the LM path, "
              "not the solution.");
DEFINE_string(loss, "none", "none, huber, cauchy or soft_l1");
DEFINE_double(loss_scale, 1.0, "Scale of the robust loss, in pixels.");
DEFINE_bool(fix_intrinsics, false, "Hold every camera's f, k1, k2 constant.");
DEFINE_string(camera_model, "bal", "bal (f, k1, k2, as BAL files store) or pinhole");
DEFINE_string(camera_block, "joint",
              "joint (one [pose | intrinsics] parameter block per camera, as Ceres' "
              "bundle_adjuster; faster Schur elimination) or split (pose and intrinsics blocks)");

namespace se3ba {
namespace {

template <typename Enum>
Enum parse_ceres_enum(const std::string& flag, const std::string& value,
                      bool (*parse)(std::string, Enum*), const std::string& valid) {
  Enum result;
  if (!parse(value, &result)) {
    throw UsageError("--" + flag + "=" + value +
                     " is not a valid value; expected one of: " + valid);
  }
  return result;
}

void require(bool ok, const std::string& flag, const std::string& what) {
  if (!ok) throw UsageError("--" + flag + " " + what);
}

}  // namespace

ceres::Solver::Options solver_options_from_flags(int num_cameras,
                                                 const std::vector<BalObservation>* observations) {
  ceres::Solver::Options options;
  if (FLAGS_linear_solver == "auto") {
    options.linear_solver_type = num_cameras >= 0 && num_cameras <= kDenseSchurMaxCameras
                                     ? ceres::DENSE_SCHUR
                                     : ceres::SPARSE_SCHUR;
  } else {
    options.linear_solver_type = parse_ceres_enum<ceres::LinearSolverType>(
        "linear_solver", FLAGS_linear_solver, ceres::StringToLinearSolverType,
        "auto, dense_qr, dense_normal_cholesky, sparse_normal_cholesky, dense_schur, "
        "sparse_schur, iterative_schur, cgnr");
  }
  options.preconditioner_type = parse_ceres_enum<ceres::PreconditionerType>(
      "preconditioner", FLAGS_preconditioner, ceres::StringToPreconditionerType,
      "identity, jacobi, schur_jacobi, cluster_jacobi, cluster_tridiagonal");
  options.trust_region_strategy_type = parse_ceres_enum<ceres::TrustRegionStrategyType>(
      "trust_region_strategy", FLAGS_trust_region_strategy, ceres::StringToTrustRegionStrategyType,
      "levenberg_marquardt, dogleg");
  options.dogleg_type = parse_ceres_enum<ceres::DoglegType>(
      "dogleg", FLAGS_dogleg, ceres::StringToDoglegType, "traditional_dogleg, subspace_dogleg");
  if (FLAGS_sparse_linear_algebra_library == "auto") {
    options.sparse_linear_algebra_library_type =
        options.linear_solver_type == ceres::SPARSE_SCHUR && num_cameras >= 0 && observations
            ? choose_sparse_library_for_schur(
                  reduced_camera_system_shape(num_cameras, *observations))
            : ceres::SUITE_SPARSE;
  } else {
    options.sparse_linear_algebra_library_type =
        parse_ceres_enum<ceres::SparseLinearAlgebraLibraryType>(
            "sparse_linear_algebra_library", FLAGS_sparse_linear_algebra_library,
            ceres::StringToSparseLinearAlgebraLibraryType,
            "auto, suite_sparse, eigen_sparse, accelerate_sparse, cx_sparse, no_sparse");
  }
  options.dense_linear_algebra_library_type =
      parse_ceres_enum<ceres::DenseLinearAlgebraLibraryType>(
          "dense_linear_algebra_library", FLAGS_dense_linear_algebra_library,
          ceres::StringToDenseLinearAlgebraLibraryType, "eigen, lapack");
  require(FLAGS_num_iterations >= 0, "num_iterations", "must be >= 0");
  require(FLAGS_num_threads >= 1, "num_threads", "must be >= 1");
  require(FLAGS_max_solver_time > 0, "max_solver_time", "must be > 0 seconds");
  require(FLAGS_function_tolerance >= 0, "function_tolerance", "must be >= 0");
  require(FLAGS_gradient_tolerance >= 0, "gradient_tolerance", "must be >= 0");
  require(FLAGS_parameter_tolerance >= 0, "parameter_tolerance", "must be >= 0");
  require(std::isfinite(FLAGS_initial_trust_region_radius) && FLAGS_initial_trust_region_radius > 0,
          "initial_trust_region_radius", "must be finite and > 0");
  require(FLAGS_eta > 0 && FLAGS_eta <= 1, "eta", "must be in (0, 1]");
  options.eta = FLAGS_eta;
  options.max_num_iterations = FLAGS_num_iterations;
  options.num_threads = FLAGS_num_threads;
  options.max_solver_time_in_seconds = FLAGS_max_solver_time;
  options.function_tolerance = FLAGS_function_tolerance;
  options.gradient_tolerance = FLAGS_gradient_tolerance;
  options.parameter_tolerance = FLAGS_parameter_tolerance;
  options.use_nonmonotonic_steps = FLAGS_nonmonotonic_steps;
  options.use_inner_iterations = FLAGS_inner_iterations;
  options.jacobi_scaling = FLAGS_jacobi_scaling;
  options.initial_trust_region_radius = FLAGS_initial_trust_region_radius;
  options.max_trust_region_radius =
      std::max(options.max_trust_region_radius, options.initial_trust_region_radius);
  std::string error;
  if (!options.IsValid(&error)) throw UsageError("invalid solver options: " + error);
  return options;
}

Parameterization parse_parameterization_flag(const std::string& value, const std::string& flag) {
  try {
    return parse_parameterization(value);
  } catch (const InputError& e) {
    throw UsageError("--" + flag + "=" + value + ": " + e.what());
  }
}

UpdateSide parse_update_side(const std::string& value) {
  if (value == "left") return UpdateSide::kLeft;
  if (value == "right") return UpdateSide::kRight;
  throw UsageError("--update=" + value + " is not a valid value; expected left or right");
}

std::string update_side_name(UpdateSide side) {
  return side == UpdateSide::kLeft ? "left" : "right";
}

BuildOptions build_options_from_flags(Parameterization parameterization) {
  BuildOptions options;
  options.parameterization = parameterization;
  options.num_threads = std::max(FLAGS_num_threads, 1);  // validated with the solver options
  try {
    options.convention = parse_convention(FLAGS_convention);
  } catch (const InputError& e) {
    throw UsageError("--convention=" + FLAGS_convention + ": " + e.what());
  }
  options.update = parse_update_side(FLAGS_update);
  if (parameterization == Parameterization::kSE3Chart && options.update == UpdateSide::kRight) {
    throw UsageError(
        "--update=right: se3_chart is the left update e^eps * x (chart.h); for the right update "
        "use --parameterization=se3 --update=right");
  }
  try {
    options.camera_model = parse_camera_model(FLAGS_camera_model);
  } catch (const InputError& e) {
    throw UsageError("--camera_model=" + FLAGS_camera_model + ": " + e.what());
  }
  if (options.camera_model != CameraModel::kBal && options.camera_model != CameraModel::kPinhole) {
    throw UsageError("--camera_model=" + FLAGS_camera_model +
                     ": expected bal or pinhole, the models a BAL scene is solved with (a COLMAP "
                     "model's cameras are those of its cameras file)");
  }
  try {
    if (FLAGS_chart_pivot != "auto") options.chart_pivot = parse_chart_pivot(FLAGS_chart_pivot);
  } catch (const InputError& e) {
    throw UsageError("--chart_pivot=" + FLAGS_chart_pivot + ": " + e.what());
  }
  try {
    options.camera_block = parse_camera_block(FLAGS_camera_block);
  } catch (const InputError& e) {
    throw UsageError("--camera_block=" + FLAGS_camera_block + ": " + e.what());
  }
  if (FLAGS_loss != "none" && FLAGS_loss != "huber" && FLAGS_loss != "cauchy" &&
      FLAGS_loss != "soft_l1") {
    throw UsageError("--loss=" + FLAGS_loss +
                     " is not a valid value; expected none, huber, cauchy or soft_l1");
  }
  require(std::isfinite(FLAGS_loss_scale) && FLAGS_loss_scale > 0, "loss_scale", "must be > 0");
  options.loss = FLAGS_loss;
  options.loss_scale = FLAGS_loss_scale;
  options.fix_intrinsics = FLAGS_fix_intrinsics;
  return options;
}

nlohmann::json solver_options_json(const ceres::Solver::Options& options) {
  nlohmann::json json = {
      {"linear_solver", ceres::LinearSolverTypeToString(options.linear_solver_type)},
      {"preconditioner", ceres::PreconditionerTypeToString(options.preconditioner_type)},
      {"eta", options.eta},
      {"trust_region_strategy",
       ceres::TrustRegionStrategyTypeToString(options.trust_region_strategy_type)},
      {"dogleg", ceres::DoglegTypeToString(options.dogleg_type)},
      {"sparse_linear_algebra_library",
       ceres::SparseLinearAlgebraLibraryTypeToString(options.sparse_linear_algebra_library_type)},
      {"dense_linear_algebra_library",
       ceres::DenseLinearAlgebraLibraryTypeToString(options.dense_linear_algebra_library_type)},
      {"jacobi_scaling", options.jacobi_scaling},
      {"num_iterations", options.max_num_iterations},
      {"num_threads", options.num_threads},
      {"function_tolerance", options.function_tolerance},
      {"gradient_tolerance", options.gradient_tolerance},
      {"parameter_tolerance", options.parameter_tolerance},
      {"nonmonotonic_steps", options.use_nonmonotonic_steps},
      {"inner_iterations", options.use_inner_iterations},
      {"initial_trust_region_radius", options.initial_trust_region_radius}};
  // 1e32 is Ceres' "no limit"; keep the figure finite and plain.
  json["max_solver_time"] = options.max_solver_time_in_seconds;
  return json;
}

nlohmann::json build_options_json(const BuildOptions& options) {
  return {{"parameterization", to_string(options.parameterization)},
          {"convention", to_string(options.convention)},
          {"update", update_side_name(options.update)},
          {"chart_pivot", to_string(options.chart_pivot)},
          {"camera_model", to_string(options.camera_model)},
          {"loss", options.loss},
          {"loss_scale", options.loss_scale},
          {"fix_intrinsics", options.fix_intrinsics},
          {"camera_block", to_string(options.camera_block)}};
}

}  // namespace se3ba
