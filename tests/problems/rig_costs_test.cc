// The rig reprojection costs (RigReprojectionCostOf, RigAngleAxisError): an image of a rig camera
// posed by its sensor_from_rig S and its frame's rig_from_world T. Oracles:
// ceres::GradientChecker (central differences of the cost) for every parameterization, both
// conventions and every COLMAP camera model; a Jet-autodiff twin (both transforms with Ceres'
// rotations, then the model's templated projection) for the parameterizations of COLMAP input;
// and the single-image cost at the composed pose.
#include <ceres/autodiff_cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "common/camera_intrinsics.h"
#include "common/gradient_check.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/costs.h"

namespace se3ba {
namespace {

constexpr unsigned kSeed = 1223;
constexpr int kTrials = 12;

// R, t of a stored block (identity chart anchor) as the convention's pose D.
template <Parameterization P, typename T>
void pose_rt(const T* pose, Mat3T<T>* R, Vec3T<T>* t) {
  if constexpr (P == Parameterization::kSE3Chart) {
    ceres::AngleAxisToRotationMatrix(pose + 3, R->data());  // Exp(ω), anchor = identity
    *t = Vec3T<T>(pose[0], pose[1], pose[2]);
  } else if constexpr (P == Parameterization::kSE3Quat) {
    const T &w = pose[3], &x = pose[4], &y = pose[5], &z = pose[6];  // (2.19), not normalized
    *R << w * w + x * x - y * y - z * z, T(2) * (x * y - w * z), T(2) * (z * x + w * y),
        T(2) * (x * y + w * z), w * w - x * x + y * y - z * z, T(2) * (y * z - w * x),
        T(2) * (z * x - w * y), T(2) * (y * z + w * x), w * w - x * x - y * y + z * z;
    *t = Vec3T<T>(pose[0], pose[1], pose[2]);
  } else {
    *R = Eigen::Map<const Mat3T<T>>(pose);
    *t = Vec3T<T>(pose[9], pose[10], pose[11]);
  }
}

// D ⊕ p (world-to-camera) or p ⊖ D (camera pose).
template <Parameterization P, Convention C, typename T>
Vec3T<T> transform(const T* pose, const Vec3T<T>& p) {
  Mat3T<T> R;
  Vec3T<T> t;
  pose_rt<P>(pose, &R, &t);
  return C == Convention::kWorldToCamera ? Vec3T<T>(R * p + t) : Vec3T<T>(R.transpose() * (p - t));
}

template <Parameterization P, Convention C, class M>
struct RigTwin {
  Vec2 observed;
  template <typename T>
  bool operator()(const T* sensor, const T* frame, const T* k, const T* point, T* residuals) const {
    const Vec3T<T> p_rig = transform<P, C>(frame, Vec3T<T>(point[0], point[1], point[2]));
    Eigen::Matrix<T, 2, 1> uv;
    if (!M::project(transform<P, C>(sensor, p_rig), k, &uv)) return false;
    residuals[0] = uv[0] - T(observed[0]);
    residuals[1] = uv[1] - T(observed[1]);
    return true;
  }
};

using testing::random_intrinsics;

PoseMat random_pose(std::mt19937& rng, double rotation, double translation) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double aa[3] = {rotation * u(rng), rotation * u(rng), rotation * u(rng)};
  Mat3 R;
  ceres::AngleAxisToRotationMatrix(aa, R.data());
  PoseMat T;
  T << R, translation * Vec3(u(rng), u(rng), u(rng));
  return T;
}

// A rig camera's image of a point in front of it, its observation and every block.
struct RigCase {
  PoseMat T_cam_rig, T_rig_world;
  Vec3 p_world;
  Vec2 observed;
};

RigCase random_case(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RigCase c;
  c.T_cam_rig = random_pose(rng, 0.4, 0.5);
  c.T_rig_world = random_pose(rng, 1.5, 2.0);
  const PoseMat T_cam_world = compose(c.T_cam_rig, c.T_rig_world);
  const double z = 3.0 + 10.0 * (1.0 + u(rng));
  const Vec3 p_cam(0.6 * z * u(rng), 0.45 * z * u(rng), z);
  c.p_world = T_cam_world.leftCols<3>().transpose() * (p_cam - T_cam_world.col(3));
  c.observed = Vec2(640.0 + 600.0 * u(rng), 480.0 + 450.0 * u(rng));
  return c;
}

template <Parameterization P, Convention C, class M>
void check_rig_costs(std::mt19937& rng, bool with_twin) {
  constexpr int kPose = ParameterizationTraits<P>::kAmbientSize;
  for (int trial = 0; trial < kTrials; ++trial) {
    const RigCase c = random_case(rng);
    std::vector<double> k = random_intrinsics<M>(rng);
    std::vector<double> sensor(kPose), frame(kPose), composed(kPose);
    store_world_to_camera(c.T_cam_rig, P, C, sensor.data());
    store_world_to_camera(c.T_rig_world, P, C, frame.data());
    store_world_to_camera(compose(c.T_cam_rig, c.T_rig_world), P, C, composed.data());
    std::vector<double> point(c.p_world.data(), c.p_world.data() + 3);
    const std::string what = std::string(parameterization_info(P).name) + " " + to_string(C) + " " +
                             M::kName + " trial " + std::to_string(trial);
    CostArgs args;
    args.convention = C;
    args.camera_model = M::kModel;
    args.observed = c.observed;
    args.rig = true;
    const auto cost = make_reprojection_cost(P, args);
    std::vector<double*> blocks = {sensor.data(), frame.data(), k.data(), point.data()};

    // Oracle 1: central differences of the cost.
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-4;
    ceres::GradientChecker checker(
        cost.get(), static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
    ASSERT_TRUE(testing::probe_jacobians(checker, blocks.data(), 1e-5)) << what;

    // The single-image cost at the composed pose: the same residual and intrinsics and point
    // Jacobians.
    const auto single = make_reprojection_cost(P, C, M::kModel, c.observed);
    Vec2 r, r_single;
    Eigen::Matrix<double, 2, kPose, Eigen::RowMajor> J_sensor, J_frame, J_pose_single;
    Eigen::Matrix<double, 2, M::kNumParams, Eigen::RowMajor> J_k, J_k_single;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J_p, J_p_single;
    double* J[4] = {J_sensor.data(), J_frame.data(), J_k.data(), J_p.data()};
    double* J_single[3] = {J_pose_single.data(), J_k_single.data(), J_p_single.data()};
    const double* single_blocks[3] = {composed.data(), k.data(), point.data()};
    ASSERT_TRUE(cost->Evaluate(blocks.data(), r.data(), J)) << what;
    ASSERT_TRUE(single->Evaluate(single_blocks, r_single.data(), J_single)) << what;
    const double scale = 1.0 + r_single.norm();
    EXPECT_LT((r - r_single).norm(), 1e-9 * scale) << what;
    EXPECT_LT((J_k - J_k_single).norm(), 1e-9 * (1.0 + J_k_single.norm())) << what;
    EXPECT_LT((J_p - J_p_single).norm(), 1e-9 * (1.0 + J_p_single.norm())) << what;
    // Any subset of the Jacobians: the point's alone.
    double* only_point[4] = {nullptr, nullptr, nullptr, J_p_single.data()};
    J_p_single.setZero();
    ASSERT_TRUE(cost->Evaluate(blocks.data(), r_single.data(), only_point)) << what;
    EXPECT_EQ(J_p_single, J_p) << what;

    if (!with_twin) continue;
    // Oracle 2: the Jet twin.
    ceres::AutoDiffCostFunction<RigTwin<P, C, M>, 2, kPose, kPose, M::kNumParams, 3> twin(
        new RigTwin<P, C, M>{c.observed});
    Vec2 r_twin;
    Eigen::Matrix<double, 2, kPose, Eigen::RowMajor> J_sensor_twin, J_frame_twin;
    Eigen::Matrix<double, 2, M::kNumParams, Eigen::RowMajor> J_k_twin;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J_p_twin;
    double* J_twin[4] = {J_sensor_twin.data(), J_frame_twin.data(), J_k_twin.data(),
                         J_p_twin.data()};
    ASSERT_TRUE(twin.Evaluate(blocks.data(), r_twin.data(), J_twin)) << what;
    EXPECT_LT((r - r_twin).norm(), 1e-9 * scale) << what;
    EXPECT_LT((J_sensor - J_sensor_twin).norm(), 1e-9 * (1.0 + J_sensor_twin.norm())) << what;
    EXPECT_LT((J_frame - J_frame_twin).norm(), 1e-9 * (1.0 + J_frame_twin.norm())) << what;
    EXPECT_LT((J_k - J_k_twin).norm(), 1e-9 * (1.0 + J_k_twin.norm())) << what;
    EXPECT_LT((J_p - J_p_twin).norm(), 1e-9 * (1.0 + J_p_twin.norm())) << what;
  }
}

template <class M>
void check_model() {
  std::mt19937 rng(kSeed + M::kColmapId);
  constexpr Convention kW = Convention::kWorldToCamera, kP = Convention::kCameraPose;
  using Pz = Parameterization;
  check_rig_costs<Pz::kSE3Chart, kW, M>(rng, true);
  check_rig_costs<Pz::kSE3Chart, kP, M>(rng, true);
  check_rig_costs<Pz::kSE3, kW, M>(rng, true);
  check_rig_costs<Pz::kSE3, kP, M>(rng, true);
  check_rig_costs<Pz::kSE3Quat, kW, M>(rng, true);
  check_rig_costs<Pz::kSE3Quat, kP, M>(rng, true);
  check_rig_costs<Pz::kSE3Decoupled, kW, M>(rng, true);
  check_rig_costs<Pz::kSE3Decoupled, kP, M>(rng, true);
  check_rig_costs<Pz::kQuat, kW, M>(rng, false);
  check_rig_costs<Pz::kQuat, kP, M>(rng, false);
  check_rig_costs<Pz::kQuatManifold, kW, M>(rng, false);
  check_rig_costs<Pz::kYPR, kW, M>(rng, false);
  check_rig_costs<Pz::kYPR, kP, M>(rng, false);
  check_rig_costs<Pz::kAngleAxisAutodiff, kW, M>(rng, false);
  check_rig_costs<Pz::kAngleAxisAutodiff, kP, M>(rng, false);
}

TEST(RigCosts, SimplePinholeMatchesTheOracles) { check_model<SimplePinholeCameraModel>(); }
TEST(RigCosts, PinholeMatchesTheOracles) { check_model<PinholeCameraModel>(); }
TEST(RigCosts, SimpleRadialMatchesTheOracles) { check_model<SimpleRadialCameraModel>(); }
TEST(RigCosts, RadialMatchesTheOracles) { check_model<RadialCameraModel>(); }
TEST(RigCosts, OpenCVMatchesTheOracles) { check_model<OpenCVCameraModel>(); }
TEST(RigCosts, OpenCVFisheyeMatchesTheOracles) { check_model<OpenCVFisheyeCameraModel>(); }
TEST(RigCosts, FullOpenCVMatchesTheOracles) { check_model<FullOpenCVCameraModel>(); }
TEST(RigCosts, FovMatchesTheOracles) { check_model<FovCameraModel>(); }
TEST(RigCosts, SimpleRadialFisheyeMatchesTheOracles) {
  check_model<SimpleRadialFisheyeCameraModel>();
}
TEST(RigCosts, RadialFisheyeMatchesTheOracles) { check_model<RadialFisheyeCameraModel>(); }
TEST(RigCosts, ThinPrismFisheyeMatchesTheOracles) { check_model<ThinPrismFisheyeCameraModel>(); }
TEST(RigCosts, RadTanThinPrismFisheyeMatchesTheOracles) {
  check_model<RadTanThinPrismFisheyeCameraModel>();
}
TEST(RigCosts, SimpleDivisionMatchesTheOracles) { check_model<SimpleDivisionCameraModel>(); }
TEST(RigCosts, DivisionMatchesTheOracles) { check_model<DivisionCameraModel>(); }
TEST(RigCosts, SimpleFisheyeMatchesTheOracles) { check_model<SimpleFisheyeCameraModel>(); }
TEST(RigCosts, FisheyeMatchesTheOracles) { check_model<FisheyeCameraModel>(); }
TEST(RigCosts, EucmMatchesTheOracles) { check_model<EucmCameraModel>(); }

TEST(RigCosts, RefusesTheBalModel) {
  CostArgs args;
  args.camera_model = CameraModel::kBal;
  args.rig = true;
  EXPECT_THROW(make_reprojection_cost(Parameterization::kSE3, args), InvalidValueError);
}

}  // namespace
}  // namespace se3ba
