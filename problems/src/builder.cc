#include "se3ba/problems/builder.h"

#include <ceres/loss_function.h>
#include <ceres/ordered_groups.h>
#include <ceres/product_manifold.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/matrix_ops.h"

namespace se3ba {
namespace {

PoseMat bal_camera_to_matrix(const BalCamera& camera) {
  Mat3 R;
  ceres::AngleAxisToRotationMatrix(camera.angle_axis.data(), R.data());  // column-major
  PoseMat T;
  T << R, camera.t;
  return T;
}

std::unique_ptr<ceres::LossFunction> make_loss(const std::string& name, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InvalidValueError("loss_scale must be finite and > 0, got " + std::to_string(scale));
  }
  if (name == "none") return nullptr;
  if (name == "huber") return std::make_unique<ceres::HuberLoss>(scale);
  if (name == "cauchy") return std::make_unique<ceres::CauchyLoss>(scale);
  if (name == "soft_l1") return std::make_unique<ceres::SoftLOneLoss>(scale);
  throw InvalidValueError("unknown loss '" + name +
                          "'; expected one of: none, huber, cauchy, soft_l1");
}

// The pose a camera block stores for a convention, from T_cam_world, and back (inverse(·) is its
// own inverse): world-to-camera D = T_cam_world (10.17), camera-pose D = T_cam_world⁻¹ (10.20).
PoseMat convention_pose(const PoseMat& T, Convention convention) {
  return convention == Convention::kWorldToCamera ? T : PoseMat(inverse(T));
}

void check_indices(const std::vector<int>& indices, int size, const char* what) {
  for (int i : indices) {
    if (i < 0 || i >= size) {
      throw InvalidValueError(std::string("fixed ") + what + " index " + std::to_string(i) +
                              " out of range [0, " + std::to_string(size) + ")");
    }
  }
}

}  // namespace

std::unique_ptr<ceres::Manifold> make_pose_manifold(Parameterization parameterization,
                                                    UpdateSide update) {
  switch (parameterization) {
    case Parameterization::kSE3:
      return make_se3_manifold("matrix", update);
    case Parameterization::kSE3Quat:
      return make_se3_manifold("quat", update);
    case Parameterization::kSE3Decoupled:
      return make_se3_manifold("decoupled", update);
    case Parameterization::kQuatManifold:
      return std::make_unique<
          ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::QuaternionManifold>>();
    case Parameterization::kSE3Chart:  // Euclidean in ξ (chart.h)
    case Parameterization::kQuat:
    case Parameterization::kYPR:
    case Parameterization::kAngleAxisAutodiff:
      return nullptr;
  }
  return nullptr;
}

std::unique_ptr<ceres::Manifold> make_camera_manifold(Parameterization parameterization,
                                                      UpdateSide update, CameraModel camera_model,
                                                      bool fix_intrinsics) {
  const int pose_size = pose_ambient_size(parameterization);
  const int k_size = intrinsics_size(camera_model);
  std::unique_ptr<ceres::Manifold> pose = make_pose_manifold(parameterization, update);
  std::vector<int> intrinsics_indices(k_size);
  for (int i = 0; i < k_size; ++i) intrinsics_indices[i] = i;
  if (pose == nullptr) {
    if (!fix_intrinsics) return nullptr;  // x + δ on all of [pose | intrinsics]
    for (int& i : intrinsics_indices) i += pose_size;
    return std::make_unique<ceres::SubsetManifold>(pose_size + k_size, intrinsics_indices);
  }
  std::unique_ptr<ceres::Manifold> intrinsics =
      fix_intrinsics ? std::unique_ptr<ceres::Manifold>(
                           std::make_unique<ceres::SubsetManifold>(k_size, intrinsics_indices))
                     : std::unique_ptr<ceres::Manifold>(
                           std::make_unique<ceres::EuclideanManifold<ceres::DYNAMIC>>(k_size));
  return std::make_unique<
      ceres::ProductManifold<std::unique_ptr<ceres::Manifold>, std::unique_ptr<ceres::Manifold>>>(
      std::move(pose), std::move(intrinsics));
}

void store_world_to_camera(const PoseMat& T_cam_world, Parameterization parameterization,
                           Convention convention, double* block) {
  const PoseMat D = convention_pose(T_cam_world, convention);
  switch (parameterization) {
    case Parameterization::kSE3:
    case Parameterization::kSE3Decoupled:
      Eigen::Map<Vec12>{block} = vec(D);
      return;
    case Parameterization::kSE3Quat:
    case Parameterization::kQuat:
    case Parameterization::kQuatManifold:
      Eigen::Map<PoseQuat>{block} = to_quat(D);
      return;
    case Parameterization::kYPR:
      Eigen::Map<PoseYPR>{block} = to_ypr(D);
      return;
    case Parameterization::kSE3Chart:
      Eigen::Map<Vec6>{block} = pose_to_chart(PoseMat::Identity(), D);
      return;
    case Parameterization::kAngleAxisAutodiff: {
      const Mat3 R = D.leftCols<3>();
      ceres::RotationMatrixToAngleAxis(R.data(), block);
      Eigen::Map<Vec3>{block + 3} = D.col(3);
      return;
    }
  }
}

PoseMat load_world_to_camera(const double* block, Parameterization parameterization,
                             Convention convention) {
  PoseMat D;
  switch (parameterization) {
    case Parameterization::kSE3:
    case Parameterization::kSE3Decoupled:
      D = unvec(Vec12(Eigen::Map<const Vec12>(block)));
      break;
    case Parameterization::kSE3Quat:
    case Parameterization::kQuat:
    case Parameterization::kQuatManifold:
      D = to_matrix(PoseQuat(Eigen::Map<const PoseQuat>(block)));
      break;
    case Parameterization::kYPR:
      D = to_matrix(PoseYPR(Eigen::Map<const PoseYPR>(block)));
      break;
    case Parameterization::kSE3Chart:
      D = chart_to_pose(PoseMat::Identity(), Vec6(Eigen::Map<const Vec6>(block)));
      break;
    case Parameterization::kAngleAxisAutodiff: {
      Mat3 R;
      ceres::AngleAxisToRotationMatrix(block, R.data());
      D << R, Eigen::Map<const Vec3>(block + 3);
      break;
    }
  }
  return convention_pose(D, convention);
}

PoseMat flip_bal_pinhole_frame(const PoseMat& T_cam_world) {
  PoseMat flipped = T_cam_world;
  flipped.bottomRows<2>() *= -1.0;  // F = diag(1, −1, −1) on the left
  return flipped;
}

BaProblem::BaProblem(const BalScene& scene, const BuildOptions& options)
    : options_(options),
      num_cameras_(scene.num_cameras()),
      num_points_(scene.num_points()),
      observations_(scene.observations) {
  const Parameterization param = options_.parameterization;
  const bool pinhole = options_.camera_model == CameraModel::kPinhole;
  if (pinhole && param != Parameterization::kSE3 && param != Parameterization::kSE3Decoupled &&
      param != Parameterization::kSE3Chart) {
    throw InvalidValueError(
        "the pinhole camera model needs the se3, se3_decoupled or se3_chart "
        "parameterization, not " +
        to_string(param));
  }
  loss_ = make_loss(options_.loss, options_.loss_scale);
  check_indices(options_.fixed_cameras, num_cameras_, "camera");
  check_indices(options_.fixed_points, num_points_, "point");
  for (size_t i = 0; i < observations_.size(); ++i) {
    const BalObservation& o = observations_[i];
    if (o.camera < 0 || o.camera >= num_cameras_ || o.point < 0 || o.point >= num_points_) {
      throw InvalidValueError("observation " + std::to_string(i) + " refers to camera " +
                              std::to_string(o.camera) + ", point " + std::to_string(o.point) +
                              " (scene has " + std::to_string(num_cameras_) + " cameras, " +
                              std::to_string(num_points_) + " points)");
    }
  }

  // Parameter storage, converted from BAL's world-to-camera angle-axis. se3_chart: ξ = 0 around
  // the starting pose as anchor.
  const bool chart = param == Parameterization::kSE3Chart;
  std::vector<PoseMat> anchors;
  cameras_.resize(static_cast<size_t>(num_cameras_) * camera_size());
  for (int i = 0; i < num_cameras_; ++i) {
    const BalCamera& camera = scene.cameras[i];
    PoseMat T_cam_world = bal_camera_to_matrix(camera);
    double* k = intrinsics_block(i);
    if (pinhole) {
      T_cam_world = flip_bal_pinhole_frame(T_cam_world);
      k[0] = camera.f, k[1] = camera.f, k[2] = 0.0, k[3] = 0.0;
    } else {
      k[0] = camera.f, k[1] = camera.k1, k[2] = camera.k2;
    }
    if (chart) {
      anchors.push_back(convention_pose(T_cam_world, options_.convention));
      Eigen::Map<Vec6>{pose_block(i)}.setZero();
    } else {
      store_world_to_camera(T_cam_world, param, options_.convention, pose_block(i));
    }
  }
  if (chart)
    chart_cache_ = std::make_unique<ChartCache>(std::move(anchors), cameras_.data(), camera_size());
  points_.resize(static_cast<size_t>(num_points_) * 3);
  for (int j = 0; j < num_points_; ++j) Eigen::Map<Vec3>{point_block(j)} = scene.points[j];

  // The problem: one residual block per observation; manifold and loss owned here.
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.evaluation_callback = chart_cache_.get();  // se3_chart only
  problem_ = std::make_unique<ceres::Problem>(problem_options);
  const bool joint = options_.camera_block == CameraBlock::kJoint;
  if (joint) {
    camera_manifold_ = make_camera_manifold(param, options_.update, options_.camera_model,
                                            options_.fix_intrinsics);
  } else {
    pose_manifold_ = make_pose_manifold(param, options_.update);
  }
  // Memory layout (RESULTS.md §2.5): Ceres visits its ParameterBlocks and ResidualBlocks in the
  // Schur order (points, then cameras; residuals grouped by point) and each visit is a chain of
  // dependent loads. So the parameter blocks are added first, in that order, the residual blocks
  // grouped by point (stable: BAL files and generate_scene already are), and every cost is built
  // before the first residual block: then Ceres' blocks, and our costs, each lie contiguously in
  // the order they are visited.
  std::vector<char> point_observed(num_points_, 0), camera_observed(num_cameras_, 0);
  for (const BalObservation& o : observations_)
    point_observed[o.point] = camera_observed[o.camera] = 1;
  for (int j = 0; j < num_points_; ++j) {
    if (point_observed[j]) problem_->AddParameterBlock(point_block(j), 3);
  }
  for (int i = 0; i < num_cameras_; ++i) {
    if (!camera_observed[i]) continue;  // a camera without observations stays out of the problem
    if (joint) {
      problem_->AddParameterBlock(pose_block(i), camera_size());
      if (camera_manifold_) problem_->SetManifold(pose_block(i), camera_manifold_.get());
    } else {
      problem_->AddParameterBlock(pose_block(i), pose_ambient_size());
      if (pose_manifold_) problem_->SetManifold(pose_block(i), pose_manifold_.get());
      problem_->AddParameterBlock(intrinsics_block(i), intrinsics_size());
      if (options_.fix_intrinsics) problem_->SetParameterBlockConstant(intrinsics_block(i));
    }
  }
  residual_observations_.resize(observations_.size());
  std::iota(residual_observations_.begin(), residual_observations_.end(), 0);
  std::stable_sort(residual_observations_.begin(), residual_observations_.end(),
                   [&](int a, int b) { return observations_[a].point < observations_[b].point; });
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  costs.reserve(observations_.size());
  for (const int k : residual_observations_) {
    const BalObservation& o = observations_[k];
    const Vec2 uv = pinhole ? Vec2(o.uv.x(), -o.uv.y()) : o.uv;
    costs.push_back(chart
                        ? make_chart_reprojection_cost(
                              options_.convention, options_.camera_model, uv, options_.camera_block,
                              &chart_cache_->anchor(o.camera), &chart_cache_->point(o.camera))
                        : make_reprojection_cost(param, options_.convention, options_.camera_model,
                                                 uv, options_.camera_block));
  }
  for (size_t r = 0; r < costs.size(); ++r) {
    const BalObservation& o = observations_[residual_observations_[r]];
    if (joint) {
      problem_->AddResidualBlock(costs[r].release(), loss_.get(), pose_block(o.camera),
                                 point_block(o.point));
    } else {
      problem_->AddResidualBlock(costs[r].release(), loss_.get(), pose_block(o.camera),
                                 intrinsics_block(o.camera), point_block(o.point));
    }
  }
  for (int i : options_.fixed_cameras) {
    if (!problem_->HasParameterBlock(pose_block(i))) continue;
    problem_->SetParameterBlockConstant(pose_block(i));
    if (!joint) problem_->SetParameterBlockConstant(intrinsics_block(i));
  }
  for (int j : options_.fixed_points) {
    if (problem_->HasParameterBlock(point_block(j))) {
      problem_->SetParameterBlockConstant(point_block(j));
    }
  }
}

BaProblem::~BaProblem() = default;

void BaProblem::set_ordering(ceres::Solver::Options* options) const {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int j = 0; j < num_points_; ++j) {
    double* point = const_cast<double*>(point_block(j));
    if (problem_->HasParameterBlock(point)) ordering->AddElementToGroup(point, 0);
  }
  for (int i = 0; i < num_cameras_; ++i) {
    double* pose = const_cast<double*>(pose_block(i));
    if (!problem_->HasParameterBlock(pose)) continue;
    ordering->AddElementToGroup(pose, 1);
    if (options_.camera_block == CameraBlock::kSplit) {
      ordering->AddElementToGroup(const_cast<double*>(intrinsics_block(i)), 1);
    }
  }
  options->linear_solver_ordering = ordering;
}

PoseMat BaProblem::camera_world_to_camera(int camera) const {
  PoseMat T;
  if (chart_cache_) {
    const PoseMat D = chart_to_pose(chart_cache_->anchor(camera),
                                    Vec6(Eigen::Map<const Vec6>(pose_block(camera))));
    T = convention_pose(D, options_.convention);
  } else {
    T = load_world_to_camera(pose_block(camera), options_.parameterization, options_.convention);
  }
  return options_.camera_model == CameraModel::kPinhole ? flip_bal_pinhole_frame(T) : T;
}

const PoseMat* BaProblem::chart_anchor(int camera) const {
  return chart_cache_ ? &chart_cache_->anchor(camera) : nullptr;
}

BalScene BaProblem::to_scene() const {
  BalScene scene;
  scene.cameras.resize(num_cameras_);
  for (int i = 0; i < num_cameras_; ++i) {
    BalCamera& camera = scene.cameras[i];
    const PoseMat T = camera_world_to_camera(i);
    const Mat3 R = T.leftCols<3>();
    ceres::RotationMatrixToAngleAxis(R.data(), camera.angle_axis.data());
    camera.t = T.col(3);
    const double* k = intrinsics_block(i);
    if (options_.camera_model == CameraModel::kPinhole) {
      camera.f = 0.5 * (k[0] + k[1]);
      camera.k1 = camera.k2 = 0.0;
    } else {
      camera.f = k[0], camera.k1 = k[1], camera.k2 = k[2];
    }
  }
  scene.points.resize(num_points_);
  for (int j = 0; j < num_points_; ++j) scene.points[j] = Eigen::Map<const Vec3>(point_block(j));
  scene.observations = observations_;
  return scene;
}

double BaProblem::evaluate_cost(bool apply_loss) const {
  ceres::Problem::EvaluateOptions evaluate_options;
  evaluate_options.apply_loss_function = apply_loss;
  double cost = 0.0;
  if (!problem_->Evaluate(evaluate_options, &cost, nullptr, nullptr, nullptr)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return cost;
}

double BaProblem::rms_reprojection_error_px() const {
  if (observations_.empty()) return 0.0;
  return std::sqrt(2.0 * evaluate_cost(false) / static_cast<double>(observations_.size()));
}

double BaProblem::cost() const { return evaluate_cost(true); }

}  // namespace se3ba
