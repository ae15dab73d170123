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
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "common/numeric_diff.h"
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
         " " + to_string(b.camera_model) + (b.fix_intrinsics ? " fixed-intrinsics" : "");
}

// Every BuildOptions the maps are checked for: parameterization × convention × update side
// (where it matters) × camera block layout (joint with free and with constant intrinsics, split)
// × camera model (pinhole where the builder takes it).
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
  constexpr double kStep = 1e-6;
  ceres::Problem& p = problem->problem();
  double* block = problem->pose_block(camera);
  const int ambient = p.ParameterBlockSize(block);
  const int tangent = p.ParameterBlockTangentSize(block);
  const ceres::Manifold* manifold = p.GetManifold(block);
  const std::vector<double> x0(block, block + ambient);
  const PoseMat T0_inv = inverse(problem->T_world_cam(camera));
  const auto eps_at = [&](int k, double step) {
    std::vector<double> delta(tangent, 0.0);
    delta[k] = step;
    if (manifold != nullptr) {
      EXPECT_TRUE(manifold->Plus(x0.data(), delta.data(), block));
    } else {
      for (int i = 0; i < ambient; ++i) block[i] = x0[i] + delta[i];
    }
    const Vec6 eps = se3_log(compose(problem->T_world_cam(camera), T0_inv));
    std::copy(x0.begin(), x0.end(), block);
    return eps;
  };
  Eigen::MatrixXd J_eps_delta(6, tangent);
  for (int k = 0; k < tangent; ++k) {
    J_eps_delta.col(k) = (eps_at(k, kStep) - eps_at(k, -kStep)) / (2 * kStep);
  }
  return J_eps_delta;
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
  if (!m.allFinite()) return ::testing::AssertionFailure() << "not finite:\n" << m;
  if ((m - m.transpose()).norm() > 1e-12 * (1 + m.norm())) {
    return ::testing::AssertionFailure() << "not symmetric:\n" << m;
  }
  const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().minCoeff();
  if (min_eig < -1e-12 * (1 + m.norm())) {
    return ::testing::AssertionFailure() << "eigenvalue " << min_eig << " < 0:\n" << m;
  }
  return ::testing::AssertionSuccess();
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
      EXPECT_LT(testing::relative_error(J_eps_tangent, pose_part), 1e-7) << "analytic\n"
                                                                         << J_eps_tangent
                                                                         << "\ncentral diff\n"
                                                                         << pose_part;
      EXPECT_EQ(oracle.rightCols(oracle.cols() - J_eps_tangent.cols()).norm(), 0.0);
    }
  }
}

TEST(CovarianceTest, QuatManifoldTangentIsHalfTheLeftRotationVector) {
  // Ceres' QuaternionManifold: Plus(q, δ) = [cos|δ|; sin|δ|·δ/|δ|]·q rotates by 2δ on the left.
  BaProblem problem(solved_scene(), build(Parameterization::kQuatManifold, Convention::kCameraPose));
  const Eigen::MatrixXd J_eps_tangent = pose_tangent_to_eps(problem, 2);
  EXPECT_LT((J_eps_tangent.bottomRightCorner<3, 3>() - 2.0 * Mat3::Identity()).norm(), 1e-15);
  EXPECT_EQ(J_eps_tangent.bottomLeftCorner<3, 3>().norm(), 0.0);
  EXPECT_LT((J_eps_tangent.topLeftCorner<3, 3>() - Mat3::Identity()).norm(), 1e-15);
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
      const CovarianceResult other =
          estimate_camera_covariances(solved_scene(), build(p, c), {});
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
  EXPECT_EQ(result.restriction_note, "restricted to the first 2 of 3 requested cameras (max_cameras = 2)");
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
  BalScene scene = solved_scene();
  std::vector<BalObservation> kept;
  int seen_by_4 = 0;
  for (const BalObservation& o : scene.observations) {
    if (o.camera == 4 && ++seen_by_4 > 1) continue;
    kept.push_back(o);
  }
  scene.observations = kept;
  try {
    estimate_camera_covariances(scene, build(Parameterization::kSE3), {});
    ADD_FAILURE() << "no CovarianceError";
  } catch (const CovarianceError& e) {
    EXPECT_EQ(e.reason(), CovarianceError::Reason::kRankDeficient);
    EXPECT_THAT(e.what(), HasSubstr("SPARSE_QR"));
    EXPECT_THAT(e.what(), Not(HasSubstr("--")));
  }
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
  EXPECT_THAT(native_tangent_description(build(Parameterization::kSE3, Convention::kCameraPose,
                                               UpdateSide::kRight)),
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
