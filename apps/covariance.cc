#include "apps/covariance.h"

#include <stdexcept>

namespace se3ba {
namespace {

template <typename Matrix>
nlohmann::json matrix_json(const Matrix& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

template <typename Vector>
nlohmann::json vector_json(const Vector& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

}  // namespace

CovarianceGauge parse_covariance_gauge_flag(const std::string& value) {
  try {
    return parse_covariance_gauge(value);
  } catch (const InvalidValueError&) {
    throw UsageError("--covariance_gauge=" + value +
                     " is not a valid value; expected fix_first_camera or null_space");
  }
}

CovarianceOptions covariance_options_from_flags(const CovarianceFlags& flags, int num_threads) {
  CovarianceOptions options;
  options.gauge = parse_covariance_gauge_flag(flags.gauge);
  options.pixel_sigma = flags.pixel_sigma;
  for (const std::string& item : split_list(flags.cameras)) {
    try {
      std::size_t used = 0;
      options.cameras.push_back(std::stoi(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError("--covariance_cameras: '" + item + "' is not a camera index");
    }
  }
  if (flags.max_cameras < 1) throw UsageError("--covariance_max_cameras must be >= 1");
  options.max_cameras = flags.max_cameras;
  options.max_dense_parameters = flags.max_dense_parameters;
  options.num_threads = num_threads;
  return options;
}

UsageError covariance_usage_error(const CovarianceRequestError& error) {
  using Reason = CovarianceRequestError::Reason;
  const std::string value = std::to_string(error.value());
  const std::string limit = std::to_string(error.limit());
  switch (error.reason()) {
    case Reason::kPixelSigma:
      return UsageError("--covariance_pixel_sigma must be > 0");
    case Reason::kMaxCameras:
      return UsageError("--covariance_max_cameras must be >= 1");
    case Reason::kNoSuchCamera:
      return UsageError("--covariance_cameras: camera " + value +
                        " does not exist (the scene has " + limit + " cameras)");
    case Reason::kTooLargeForDense:
      return UsageError(
          "--covariance_gauge=null_space needs a dense SVD of the Jacobian, and this problem has " +
          value + " free tangent parameters (> --covariance_max_dense_parameters=" + limit +
          "); use --covariance_gauge=fix_first_camera");
    case Reason::kTooLargeForSparse:
      return UsageError("covariance: the problem has " + value +
                        " free tangent parameters (> --covariance_max_sparse_parameters=" + limit +
                        "); refusing");
    case Reason::kEmptyScene:
      break;
  }
  return UsageError(error.what());
}

void check_covariance_flags_feasible(BaProblem* problem, const CovarianceOptions& options) {
  try {
    check_covariance_feasible(problem, options);
  } catch (const CovarianceRequestError& e) {
    throw covariance_usage_error(e);
  }
}

namespace {

template <typename Scene>
CovarianceResult estimate_for_flags(const Scene& scene, const BuildOptions& build,
                                    const CovarianceOptions& options) {
  CovarianceResult result;
  try {
    result = estimate_camera_covariances(scene, build, options);
  } catch (const CovarianceRequestError& e) {
    throw covariance_usage_error(e);
  } catch (const CovarianceError& e) {
    if (e.reason() != CovarianceError::Reason::kRankDeficient) throw;
    throw CovarianceError(
        e.reason(),
        "covariance: ceres::Covariance::Compute failed with " +
            std::string(options.gauge == CovarianceGauge::kFixFirstCamera
                            ? "SPARSE_QR (the gauge-fixed Jacobian is rank deficient: an "
                              "unconstrained camera or point, or nearly unobservable intrinsics; "
                              "try --fix_intrinsics or --covariance_gauge=null_space)"
                            : "DENSE_SVD (the Jacobian has more than 7 null directions or is too "
                              "ill-conditioned; try --fix_intrinsics)"),
        e.camera());
  }
  // The library's note names CovarianceOptions::max_cameras; ba_solve's names the flag.
  result.restriction_note.clear();
  if (result.num_cameras_requested > options.max_cameras) {
    result.restriction_note =
        "restricted to the first " + std::to_string(options.max_cameras) + " of " +
        std::to_string(result.num_cameras_requested) +
        " requested cameras (--covariance_max_cameras=" + std::to_string(options.max_cameras) + ")";
  }
  if (result.num_cameras_unobserved > 0) {
    result.restriction_note += std::string(result.restriction_note.empty() ? "" : "; ") +
                               std::to_string(result.num_cameras_unobserved) +
                               " camera(s) without observations left out";
  }
  return result;
}

}  // namespace

CovarianceResult estimate_camera_covariances_for_flags(const BalScene& scene,
                                                       const BuildOptions& build,
                                                       const CovarianceOptions& options) {
  return estimate_for_flags(scene, build, options);
}

CovarianceResult estimate_camera_covariances_for_flags(const BaScene& scene,
                                                       const BuildOptions& build,
                                                       const CovarianceOptions& options) {
  return estimate_for_flags(scene, build, options);
}

nlohmann::json covariance_json(const CovarianceResult& result, const BuildOptions& build,
                               const std::string& camera_frame) {
  nlohmann::json gauge = {{"type", to_string(result.options.gauge)}};
  if (result.options.gauge == CovarianceGauge::kFixFirstCamera) {
    gauge["fixed_camera"] = result.gauge.camera;
    gauge["fixed_point"] = result.gauge.point;
    gauge["fixed_point_coordinate"] = std::string(1, "xyz"[result.gauge.coordinate]);
    gauge["description"] =
        "minimal gauge: the pose of camera " + std::to_string(result.gauge.camera) +
        " is held constant (6 dof) and coordinate " + "xyz"[result.gauge.coordinate] +
        " of point " + std::to_string(result.gauge.point) +
        " is held constant (the scale); each covariance is relative to camera " +
        std::to_string(result.gauge.camera) + ", whose own covariance is zero";
  } else {
    gauge["null_space_rank"] = kCovarianceGaugeDof;
    gauge["description"] =
        "no parameter held: Moore-Penrose pseudo-inverse of J^T J (DENSE_SVD, the 7 smallest "
        "eigenvalues dropped), i.e. the minimum-norm gauge in the tangent coordinates of all "
        "parameters";
  }
  nlohmann::json cameras = nlohmann::json::array();
  for (const CameraCovariance& cam : result.cameras) {
    cameras.push_back(
        {{"camera", cam.camera},
         {"held_by_gauge", cam.held_by_gauge},
         {"tangent", {{"covariance", matrix_json(cam.tangent_cov)}}},
         {"se3",
          {{"mean_T_world_cam", matrix_json(cam.T_world_cam)},
           {"covariance", matrix_json(cam.se3_cov)}}},
         {"ypr", {{"mean", vector_json(cam.ypr.mean)}, {"covariance", matrix_json(cam.ypr.cov)}}},
         {"quat",
          {{"mean", vector_json(cam.quat.mean)}, {"covariance", matrix_json(cam.quat.cov)}}}});
  }
  return {{"format", "se3ba camera covariances 1"},
          {"parameterization", to_string(build.parameterization)},
          {"convention", to_string(build.convention)},
          {"update", build.update == UpdateSide::kLeft ? "left" : "right"},
          {"gauge", gauge},
          {"algorithm", result.algorithm},
          {"pixel_sigma", result.options.pixel_sigma},
          {"a_posteriori_pixel_sigma", result.a_posteriori_sigma_px},
          {"num_cameras_total", result.num_cameras_total},
          {"num_cameras_reported", static_cast<int>(result.cameras.size())},
          {"restricted", result.restricted},
          {"restriction_note", result.restriction_note},
          {"conventions",
           {{"matrices", "row-major nested arrays"},
            {"tangent",
             "ceres::Covariance in the parameterization's own tangent: " + result.native_tangent +
                 "; scaled by pixel_sigma^2; an image of a rig camera: its frame's "
                 "and its rig camera's tangents, [frame; rig camera] (zero where held)"},
            {"se3",
             "covariance of eps = [t; w] (translation first) in T = exp(eps) * T_world_cam (left "
             "perturbation, world frame); T_world_cam maps camera-frame points to the world; " +
                 camera_frame},
            {"ypr",
             "[x y z yaw pitch roll] of T_world_cam, radians, R = Rz(yaw) Ry(pitch) Rx(roll) "
             "[Blanco10 (2.18)]; first-order propagation of the se3 covariance"},
            {"quat",
             "[x y z qr qx qy qz] of T_world_cam, qr >= 0 [Blanco10 (1.2.2)]; first-order "
             "propagation of the se3 covariance (rank 6)"}}},
          {"cameras", cameras}};
}

}  // namespace se3ba
