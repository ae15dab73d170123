#include "apps/covariance.h"

#include <ceres/covariance.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "apps/app_common.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/ply.h"

namespace se3ba {
namespace {

constexpr int kGaugeDof = 7;           // rotation 3, translation 3, scale 1
constexpr double kTangentStep = 1e-6;  // central-difference step for the tangent → ε map

PoseMat world_to_camera_inverse(const PoseMat& T_cam_world) { return inverse(T_cam_world); }

// J (6×d): d ε / d δ at δ = 0, where ε = log(T_world_cam(x ⊞ δ) · T_world_cam(x)⁻¹) and ⊞ is
// the block's manifold Plus (x + δ without one). Central differences through BaProblem, so it
// holds for every parameterization and convention.
Eigen::Matrix<double, 6, Eigen::Dynamic> tangent_to_eps(BaProblem* problem, int camera) {
  ceres::Problem& p = problem->problem();
  double* block = problem->pose_block(camera);
  const int ambient = p.ParameterBlockSize(block);
  const int tangent = p.ParameterBlockTangentSize(block);
  const ceres::Manifold* manifold = p.GetManifold(block);
  const std::vector<double> x0(block, block + ambient);
  const PoseMat T0_inv = problem->camera_world_to_camera(camera);  // (T_world_cam)⁻¹
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_eps_delta(6, tangent);
  std::vector<double> delta(tangent, 0.0);
  const auto eps_at = [&](double step, int k) {
    delta.assign(tangent, 0.0);
    delta[k] = step;
    if (manifold != nullptr) {
      manifold->Plus(x0.data(), delta.data(), block);
    } else {
      for (int i = 0; i < ambient; ++i) block[i] = x0[i] + delta[i];
    }
    const PoseMat T = world_to_camera_inverse(problem->camera_world_to_camera(camera));
    return Vec6(se3_log(compose(T, T0_inv)));
  };
  for (int k = 0; k < tangent; ++k) {
    J_eps_delta.col(k) = (eps_at(kTangentStep, k) - eps_at(-kTangentStep, k)) / (2 * kTangentStep);
  }
  std::copy(x0.begin(), x0.end(), block);
  return J_eps_delta;
}

int free_tangent_parameters(BaProblem* problem) {
  ceres::Problem& p = problem->problem();
  std::vector<double*> blocks;
  p.GetParameterBlocks(&blocks);
  int n = 0;
  for (double* b : blocks) {
    if (!p.IsParameterBlockConstant(b)) n += p.ParameterBlockTangentSize(b);
  }
  return n;
}

std::vector<int> requested_cameras(const CovarianceOptions& options, int num_cameras,
                                   bool* restricted, std::string* note) {
  std::vector<int> cameras = options.cameras;
  if (cameras.empty()) {
    for (int i = 0; i < num_cameras; ++i) cameras.push_back(i);
  }
  for (int c : cameras) {
    if (c < 0 || c >= num_cameras) {
      throw UsageError("--covariance_cameras: camera " + std::to_string(c) +
                       " does not exist (the scene has " + std::to_string(num_cameras) +
                       " cameras)");
    }
  }
  std::sort(cameras.begin(), cameras.end());
  cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
  *restricted = false;
  if (static_cast<int>(cameras.size()) > options.max_cameras) {
    *restricted = true;
    std::ostringstream out;
    out << "restricted to the first " << options.max_cameras << " of " << cameras.size()
        << " requested cameras (--covariance_max_cameras=" << options.max_cameras << ")";
    *note = out.str();
    cameras.resize(options.max_cameras);
  }
  return cameras;
}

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

CovarianceGauge parse_covariance_gauge(const std::string& value) {
  if (value == "fix_first_camera") return CovarianceGauge::kFixFirstCamera;
  if (value == "null_space") return CovarianceGauge::kNullSpace;
  throw UsageError("--covariance_gauge=" + value +
                   " is not a valid value; expected fix_first_camera or null_space");
}

std::string to_string(CovarianceGauge gauge) {
  return gauge == CovarianceGauge::kFixFirstCamera ? "fix_first_camera" : "null_space";
}

GaugeFixing choose_gauge_fixing(const BalScene& scene) {
  if (scene.num_cameras() == 0 || scene.num_points() == 0) {
    throw UsageError("covariance: the scene needs at least one camera and one point");
  }
  GaugeFixing gauge;
  std::vector<int> track(scene.num_points(), 0);
  std::vector<int> seen(scene.num_cameras(), 0);
  for (const BalObservation& o : scene.observations) ++track[o.point], ++seen[o.camera];
  gauge.camera = static_cast<int>(
      std::find_if(seen.begin(), seen.end(), [](int n) { return n > 0; }) - seen.begin());
  if (gauge.camera == scene.num_cameras()) {
    throw UsageError("covariance: the scene has no observations");
  }
  const Vec3 centre = bal_camera_center(scene.cameras[gauge.camera]);
  double best_distance = -1;
  for (int j = 0; j < scene.num_points(); ++j) {
    const double distance = (scene.points[j] - centre).norm();
    if (gauge.point < 0 || track[j] > track[gauge.point] ||
        (track[j] == track[gauge.point] && distance > best_distance)) {
      gauge.point = j;
      best_distance = distance;
    }
  }
  (scene.points[gauge.point] - centre).cwiseAbs().maxCoeff(&gauge.coordinate);
  return gauge;
}

std::unique_ptr<ceres::Manifold> apply_gauge_fixing(BaProblem* problem, const GaugeFixing& gauge) {
  auto subset = std::make_unique<ceres::SubsetManifold>(3, std::vector<int>{gauge.coordinate});
  problem->problem().SetParameterBlockConstant(problem->pose_block(gauge.camera));
  problem->problem().SetManifold(problem->point_block(gauge.point), subset.get());
  return subset;
}

void check_covariance_feasible(BaProblem* problem, const CovarianceOptions& options) {
  if (!(options.pixel_sigma > 0) || !std::isfinite(options.pixel_sigma)) {
    throw UsageError("--covariance_pixel_sigma must be > 0");
  }
  bool restricted = false;
  std::string note;
  requested_cameras(options, problem->num_cameras(), &restricted, &note);
  const int n = free_tangent_parameters(problem);
  if (options.gauge == CovarianceGauge::kNullSpace && n > options.max_dense_parameters) {
    throw UsageError(
        "--covariance_gauge=null_space needs a dense SVD of the Jacobian, and this "
        "problem has " +
        std::to_string(n) + " free tangent parameters (> --covariance_max_dense_parameters=" +
        std::to_string(options.max_dense_parameters) +
        "); use --covariance_gauge=fix_first_camera");
  }
  if (options.gauge == CovarianceGauge::kFixFirstCamera && n > options.max_sparse_parameters) {
    throw UsageError("covariance: the problem has " + std::to_string(n) +
                     " free tangent parameters (> --covariance_max_sparse_parameters=" +
                     std::to_string(options.max_sparse_parameters) + "); refusing");
  }
}

std::string native_tangent_description(const BuildOptions& build) {
  const std::string pose = build.convention == Convention::kWorldToCamera
                               ? "T_cam_world (world-to-camera, as stored)"
                               : "T_world_cam (the camera pose, as stored)";
  const std::string side = build.update == UpdateSide::kLeft ? "left" : "right";
  switch (build.parameterization) {
    case Parameterization::kSE3:
    case Parameterization::kSE3Quat:
      return "se(3) tangent eps = [t; w] of " + pose + ", " + side + " update (" +
             (side == "left" ? "e^eps * D" : "D * e^eps") + ")";
    case Parameterization::kSE3Decoupled:
      return "[dt; w] of " + pose + ": t <- t + dt, R <- " +
             (side == "left" ? "Exp(w) * R" : "R * Exp(w)");
    case Parameterization::kSE3Chart:
      return "chart coordinates xi = [t; w] of " + pose +
             " anchored at the solution (xi = 0), where they are the se(3) tangent of the left "
             "update e^eps * D";
    case Parameterization::kQuat:
      return "[dx dy dz; dq(3)] of " + pose +
             ": R^3 x Ceres QuaternionManifold set on the 7 additive parameters for the estimate "
             "(the quaternion's norm is unobservable); dq is half the rotation vector, "
             "left-multiplied";
    case Parameterization::kQuatManifold:
      return "tangent of R^3 x Ceres QuaternionManifold of " + pose +
             " in the block's storage order; the quaternion part is half the rotation vector, "
             "left-multiplied";
    case Parameterization::kYPR:
      return "[dx dy dz dyaw dpitch droll] of " + pose + " (additive YPR storage)";
    case Parameterization::kAngleAxisAutodiff:
      return "[d angle_axis(3), dt(3)] of " + pose + " (additive BAL storage)";
  }
  return "unknown";
}

CovarianceResult estimate_camera_covariances(const BalScene& scene, const BuildOptions& build,
                                             const CovarianceOptions& options) {
  // BaProblem does not own manifolds: the ones set here outlive `problem` (declared first).
  std::vector<std::unique_ptr<ceres::Manifold>> manifolds;
  CovarianceResult result;
  result.options = options;
  result.native_tangent = native_tangent_description(build);
  result.num_cameras_total = scene.num_cameras();
  // Split camera blocks: the covariance is of the pose block alone, and the gauge fixes poses.
  BuildOptions split_build = build;
  split_build.camera_block = CameraBlock::kSplit;
  BaProblem problem(scene, split_build);
  ceres::Problem& p = problem.problem();
  if (build.parameterization == Parameterization::kQuat) {
    // 7 additive parameters, normalized inside the cost: one null direction per camera. Give the
    // blocks a manifold so the Jacobian has full rank (the pose is unchanged).
    manifolds.push_back(
        std::make_unique<
            ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::QuaternionManifold>>());
    for (int i = 0; i < problem.num_cameras(); ++i) {
      if (p.HasParameterBlock(problem.pose_block(i))) {
        p.SetManifold(problem.pose_block(i), manifolds.back().get());
      }
    }
  }
  check_covariance_feasible(&problem, options);
  std::vector<int> cameras = requested_cameras(options, problem.num_cameras(), &result.restricted,
                                               &result.restriction_note);

  ceres::Covariance::Options cov_options;
  cov_options.num_threads = options.num_threads;
  if (options.gauge == CovarianceGauge::kFixFirstCamera) {
    result.gauge = choose_gauge_fixing(scene);
    manifolds.push_back(apply_gauge_fixing(&problem, result.gauge));
    cov_options.algorithm_type = ceres::SPARSE_QR;
    result.algorithm = "SPARSE_QR";
  } else {
    cov_options.algorithm_type = ceres::DENSE_SVD;
    cov_options.null_space_rank = kGaugeDof;
    result.algorithm = "DENSE_SVD";
  }

  const int free_dof = free_tangent_parameters(&problem);
  const int num_residuals = 2 * scene.num_observations();
  const int redundancy =
      num_residuals - free_dof + (options.gauge == CovarianceGauge::kNullSpace ? kGaugeDof : 0);
  result.a_posteriori_sigma_px =
      redundancy > 0 ? std::sqrt(2.0 * problem.cost() / redundancy) : 0.0;

  std::vector<int> unobserved;
  for (int c : cameras) {
    if (!p.HasParameterBlock(problem.pose_block(c))) unobserved.push_back(c);
  }
  if (!unobserved.empty()) {
    cameras.erase(
        std::remove_if(cameras.begin(), cameras.end(),
                       [&](int c) { return !p.HasParameterBlock(problem.pose_block(c)); }),
        cameras.end());
    result.restricted = true;
    result.restriction_note += std::string(result.restriction_note.empty() ? "" : "; ") +
                               std::to_string(unobserved.size()) +
                               " camera(s) without observations left out";
  }
  std::vector<std::pair<const double*, const double*>> blocks;
  for (int c : cameras) {
    const double* b = problem.pose_block(c);
    if (!p.IsParameterBlockConstant(b)) blocks.emplace_back(b, b);
  }
  ceres::Covariance covariance(cov_options);
  if (!blocks.empty() && !covariance.Compute(blocks, &p)) {
    throw CovarianceError(
        "covariance: ceres::Covariance::Compute failed with " + result.algorithm +
        (options.gauge == CovarianceGauge::kFixFirstCamera
             ? " (the gauge-fixed Jacobian is rank deficient: an unconstrained camera or point, "
               "or nearly unobservable intrinsics; try --fix_intrinsics or "
               "--covariance_gauge=null_space)"
             : " (the Jacobian has more than 7 null directions or is too ill-conditioned; try "
               "--fix_intrinsics)"));
  }
  const double variance = options.pixel_sigma * options.pixel_sigma;
  for (int c : cameras) {
    CameraCovariance cam;
    cam.camera = c;
    double* block = problem.pose_block(c);
    const int tangent = p.ParameterBlockTangentSize(block);
    cam.held_by_gauge = p.IsParameterBlockConstant(block);
    cam.tangent_cov = Eigen::MatrixXd::Zero(tangent, tangent);
    if (!cam.held_by_gauge) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov(tangent, tangent);
      if (!covariance.GetCovarianceBlockInTangentSpace(block, block, cov.data())) {
        throw CovarianceError("covariance: no covariance block for camera " + std::to_string(c));
      }
      cam.tangent_cov = variance * cov;
    }
    cam.T_world_cam = inverse(problem.camera_world_to_camera(c));
    const auto J_eps_delta = tangent_to_eps(&problem, c);
    cam.se3_cov = J_eps_delta * cam.tangent_cov * J_eps_delta.transpose();
    cam.se3_cov = 0.5 * (cam.se3_cov + cam.se3_cov.transpose()).eval();
    cam.ypr = tangent_to_ypr(cam.T_world_cam, cam.se3_cov);
    cam.quat = tangent_to_quat(cam.T_world_cam, cam.se3_cov);
    if (!cam.tangent_cov.allFinite() || !cam.se3_cov.allFinite() || !cam.ypr.cov.allFinite() ||
        !cam.quat.cov.allFinite() || !cam.ypr.mean.allFinite() || !cam.quat.mean.allFinite()) {
      throw CovarianceError("covariance: non-finite covariance for camera " + std::to_string(c));
    }
    result.cameras.push_back(std::move(cam));
  }
  return result;
}

nlohmann::json covariance_json(const CovarianceResult& result, const BuildOptions& build) {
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
    gauge["null_space_rank"] = kGaugeDof;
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
            {"tangent", "ceres::Covariance in the parameterization's own tangent: " +
                            result.native_tangent + "; scaled by pixel_sigma^2"},
            {"se3",
             "covariance of eps = [t; w] (translation first) in T = exp(eps) * T_world_cam (left "
             "perturbation, world frame); T_world_cam maps camera-frame points to the world, the "
             "camera looks down -z (BAL)"},
            {"ypr",
             "[x y z yaw pitch roll] of T_world_cam, radians, R = Rz(yaw) Ry(pitch) Rx(roll) "
             "[Blanco10 (2.18)]; first-order propagation of the se3 covariance"},
            {"quat",
             "[x y z qr qx qy qz] of T_world_cam, qr >= 0 [Blanco10 (1.2.2)]; first-order "
             "propagation of the se3 covariance (rank 6)"}}},
          {"cameras", cameras}};
}

}  // namespace se3ba
