// Camera covariances through the library API (se3ba/problems/covariance.h), without the CLI: a
// small generated scene is solved and its covariances estimated. The analytic tangent → ε maps
// are checked against central differences of the pose under each block's own Plus (how the
// estimate used to build them), and the whole result against figures of that earlier
// implementation.
#include "se3ba/problems/covariance.h"

#include <ceres/manifold.h>
#include <ceres/solver.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/scenes.h"
#include "eps_oracle.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// The scene of every test: 5 cameras on a ring, 60 points, 0.5 px noise, solved with se3.
const BalScene& solved_scene() {
  static const BalScene scene = [] {
    GeneratorOptions g;
    g.layout = "ring";
    g.num_cameras = 5;
    g.num_points = 60;
    g.pixel_noise = 0.5;
    g.seed = 11;
    BuildOptions build;
    build.parameterization = Parameterization::kSE3;
    BaProblem problem(generate_scene(g), build);
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    solver.max_num_iterations = 100;
    solver.function_tolerance = 1e-15;
    solver.gradient_tolerance = 1e-15;
    solver.parameter_tolerance = 1e-14;
    solver.logging_type = ceres::SILENT;
    problem.set_ordering(&solver);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem.problem(), &summary);
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    return problem.to_scene();
  }();
  return scene;
}

BuildOptions build(Parameterization p, Convention c = Convention::kWorldToCamera,
                   UpdateSide u = UpdateSide::kLeft) {
  BuildOptions options;
  options.parameterization = p;
  options.convention = c;
  options.update = u;
  return options;
}

std::string name(const BuildOptions& b) {
  return to_string(b.parameterization) + " " + to_string(b.convention) + " " +
         (b.update == UpdateSide::kLeft ? "left" : "right") + " " + to_string(b.camera_block) +
         " " + to_string(b.camera_model) + (b.fix_intrinsics ? " fixed-intrinsics" : "") +
         (b.parameterization == Parameterization::kSE3Chart ? " " + to_string(b.chart_pivot) : "");
}

// Every BuildOptions the maps are checked for: parameterization × convention × update side
// (where it matters) × camera block layout (joint with free and with constant intrinsics, split)
// × camera model (pinhole where the builder takes it) × chart pivot (se3_chart).
std::vector<BuildOptions> every_layout() {
  std::vector<BuildOptions> all;
  for (Parameterization p : kAllParameterizations) {
    const bool pinhole_too = p == Parameterization::kSE3 || p == Parameterization::kSE3Decoupled ||
                             p == Parameterization::kSE3Chart;
    for (Convention c : kAllConventions) {
      for (UpdateSide u : {UpdateSide::kLeft, UpdateSide::kRight}) {
        if (u == UpdateSide::kRight && !has_update_side(p)) continue;
        for (CameraModel m : {CameraModel::kBal, CameraModel::kPinhole}) {
          if (m == CameraModel::kPinhole && !pinhole_too) continue;
          for (int layout = 0; layout < 3; ++layout) {
            BuildOptions b = build(p, c, u);
            b.camera_model = m;
            b.camera_block = layout == 2 ? CameraBlock::kSplit : CameraBlock::kJoint;
            b.fix_intrinsics = layout == 1;
            all.push_back(b);
            if (p != Parameterization::kSE3Chart) continue;
            for (ChartPivot pivot : {ChartPivot::kWorldOrigin, ChartPivot::kPointCentroid}) {
              b.chart_pivot = pivot;
              all.push_back(b);
            }
          }
        }
      }
    }
  }
  return all;
}

// The earlier construction of the map (apps/covariance.cc before the library had it), here the
// oracle: ε = log(T_world_cam(x ⊞ δ)·T_world_cam(x)⁻¹) by central differences, ⊞ the Plus of the
// manifold set on the camera's whole parameter block (x + δ without one), over that block's
// tangent.
Eigen::MatrixXd central_difference_tangent_to_eps(BaProblem* problem, int camera) {
  return testing::central_difference_eps(problem, camera, {problem->pose_block(camera)});
}

// Moves camera `camera`'s pose block off the special points of its storage: se3_chart away from
// ξ = 0 (the anchor), quat off unit norm (the cost normalizes it).
void move_off_special_points(BaProblem* problem, int camera) {
  double* block = problem->pose_block(camera);
  switch (problem->options().parameterization) {
    case Parameterization::kSE3Chart: {
      const Vec6 xi(0.3, -0.2, 0.5, 0.4, -0.3, 0.6);
      std::copy(xi.data(), xi.data() + 6, block);
      break;
    }
    case Parameterization::kQuat:
      for (int i = 3; i < 7; ++i) block[i] *= 1.3;
      break;
    default:
      break;
  }
}

::testing::AssertionResult IsSymmetricPsd(const Eigen::MatrixXd& m) {
  return testing::is_symmetric_psd(m, 1e-12);
}

TEST(CovarianceTest, PoseTangentToEpsMatchesCentralDifferencesOfThePlus) {
  const BalScene& scene = solved_scene();
  for (const BuildOptions& options : every_layout()) {
    SCOPED_TRACE(name(options));
    BaProblem problem(scene, options);
    for (int camera = 0; camera < problem.num_cameras(); ++camera) {
      SCOPED_TRACE("camera " + std::to_string(camera));
      if (camera % 2 == 1) move_off_special_points(&problem, camera);
      const Eigen::MatrixXd J_eps_tangent = pose_tangent_to_eps(problem, camera);
      ASSERT_EQ(J_eps_tangent.cols(), problem.pose_tangent_size());
      const Eigen::MatrixXd oracle = central_difference_tangent_to_eps(&problem, camera);
      // The pose's tangent coordinates come first in the camera block's (kJoint: the
      // intrinsics follow, and do not move the pose).
      ASSERT_GE(oracle.cols(), J_eps_tangent.cols());
      const Eigen::MatrixXd pose_part = oracle.leftCols(J_eps_tangent.cols());
      EXPECT_LT(testing::relative_error(J_eps_tangent, pose_part), 1e-7)
          << "analytic\n"
          << J_eps_tangent << "\ncentral diff\n"
          << pose_part;
      EXPECT_EQ(oracle.rightCols(oracle.cols() - J_eps_tangent.cols()).norm(), 0.0);
    }
  }
}

// Figures of the earlier implementation (apps/covariance.cc, whose tangent → ε map was central
// differences through the pose block's Plus) on solved_scene(), kFixFirstCamera, pixel_sigma 1.
constexpr double kOldSigmaPx = 0.5054523364;
struct OldCamera {
  int camera;
  double se3_upper[21];  // se3_cov, upper triangle row by row
  double ypr_diag[6];
  double quat_diag[7];
};
constexpr OldCamera kOldSe3Cameras[] = {
    {2,
     {0.02685190236,    -0.02088300587,  -0.0001639555485, -5.426188117e-06, -6.941121189e-05,
      -3.803219238e-05, 0.01674069509,   0.0001905498385,  5.630456245e-06,  7.645906612e-05,
      1.694011052e-05,  2.477781041e-05, -3.811289452e-07, 8.880023059e-07,  -2.671030295e-06,
      4.617503111e-06,  1.467056274e-06, 2.822690596e-07,  9.128499522e-06,  -7.260772896e-07,
      1.36760102e-05},
     {0.02774386668, 0.01735910123, 0.0009218767883, 1.367457253e-05, 4.729290138e-06,
      9.016738416e-06},
     {0.02774386668, 0.01735910123, 0.0009218767883, 2.041901536e-06, 2.393508861e-06,
      1.196305626e-06, 1.223787184e-06}},
    {4,
     {0.01140322287,    -0.02374243428,  -6.024224706e-05, 5.951211925e-06,  9.792293279e-05,
      5.129799895e-05,  0.05387550936,   0.000176077116,   -1.036970144e-05, -0.000158356807,
      -0.0001371155766, 1.551741737e-05, 4.573077504e-07,  -1.654611268e-06, -5.558856225e-07,
      5.520112319e-06,  1.515534688e-06, -4.264583923e-07, 8.775148545e-06,  -9.12374045e-07,
      2.138122687e-05},
     {0.01432427483, 0.05319921498, 0.0007176048223, 2.137991647e-05, 7.542123362e-06,
      6.753143599e-06},
     {0.01432427483, 0.05319921498, 0.0007176048223, 8.099599018e-07, 8.474679877e-07,
      3.434584068e-06, 3.827109976e-06}}};
// Camera 3's tangent_cov diagonal, in each parameterization's own tangent.
struct OldTangent {
  Parameterization parameterization;
  Convention convention;
  UpdateSide update;
  double diag[6];
};
constexpr OldTangent kOldTangentDiag[] = {{Parameterization::kSE3,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {0.002228231758, 0.0009150558992, 0.04309498706,
                                            7.312873439e-06, 1.3898622e-05, 6.097419988e-06}},
                                          {Parameterization::kSE3,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kRight,
                                           {0.02354938882, 0.01978020588, 0.0004832412947,
                                            4.461780957e-06, 9.092398988e-06, 1.375473548e-05}},
                                          {Parameterization::kSE3,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {0.02354938882, 0.01978020588, 0.0004832412947,
                                            4.461780957e-06, 9.092398988e-06, 1.375473548e-05}},
                                          {Parameterization::kSE3,
                                           Convention::kCameraPose,
                                           UpdateSide::kRight,
                                           {0.002228231758, 0.0009150558992, 0.04309498706,
                                            7.312873439e-06, 1.3898622e-05, 6.097419988e-06}},
                                          {Parameterization::kSE3Quat,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {0.002228231758, 0.0009150558992, 0.04309498706,
                                            7.312873439e-06, 1.3898622e-05, 6.097419988e-06}},
                                          {Parameterization::kSE3Quat,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kRight,
                                           {0.02354938882, 0.01978020588, 0.0004832412947,
                                            4.461780957e-06, 9.092398988e-06, 1.375473548e-05}},
                                          {Parameterization::kSE3Quat,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {0.02354938882, 0.01978020588, 0.0004832412947,
                                            4.461780957e-06, 9.092398988e-06, 1.375473548e-05}},
                                          {Parameterization::kSE3Quat,
                                           Convention::kCameraPose,
                                           UpdateSide::kRight,
                                           {0.002228231758, 0.0009150558992, 0.04309498706,
                                            7.312873439e-06, 1.3898622e-05, 6.097419988e-06}},
                                          {Parameterization::kSE3Decoupled,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {0.0006160951974, 7.033783726e-05, 0.04312640296,
                                            7.312873439e-06, 1.3898622e-05, 6.097419988e-06}},
                                          {Parameterization::kSE3Decoupled,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kRight,
                                           {0.0006160951974, 7.033783726e-05, 0.04312640296,
                                            4.461780957e-06, 9.092398988e-06, 1.375473548e-05}},
                                          {Parameterization::kSE3Decoupled,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {0.02375512834, 0.02098755358, 0.001495592794,
                                            4.461780957e-06, 9.092398988e-06, 1.375473548e-05}},
                                          {Parameterization::kSE3Decoupled,
                                           Convention::kCameraPose,
                                           UpdateSide::kRight,
                                           {0.02375512834, 0.02098755358, 0.001495592794,
                                            7.312873439e-06, 1.3898622e-05, 6.097419988e-06}},
                                          {Parameterization::kSE3Chart,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {0.002228231758, 0.0009150558992, 0.04309498706,
                                            7.312873439e-06, 1.3898622e-05, 6.097419988e-06}},
                                          {Parameterization::kSE3Chart,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {0.02354938882, 0.01978020588, 0.0004832412947,
                                            4.461780957e-06, 9.092398988e-06, 1.375473548e-05}},
                                          {Parameterization::kQuat,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {0.0006160951974, 7.033783726e-05, 0.04312640296,
                                            1.82821836e-06, 3.4746555e-06, 1.524354997e-06}},
                                          {Parameterization::kQuat,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {0.02375512834, 0.02098755358, 0.001495592794,
                                            1.115445239e-06, 2.273099747e-06, 3.438683871e-06}},
                                          {Parameterization::kQuatManifold,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {0.0006160951974, 7.033783726e-05, 0.04312640296,
                                            1.82821836e-06, 3.4746555e-06, 1.524354997e-06}},
                                          {Parameterization::kQuatManifold,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {0.02375512834, 0.02098755358, 0.001495592794,
                                            1.115445239e-06, 2.273099747e-06, 3.438683871e-06}},
                                          {Parameterization::kYPR,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {0.0006160951974, 7.033783726e-05, 0.04312640296,
                                            2.358444734e-05, 1.397154557e-05, 1.923818446e-05}},
                                          {Parameterization::kYPR,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {0.02375512834, 0.02098755358, 0.001495592794,
                                            1.375497923e-05, 6.24106347e-06, 7.313116856e-06}},
                                          {Parameterization::kAngleAxisAutodiff,
                                           Convention::kWorldToCamera,
                                           UpdateSide::kLeft,
                                           {6.403306371e-06, 1.505897678e-05, 1.162845524e-05,
                                            0.0006160951974, 7.033783726e-05, 0.04312640296}},
                                          {Parameterization::kAngleAxisAutodiff,
                                           Convention::kCameraPose,
                                           UpdateSide::kLeft,
                                           {6.403306371e-06, 1.505897678e-05, 1.162845524e-05,
                                            0.02375512834, 0.02098755358, 0.001495592794}}};
// kNullSpace, se3, world-to-camera: camera 3's se3_cov diagonal.
constexpr double kOldNullSpaceSe3Diag[] = {0.01261152102,   0.007340945375,  0.0001250512013,
                                           2.359367069e-06, 3.090465412e-06, 6.452922663e-06};

::testing::AssertionResult Near(double actual, double expected, double relative) {
  if (std::abs(actual - expected) <= relative * std::abs(expected)) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << actual << " vs " << expected << " (relative error "
                                       << std::abs(actual - expected) / std::abs(expected) << ")";
}

TEST(CovarianceTest, WholeResultMatchesTheEarlierImplementation) {
  constexpr double kRelative = 1e-6;
  const BalScene& scene = solved_scene();
  Mat6 reference[5];
  for (const OldCamera& old : kOldSe3Cameras) {
    int k = 0;
    for (int r = 0; r < 6; ++r) {
      for (int c = r; c < 6; ++c)
        reference[old.camera](r, c) = reference[old.camera](c, r) = old.se3_upper[k++];
    }
  }
  for (const OldTangent& old : kOldTangentDiag) {
    for (CameraBlock layout : {CameraBlock::kJoint, CameraBlock::kSplit}) {
      BuildOptions options = build(old.parameterization, old.convention, old.update);
      options.camera_block = layout;
      // The chart of these figures had pivot 0 in D's output frame (chart.h): the camera centre
      // for world-to-camera, the world origin for camera pose. Its chart coordinates, not ε,
      // depend on the pivot.
      options.chart_pivot = old.convention == Convention::kWorldToCamera ? ChartPivot::kCameraCentre
                                                                         : ChartPivot::kWorldOrigin;
      SCOPED_TRACE(name(options));
      const CovarianceResult result = estimate_camera_covariances(scene, options, {});
      EXPECT_EQ(result.gauge.camera, 0);
      EXPECT_EQ(result.gauge.point, 47);
      EXPECT_EQ(result.gauge.coordinate, 0);
      EXPECT_TRUE(Near(result.a_posteriori_sigma_px, kOldSigmaPx, kRelative));
      ASSERT_EQ(result.cameras.size(), 5u);
      for (int k = 0; k < 6; ++k) {
        EXPECT_TRUE(Near(result.cameras[3].tangent_cov(k, k), old.diag[k], kRelative)) << k;
      }
      for (const OldCamera& cam : kOldSe3Cameras) {
        const CameraCovariance& now = result.cameras[cam.camera];
        EXPECT_LE((now.se3_cov - reference[cam.camera]).norm(),
                  kRelative * reference[cam.camera].norm())
            << "camera " << cam.camera << "\n"
            << now.se3_cov << "\nvs\n"
            << reference[cam.camera];
        for (int k = 0; k < 6; ++k)
          EXPECT_TRUE(Near(now.ypr.cov(k, k), cam.ypr_diag[k], kRelative)) << k;
        for (int k = 0; k < 7; ++k)
          EXPECT_TRUE(Near(now.quat.cov(k, k), cam.quat_diag[k], kRelative)) << k;
      }
    }
  }
  CovarianceOptions null_space;
  null_space.gauge = CovarianceGauge::kNullSpace;
  const CovarianceResult result =
      estimate_camera_covariances(scene, build(Parameterization::kSE3), null_space);
  for (int k = 0; k < 6; ++k) {
    EXPECT_TRUE(Near(result.cameras[3].se3_cov(k, k), kOldNullSpaceSe3Diag[k], kRelative)) << k;
  }
}

TEST(CovarianceTest, QuatManifoldTangentIsHalfTheLeftRotationVector) {
  // Ceres' QuaternionManifold: Plus(q, δ) = [cos|δ|; sin|δ|·δ/|δ|]·q rotates by 2δ on the left.
  BaProblem problem(solved_scene(),
                    build(Parameterization::kQuatManifold, Convention::kCameraPose));
  const Mat6 J_eps_tangent = pose_tangent_to_eps(problem, 2);
  const Mat3 J_w_dq = J_eps_tangent.bottomRightCorner<3, 3>();
  const Mat3 J_w_dt = J_eps_tangent.bottomLeftCorner<3, 3>();
  const Mat3 J_t_dt = J_eps_tangent.topLeftCorner<3, 3>();
  EXPECT_LT((J_w_dq - 2.0 * Mat3::Identity()).norm(), 1e-15);
  EXPECT_EQ(J_w_dt.norm(), 0.0);
  EXPECT_LT((J_t_dt - Mat3::Identity()).norm(), 1e-15);
}

TEST(CovarianceTest, GaugeCameraIsZeroAndOthersAreSymmetricPositiveDefinite) {
  const CovarianceResult result =
      estimate_camera_covariances(solved_scene(), build(Parameterization::kSE3), {});
  EXPECT_EQ(result.algorithm, "SPARSE_QR");
  EXPECT_EQ(result.gauge.camera, 0);
  EXPECT_FALSE(result.restricted);
  ASSERT_EQ(result.cameras.size(), 5u);
  for (const CameraCovariance& cam : result.cameras) {
    SCOPED_TRACE("camera " + std::to_string(cam.camera));
    EXPECT_EQ(cam.held_by_gauge, cam.camera == 0);
    if (cam.held_by_gauge) {
      EXPECT_EQ(cam.tangent_cov.norm(), 0.0);
      EXPECT_EQ(cam.se3_cov.norm(), 0.0);
      EXPECT_EQ(cam.ypr.cov.norm(), 0.0);
      EXPECT_EQ(cam.quat.cov.norm(), 0.0);
      continue;
    }
    EXPECT_TRUE(IsSymmetricPsd(cam.tangent_cov));
    EXPECT_TRUE(IsSymmetricPsd(cam.se3_cov));
    EXPECT_TRUE(IsSymmetricPsd(cam.ypr.cov));
    EXPECT_TRUE(IsSymmetricPsd(cam.quat.cov));
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(cam.se3_cov).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(CovarianceTest, NullSpaceGaugeGivesSymmetricPsdCovariancesForEveryCamera) {
  CovarianceOptions options;
  options.gauge = CovarianceGauge::kNullSpace;
  const CovarianceResult result =
      estimate_camera_covariances(solved_scene(), build(Parameterization::kSE3), options);
  EXPECT_EQ(result.algorithm, "DENSE_SVD");
  ASSERT_EQ(result.cameras.size(), 5u);
  for (const CameraCovariance& cam : result.cameras) {
    EXPECT_FALSE(cam.held_by_gauge);
    EXPECT_TRUE(IsSymmetricPsd(cam.se3_cov));
    EXPECT_GT(cam.se3_cov.trace(), 0.0);
  }
}

TEST(CovarianceTest, Se3Se3ChartAndYprGiveTheSameSe3Covariance) {
  // The pose covariance belongs to the estimator, not to the coordinates it is solved in.
  for (Convention c : kAllConventions) {
    const CovarianceResult se3 =
        estimate_camera_covariances(solved_scene(), build(Parameterization::kSE3, c), {});
    for (Parameterization p : {Parameterization::kSE3Chart, Parameterization::kYPR}) {
      SCOPED_TRACE(to_string(p) + " " + to_string(c));
      const CovarianceResult other = estimate_camera_covariances(solved_scene(), build(p, c), {});
      ASSERT_EQ(other.cameras.size(), se3.cameras.size());
      for (std::size_t i = 1; i < se3.cameras.size(); ++i) {
        const Mat6& a = other.cameras[i].se3_cov;
        const Mat6& b = se3.cameras[i].se3_cov;
        EXPECT_LE((a - b).norm(), 1e-6 * b.norm()) << "camera " << i << "\n" << a << "\nvs\n" << b;
      }
    }
  }
}

TEST(CovarianceTest, MeanPoseIsTheProblemsTWorldCam) {
  const BuildOptions options = build(Parameterization::kYPR, Convention::kCameraPose);
  const CovarianceResult result = estimate_camera_covariances(solved_scene(), options, {});
  BaProblem problem(solved_scene(), options);
  for (const CameraCovariance& cam : result.cameras) {
    EXPECT_LT((cam.T_world_cam - problem.T_world_cam(cam.camera)).norm(), 1e-12);
  }
}

TEST(CovarianceTest, RestrictsToMaxCamerasAndLeavesOutUnobservedCameras) {
  BalScene scene = solved_scene();
  scene.cameras.push_back(scene.cameras[1]);  // camera 5: no observations
  CovarianceOptions options;
  options.cameras = {5, 4, 1, 4};
  options.max_cameras = 2;
  CovarianceResult result =
      estimate_camera_covariances(scene, build(Parameterization::kSE3), options);
  EXPECT_TRUE(result.restricted);
  EXPECT_EQ(result.num_cameras_requested, 3);
  EXPECT_EQ(result.num_cameras_unobserved, 0);
  EXPECT_EQ(result.restriction_note,
            "restricted to the first 2 of 3 requested cameras (max_cameras = 2)");
  ASSERT_EQ(result.cameras.size(), 2u);
  EXPECT_EQ(result.cameras[0].camera, 1);
  EXPECT_EQ(result.cameras[1].camera, 4);

  options.max_cameras = 3;
  result = estimate_camera_covariances(scene, build(Parameterization::kSE3), options);
  EXPECT_TRUE(result.restricted);
  EXPECT_EQ(result.num_cameras_unobserved, 1);
  EXPECT_EQ(result.restriction_note, "1 camera(s) without observations left out");
  EXPECT_EQ(result.cameras.size(), 2u);
  EXPECT_EQ(result.num_cameras_total, 6);
}

TEST(CovarianceTest, PixelSigmaScalesTheCovarianceQuadratically) {
  CovarianceOptions one, two;
  two.pixel_sigma = 2.0;
  const BuildOptions options = build(Parameterization::kAngleAxisAutodiff);
  const auto a = estimate_camera_covariances(solved_scene(), options, one);
  const auto b = estimate_camera_covariances(solved_scene(), options, two);
  EXPECT_LE((b.cameras[2].se3_cov - 4 * a.cameras[2].se3_cov).norm(),
            1e-12 * b.cameras[2].se3_cov.norm());
  EXPECT_GT(a.a_posteriori_sigma_px, 0.2);
  EXPECT_LT(a.a_posteriori_sigma_px, 1.0);  // the scene's noise is 0.5 px
}

TEST(CovarianceTest, InfeasibleRequestsThrowCovarianceRequestErrorNamingNoFlag) {
  using Reason = CovarianceRequestError::Reason;
  const BalScene& scene = solved_scene();
  const BuildOptions options = build(Parameterization::kSE3);
  const auto reason_of = [&](const CovarianceOptions& cov) {
    try {
      estimate_camera_covariances(scene, options, cov);
    } catch (const CovarianceRequestError& e) {
      const InvalidValueError& as_invalid_value = e;  // and so an InputError
      EXPECT_THAT(as_invalid_value.what(), Not(HasSubstr("--"))) << e.what();
      EXPECT_THAT(e.what(), HasSubstr("covariance: "));
      return std::make_tuple(e.reason(), e.value(), e.limit());
    }
    ADD_FAILURE() << "no CovarianceRequestError";
    return std::make_tuple(Reason::kEmptyScene, -1LL, -1LL);
  };
  CovarianceOptions missing;
  missing.cameras = {1, 7};
  EXPECT_EQ(reason_of(missing), std::make_tuple(Reason::kNoSuchCamera, 7LL, 5LL));
  missing.cameras = {-1};
  EXPECT_EQ(reason_of(missing), std::make_tuple(Reason::kNoSuchCamera, -1LL, 5LL));
  // 5 cameras × (6 + 3) + 60 points × 3 = 225 free tangent parameters (before the gauge).
  CovarianceOptions dense;
  dense.gauge = CovarianceGauge::kNullSpace;
  dense.max_dense_parameters = 100;
  EXPECT_EQ(reason_of(dense), std::make_tuple(Reason::kTooLargeForDense, 225LL, 100LL));
  CovarianceOptions sparse;
  sparse.max_sparse_parameters = 100;
  EXPECT_EQ(reason_of(sparse), std::make_tuple(Reason::kTooLargeForSparse, 225LL, 100LL));
  CovarianceOptions sigma;
  sigma.pixel_sigma = 0.0;
  EXPECT_EQ(std::get<0>(reason_of(sigma)), Reason::kPixelSigma);
  sigma.pixel_sigma = std::numeric_limits<double>::infinity();
  EXPECT_EQ(std::get<0>(reason_of(sigma)), Reason::kPixelSigma);
  CovarianceOptions none;
  none.max_cameras = 0;
  EXPECT_EQ(std::get<0>(reason_of(none)), Reason::kMaxCameras);

  // check_covariance_feasible says so before a solve.
  BaProblem problem(scene, options);
  EXPECT_THROW(check_covariance_feasible(&problem, dense), CovarianceRequestError);
  EXPECT_THROW(check_covariance_feasible(&problem, missing), InvalidValueError);
  EXPECT_NO_THROW(check_covariance_feasible(&problem, CovarianceOptions{}));
}

TEST(CovarianceTest, RankDeficientGaugeFixedProblemIsACovarianceError) {
  // Free intrinsics of a camera that sees only one point: f, k1, k2 are not all observable.
  const BalScene scene = testing::with_one_observation_of(solved_scene(), 4);
  try {
    estimate_camera_covariances(scene, build(Parameterization::kSE3), {});
    ADD_FAILURE() << "no CovarianceError";
  } catch (const CovarianceError& e) {
    EXPECT_EQ(e.reason(), CovarianceError::Reason::kRankDeficient);
    EXPECT_THAT(e.what(), HasSubstr("SPARSE_QR"));
    EXPECT_THAT(e.what(), Not(HasSubstr("--")));
  }
}

TEST(CovarianceTest, SceneWithoutAJacobianIsACovarianceErrorWithEitherGauge) {
  // Camera 0 unrotated, one of its points in its focal plane (p_cam.z = X.z + t.z = 0): that
  // residual cannot be evaluated, and ceres::Covariance would run on no Jacobian (found by the
  // bal_covariance fuzz target). A finite residual whose Jacobian is not (a point at 1.5e308 and
  // autodiff's angle-axis rotation) is the corpus' finding-jacobian-overflow.txt, which the
  // robustness replay runs.
  BalScene scene = solved_scene();
  scene.cameras[0].angle_axis = Vec3::Zero();
  const auto seen = std::find_if(scene.observations.begin(), scene.observations.end(),
                                 [](const BalObservation& o) { return o.camera == 0; });
  ASSERT_NE(seen, scene.observations.end());
  scene.points[seen->point].z() = -scene.cameras[0].t.z();
  for (const CovarianceGauge gauge :
       {CovarianceGauge::kFixFirstCamera, CovarianceGauge::kNullSpace}) {
    for (const Parameterization p : {Parameterization::kSE3, Parameterization::kSE3Chart}) {
      CovarianceOptions options;
      options.gauge = gauge;
      try {
        estimate_camera_covariances(scene, build(p), options);
        ADD_FAILURE() << "no CovarianceError with " << to_string(gauge);
      } catch (const CovarianceError& e) {
        EXPECT_EQ(e.reason(), CovarianceError::Reason::kNotEvaluable);
        EXPECT_THAT(e.what(), HasSubstr("cannot be evaluated at this scene"));
      }
    }
  }
}

TEST(CovarianceTest, NeverReturnsANegativeVariance) {
  // Found by the bal_covariance fuzz target (corpus/bal_covariance/finding-negative-variance.txt):
  // camera 0 at 9.2e19 from the origin, 4 observations. With the quat parameterization and the
  // null_space gauge the YPR covariance's x variance came out −9e-226, J·Σ·Jᵀ cancelling to noise
  // (|t|²·Σ_ωω against Σ_tt). Rounding decides the sign, so the test asks for the property: every
  // estimate either refuses (kIndefinite, or another CovarianceError) or has no variance below
  // −1e-9 of its largest.
  BalScene scene;
  scene.cameras.resize(2);
  scene.cameras[0].angle_axis = Vec3(5.0, 0.0, 0.0);
  scene.cameras[0].t = Vec3(0.0, 92233720368547758080.0, 0.0);
  scene.cameras[0].f = 500.0;
  scene.cameras[1].angle_axis = Vec3(0.01, -0.02, 0.0);
  scene.cameras[1].t = Vec3(-1.0, 0.0, 0.0);
  scene.cameras[1].f = 520.0;
  scene.cameras[1].k1 = 1e-3;
  scene.cameras[1].k2 = -1e-6;
  scene.points = {Vec3(0.111111111111111111, -0.0625, -10.0), Vec3(-0.8, 214746.718345, -100.0),
                  Vec3(0.2, -0.05, -9.75)};
  scene.observations = {{0, 0, Vec2(-12.5, 3.25)},
                        {0, 1, Vec2(40.125, -7.5)},
                        {1, 1, Vec2(38.0, -92233720368547758086.0)},
                        {1, 2, Vec2(1e21, 2.5)}};
  const auto check = [](const Eigen::MatrixXd& cov, const std::string& what) {
    const double largest = cov.diagonal().cwiseAbs().maxCoeff();
    EXPECT_GE(cov.diagonal().minCoeff(), -1e-9 * largest) << what;
  };
  int estimates = 0;
  for (const Parameterization p : kAllParameterizations) {
    for (const CovarianceGauge gauge :
         {CovarianceGauge::kFixFirstCamera, CovarianceGauge::kNullSpace}) {
      CovarianceOptions options;
      options.gauge = gauge;
      try {
        const CovarianceResult result =
            estimate_camera_covariances(scene, build(p, Convention::kCameraPose), options);
        ++estimates;
        for (const CameraCovariance& camera : result.cameras) {
          const std::string what =
              to_string(p) + ", " + to_string(gauge) + ", camera " + std::to_string(camera.camera);
          check(camera.tangent_cov, what + ", tangent");
          check(camera.se3_cov, what + ", se(3)");
          check(camera.ypr.cov, what + ", YPR");
          check(camera.quat.cov, what + ", quaternion");
        }
      } catch (const CovarianceError& e) {
        if (e.reason() == CovarianceError::Reason::kIndefinite) {
          EXPECT_THAT(e.what(), HasSubstr("has a negative variance"));
        }
      }
    }
  }
  RecordProperty("estimates", estimates);
}

TEST(CovarianceTest, ChooseGaugeFixingHoldsTheLongestTrackAlongItsLargestOffset) {
  const BalScene& scene = solved_scene();
  const GaugeFixing gauge = choose_gauge_fixing(scene);
  EXPECT_EQ(gauge.camera, 0);
  std::vector<int> track(scene.num_points(), 0);
  for (const BalObservation& o : scene.observations) ++track[o.point];
  EXPECT_EQ(track[gauge.point], *std::max_element(track.begin(), track.end()));
  const Vec3 offset = scene.points[gauge.point] - bal_camera_center(scene.cameras[0]);
  EXPECT_EQ(std::abs(offset[gauge.coordinate]), offset.cwiseAbs().maxCoeff());

  EXPECT_THROW(choose_gauge_fixing(BalScene{}), CovarianceRequestError);
  BalScene unobserved = scene;
  unobserved.observations.clear();
  try {
    choose_gauge_fixing(unobserved);
    ADD_FAILURE() << "no CovarianceRequestError";
  } catch (const CovarianceRequestError& e) {
    EXPECT_EQ(e.reason(), CovarianceRequestError::Reason::kEmptyScene);
  }
}

TEST(CovarianceTest, ApplyGaugeFixingHoldsThePoseAndOnePointCoordinate) {
  BaProblem problem(solved_scene(), build(Parameterization::kSE3, Convention::kWorldToCamera));
  const GaugeFixing gauge = choose_gauge_fixing(solved_scene());
  const std::unique_ptr<ceres::Manifold> keep = apply_gauge_fixing(&problem, gauge);
  ceres::Problem& p = problem.problem();
  EXPECT_TRUE(p.IsParameterBlockConstant(problem.pose_block(gauge.camera)));
  EXPECT_FALSE(p.IsParameterBlockConstant(problem.pose_block(1)));
  EXPECT_EQ(p.ParameterBlockTangentSize(problem.point_block(gauge.point)), 2);
  EXPECT_EQ(p.GetManifold(problem.point_block(gauge.point)), keep.get());
}

TEST(CovarianceTest, GaugeNamesRoundTripAndUnknownOnesThrowInvalidValueError) {
  for (CovarianceGauge g : {CovarianceGauge::kFixFirstCamera, CovarianceGauge::kNullSpace}) {
    EXPECT_EQ(parse_covariance_gauge(to_string(g)), g);
  }
  EXPECT_EQ(to_string(CovarianceGauge::kNullSpace), "null_space");
  try {
    parse_covariance_gauge("free");
    ADD_FAILURE() << "no InvalidValueError";
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'free'"));
    EXPECT_THAT(e.what(), HasSubstr("fix_first_camera or null_space"));
  }
}

TEST(CovarianceTest, NativeTangentDescriptionNamesTheCoordinates) {
  EXPECT_THAT(native_tangent_description(build(Parameterization::kYPR)), HasSubstr("dyaw"));
  EXPECT_THAT(native_tangent_description(
                  build(Parameterization::kSE3, Convention::kCameraPose, UpdateSide::kRight)),
              HasSubstr("D * e^eps"));
  EXPECT_THAT(native_tangent_description(build(Parameterization::kQuat)),
              HasSubstr("QuaternionManifold"));
  for (Parameterization p : kAllParameterizations) {
    const CovarianceResult result =
        estimate_camera_covariances(solved_scene(), build(p, Convention::kCameraPose), {});
    EXPECT_EQ(result.native_tangent, native_tangent_description(build(p, Convention::kCameraPose)));
    EXPECT_THAT(result.native_tangent, HasSubstr("T_world_cam"));
  }
}

}  // namespace
}  // namespace se3ba
