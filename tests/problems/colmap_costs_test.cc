// The reprojection costs with COLMAP's camera models (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL,
// RADIAL, OPENCV, OPENCV_FISHEYE, FULL_OPENCV), in the pose parameterizations that matter for
// COLMAP models (se3_chart, se3, se3_quat, se3_decoupled), both conventions and both layouts: two
// oracles each, ceres::GradientChecker (central differences of the cost) and a Jet-autodiff twin
// written here (the pose transform with Ceres' rotations, then the camera model's templated
// projection).
#include <ceres/autodiff_cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "common/camera_intrinsics.h"
#include "common/gradient_check.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/costs.h"

namespace se3ba {
namespace {

constexpr unsigned kSeed = 1216;
constexpr int kTrials = 25;

// The twin: p_cam from the ambient pose block (identity chart anchor), then M's projection.
template <Parameterization P, Convention C, class M>
struct Twin {
  Vec2 observed;
  template <typename T>
  bool operator()(const T* pose, const T* k, const T* point, T* residuals) const {
    Mat3T<T> R;
    Vec3T<T> t;
    if constexpr (P == Parameterization::kSE3Chart) {
      ceres::AngleAxisToRotationMatrix(pose + 3, R.data());  // Exp(ω), anchor = identity
      t = Vec3T<T>(pose[0], pose[1], pose[2]);
    } else if constexpr (P == Parameterization::kSE3Quat) {
      const T &w = pose[3], &x = pose[4], &y = pose[5], &z = pose[6];  // (2.19), not normalized
      R << w * w + x * x - y * y - z * z, T(2) * (x * y - w * z), T(2) * (z * x + w * y),
          T(2) * (x * y + w * z), w * w - x * x + y * y - z * z, T(2) * (y * z - w * x),
          T(2) * (z * x - w * y), T(2) * (y * z + w * x), w * w - x * x - y * y + z * z;
      t = Vec3T<T>(pose[0], pose[1], pose[2]);
    } else {
      R = Eigen::Map<const Mat3T<T>>(pose);
      t = Vec3T<T>(pose[9], pose[10], pose[11]);
    }
    const Vec3T<T> p(point[0], point[1], point[2]);
    const Vec3T<T> p_cam =
        C == Convention::kWorldToCamera ? Vec3T<T>(R * p + t) : Vec3T<T>(R.transpose() * (p - t));
    Eigen::Matrix<T, 2, 1> uv;
    if (!M::project(p_cam, k, &uv)) return false;
    residuals[0] = uv[0] - T(observed[0]);
    residuals[1] = uv[1] - T(observed[1]);
    return true;
  }
};

using testing::random_intrinsics;

template <Parameterization P, Convention C, class M>
void check_costs(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < kTrials; ++trial) {
    Vec6 v;
    for (int i = 0; i < 6; ++i) v[i] = (i < 3 ? 2.0 : 1.5) * u(rng);
    Mat3 R;
    ceres::AngleAxisToRotationMatrix(v.data() + 3, R.data());
    PoseMat T_cam_world;
    T_cam_world << R, v.head<3>();
    const double z = 3.0 + 10.0 * (1.0 + u(rng));
    const Vec3 p_cam(0.6 * z * u(rng), 0.45 * z * u(rng), z);  // up to the image border
    const Vec3 p_world = R.transpose() * (p_cam - T_cam_world.col(3));
    std::vector<double> k = random_intrinsics<M>(rng);
    const Vec2 observed(640.0 + 600.0 * u(rng), 480.0 + 450.0 * u(rng));
    std::vector<double> pose(ParameterizationTraits<P>::kAmbientSize);
    store_world_to_camera(T_cam_world, P, C, pose.data());

    const std::string what = std::string(parameterization_info(P).name) + " " + to_string(C) + " " +
                             M::kName + " trial " + std::to_string(trial);
    const ReprojectionCostOf<P, C, M, CameraBlock::kSplit> cost(observed);
    std::vector<double> point(p_world.data(), p_world.data() + 3);
    std::vector<double*> blocks = {pose.data(), k.data(), point.data()};

    // Oracle 1: central differences of the cost itself.
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-4;  // GradientChecker uses Ridders' method
    ceres::GradientChecker checker(
        &cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), numeric);
    // 1e-5: Ridders on the OPENCV model's tangential terms reaches ~5e-6; the Jet twin below is the
    // tight oracle (1e-9).
    ASSERT_TRUE(testing::probe_jacobians(checker, blocks.data(), 1e-5)) << what;

    // Oracle 2: the Jet twin, values and Jacobians.
    ceres::AutoDiffCostFunction<Twin<P, C, M>, 2, ParameterizationTraits<P>::kAmbientSize,
                                M::kNumParams, 3>
        twin(new Twin<P, C, M>{observed});
    constexpr int kPose = ParameterizationTraits<P>::kAmbientSize;
    Vec2 r, r_twin;
    Eigen::Matrix<double, 2, kPose, Eigen::RowMajor> J_pose, J_pose_twin;
    Eigen::Matrix<double, 2, M::kNumParams, Eigen::RowMajor> J_k, J_k_twin;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J_p, J_p_twin;
    double* J[3] = {J_pose.data(), J_k.data(), J_p.data()};
    double* J_twin[3] = {J_pose_twin.data(), J_k_twin.data(), J_p_twin.data()};
    ASSERT_TRUE(cost.Evaluate(blocks.data(), r.data(), J));
    ASSERT_TRUE(twin.Evaluate(blocks.data(), r_twin.data(), J_twin));
    const double scale = 1.0 + r_twin.norm();
    EXPECT_LT((r - r_twin).norm(), 1e-9 * scale) << what;
    EXPECT_LT((J_pose - J_pose_twin).norm(), 1e-9 * (1.0 + J_pose_twin.norm())) << what;
    EXPECT_LT((J_k - J_k_twin).norm(), 1e-9 * (1.0 + J_k_twin.norm())) << what;
    EXPECT_LT((J_p - J_p_twin).norm(), 1e-9 * (1.0 + J_p_twin.norm())) << what;

    // The joint layout: the same numbers, the camera Jacobian [J_pose | J_k].
    const ReprojectionCostOf<P, C, M, CameraBlock::kJoint> joint(observed);
    std::vector<double> camera = pose;
    camera.insert(camera.end(), k.begin(), k.end());
    double* joint_blocks[2] = {camera.data(), point.data()};
    Eigen::Matrix<double, 2, kPose + M::kNumParams, Eigen::RowMajor> J_camera;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J_p_joint;
    double* J_joint[2] = {J_camera.data(), J_p_joint.data()};
    Vec2 r_joint;
    ASSERT_TRUE(joint.Evaluate(joint_blocks, r_joint.data(), J_joint));
    EXPECT_EQ(r_joint, r) << what;
    using JPose = Mat<2, kPose>;
    using JK = Mat<2, M::kNumParams>;
    EXPECT_EQ(JPose(J_camera.template leftCols<kPose>()), JPose(J_pose)) << what;
    EXPECT_EQ(JK(J_camera.template rightCols<M::kNumParams>()), JK(J_k)) << what;
    EXPECT_EQ(J_p_joint, J_p) << what;
  }
}

template <class M>
void check_model() {
  std::mt19937 rng(kSeed + M::kColmapId);
  constexpr Convention kW = Convention::kWorldToCamera, kP = Convention::kCameraPose;
  check_costs<Parameterization::kSE3Chart, kW, M>(rng);
  check_costs<Parameterization::kSE3Chart, kP, M>(rng);
  check_costs<Parameterization::kSE3, kW, M>(rng);
  check_costs<Parameterization::kSE3, kP, M>(rng);
  check_costs<Parameterization::kSE3Quat, kW, M>(rng);
  check_costs<Parameterization::kSE3Quat, kP, M>(rng);
  check_costs<Parameterization::kSE3Decoupled, kW, M>(rng);
}

TEST(ColmapCameraModelCosts, SimplePinholeMatchesBothOracles) {
  check_model<SimplePinholeCameraModel>();
}
TEST(ColmapCameraModelCosts, PinholeMatchesBothOracles) { check_model<PinholeCameraModel>(); }
TEST(ColmapCameraModelCosts, SimpleRadialMatchesBothOracles) {
  check_model<SimpleRadialCameraModel>();
}
TEST(ColmapCameraModelCosts, RadialMatchesBothOracles) { check_model<RadialCameraModel>(); }
TEST(ColmapCameraModelCosts, OpenCVMatchesBothOracles) { check_model<OpenCVCameraModel>(); }
TEST(ColmapCameraModelCosts, OpenCVFisheyeMatchesBothOracles) {
  check_model<OpenCVFisheyeCameraModel>();
}
TEST(ColmapCameraModelCosts, FullOpenCVMatchesBothOracles) { check_model<FullOpenCVCameraModel>(); }
TEST(ColmapCameraModelCosts, FovMatchesBothOracles) { check_model<FovCameraModel>(); }
TEST(ColmapCameraModelCosts, SimpleRadialFisheyeMatchesBothOracles) {
  check_model<SimpleRadialFisheyeCameraModel>();
}
TEST(ColmapCameraModelCosts, RadialFisheyeMatchesBothOracles) {
  check_model<RadialFisheyeCameraModel>();
}
TEST(ColmapCameraModelCosts, ThinPrismFisheyeMatchesBothOracles) {
  check_model<ThinPrismFisheyeCameraModel>();
}
TEST(ColmapCameraModelCosts, RadTanThinPrismFisheyeMatchesBothOracles) {
  check_model<RadTanThinPrismFisheyeCameraModel>();
}
TEST(ColmapCameraModelCosts, SimpleDivisionMatchesBothOracles) {
  check_model<SimpleDivisionCameraModel>();
}
TEST(ColmapCameraModelCosts, DivisionMatchesBothOracles) { check_model<DivisionCameraModel>(); }
TEST(ColmapCameraModelCosts, SimpleFisheyeMatchesBothOracles) {
  check_model<SimpleFisheyeCameraModel>();
}
TEST(ColmapCameraModelCosts, FisheyeMatchesBothOracles) { check_model<FisheyeCameraModel>(); }
TEST(ColmapCameraModelCosts, EucmMatchesBothOracles) { check_model<EucmCameraModel>(); }

// The autodiff baseline with a COLMAP model is the same model: equal residuals to the analytic
// cost of the angle-axis pose's matrix.
TEST(ColmapCameraModelCosts, AutodiffBaselineIsTheSameModel) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  using M = OpenCVCameraModel;
  for (int trial = 0; trial < kTrials; ++trial) {
    double aa_t[6] = {u(rng), u(rng), u(rng), u(rng), u(rng), u(rng)};
    Mat3 R;
    ceres::AngleAxisToRotationMatrix(aa_t, R.data());
    PoseMat T;
    T << R, Vec3(aa_t[3], aa_t[4], aa_t[5]);
    const Vec3 p_cam(u(rng), u(rng), 5.0 + u(rng));
    const Vec3 p = R.transpose() * (p_cam - T.col(3));
    std::vector<double> k = random_intrinsics<M>(rng);
    const Vec2 observed(600, 500);
    const auto autodiff =
        make_reprojection_cost(Parameterization::kAngleAxisAutodiff, Convention::kWorldToCamera,
                               CameraModel::kOpenCV, observed);
    const auto analytic = make_reprojection_cost(Parameterization::kSE3, Convention::kWorldToCamera,
                                                 CameraModel::kOpenCV, observed);
    std::vector<double> pose12(12);
    store_world_to_camera(T, Parameterization::kSE3, Convention::kWorldToCamera, pose12.data());
    const double* a_blocks[3] = {aa_t, k.data(), p.data()};
    const double* b_blocks[3] = {pose12.data(), k.data(), p.data()};
    Vec2 ra, rb;
    ASSERT_TRUE(autodiff->Evaluate(a_blocks, ra.data(), nullptr));
    ASSERT_TRUE(analytic->Evaluate(b_blocks, rb.data(), nullptr));
    EXPECT_LT((ra - rb).norm(), 1e-9 * (1.0 + ra.norm()));
  }
}

}  // namespace
}  // namespace se3ba
