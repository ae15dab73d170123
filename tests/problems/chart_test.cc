// Tests of the se3_chart parameterization (chart.h): the chart and its step (chart′) against
// central differences and Jet autodiff, SE3ChartCost around non-identity anchors against
// ceres::GradientChecker and an autodiff twin, the cached and the uncached path, the chart
// Jacobian at ξ = 0 against se3's tangent Jacobian (10.18)/(10.20), ChartCache, and a solve.
#include "se3ba/problems/chart.h"

#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

#include "common/bal_camera.h"
#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/param_names.h"
#include "common/random_poses.h"
#include "common/scenes.h"
#include "common/solver.h"
#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/projection.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/costs.h"
#include "se3ba/problems/generator.h"

namespace se3ba {
namespace {

using testing::kSeed;

// D(ξ) written once more with Ceres' rotation functions for Exp, templated for Jets: the camera
// turned by Exp(ω) about the pivot c, then moved by ρ.
template <typename T>
PoseMatT<T> twin_chart(const ChartAnchor& anchor, const T* xi) {
  const Mat3T<T> E = testing::exp_by_quaternion(xi + 3);
  const Vec3T<T> c = anchor.pivot.cast<T>();
  PoseMatT<T> D;
  D.template leftCols<3>() = E * anchor.pose.leftCols<3>().cast<T>();
  D.col(3) = E * (anchor.pose.col(3).cast<T>() - c) + c + Vec3T<T>(xi[0], xi[1], xi[2]);
  return D;
}

// Anchors with pivot 0 (the chart of world-to-camera camera_centre) and with pivots at random.
std::vector<ChartAnchor> test_anchors(std::mt19937& rng) {
  std::vector<ChartAnchor> anchors;
  for (const PoseMat& pose : testing::test_poses(rng)) {
    anchors.emplace_back(pose);
    anchors.emplace_back(pose, testing::random_vec3(rng, 20.0));
  }
  return anchors;
}

Vec6 random_xi(std::mt19937& rng, double max_angle) {
  Vec6 xi;
  xi << testing::random_vec3(rng, 2.0), testing::random_vec3(rng, max_angle / std::sqrt(3.0));
  return xi;
}

// Left perturbation ε of D(ξ + δ) relative to D(ξ): log(D(ξ + δ)·D(ξ)⁻¹), templated.
template <typename T>
Vec6T<T> left_perturbation(const PoseMatT<T>& D_new, const PoseMat& D) {
  const Mat3 R = D.leftCols<3>();
  PoseMatT<T> delta;
  delta.template leftCols<3>() = D_new.template leftCols<3>() * R.transpose().cast<T>();
  delta.col(3) = D_new.col(3) - delta.template leftCols<3>() * D.col(3).cast<T>();
  return se3_log<T>(delta);
}

TEST(Chart, AtZeroIsTheAnchorAndPoseToChartInvertsIt) {
  std::mt19937 rng(kSeed);
  for (const ChartAnchor& anchor : test_anchors(rng)) {
    EXPECT_LT(testing::relative_error(chart_to_pose(anchor, Vec6::Zero()), anchor.pose), 1e-15);
    const Vec6 xi = random_xi(rng, 2.5);
    const PoseMat D = chart_to_pose(anchor, xi);
    EXPECT_LT(testing::relative_error(D, twin_chart<double>(anchor, xi.data())), 1e-13);
    EXPECT_LT(testing::relative_error(pose_to_chart(anchor, D), xi), 1e-10);
    EXPECT_LT(pose_to_chart(anchor, anchor.pose).norm(), 1e-13);
  }
}

// The pivot is the point ω turns the camera about: D(ξ) maps the pivot where the anchor does,
// moved by ρ, and for c = t_a (world-to-camera: the world origin) the translation is t_a + ρ.
TEST(Chart, TheRotationTurnsTheCameraAboutThePivot) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 20; ++trial) {
    const PoseMat pose = testing::random_pose(rng);
    const Vec6 xi = random_xi(rng, 2.0);
    const Vec3 rho = xi.head<3>();
    // A world point p whose camera-frame image is the pivot: D(ξ) ⊕ p = c + ρ.
    const ChartAnchor anchor(pose, testing::random_vec3(rng, 10.0));
    const Mat3 R_a = pose.leftCols<3>();
    const Vec3 p = R_a.transpose() * (anchor.pivot - pose.col(3));
    const PoseMat D = chart_to_pose(anchor, xi);
    EXPECT_LT(
        testing::relative_error(Vec3(D.leftCols<3>() * p + D.col(3)), Vec3(anchor.pivot + rho)),
        1e-12);
    const ChartAnchor origin(pose, pose.col(3));
    EXPECT_LT(
        testing::relative_error(Vec3(chart_to_pose(origin, xi).col(3)), Vec3(pose.col(3) + rho)),
        1e-14);
    EXPECT_LT(testing::relative_error(chart_point(anchor, xi.data()).rho_plus_pivot,
                                      Vec3(rho + anchor.pivot)),
              1e-15);
  }
}

// (chart′): dε/dδ = [I, [ρ + c]×·J_l(ω); 0, J_l(ω)], by central differences of chart_to_pose and
// by Jet autodiff of the twin chart.
TEST(Chart, StepIsTheLeftPerturbationOfChartPrime) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 40; ++trial) {
    const ChartAnchor anchor(testing::random_pose(rng),
                             trial % 2 == 0 ? Vec3::Zero() : testing::random_vec3(rng, 10.0));
    const Vec6 xi = random_xi(rng, trial % 4 < 2 ? 1e-7 : 2.5);
    const PoseMat D = chart_to_pose(anchor, xi);
    const ChartPoint c = chart_point(anchor, xi.data());
    MatT<double, 6, 6> expected = MatT<double, 6, 6>::Zero();
    expected.topLeftCorner<3, 3>().setIdentity();
    expected.topRightCorner<3, 3>() = hat(Vec3(xi.head<3>() + anchor.pivot)) * c.J_l;
    expected.bottomRightCorner<3, 3>() = c.J_l;
    const auto chart = [&](const Vec6& d) {
      return left_perturbation<double>(chart_to_pose(anchor, Vec6(xi + d)), D);
    };
    const auto twin = [&](const auto& d) {
      using T = testing::ScalarOf<decltype(d)>;
      const Vec6T<T> x = xi.cast<T>() + d;
      return left_perturbation<T>(twin_chart<T>(anchor, x.data()), D);
    };
    EXPECT_TRUE(
        testing::matches_both_oracles(expected, chart, twin, Vec6(Vec6::Zero()), 1e-7, 1e-10))
        << "trial " << trial;
    EXPECT_LT(testing::relative_error(c.J_l, so3_left_jacobian(Vec3(xi.tail<3>()))), 1e-15);
  }
}

// ---- SE3ChartCost around non-identity anchors ---------------------------------------------

struct ChartCase {
  Convention convention;
  CameraModel camera_model;
  CameraBlock camera_block;
};

std::string chart_case_name(const ::testing::TestParamInfo<ChartCase>& info) {
  std::string name = to_string(info.param.convention) + "_" + to_string(info.param.camera_model) +
                     "_" + to_string(info.param.camera_block);
  return testing::gtest_name(name);
}

std::vector<ChartCase> chart_cases() {
  std::vector<ChartCase> cases;
  for (Convention c : kAllConventions) {
    for (CameraModel m : {CameraModel::kBal, CameraModel::kPinhole}) {
      for (CameraBlock b : {CameraBlock::kSplit, CameraBlock::kJoint}) cases.push_back({c, m, b});
    }
  }
  return cases;
}

// The cost with Jets: D(ξ) by twin_chart, then the camera model (camera_models.h / Appendix A).
struct TwinChartError {
  Vec2 observed;
  ChartAnchor anchor;
  Convention convention;
  CameraModel camera_model;

  // DynamicAutoDiffCostFunction's signature: blocks ξ, intrinsics, point.
  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const T* xi = parameters[0];
    const T* k = parameters[1];
    const T* point = parameters[2];
    const PoseMatT<T> D = twin_chart<T>(anchor, xi);
    const Mat3T<T> R = D.template leftCols<3>();
    const Vec3T<T> p(point[0], point[1], point[2]);
    const Vec3T<T> p_cam = convention == Convention::kWorldToCamera
                               ? Vec3T<T>(R * p + D.col(3))
                               : Vec3T<T>(R.transpose() * (p - D.col(3)));
    testing::camera_model_residual(camera_model, p_cam, k, observed, residuals);
    return true;
  }
};

struct ChartConfig {
  ChartAnchor anchor;
  Vec6 xi;
  std::vector<double> intrinsics;
  Vec3 p_world;
  Vec2 observed;
};

ChartConfig random_chart_config(std::mt19937& rng, const ChartCase& c, int trial) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), depth(2.0, 20.0), focal(300.0, 1500.0);
  ChartConfig config;
  // Pivot 0 on even trials, anywhere near the scene on odd ones.
  config.anchor = ChartAnchor(testing::random_pose(rng),
                              trial % 2 == 0 ? Vec3::Zero() : testing::random_vec3(rng, 10.0));
  config.xi = trial % 5 == 0 ? Vec6::Zero() : random_xi(rng, trial % 5 == 1 ? 1e-6 : 1.5);
  const PoseMat D = chart_to_pose(config.anchor, config.xi);
  const PoseMat T_cam_world = c.convention == Convention::kWorldToCamera ? D : PoseMat(inverse(D));
  const double z = depth(rng);
  const double sign_z = c.camera_model == CameraModel::kBal ? -1.0 : 1.0;
  const Vec3 p_cam(0.8 * z * u(rng), 0.8 * z * u(rng), sign_z * z);
  const Mat3 R = T_cam_world.leftCols<3>();
  config.p_world = R.transpose() * (p_cam - T_cam_world.col(3));
  if (c.camera_model == CameraModel::kBal) {
    config.intrinsics = {focal(rng), 0.3 * u(rng), 0.1 * u(rng)};
  } else {
    config.intrinsics = {focal(rng), focal(rng), 300.0 * u(rng), 300.0 * u(rng)};
  }
  config.observed = Vec2(200.0 * u(rng), 200.0 * u(rng));
  return config;
}

// Parameters in the case's layout ([ξ | k] joint, or ξ and k split) and Jacobians of the
// split shape (the joint camera Jacobian is split back into its ξ and k columns).
struct ChartEvaluation {
  bool ok = false;
  Vec2 residuals;
  std::vector<double> J_xi, J_k, J_point;
};

ChartEvaluation evaluate_chart_cost(const ceres::CostFunction& cost, const ChartCase& c,
                                    const ChartConfig& config) {
  const int K = intrinsics_size(c.camera_model);
  ChartEvaluation e;
  e.J_xi.resize(12), e.J_k.resize(2 * K), e.J_point.resize(6);
  if (c.camera_block == CameraBlock::kSplit) {
    const double* parameters[3] = {config.xi.data(), config.intrinsics.data(),
                                   config.p_world.data()};
    double* J[3] = {e.J_xi.data(), e.J_k.data(), e.J_point.data()};
    e.ok = cost.Evaluate(parameters, e.residuals.data(), J);
    return e;
  }
  std::vector<double> camera(config.xi.data(), config.xi.data() + 6);
  camera.insert(camera.end(), config.intrinsics.begin(), config.intrinsics.end());
  const double* parameters[2] = {camera.data(), config.p_world.data()};
  std::vector<double> J_camera(2 * (6 + K), std::numeric_limits<double>::quiet_NaN());
  double* J[2] = {J_camera.data(), e.J_point.data()};
  e.ok = cost.Evaluate(parameters, e.residuals.data(), J);
  for (int row = 0; row < 2; ++row) {
    for (int col = 0; col < 6; ++col) e.J_xi[row * 6 + col] = J_camera[row * (6 + K) + col];
    for (int col = 0; col < K; ++col) e.J_k[row * K + col] = J_camera[row * (6 + K) + 6 + col];
  }
  return e;
}

void expect_same_evaluation(const ChartEvaluation& a, const ChartEvaluation& b,
                            const std::string& what) {
  ASSERT_TRUE(a.ok && b.ok) << what;
  EXPECT_EQ(a.residuals, b.residuals) << what;
  EXPECT_EQ(a.J_xi, b.J_xi) << what;
  EXPECT_EQ(a.J_k, b.J_k) << what;
  EXPECT_EQ(a.J_point, b.J_point) << what;
}

class ChartCostTest : public ::testing::TestWithParam<ChartCase> {
 protected:
  std::unique_ptr<ceres::CostFunction> cost(const ChartConfig& config,
                                            const ChartPoint* cached = nullptr) const {
    const ChartCase& c = GetParam();
    return make_chart_reprojection_cost(c.convention, c.camera_model, config.observed,
                                        c.camera_block, &config.anchor, cached);
  }
};

TEST_P(ChartCostTest, PassesGradientCheckerAndMatchesTheAutodiffTwin) {
  const ChartCase& c = GetParam();
  const int K = intrinsics_size(c.camera_model);
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 40; ++trial) {
    const ChartConfig config = random_chart_config(rng, c, trial);
    // Split layout for the oracles; the joint cost is compared entry by entry below.
    const auto split = make_chart_reprojection_cost(c.convention, c.camera_model, config.observed,
                                                    CameraBlock::kSplit, &config.anchor, nullptr);
    ceres::NumericDiffOptions numeric_diff_options;
    numeric_diff_options.ridders_relative_initial_step_size = 1e-4;
    const std::vector<const ceres::Manifold*> euclidean = {nullptr, nullptr, nullptr};
    const ceres::GradientChecker checker(split.get(), &euclidean, numeric_diff_options);
    const double* parameters[3] = {config.xi.data(), config.intrinsics.data(),
                                   config.p_world.data()};
    ceres::GradientChecker::ProbeResults results;
    checker.Probe(parameters, 1e-7, &results);
    ASSERT_TRUE(results.return_value) << results.error_log;
    for (int b = 0; b < 3; ++b) {
      ASSERT_LT(
          testing::relative_error(results.local_jacobians[b], results.local_numeric_jacobians[b]),
          1e-7)
          << "block " << b << " trial " << trial;
    }
    const auto twin = std::make_unique<ceres::DynamicAutoDiffCostFunction<TwinChartError>>(
        new TwinChartError{config.observed, config.anchor, c.convention, c.camera_model});
    twin->AddParameterBlock(6);
    twin->AddParameterBlock(K);
    twin->AddParameterBlock(3);
    twin->SetNumResiduals(2);
    Vec2 twin_r;
    std::vector<double> twin_J_xi(12), twin_J_k(2 * K), twin_J_point(6);
    double* twin_J[3] = {twin_J_xi.data(), twin_J_k.data(), twin_J_point.data()};
    ASSERT_TRUE(twin->Evaluate(parameters, twin_r.data(), twin_J));
    const ChartEvaluation e = evaluate_chart_cost(*cost(config), c, config);
    ASSERT_TRUE(e.ok);
    EXPECT_LT(testing::relative_error(e.residuals, twin_r), 1e-10) << "trial " << trial;
    auto as_matrix = [](const std::vector<double>& v) {
      return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<int>(v.size()));
    };
    EXPECT_LT(testing::relative_error(as_matrix(e.J_xi), as_matrix(twin_J_xi)), 1e-10)
        << "trial " << trial;
    EXPECT_LT(testing::relative_error(as_matrix(e.J_k), as_matrix(twin_J_k)), 1e-10);
    EXPECT_LT(testing::relative_error(as_matrix(e.J_point), as_matrix(twin_J_point)), 1e-10);
  }
}

// A current ChartPoint is used as is; a stale one (computed at other coordinates) is ignored:
// either way the numbers are those of the uncached cost, bit for bit.
TEST_P(ChartCostTest, CachedAndStaleChartPointsGiveTheUncachedNumbers) {
  const ChartCase& c = GetParam();
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 20; ++trial) {
    const ChartConfig config = random_chart_config(rng, c, trial);
    const ChartEvaluation uncached = evaluate_chart_cost(*cost(config), c, config);
    const ChartPoint current = chart_point(config.anchor, config.xi.data());
    expect_same_evaluation(evaluate_chart_cost(*cost(config, &current), c, config), uncached,
                           "current");
    const Vec6 other = config.xi + Vec6::Constant(1e-3);
    const ChartPoint stale = chart_point(config.anchor, other.data());
    ASSERT_FALSE(stale.at(config.xi.data()));
    expect_same_evaluation(evaluate_chart_cost(*cost(config, &stale), c, config), uncached,
                           "stale");
  }
}

// At ξ = 0 the chart's Jacobian is se3's: the ambient Jacobian of BalSE3Cost / PinholeSE3Cost
// at vec(A) times the left SE3Manifold's PlusJacobian (10.14), i.e. (10.18) / (10.20), times
// dε/dξ = [I, [c]×; 0, I] ((chart′) at ξ = 0; the identity for pivot 0).
TEST_P(ChartCostTest, AtZeroTheJacobianIsTheSe3TangentJacobian) {
  const ChartCase& c = GetParam();
  const int K = intrinsics_size(c.camera_model);
  std::mt19937 rng(kSeed);
  const SE3Manifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    ChartConfig config = random_chart_config(rng, c, trial);
    config.xi.setZero();
    const ChartEvaluation chart = evaluate_chart_cost(*cost(config), c, config);
    ASSERT_TRUE(chart.ok);
    const auto se3 = make_reprojection_cost(Parameterization::kSE3, c.convention, c.camera_model,
                                            config.observed, CameraBlock::kSplit);
    const Vec12 pose = vec(config.anchor.pose);
    const double* parameters[3] = {pose.data(), config.intrinsics.data(), config.p_world.data()};
    Eigen::Matrix<double, 2, 12, Eigen::RowMajor> J_ambient;
    std::vector<double> J_k(2 * K), J_point(6);
    double* J[3] = {J_ambient.data(), J_k.data(), J_point.data()};
    Vec2 r;
    ASSERT_TRUE(se3->Evaluate(parameters, r.data(), J));
    Eigen::Matrix<double, 12, 6, Eigen::RowMajor> plus_jacobian;
    ASSERT_TRUE(manifold.PlusJacobian(pose.data(), plus_jacobian.data()));
    Eigen::Matrix<double, 6, 6> J_eps_xi = Eigen::Matrix<double, 6, 6>::Identity();
    J_eps_xi.topRightCorner<3, 3>() = hat(config.anchor.pivot);
    const Eigen::Matrix<double, 2, 6, Eigen::RowMajor> J_tangent =
        J_ambient * plus_jacobian * J_eps_xi;
    const Eigen::Map<const Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> J_xi(chart.J_xi.data());
    EXPECT_LT(testing::relative_error(J_xi, J_tangent), 1e-12) << "trial " << trial;
    EXPECT_LT(testing::relative_error(chart.residuals, r), 1e-12);
  }
}

// The anchor is borrowed, not copied; no anchor means the identity.
TEST(SE3ChartCost, BorrowsItsAnchorAndDefaultsToTheIdentity) {
  std::mt19937 rng(kSeed);
  const ChartAnchor anchor(testing::random_pose(rng), testing::random_vec3(rng, 1.0));
  const SE3ChartCost<Convention::kWorldToCamera> anchored(Vec2::Zero(), &anchor);
  EXPECT_EQ(&anchored.anchor(), &anchor);
  const SE3ChartCost<Convention::kCameraPose, CameraModel::kPinhole, CameraBlock::kJoint> identity(
      Vec2::Zero());
  EXPECT_EQ(identity.anchor().pose, PoseMat::Identity());
  EXPECT_EQ(identity.anchor().pivot, Vec3::Zero());
  EXPECT_EQ(identity.parameter_block_sizes(), (std::vector<int32_t>{6 + 4, 3}));
}

INSTANTIATE_TEST_SUITE_P(AllChartCosts, ChartCostTest, ::testing::ValuesIn(chart_cases()),
                         chart_case_name);

// ---- ChartCache and BaProblem ---------------------------------------------------------------

TEST(ChartCache, PrepareForEvaluationRecomputesStalePointsOnly) {
  std::mt19937 rng(kSeed);
  std::vector<ChartAnchor> anchors = {testing::random_pose(rng),
                                      {testing::random_pose(rng), testing::random_vec3(rng, 3.0)}};
  constexpr int kStride = 9;  // [ξ | f k1 k2]
  std::vector<double> blocks(2 * kStride, 0.0);
  ChartCache cache(anchors, blocks.data(), kStride);
  ASSERT_EQ(cache.num_cameras(), 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(cache.anchor(i).pose, anchors[i].pose);
    EXPECT_EQ(cache.anchor(i).pivot, anchors[i].pivot);
    EXPECT_TRUE(cache.point(i).at(blocks.data() + i * kStride));
    EXPECT_EQ(cache.chart_coordinates(i), blocks.data() + i * kStride);
  }
  const ChartPoint* second = &cache.point(1);
  const Vec6 xi = random_xi(rng, 1.0);
  std::copy(xi.data(), xi.data() + 6, blocks.begin() + kStride);
  EXPECT_FALSE(cache.point(1).at(blocks.data() + kStride));
  cache.PrepareForEvaluation(true, true);
  EXPECT_EQ(&cache.point(1), second);  // costs keep pointing at it
  EXPECT_TRUE(cache.point(1).at(blocks.data() + kStride));
  EXPECT_EQ(cache.point(1).R, chart_point(anchors[1], xi.data()).R);
  EXPECT_EQ(cache.point(1).t, chart_point(anchors[1], xi.data()).t);
  EXPECT_EQ(cache.point(0).R, anchors[0].pose.leftCols<3>());
}

BalScene perturbed_scene() {
  GeneratorOptions options;
  options.num_cameras = 6;
  options.num_points = 60;
  options.k1 = 0.02;
  options.seed = kSeed;
  return testing::perturbed(generate_scene(options), 2.0, 0.1, 0.1, kSeed);
}

// The world point each camera's chart pivots about, computed here from the scene.
Vec3 expected_pivot_world(const BalScene& scene, int camera, ChartPivot pivot) {
  const PoseMat T = testing::bal_world_to_camera_matrix(scene.cameras[camera]);
  if (pivot == ChartPivot::kWorldOrigin) return Vec3::Zero();
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (const BalObservation& o : scene.observations) {
    if (o.camera != camera) continue;
    sum += scene.points[o.point];
    ++count;
  }
  if (pivot == ChartPivot::kPointCentroid && count > 0) return sum / count;
  return PoseMat(inverse(T)).col(3);  // the camera centre
}

// The chart anchored at the starting poses reaches the se3 solution whatever its pivot: same
// cost, same cameras; its anchors are the starting poses and its pivots the chosen points.
TEST(ChartProblem, SolvesToTheSe3SolutionWithEveryPivot) {
  const BalScene scene = perturbed_scene();
  for (Convention c : kAllConventions) {
    std::vector<double> costs;
    for (const ChartPivot pivot : kAllChartPivots) {
      for (Parameterization p : {Parameterization::kSE3, Parameterization::kSE3Chart}) {
        if (p == Parameterization::kSE3 && pivot != ChartPivot::kCameraCentre) continue;
        BuildOptions build;
        build.parameterization = p;
        build.convention = c;
        build.chart_pivot = pivot;
        BaProblem problem(scene, build);
        EXPECT_EQ(problem.chart_cache() != nullptr, p == Parameterization::kSE3Chart);
        ceres::Solver::Options options =
            testing::tight_solver_options(ceres::DENSE_SCHUR, 100, 1e-14, 1e-14, 1e-14);
        problem.set_ordering(&options);
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem.problem(), &summary);
        ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
        costs.push_back(problem.cost());
        EXPECT_NEAR(summary.final_cost, costs.back(), 1e-9 * costs.back());
        if (p != Parameterization::kSE3Chart) {
          EXPECT_EQ(problem.chart_anchor(0), nullptr);
          continue;
        }
        // The chart moved away from its anchor and the cache follows the solution.
        const ChartCache& cache = *problem.chart_cache();
        for (int i = 0; i < problem.num_cameras(); ++i) {
          EXPECT_GT(Eigen::Map<const Vec6>(problem.pose_block(i)).norm(), 0.0);
          EXPECT_TRUE(cache.point(i).at(problem.pose_block(i)));
          const PoseMat T = testing::bal_world_to_camera_matrix(scene.cameras[i]);
          const ChartAnchor& anchor = *problem.chart_anchor(i);
          EXPECT_EQ(anchor.pose, c == Convention::kWorldToCamera ? T : PoseMat(inverse(T)));
          const Vec3 p_world = expected_pivot_world(scene, i, pivot);
          const Vec3 expected = c == Convention::kWorldToCamera
                                    ? Vec3(T.leftCols<3>() * p_world + T.col(3))
                                    : p_world;
          EXPECT_LT((anchor.pivot - expected).norm(), 1e-12 * (1.0 + expected.norm()))
              << to_string(pivot) << " camera " << i;
        }
        // The reported scene is the chart's poses: rebuilt from it, se3 sees the same cost.
        EXPECT_NEAR(BaProblem(problem.to_scene(), BuildOptions()).cost(), costs.back(),
                    1e-9 * costs.back());
      }
    }
    // Same minimum (the cameras themselves differ by a gauge motion: BA fixes no frame).
    for (double cost : costs) EXPECT_NEAR(cost, costs[0], 1e-9 * costs[0]) << to_string(c);
    EXPECT_LT(costs[0], 1e-3 * BaProblem(scene, BuildOptions()).cost());
  }
}

TEST(ChartPivot, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const ChartPivot pivot : kAllChartPivots)
    EXPECT_EQ(parse_chart_pivot(to_string(pivot)), pivot);
  EXPECT_EQ(std::size(kAllChartPivots), 3u);
  EXPECT_EQ(to_string(ChartPivot::kWorldOrigin), "world_origin");
  EXPECT_THROW(parse_chart_pivot("centroid"), InvalidValueError);
}

}  // namespace
}  // namespace se3ba
