// Camera covariances (apps/covariance.h) against a Monte-Carlo estimate: re-solve a tiny
// synthetic scene (BAL, and a COLMAP model with shared refined intrinsics) with resampled
// observation noise in the same gauge and compare the sample covariance of the camera poses with
// the prediction; plus the invariances the estimate must have (parameterization, convention,
// BalScene or BaScene) and its limits.
#include "apps/covariance.h"

#include <ceres/solver.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <random>

#include "apps/app_common.h"
#include "common/matchers.h"
#include "common/scenes.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

constexpr uint32_t kSeed = 20240;
constexpr double kPixelSigma = 0.5;
constexpr int kTrials = 50;

BalScene tiny_scene(bool noise_free = true) {
  GeneratorOptions g;
  g.layout = "ring";
  g.num_cameras = 5;
  g.num_points = 60;
  g.pixel_noise = noise_free ? 0.0 : kPixelSigma;
  g.seed = 11;
  return generate_scene(g);
}

BuildOptions build(Parameterization p, bool fix_intrinsics = true,
                   Convention c = Convention::kWorldToCamera) {
  BuildOptions options;
  options.parameterization = p;
  options.convention = c;
  options.fix_intrinsics = fix_intrinsics;
  return options;
}

ceres::Solver::Options quiet_solver() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = 50;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  return options;
}

PoseMat T_world_cam(const BaProblem& problem, int camera) {
  return inverse(problem.camera_world_to_camera(camera));
}

::testing::AssertionResult IsSymmetricPsd(const Eigen::MatrixXd& m) {
  return testing::is_symmetric_psd(m, 1e-9);
}

// One Monte-Carlo trial: `truth` with fresh noise from `noise` on every observation, solved
// under `options` in `gauge`; the solved camera poses T_world_cam, camera by camera.
template <typename Scene>
void resolve_with_noise(const Scene& truth, const BuildOptions& options, const GaugeFixing& gauge,
                        std::mt19937* rng, std::normal_distribution<double>* noise,
                        std::vector<PoseMat>* T_world_cams) {
  Scene noisy = truth;
  for (BalObservation& o : noisy.observations) o.uv += Vec2((*noise)(*rng), (*noise)(*rng));
  BaProblem problem(noisy, options);
  const auto keep = apply_gauge_fixing(&problem, gauge);
  ceres::Solver::Options solver = quiet_solver();
  problem.set_ordering(&solver);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem.problem(), &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  T_world_cams->clear();
  for (int i = 0; i < problem.num_cameras(); ++i) T_world_cams->push_back(T_world_cam(problem, i));
}

TEST(CovarianceTest, MatchesMonteCarloResolvesInTheSameGauge) {
  const BalScene truth = tiny_scene();
  const BuildOptions options = build(Parameterization::kSE3);
  CovarianceOptions cov_options;
  cov_options.pixel_sigma = kPixelSigma;
  const CovarianceResult predicted = estimate_camera_covariances(truth, options, cov_options);
  ASSERT_EQ(predicted.cameras.size(), 5u);
  const int n = truth.num_cameras();

  std::mt19937 rng(kSeed);
  std::normal_distribution<double> noise(0.0, kPixelSigma);
  std::vector<std::vector<Vec6>> eps(n), ypr(n);
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<PoseMat> solved;
    ASSERT_NO_FATAL_FAILURE(
        resolve_with_noise(truth, options, predicted.gauge, &rng, &noise, &solved))
        << "trial " << trial;
    for (int i = 0; i < n; ++i) {
      const PoseMat& T = solved[i];
      eps[i].push_back(se3_log(compose(T, inverse(predicted.cameras[i].T_world_cam))));
      ypr[i].push_back(to_ypr(T) - predicted.cameras[i].ypr.mean);
    }
  }

  // Whitened squared error εᵀ·Σ⁻¹·ε averages 6 (the dimension) when Σ is right.
  const auto mean_mahalanobis = [&](const std::vector<std::vector<Vec6>>& samples, bool use_ypr) {
    double sum = 0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      if (predicted.cameras[i].held_by_gauge) continue;
      const Mat6 cov = use_ypr ? predicted.cameras[i].ypr.cov : predicted.cameras[i].se3_cov;
      const Eigen::LDLT<Mat6> ldlt(cov);
      for (const Vec6& e : samples[i]) sum += e.dot(ldlt.solve(e)), ++count;
    }
    return sum / count;
  };
  const double se3_d2 = mean_mahalanobis(eps, false);
  const double ypr_d2 = mean_mahalanobis(ypr, true);
  RecordProperty("mean_mahalanobis_se3", std::to_string(se3_d2));
  RecordProperty("mean_mahalanobis_ypr", std::to_string(ypr_d2));
  EXPECT_NEAR(se3_d2, 6.0, 1.5);
  EXPECT_NEAR(ypr_d2, 6.0, 1.5);

  // And per component: the sample variances match the predicted ones.
  for (int i = 0; i < n; ++i) {
    const CameraCovariance& cam = predicted.cameras[i];
    if (cam.held_by_gauge) {
      for (const Vec6& e : eps[i]) EXPECT_LT(e.norm(), 1e-9);
      continue;
    }
    Mat6 sample = Mat6::Zero();
    for (const Vec6& e : eps[i]) sample += e * e.transpose() / kTrials;
    for (int k = 0; k < 6; ++k) {
      const double ratio = sample(k, k) / cam.se3_cov(k, k);
      EXPECT_GT(ratio, 0.4) << "camera " << i << " component " << k << "\nsample\n"
                            << sample << "\npredicted\n"
                            << cam.se3_cov;
      EXPECT_LT(ratio, 2.2) << "camera " << i << " component " << k << "\nsample\n"
                            << sample << "\npredicted\n"
                            << cam.se3_cov;
    }
  }
}

// A COLMAP model of the tiny ring: one SIMPLE_RADIAL camera shared by the 5 images, keypoints
// exact (the truth) or with noise.
BaScene tiny_colmap_scene() {
  GeneratorOptions g;
  g.layout = "ring";
  g.num_cameras = 5;
  g.num_points = 60;
  g.pixel_noise = 0.0;
  g.seed = 11;
  return ba_scene_from_colmap(generate_colmap_model(g, CameraModel::kSimpleRadial));
}

// COLMAP's refine defaults: focal length and k refined, principal point held.
BuildOptions colmap_build(Parameterization p) {
  BuildOptions options;
  options.parameterization = p;
  options.fix_principal_point = true;
  return options;
}

TEST(CovarianceTest, ColmapModelWithSharedRefinedIntrinsicsMatchesMonteCarlo) {
  const BaScene truth = tiny_colmap_scene();
  CovarianceOptions cov_options;
  cov_options.pixel_sigma = kPixelSigma;
  BuildOptions options = colmap_build(Parameterization::kSE3Chart);
  set_colmap_gauge(truth, &options);  // the solve's gauge: replaced by the covariance gauge
  const CovarianceResult predicted = estimate_camera_covariances(truth, options, cov_options);
  ASSERT_EQ(predicted.cameras.size(), 5u);
  EXPECT_EQ(predicted.gauge.camera, 0);

  BuildOptions resolve = colmap_build(Parameterization::kSE3Chart);
  resolve.camera_block = CameraBlock::kSplit;
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> noise(0.0, kPixelSigma);
  std::vector<std::vector<Vec6>> eps(truth.num_images());
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<PoseMat> solved;
    ASSERT_NO_FATAL_FAILURE(
        resolve_with_noise(truth, resolve, predicted.gauge, &rng, &noise, &solved))
        << "trial " << trial;
    for (int i = 0; i < truth.num_images(); ++i) {
      const PoseMat& T = solved[i];
      eps[i].push_back(se3_log(compose(T, inverse(predicted.cameras[i].T_world_cam))));
    }
  }
  double sum = 0;
  int count = 0;
  for (int i = 0; i < truth.num_images(); ++i) {
    const CameraCovariance& cam = predicted.cameras[i];
    if (cam.held_by_gauge) {
      for (const Vec6& e : eps[i]) EXPECT_LT(e.norm(), 1e-9);
      continue;
    }
    const Eigen::LDLT<Mat6> ldlt(cam.se3_cov);
    for (const Vec6& e : eps[i]) sum += e.dot(ldlt.solve(e)), ++count;
    Mat6 sample = Mat6::Zero();
    for (const Vec6& e : eps[i]) sample += e * e.transpose() / kTrials;
    for (int k = 0; k < 6; ++k) {
      const double ratio = sample(k, k) / cam.se3_cov(k, k);
      EXPECT_GT(ratio, 0.4) << "image " << i << " component " << k;
      EXPECT_LT(ratio, 2.2) << "image " << i << " component " << k;
    }
  }
  RecordProperty("mean_mahalanobis_se3", std::to_string(sum / count));
  EXPECT_NEAR(sum / count, 6.0, 1.5);

  // The solve's gauge holds make no difference: the same estimate without them.
  const CovarianceResult without_holds =
      estimate_camera_covariances(truth, colmap_build(Parameterization::kSE3Chart), cov_options);
  for (std::size_t i = 0; i < predicted.cameras.size(); ++i) {
    const Mat6& expected = predicted.cameras[i].se3_cov;
    EXPECT_LE((without_holds.cameras[i].se3_cov - expected).norm(), 1e-10 * expected.norm()) << i;
  }
}

TEST(CovarianceTest, BaSceneOverloadGivesTheBalSceneCovariances) {
  const BalScene bal = tiny_scene(false);
  for (CameraModel model : {CameraModel::kBal, CameraModel::kPinhole}) {
    SCOPED_TRACE(to_string(model));
    BuildOptions options = build(Parameterization::kSE3, model == CameraModel::kPinhole);
    options.camera_model = model;
    const CovarianceResult from_bal = estimate_camera_covariances(bal, options, {});
    const BaScene scene = ba_scene_from_bal(bal, model);
    const CovarianceResult from_ba = estimate_camera_covariances(scene, options, {});
    const GaugeFixing gauge = choose_gauge_fixing(scene);
    EXPECT_EQ(gauge.camera, from_bal.gauge.camera);
    EXPECT_EQ(gauge.point, from_bal.gauge.point);
    EXPECT_EQ(gauge.coordinate, from_bal.gauge.coordinate);
    ASSERT_EQ(from_ba.cameras.size(), from_bal.cameras.size());
    // T_world_cam is in the scene's frame: the BAL one, or turned by F for the pinhole model.
    PoseMat F = PoseMat::Identity();
    if (model == CameraModel::kPinhole) F.leftCols<3>() = Vec3(1, -1, -1).asDiagonal();
    for (std::size_t i = 0; i < from_ba.cameras.size(); ++i) {
      const CameraCovariance& a = from_ba.cameras[i];
      const CameraCovariance& b = from_bal.cameras[i];
      EXPECT_EQ(a.held_by_gauge, b.held_by_gauge);
      EXPECT_LE((a.se3_cov - b.se3_cov).norm(), 1e-12 * (1 + b.se3_cov.norm())) << i;
      EXPECT_LE((a.tangent_cov - b.tangent_cov).norm(), 1e-12 * (1 + b.tangent_cov.norm())) << i;
      EXPECT_LE((compose(a.T_world_cam, F) - b.T_world_cam).norm(), 1e-12) << i;
    }
  }
}

TEST(CovarianceTest, EveryParameterizationAndConventionGivesTheSameSe3Covariance) {
  // The pose covariance is a property of the estimator, not of the coordinates it is solved in.
  const BalScene scene = tiny_scene(/*noise_free=*/false);
  const CovarianceOptions cov_options;
  const CovarianceResult reference =
      estimate_camera_covariances(scene, build(Parameterization::kSE3, false), cov_options);
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      SCOPED_TRACE(to_string(p) + " " + to_string(c));
      const CovarianceResult result =
          estimate_camera_covariances(scene, build(p, false, c), cov_options);
      ASSERT_EQ(result.cameras.size(), reference.cameras.size());
      EXPECT_EQ(result.gauge.point, reference.gauge.point);
      for (std::size_t i = 0; i < result.cameras.size(); ++i) {
        const Mat6& a = result.cameras[i].se3_cov;
        const Mat6& b = reference.cameras[i].se3_cov;
        EXPECT_LE((a - b).norm(), 1e-5 * b.norm() + 1e-14) << "camera " << i << "\n"
                                                           << a << "\nvs se3\n"
                                                           << b;
        EXPECT_TRUE(IsSymmetricPsd(result.cameras[i].tangent_cov));
        EXPECT_EQ(result.cameras[i].tangent_cov.rows(), 6);  // quat: its manifold, see the header
      }
    }
  }
}

TEST(CovarianceTest, GaugeCameraIsHeldAndOthersArePositiveDefinite) {
  const CovarianceResult result =
      estimate_camera_covariances(tiny_scene(false), build(Parameterization::kSE3), {});
  EXPECT_EQ(result.algorithm, "SPARSE_QR");
  for (const CameraCovariance& cam : result.cameras) {
    EXPECT_EQ(cam.held_by_gauge, cam.camera == result.gauge.camera);
    if (cam.held_by_gauge) {
      EXPECT_EQ(cam.se3_cov.norm(), 0.0);
      continue;
    }
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(cam.se3_cov).eigenvalues().minCoeff(), 0.0);
    EXPECT_TRUE(IsSymmetricPsd(cam.ypr.cov));
    EXPECT_TRUE(IsSymmetricPsd(cam.quat.cov));
    // The 7×7 quaternion covariance has no component along the unit quaternion.
    const Vec4 q = cam.quat.mean.tail<4>();
    EXPECT_LT((cam.quat.cov.bottomRightCorner<4, 4>() * q).norm(), 1e-9 * cam.quat.cov.norm());
  }
}

TEST(CovarianceTest, NullSpaceGaugeGivesSymmetricPsdCovariancesForEveryCamera) {
  CovarianceOptions options;
  options.gauge = CovarianceGauge::kNullSpace;
  const CovarianceResult result =
      estimate_camera_covariances(tiny_scene(false), build(Parameterization::kSE3), options);
  EXPECT_EQ(result.algorithm, "DENSE_SVD");
  ASSERT_EQ(result.cameras.size(), 5u);
  for (const CameraCovariance& cam : result.cameras) {
    EXPECT_FALSE(cam.held_by_gauge);
    EXPECT_TRUE(IsSymmetricPsd(cam.se3_cov));
    EXPECT_GT(cam.se3_cov.trace(), 0.0);
  }
}

TEST(CovarianceTest, PixelSigmaScalesTheCovarianceQuadratically) {
  const BalScene scene = tiny_scene(false);
  CovarianceOptions one, two;
  two.pixel_sigma = 2.0;
  const auto a = estimate_camera_covariances(scene, build(Parameterization::kYPR), one);
  const auto b = estimate_camera_covariances(scene, build(Parameterization::kYPR), two);
  EXPECT_LE((b.cameras[2].se3_cov - 4 * a.cameras[2].se3_cov).norm(),
            1e-9 * b.cameras[2].se3_cov.norm());
  EXPECT_GT(a.a_posteriori_sigma_px, 0.2);
  EXPECT_LT(a.a_posteriori_sigma_px, 1.0);  // the scene's noise is 0.5 px
}

TEST(CovarianceTest, RestrictsToMaxCamerasAndSaysSo) {
  CovarianceOptions options;
  options.cameras = {4, 1, 3};
  options.max_cameras = 2;
  const CovarianceResult result =
      estimate_camera_covariances(tiny_scene(false), build(Parameterization::kSE3), options);
  EXPECT_TRUE(result.restricted);
  EXPECT_THAT(result.restriction_note, ::testing::HasSubstr("first 2"));
  ASSERT_EQ(result.cameras.size(), 2u);
  EXPECT_EQ(result.cameras[0].camera, 1);
  EXPECT_EQ(result.cameras[1].camera, 3);
}

TEST(CovarianceTest, RefusesTooLargeProblemsAndUnknownCameras) {
  const BalScene scene = tiny_scene(false);
  CovarianceOptions dense;
  dense.gauge = CovarianceGauge::kNullSpace;
  dense.max_dense_parameters = 100;
  EXPECT_THROW(estimate_camera_covariances_for_flags(scene, build(Parameterization::kSE3), dense),
               UsageError);
  CovarianceOptions sparse;
  sparse.max_sparse_parameters = 100;
  EXPECT_THROW(estimate_camera_covariances_for_flags(scene, build(Parameterization::kSE3), sparse),
               UsageError);
  CovarianceOptions missing;
  missing.cameras = {7};
  EXPECT_THROW(estimate_camera_covariances_for_flags(scene, build(Parameterization::kSE3), missing),
               UsageError);
  BaProblem problem(scene, build(Parameterization::kSE3));
  EXPECT_THROW(check_covariance_flags_feasible(&problem, dense), UsageError);
  EXPECT_NO_THROW(check_covariance_flags_feasible(&problem, CovarianceOptions{}));
}

TEST(CovarianceTest, RankDeficientGaugeFixedProblemIsACovarianceError) {
  // Free intrinsics of a camera that sees only two points: f, k1, k2 are not all observable.
  const BalScene scene = testing::with_one_observation_of(tiny_scene(false), 4);
  EXPECT_THROW(estimate_camera_covariances(scene, build(Parameterization::kSE3, false), {}),
               CovarianceError);
}

TEST(CovarianceTest, ChooseGaugeFixingHoldsTheLongestTrackAlongItsLargestOffset) {
  const BalScene scene = tiny_scene(false);
  const GaugeFixing gauge = choose_gauge_fixing(scene);
  EXPECT_EQ(gauge.camera, 0);
  std::vector<int> track(scene.num_points(), 0);
  for (const BalObservation& o : scene.observations) ++track[o.point];
  EXPECT_EQ(track[gauge.point], *std::max_element(track.begin(), track.end()));
  const Vec3 offset = scene.points[gauge.point] - bal_camera_center(scene.cameras[0]);
  EXPECT_EQ(std::abs(offset[gauge.coordinate]), offset.cwiseAbs().maxCoeff());
  EXPECT_THROW(choose_gauge_fixing(BalScene{}), CovarianceRequestError);
}

TEST(CovarianceTest, JsonStatesGaugeFrameAndComponentOrder) {
  const BuildOptions options = build(Parameterization::kYPR);
  const CovarianceResult result = estimate_camera_covariances(tiny_scene(false), options, {});
  const nlohmann::json json = covariance_json(result, options);
  EXPECT_EQ(json["gauge"]["type"], "fix_first_camera");
  EXPECT_EQ(json["gauge"]["fixed_point"], result.gauge.point);
  EXPECT_THAT(json["conventions"]["tangent"].get<std::string>(), ::testing::HasSubstr("yaw"));
  EXPECT_THAT(json["conventions"]["se3"].get<std::string>(), ::testing::HasSubstr("world frame"));
  EXPECT_EQ(json["cameras"][1]["quat"]["covariance"].size(), 7u);
  EXPECT_EQ(json["cameras"][1]["ypr"]["mean"].size(), 6u);
  EXPECT_DOUBLE_EQ(json["cameras"][1]["se3"]["covariance"][2][3].get<double>(),
                   result.cameras[1].se3_cov(2, 3));
  EXPECT_THAT(json["conventions"]["tangent"].get<std::string>(),
              ::testing::HasSubstr(native_tangent_description(options)));
  EXPECT_EQ(parse_covariance_gauge("null_space"), CovarianceGauge::kNullSpace);
  EXPECT_EQ(to_string(CovarianceGauge::kFixFirstCamera), "fix_first_camera");
  EXPECT_THROW(parse_covariance_gauge_flag("none"), UsageError);
}

TEST(CovarianceTest, FlagsGiveOptionsAndLibraryErrorsNameTheFlags) {
  CovarianceFlags flags;
  flags.gauge = "null_space";
  flags.pixel_sigma = 0.7;
  flags.cameras = "3, 1";
  flags.max_cameras = 4;
  flags.max_dense_parameters = 99;
  const CovarianceOptions options = covariance_options_from_flags(flags, 3);
  EXPECT_EQ(options.gauge, CovarianceGauge::kNullSpace);
  EXPECT_EQ(options.pixel_sigma, 0.7);
  EXPECT_EQ(options.cameras, (std::vector<int>{3, 1}));
  EXPECT_EQ(options.max_cameras, 4);
  EXPECT_EQ(options.max_dense_parameters, 99);
  EXPECT_EQ(options.num_threads, 3);
  const auto usage_message = [](const CovarianceFlags& f) {
    try {
      covariance_options_from_flags(f, 1);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no UsageError");
  };
  CovarianceFlags bad = flags;
  bad.cameras = "1,x2";
  EXPECT_EQ(usage_message(bad), "--covariance_cameras: 'x2' is not a camera index");
  bad = flags;
  bad.max_cameras = 0;
  EXPECT_EQ(usage_message(bad), "--covariance_max_cameras must be >= 1");
  bad = flags;
  bad.gauge = "free";
  EXPECT_EQ(
      usage_message(bad),
      "--covariance_gauge=free is not a valid value; expected fix_first_camera or null_space");

  // The library's errors, worded as ba_solve always worded them.
  using Reason = CovarianceRequestError::Reason;
  const auto mapped = [](Reason reason, long long value, long long limit) {
    return std::string(
        covariance_usage_error(CovarianceRequestError(reason, "covariance: x", value, limit))
            .what());
  };
  EXPECT_EQ(mapped(Reason::kPixelSigma, 0, 0), "--covariance_pixel_sigma must be > 0");
  EXPECT_EQ(mapped(Reason::kMaxCameras, 0, 1), "--covariance_max_cameras must be >= 1");
  EXPECT_EQ(mapped(Reason::kNoSuchCamera, 7, 5),
            "--covariance_cameras: camera 7 does not exist (the scene has 5 cameras)");
  EXPECT_EQ(mapped(Reason::kTooLargeForDense, 225, 100),
            "--covariance_gauge=null_space needs a dense SVD of the Jacobian, and this problem has "
            "225 free tangent parameters (> --covariance_max_dense_parameters=100); use "
            "--covariance_gauge=fix_first_camera");
  EXPECT_EQ(mapped(Reason::kTooLargeForSparse, 225, 100),
            "covariance: the problem has 225 free tangent parameters (> "
            "--covariance_max_sparse_parameters=100); refusing");
  EXPECT_EQ(mapped(Reason::kEmptyScene, 0, 0), "covariance: x");

  // Through the estimate: the same messages, and the restriction note names the flag.
  const BalScene scene = tiny_scene(false);
  CovarianceOptions missing;
  missing.cameras = {7};
  try {
    estimate_camera_covariances_for_flags(scene, build(Parameterization::kSE3), missing);
    ADD_FAILURE() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(),
                 "--covariance_cameras: camera 7 does not exist (the scene has 5 cameras)");
  }
  CovarianceOptions few;
  few.cameras = {4, 1, 3};
  few.max_cameras = 2;
  const CovarianceResult result =
      estimate_camera_covariances_for_flags(scene, build(Parameterization::kSE3), few);
  EXPECT_EQ(result.restriction_note,
            "restricted to the first 2 of 3 requested cameras (--covariance_max_cameras=2)");
}

TEST(CovarianceTest, RankDeficientErrorSuggestsTheFlags) {
  const BalScene scene = testing::with_one_observation_of(tiny_scene(false), 4);
  try {
    estimate_camera_covariances_for_flags(scene, build(Parameterization::kSE3, false), {});
    ADD_FAILURE() << "no CovarianceError";
  } catch (const CovarianceError& e) {
    EXPECT_STREQ(e.what(),
                 "covariance: ceres::Covariance::Compute failed with SPARSE_QR (the gauge-fixed "
                 "Jacobian is rank deficient: an unconstrained camera or point, or nearly "
                 "unobservable intrinsics; try --fix_intrinsics or --covariance_gauge=null_space)");
  }
}

}  // namespace
}  // namespace se3ba
