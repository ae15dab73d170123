#include "se3ba/problems/covariance.h"

#include <ceres/covariance.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "se3ba/core/conversions.h"
#include "se3ba/core/gaussian.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/chart.h"

namespace se3ba {
namespace {

using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

// ε_D = [Jt + [t]×·Jw; Jw]: the left perturbation of D = [R | t] when its translation moves by
// Jt·δ and its rotation by R ← Exp(Jw·δ)·R (D'·D⁻¹ = [Exp(ω) | t + Jt·δ − Exp(ω)·t]).
Mat6X left_perturbation(const Vec3& t, const Mat3X& J_t_delta, const Mat3X& J_w_delta) {
  Mat6X J_eps_delta(6, J_t_delta.cols());
  J_eps_delta.topRows<3>() = J_t_delta + hat(t) * J_w_delta;
  J_eps_delta.bottomRows<3>() = J_w_delta;
  return J_eps_delta;
}

// d ε_D / d δ at δ = 0 for the stored pose D = [R | t] of `block` under the update of
// `parameterization` (the formulas of pose_tangent_to_eps in covariance.h).
Mat6X stored_pose_tangent_to_eps(Parameterization parameterization, UpdateSide update,
                                 const double* block, const PoseMat& D, const Vec3& chart_pivot) {
  const Mat3 R = D.leftCols<3>();
  const Vec3 t = D.col(3);
  const Mat3 I = Mat3::Identity();
  Mat3X J_t_delta = Mat3X::Zero(3, pose_tangent_size(parameterization));
  Mat3X J_w_delta = Mat3X::Zero(3, pose_tangent_size(parameterization));
  switch (parameterization) {
    case Parameterization::kSE3:
    case Parameterization::kSE3Quat:  // e^δ·D or D·e^δ = e^(Ad_D·δ)·D   [Blanco10, (10.6), (10.8)]
      return update == UpdateSide::kLeft ? Mat6X(Mat6::Identity()) : Mat6X(se3_adjoint(D));
    case Parameterization::kSE3Decoupled:  // t + δt; Exp(ω)·R or R·Exp(ω) = Exp(R·ω)·R
      J_t_delta.leftCols<3>() = I;
      J_w_delta.rightCols<3>() = update == UpdateSide::kLeft ? I : R;
      break;
    case Parameterization::kSE3Chart: {  // (chart′) of chart.h: ε = [δρ + [ρ + c]×·J_l·δω; J_l·δω]
      const Vec6 xi = Eigen::Map<const Vec6>(block);
      const Mat3 J_l = so3_left_jacobian(Vec3(xi.tail<3>()));
      Mat6X J_eps_xi = Mat6X::Identity(6, 6);
      J_eps_xi.topRightCorner<3, 3>() = hat(Vec3(xi.head<3>() + chart_pivot)) * J_l;
      J_eps_xi.bottomRightCorner<3, 3>() = J_l;
      return J_eps_xi;
    }
    case Parameterization::kQuat: {
      // [x y z | q] + δ, R = R(q/|q|): with n = q/|q|, dn = (I − n·nᵀ)·δq/|q| [Blanco10, (1.7)]
      // and Exp(ω) = n'·n* ≈ [1; ω/2], ω = 2·vec(dn ⊗ n*) = (2/|q|)·vec(δq ⊗ n*) (vec(n ⊗ n*) = 0).
      const Quat q = Eigen::Map<const Quat>(block + 3);
      const double norm = q.norm();
      const Quat n_conj = quat_conjugate(Quat(q / norm));
      J_t_delta.leftCols<3>() = I;
      J_w_delta.rightCols<4>() = (2.0 / norm) * quat_right_matrix(n_conj).bottomRows<3>();
      break;
    }
    case Parameterization::kQuatManifold:
      // R³ × ceres::QuaternionManifold: q ← [cos|δ|; sin|δ|·δ/|δ|]·q, a left rotation by ω = 2·δ.
      J_t_delta.leftCols<3>() = I;
      J_w_delta.rightCols<3>() = 2.0 * I;
      break;
    case Parameterization::kYPR: {  // [t | yaw pitch roll] + δ: ω_k = vee(∂R/∂angle_k·Rᵀ) (2.18)
      Mat3 dR_dyaw, dR_dpitch, dR_droll;
      ypr_to_rotation_derivatives(block[3], block[4], block[5], &dR_dyaw, &dR_dpitch, &dR_droll);
      J_t_delta.leftCols<3>() = I;
      J_w_delta.col(3) = vee(Mat3(dR_dyaw * R.transpose()));
      J_w_delta.col(4) = vee(Mat3(dR_dpitch * R.transpose()));
      J_w_delta.col(5) = vee(Mat3(dR_droll * R.transpose()));
      break;
    }
    case Parameterization::kAngleAxisAutodiff:  // [a | t] + δ: Exp(a + δa) ≈ Exp(J_l(a)·δa)·Exp(a)
      J_w_delta.leftCols<3>() = so3_left_jacobian(Vec3(Eigen::Map<const Vec3>(block)));
      J_t_delta.rightCols<3>() = I;
      break;
  }
  return left_perturbation(t, J_t_delta, J_w_delta);
}

// d ε/d δ of one pose block (`anchor`: its chart anchor, or nullptr), ε the left perturbation of
// the pose T_in_out it holds as D (camera pose) or D⁻¹ (world-to-camera): T_world_cam for an
// image, T_world_rig for a frame, T_rig_cam for a rig camera.
Mat6X block_tangent_to_eps(const BaProblem& problem, const double* block, const ChartAnchor* anchor,
                           Parameterization tangent) {
  const BuildOptions& build = problem.options();
  // The stored pose D in the model's camera frame. T_world_cam differs from D⁻¹ (or D) only by a
  // fixed rotation of the camera frame (the pinhole flip), on the right: ε does not see it.
  const PoseMat D = anchor != nullptr ? chart_to_pose(*anchor, Vec6(Eigen::Map<const Vec6>(block)))
                                      : load_world_to_camera(block, build.parameterization,
                                                             Convention::kWorldToCamera);
  const Mat6X J_epsD_delta = stored_pose_tangent_to_eps(
      tangent, build.update, block, D, anchor != nullptr ? anchor->pivot : Vec3::Zero());
  if (build.convention == Convention::kCameraPose) return J_epsD_delta;
  return -se3_adjoint(PoseMat(inverse(D))) * J_epsD_delta;
}

// The pose blocks an image's pose depends on: its own (with rigs its frame's), then, for a rig
// camera's image, the rig camera's.
std::vector<double*> camera_pose_blocks(BaProblem* problem, int camera) {
  std::vector<double*> blocks = {problem->pose_block(camera)};
  if (problem->has_rigs() && problem->image_sensor(camera) >= 0) {
    blocks.push_back(problem->sensor_block(problem->image_sensor(camera)));
  }
  return blocks;
}

// pose_tangent_to_eps for the update of `tangent` (the problem's parameterization, or
// kQuatManifold on a kQuat block: the two share their storage).
Mat6X tangent_to_eps(const BaProblem& problem, int camera, Parameterization tangent) {
  const Mat6X J_frame = block_tangent_to_eps(problem, problem.pose_block(camera),
                                             problem.chart_anchor(camera), tangent);
  const int sensor = problem.has_rigs() ? problem.image_sensor(camera) : -1;
  if (sensor < 0) return J_frame;
  // T_world_cam = A·B with A = T_world_rig, B = T_rig_cam: A·e^εB·B = e^(Ad(A)·εB)·A·B.
  const ChartCache* chart = problem.chart_cache();
  const Mat6X J_sensor = block_tangent_to_eps(
      problem, problem.sensor_block(sensor),
      chart != nullptr ? &chart->anchor(problem.num_frames() + sensor) : nullptr, tangent);
  const PoseMat T_world_rig = inverse(problem.T_rig_world(problem.image_frame(camera)));
  Mat6X J(6, J_frame.cols() + J_sensor.cols());
  J << J_frame, se3_adjoint(T_world_rig) * J_sensor;
  return J;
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

std::vector<int> requested_cameras(const CovarianceOptions& options, int num_cameras) {
  std::vector<int> cameras = options.cameras;
  if (cameras.empty()) {
    for (int i = 0; i < num_cameras; ++i) cameras.push_back(i);
  }
  for (int c : cameras) {
    if (c < 0 || c >= num_cameras) {
      throw CovarianceRequestError(CovarianceRequestError::Reason::kNoSuchCamera,
                                   "covariance: camera " + std::to_string(c) +
                                       " does not exist (the scene has " +
                                       std::to_string(num_cameras) + " cameras)",
                                   c, num_cameras);
    }
  }
  std::sort(cameras.begin(), cameras.end());
  cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
  return cameras;
}

// The gauge of choose_gauge_fixing from camera centres, points and observations.
GaugeFixing choose_gauge_fixing(const std::vector<Vec3>& centres, const std::vector<Vec3>& points,
                                const std::vector<BalObservation>& observations) {
  const int num_cameras = static_cast<int>(centres.size());
  const int num_points = static_cast<int>(points.size());
  if (num_cameras == 0 || num_points == 0) {
    throw CovarianceRequestError(CovarianceRequestError::Reason::kEmptyScene,
                                 "covariance: the scene needs at least one camera and one point");
  }
  GaugeFixing gauge;
  std::vector<int> track(num_points, 0);
  std::vector<int> seen(num_cameras, 0);
  for (const BalObservation& o : observations) ++track[o.point], ++seen[o.camera];
  gauge.camera = static_cast<int>(
      std::find_if(seen.begin(), seen.end(), [](int n) { return n > 0; }) - seen.begin());
  if (gauge.camera == num_cameras) {
    throw CovarianceRequestError(CovarianceRequestError::Reason::kEmptyScene,
                                 "covariance: the scene has no observations");
  }
  const Vec3 centre = centres[gauge.camera];
  double best_distance = -1;
  for (int j = 0; j < num_points; ++j) {
    const double distance = (points[j] - centre).norm();
    if (gauge.point < 0 || track[j] > track[gauge.point] ||
        (track[j] == track[gauge.point] && distance > best_distance)) {
      gauge.point = j;
      best_distance = distance;
    }
  }
  (points[gauge.point] - centre).cwiseAbs().maxCoeff(&gauge.coordinate);
  return gauge;
}

}  // namespace

CovarianceGauge parse_covariance_gauge(const std::string& value) {
  if (value == "fix_first_camera") return CovarianceGauge::kFixFirstCamera;
  if (value == "null_space") return CovarianceGauge::kNullSpace;
  throw InvalidValueError("covariance gauge '" + value +
                          "' is not a valid value; expected fix_first_camera or null_space");
}

std::string to_string(CovarianceGauge gauge) {
  return gauge == CovarianceGauge::kFixFirstCamera ? "fix_first_camera" : "null_space";
}

GaugeFixing choose_gauge_fixing(const BalScene& scene) {
  std::vector<Vec3> centres;
  centres.reserve(scene.cameras.size());
  for (const BalCamera& camera : scene.cameras) centres.push_back(bal_camera_center(camera));
  return choose_gauge_fixing(centres, scene.points, scene.observations);
}

GaugeFixing choose_gauge_fixing(const BaScene& scene) {
  std::vector<Vec3> centres;
  centres.reserve(scene.images.size());
  for (const BaImage& image : scene.images) centres.push_back(inverse(image.T_cam_world).col(3));
  return choose_gauge_fixing(centres, scene.points, scene.observations);
}

std::unique_ptr<ceres::Manifold> apply_gauge_fixing(BaProblem* problem, const GaugeFixing& gauge) {
  auto subset = std::make_unique<ceres::SubsetManifold>(3, std::vector<int>{gauge.coordinate});
  problem->problem().SetParameterBlockConstant(problem->pose_block(gauge.camera));
  problem->problem().SetManifold(problem->point_block(gauge.point), subset.get());
  return subset;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> pose_tangent_to_eps(const BaProblem& problem, int camera) {
  return tangent_to_eps(problem, camera, problem.options().parameterization);
}

void check_covariance_feasible(BaProblem* problem, const CovarianceOptions& options) {
  using Reason = CovarianceRequestError::Reason;
  if (!(options.pixel_sigma > 0) || !std::isfinite(options.pixel_sigma)) {
    std::ostringstream out;
    out << "covariance: pixel_sigma must be a finite value > 0 (got " << options.pixel_sigma << ")";
    throw CovarianceRequestError(Reason::kPixelSigma, out.str());
  }
  if (options.max_cameras < 1) {
    throw CovarianceRequestError(
        Reason::kMaxCameras,
        "covariance: max_cameras must be >= 1 (got " + std::to_string(options.max_cameras) + ")",
        options.max_cameras, 1);
  }
  requested_cameras(options, problem->num_cameras());
  const int n = free_tangent_parameters(problem);
  if (options.gauge == CovarianceGauge::kNullSpace && n > options.max_dense_parameters) {
    throw CovarianceRequestError(
        Reason::kTooLargeForDense,
        "covariance: the null_space gauge needs a dense SVD of the Jacobian, and this problem "
        "has " +
            std::to_string(n) + " free tangent parameters (> max_dense_parameters = " +
            std::to_string(options.max_dense_parameters) + "); use the fix_first_camera gauge",
        n, options.max_dense_parameters);
  }
  if (options.gauge == CovarianceGauge::kFixFirstCamera && n > options.max_sparse_parameters) {
    throw CovarianceRequestError(Reason::kTooLargeForSparse,
                                 "covariance: the problem has " + std::to_string(n) +
                                     " free tangent parameters (> max_sparse_parameters = " +
                                     std::to_string(options.max_sparse_parameters) + "); refusing",
                                 n, options.max_sparse_parameters);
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
             " anchored at the solution (xi = 0), w turning the camera about the " +
             to_string(build.chart_pivot) +
             " c; at xi = 0 the left update e^eps * D has eps = [dt + [c]x * dw; dw] (c in D's "
             "output frame; eps = xi where c = 0)";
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

namespace {

// has_negative_variance (gaussian.h): rounding dominates the propagation (at a scene's extreme
// scale or conditioning, J·Σ·Jᵀ cancels to noise).
void check_variances(const Eigen::MatrixXd& cov, int camera, const char* which) {
  if (!has_negative_variance(cov)) return;
  Eigen::Index k = 0;
  const double smallest = cov.diagonal().minCoeff(&k);
  std::ostringstream out;
  out << "covariance: camera " << camera << "'s " << which << " covariance has a negative "
      << "variance (" << smallest << " at [" << k << "][" << k << "], the largest entry in "
      << "magnitude " << cov.cwiseAbs().maxCoeff()
      << "): rounding dominates the estimate at this scene's scale or conditioning";
  throw CovarianceError(CovarianceError::Reason::kIndefinite, out.str(), camera);
}

int num_scene_cameras(const BalScene& scene) { return scene.num_cameras(); }
int num_scene_cameras(const BaScene& scene) { return scene.num_images(); }

// estimate_camera_covariances for a BalScene or a BaScene (BaProblem and choose_gauge_fixing
// have both).
template <typename Scene>
CovarianceResult estimate_covariances(const Scene& scene, const BuildOptions& build,
                                      const CovarianceOptions& options) {
  // BaProblem does not own manifolds: the ones set here outlive `problem` (declared first).
  std::vector<std::unique_ptr<ceres::Manifold>> manifolds;
  CovarianceResult result;
  result.options = options;
  result.native_tangent = native_tangent_description(build);
  result.num_cameras_total = num_scene_cameras(scene);
  // Split camera blocks: the covariance is of the pose block alone, and the gauge fixes poses.
  // The solve's own gauge holds give way to the covariance gauge.
  BuildOptions split_build = build;
  split_build.camera_block = CameraBlock::kSplit;
  split_build.fixed_poses.clear();
  split_build.fixed_translation_x_cameras.clear();
  BaProblem problem(scene, split_build);
  ceres::Problem& p = problem.problem();
  // The update whose tangent the covariance is in.
  Parameterization tangent = build.parameterization;
  if (build.parameterization == Parameterization::kQuat) {
    // 7 additive parameters, normalized inside the cost: one null direction per camera. Give the
    // blocks a manifold so the Jacobian has full rank (the pose is unchanged).
    manifolds.push_back(
        std::make_unique<
            ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::QuaternionManifold>>());
    for (int i = 0; i < problem.num_cameras(); ++i) {
      for (double* block : camera_pose_blocks(&problem, i)) {
        if (p.HasParameterBlock(block)) p.SetManifold(block, manifolds.back().get());
      }
    }
    tangent = Parameterization::kQuatManifold;
  }
  check_covariance_feasible(&problem, options);
  std::vector<int> cameras = requested_cameras(options, problem.num_cameras());
  result.num_cameras_requested = static_cast<int>(cameras.size());
  if (result.num_cameras_requested > options.max_cameras) {
    result.restricted = true;
    result.restriction_note =
        "restricted to the first " + std::to_string(options.max_cameras) + " of " +
        std::to_string(result.num_cameras_requested) +
        " requested cameras (max_cameras = " + std::to_string(options.max_cameras) + ")";
    cameras.resize(options.max_cameras);
  }

  ceres::Covariance::Options cov_options;
  cov_options.num_threads = options.num_threads;
  if (options.gauge == CovarianceGauge::kFixFirstCamera) {
    result.gauge = choose_gauge_fixing(scene);
    manifolds.push_back(apply_gauge_fixing(&problem, result.gauge));
    cov_options.algorithm_type = ceres::SPARSE_QR;
    result.algorithm = "SPARSE_QR";
  } else {
    cov_options.algorithm_type = ceres::DENSE_SVD;
    cov_options.null_space_rank = kCovarianceGaugeDof;
    result.algorithm = "DENSE_SVD";
  }

  // Ceres' Covariance::Compute ignores a failed evaluation of its Jacobian: evaluate it first.
  // The gradient needs every residual block's Jacobian, which Ceres checks for non-finite
  // entries, without the whole sparse Jacobian that Compute builds.
  double cost = 0.0;
  if (std::vector<double> gradient;
      !p.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, &gradient, nullptr) ||
      !std::isfinite(cost)) {
    throw CovarianceError(
        CovarianceError::Reason::kNotEvaluable,
        "covariance: the residuals or their Jacobian cannot be evaluated at this "
        "scene (a point in a camera's focal plane, or a projection or derivative "
        "that overflows); expected every observation to project to a finite point "
        "with a finite Jacobian");
  }
  const int free_dof = free_tangent_parameters(&problem);
  const int num_residuals = 2 * static_cast<int>(scene.observations.size());
  const int redundancy = num_residuals - free_dof +
                         (options.gauge == CovarianceGauge::kNullSpace ? kCovarianceGaugeDof : 0);
  result.a_posteriori_sigma_px = redundancy > 0 ? std::sqrt(2.0 * cost / redundancy) : 0.0;

  const auto unobserved = [&](int c) { return !p.HasParameterBlock(problem.pose_block(c)); };
  result.num_cameras_unobserved =
      static_cast<int>(std::count_if(cameras.begin(), cameras.end(), unobserved));
  if (result.num_cameras_unobserved > 0) {
    cameras.erase(std::remove_if(cameras.begin(), cameras.end(), unobserved), cameras.end());
    result.restricted = true;
    result.restriction_note += std::string(result.restriction_note.empty() ? "" : "; ") +
                               std::to_string(result.num_cameras_unobserved) +
                               " camera(s) without observations left out";
  }
  // Every free pose block a reported pose depends on, and the cross terms of a rig camera's image.
  std::set<std::pair<const double*, const double*>> pairs;
  for (int c : cameras) {
    const std::vector<double*> own = camera_pose_blocks(&problem, c);
    for (std::size_t i = 0; i < own.size(); ++i) {
      for (std::size_t j = i; j < own.size(); ++j) {
        if (!p.IsParameterBlockConstant(own[i]) && !p.IsParameterBlockConstant(own[j])) {
          pairs.emplace(own[i], own[j]);
        }
      }
    }
  }
  const std::vector<std::pair<const double*, const double*>> blocks(pairs.begin(), pairs.end());
  ceres::Covariance covariance(cov_options);
  if (!blocks.empty() && !covariance.Compute(blocks, &p)) {
    throw CovarianceError(
        CovarianceError::Reason::kRankDeficient,
        "covariance: ceres::Covariance::Compute failed with " + result.algorithm +
            (options.gauge == CovarianceGauge::kFixFirstCamera
                 ? " (the gauge-fixed Jacobian is rank deficient: an unconstrained camera or "
                   "point, or nearly unobservable intrinsics; hold the intrinsics constant or use "
                   "the null_space gauge)"
                 : " (the Jacobian has more than 7 null directions or is too ill-conditioned; "
                   "hold the intrinsics constant)"));
  }
  const double variance = options.pixel_sigma * options.pixel_sigma;
  const int n = pose_tangent_size(tangent);  // every pose block's, as in tangent_to_eps
  for (int c : cameras) {
    CameraCovariance cam;
    cam.camera = c;
    // The joint covariance of the pose blocks (a rig camera's image: [frame; rig camera]).
    // Each block n × n: a block BaProblem holds (fix_sensor_from_rig, fix_rig_from_world) is
    // constant without a manifold, so Ceres would give its ambient size.
    const std::vector<double*> own = camera_pose_blocks(&problem, c);
    cam.tangent_cov = Eigen::MatrixXd::Zero(own.size() * n, own.size() * n);
    cam.held_by_gauge = true;
    for (std::size_t i = 0; i < own.size(); ++i) {
      if (p.IsParameterBlockConstant(own[i])) continue;
      if (p.ParameterBlockTangentSize(own[i]) != n) {
        throw std::logic_error("covariance: a free pose block's tangent size is not the update's");
      }
      cam.held_by_gauge = false;
      for (std::size_t j = i; j < own.size(); ++j) {
        if (p.IsParameterBlockConstant(own[j])) continue;
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> cov(n, n);
        if (!covariance.GetCovarianceBlockInTangentSpace(own[i], own[j], cov.data())) {
          throw CovarianceError(CovarianceError::Reason::kNoBlock,
                                "covariance: no covariance block for camera " + std::to_string(c),
                                c);
        }
        // A diagonal block as Ceres gives it is symmetric only to rounding (DENSE_SVD's V·S⁺·Vᵀ
        // on an ill-conditioned scene is not, to 1e-9 of its largest entry): symmetrized, as
        // se3_cov below.
        if (j == i) cov = (0.5 * (cov + cov.transpose())).eval();
        cam.tangent_cov.block(i * n, j * n, n, n) = variance * cov;
        if (j != i) cam.tangent_cov.block(j * n, i * n, n, n) = variance * cov.transpose();
      }
    }
    cam.T_world_cam = problem.T_world_cam(c);
    const Mat6X J_eps_tangent = tangent_to_eps(problem, c, tangent);
    cam.se3_cov = J_eps_tangent * cam.tangent_cov * J_eps_tangent.transpose();
    cam.se3_cov = 0.5 * (cam.se3_cov + cam.se3_cov.transpose()).eval();
    const auto non_finite = [c] {
      return CovarianceError(CovarianceError::Reason::kNonFinite,
                             "covariance: non-finite covariance for camera " + std::to_string(c),
                             c);
    };
    if (!cam.tangent_cov.allFinite() || !cam.se3_cov.allFinite()) throw non_finite();
    // Before the propagation to YPR and quaternion, which refuses a negative variance itself.
    check_variances(cam.tangent_cov, c, "tangent");
    check_variances(cam.se3_cov, c, "se(3)");
    cam.ypr = tangent_to_ypr(cam.T_world_cam, cam.se3_cov);
    cam.quat = tangent_to_quat(cam.T_world_cam, cam.se3_cov);
    if (!cam.ypr.cov.allFinite() || !cam.quat.cov.allFinite() || !cam.ypr.mean.allFinite() ||
        !cam.quat.mean.allFinite()) {
      throw non_finite();
    }
    check_variances(cam.ypr.cov, c, "YPR");
    check_variances(cam.quat.cov, c, "quaternion");
    result.cameras.push_back(std::move(cam));
  }
  return result;
}

}  // namespace

CovarianceResult estimate_camera_covariances(const BalScene& scene, const BuildOptions& build,
                                             const CovarianceOptions& options) {
  return estimate_covariances(scene, build, options);
}

CovarianceResult estimate_camera_covariances(const BaScene& scene, const BuildOptions& build,
                                             const CovarianceOptions& options) {
  return estimate_covariances(scene, build, options);
}

}  // namespace se3ba
