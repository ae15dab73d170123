// Tests of the reprojection cost functions (costs.h): value against the BAL / pinhole reference,
// ceres::GradientChecker (manifold attached), an autodiff twin of each cost, any subset of
// Jacobians, and P_z == 0.
#include "se3ba/problems/costs.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "common/bal_camera.h"
#include "common/numeric_diff.h"
#include "common/param_names.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/projection.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/problems/builder.h"

namespace se3ba {
namespace {

using testing::kSeed;

constexpr int kTrials = 40;

struct CostCase {
  Parameterization parameterization;
  Convention convention;
  CameraModel camera_model;
  UpdateSide update;
};

void PrintTo(const CostCase& c, std::ostream* os) {
  *os << to_string(c.parameterization) << ' ' << to_string(c.convention) << ' '
      << to_string(c.camera_model) << (c.update == UpdateSide::kLeft ? " left" : " right");
}

std::string case_name(const ::testing::TestParamInfo<CostCase>& info) {
  std::string name = to_string(info.param.parameterization) + "_" +
                     to_string(info.param.convention) + "_" + to_string(info.param.camera_model) +
                     (info.param.update == UpdateSide::kLeft ? "_left" : "_right");
  return testing::gtest_name(name);
}

std::vector<CostCase> all_cases() {
  std::vector<CostCase> cases;
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      cases.push_back({p, c, CameraModel::kBal, UpdateSide::kLeft});
      if (has_update_side(p)) cases.push_back({p, c, CameraModel::kBal, UpdateSide::kRight});
      if (p == Parameterization::kSE3 || p == Parameterization::kSE3Decoupled) {
        cases.push_back({p, c, CameraModel::kPinhole, UpdateSide::kLeft});
        cases.push_back({p, c, CameraModel::kPinhole, UpdateSide::kRight});
      }
      if (p == Parameterization::kSE3Chart) {
        cases.push_back({p, c, CameraModel::kPinhole, UpdateSide::kLeft});
      }
    }
  }
  return cases;
}

// ---- the autodiff twin: the same model written once more with Jets --------------------------

template <Parameterization P, Convention C, CameraModel M>
struct Twin {
  Vec2 observed;

  template <typename T>
  bool operator()(const T* pose, const T* k, const T* point, T* residuals) const {
    Mat3T<T> R;
    Vec3T<T> t;
    if constexpr (P == Parameterization::kYPR) {
      const PoseMatT<T> m = to_matrix(PoseYPRT<T>(Eigen::Map<const PoseYPRT<T>>(pose)));
      R = m.template leftCols<3>(), t = m.col(3);
    } else if constexpr (P == Parameterization::kQuat || P == Parameterization::kQuatManifold) {
      const PoseMatT<T> m = to_matrix(PoseQuatT<T>(Eigen::Map<const PoseQuatT<T>>(pose)));
      R = m.template leftCols<3>(), t = m.col(3);
    } else if constexpr (P == Parameterization::kSE3Quat) {
      R = quat_to_rotation(QuatT<T>(pose[3], pose[4], pose[5], pose[6]));  // not normalized
      t = Vec3T<T>(pose[0], pose[1], pose[2]);
    } else if constexpr (P == Parameterization::kAngleAxisAutodiff) {
      ceres::AngleAxisToRotationMatrix(pose, R.data());
      t = Vec3T<T>(pose[3], pose[4], pose[5]);
    } else if constexpr (P == Parameterization::kSE3Chart) {
      // ξ = [ρ; ω] around the identity anchor: D = [Exp(ω) | ρ] (Ceres' rotations for Exp).
      R = testing::exp_by_quaternion(pose + 3);
      t = Vec3T<T>(pose[0], pose[1], pose[2]);
    } else {
      R = Eigen::Map<const Mat3T<T>>(pose);
      t = Vec3T<T>(pose[9], pose[10], pose[11]);
    }
    const Vec3T<T> p(point[0], point[1], point[2]);
    const Vec3T<T> p_cam =
        C == Convention::kWorldToCamera ? Vec3T<T>(R * p + t) : Vec3T<T>(R.transpose() * (p - t));
    testing::camera_model_residual(M, p_cam, k, observed, residuals);
    return true;
  }
};

constexpr int ambient(Parameterization p) {
  return p == Parameterization::kSE3 || p == Parameterization::kSE3Decoupled ? 12
         : p == Parameterization::kYPR || p == Parameterization::kAngleAxisAutodiff ||
                 p == Parameterization::kSE3Chart
             ? 6
             : 7;
}

template <Parameterization P, Convention C, CameraModel M>
std::unique_ptr<ceres::CostFunction> twin_of(const Vec2& observed) {
  constexpr int kIntrinsics = M == CameraModel::kBal ? 3 : 4;
  return std::make_unique<
      ceres::AutoDiffCostFunction<Twin<P, C, M>, 2, ambient(P), kIntrinsics, 3>>(
      new Twin<P, C, M>{observed});
}

template <Parameterization P>
std::unique_ptr<ceres::CostFunction> twin_for(const CostCase& c, const Vec2& observed) {
  const bool wc = c.convention == Convention::kWorldToCamera;
  if constexpr (P == Parameterization::kSE3 || P == Parameterization::kSE3Decoupled ||
                P == Parameterization::kSE3Chart) {
    if (c.camera_model == CameraModel::kPinhole) {
      return wc ? twin_of<P, Convention::kWorldToCamera, CameraModel::kPinhole>(observed)
                : twin_of<P, Convention::kCameraPose, CameraModel::kPinhole>(observed);
    }
  }
  return wc ? twin_of<P, Convention::kWorldToCamera, CameraModel::kBal>(observed)
            : twin_of<P, Convention::kCameraPose, CameraModel::kBal>(observed);
}

std::unique_ptr<ceres::CostFunction> make_twin(const CostCase& c, const Vec2& observed) {
  switch (c.parameterization) {
    case Parameterization::kSE3:
      return twin_for<Parameterization::kSE3>(c, observed);
    case Parameterization::kSE3Quat:
      return twin_for<Parameterization::kSE3Quat>(c, observed);
    case Parameterization::kSE3Decoupled:
      return twin_for<Parameterization::kSE3Decoupled>(c, observed);
    case Parameterization::kSE3Chart:
      return twin_for<Parameterization::kSE3Chart>(c, observed);
    case Parameterization::kQuat:
      return twin_for<Parameterization::kQuat>(c, observed);
    case Parameterization::kQuatManifold:
      return twin_for<Parameterization::kQuatManifold>(c, observed);
    case Parameterization::kYPR:
      return twin_for<Parameterization::kYPR>(c, observed);
    case Parameterization::kAngleAxisAutodiff:
      return twin_for<Parameterization::kAngleAxisAutodiff>(c, observed);
  }
  return nullptr;
}

// ---- random configurations ------------------------------------------------------------------

Mat3 axis_angle_rotation(const Vec3& axis, double angle) {
  const Vec3 w = axis.normalized() * angle;
  Mat3 R;
  ceres::AngleAxisToRotationMatrix(w.data(), R.data());
  return R;
}

// Rotations covering the special cases: generic, tiny angle, angle near π, pitch near ±90°,
// identity.
Mat3 random_rotation(std::mt19937& rng, int trial) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  switch (trial % 5) {
    case 0:
      return quat_to_rotation(testing::random_quat(rng));
    case 1:
      return axis_angle_rotation(testing::random_vec3(rng), 1e-7);
    case 2:
      return axis_angle_rotation(testing::random_vec3(rng), M_PI - 1e-6);
    case 3:
      return ypr_to_rotation(angle(rng), (trial % 2 ? 1.0 : -1.0) * (M_PI / 2 - 1e-5), angle(rng));
    default:
      return Mat3::Identity();
  }
}

struct Config {
  PoseMat T_cam_world;  // in the camera model's own frame
  Vec3 p_world;
  std::vector<double> intrinsics;
  Vec2 observed;
  std::vector<double> pose;  // the stored block
};

// The prediction computed independently of the costs: BAL through ceres' angle-axis and
// camera_models.h, pinhole through projection.h.
Vec2 reference_prediction(CameraModel model, const PoseMat& T, const Vec3& p_world,
                          const std::vector<double>& k) {
  const Vec3 p_cam = T.leftCols<3>() * p_world + T.col(3);
  if (model == CameraModel::kPinhole) {
    return project_pinhole(p_cam, PinholeIntrinsics{k[0], k[1], k[2], k[3]});
  }
  double camera[6];
  const Mat3 R = T.leftCols<3>();
  ceres::RotationMatrixToAngleAxis(R.data(), camera);
  for (int i = 0; i < 3; ++i) camera[3 + i] = T(i, 3);
  return bal_project_camera_point(bal_world_to_camera(camera, p_world), k.data());
}

Config random_config(std::mt19937& rng, const CostCase& c, int trial) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(2.0, 20.0);
  Config config;
  config.T_cam_world << random_rotation(rng, trial), testing::random_vec3(rng, 3.0);
  // A point in front of the camera, up to the image border (|q| ≈ 0.8).
  const double z = depth(rng);
  const double sign_z = c.camera_model == CameraModel::kBal ? -1.0 : 1.0;
  const Vec3 p_cam(0.8 * z * u(rng), 0.8 * z * u(rng), sign_z * z);
  const Mat3 R = config.T_cam_world.leftCols<3>();
  config.p_world = R.transpose() * (p_cam - config.T_cam_world.col(3));
  std::uniform_real_distribution<double> focal(300.0, 1500.0);
  if (c.camera_model == CameraModel::kBal) {
    config.intrinsics = {focal(rng), 0.3 * u(rng), 0.1 * u(rng)};
  } else {
    config.intrinsics = {focal(rng), focal(rng), 300.0 * u(rng), 300.0 * u(rng)};
  }
  config.observed =
      reference_prediction(c.camera_model, config.T_cam_world, config.p_world, config.intrinsics) +
      Vec2(3.0 * u(rng), 3.0 * u(rng));
  config.pose.resize(ambient(c.parameterization));
  store_world_to_camera(config.T_cam_world, c.parameterization, c.convention, config.pose.data());
  if (c.parameterization == Parameterization::kQuat) {
    // x + δ leaves the unit sphere: the cost normalizes, so any |q| > 0 is the same pose.
    const double scale = std::exp(0.7 * u(rng));
    for (int i = 3; i < 7; ++i) config.pose[i] *= scale;
  }
  return config;
}

std::string describe(const Config& config) {
  std::ostringstream os;
  os.precision(17);
  os << "T_cam_world=\n"
     << config.T_cam_world << "\np_world=" << config.p_world.transpose() << "\nintrinsics=";
  for (double k : config.intrinsics) os << k << ' ';
  os << "\nobserved=" << config.observed.transpose() << "\npose=";
  for (double v : config.pose) os << v << ' ';
  return os.str();
}

// Residuals and all Jacobians of a cost at a configuration (row-major like Ceres).
struct Evaluation {
  bool ok = false;
  Vec2 residuals;
  std::vector<std::vector<double>> jacobians;
};

Evaluation evaluate(const ceres::CostFunction& cost, const Config& config) {
  const double* parameters[3] = {config.pose.data(), config.intrinsics.data(),
                                 config.p_world.data()};
  Evaluation e;
  std::vector<double*> J(3);
  for (int b = 0; b < 3; ++b) {
    e.jacobians.emplace_back(2 * cost.parameter_block_sizes()[b],
                             std::numeric_limits<double>::quiet_NaN());
    J[b] = e.jacobians[b].data();
  }
  e.ok = cost.Evaluate(parameters, e.residuals.data(), J.data());
  return e;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

class CostTest : public ::testing::TestWithParam<CostCase> {
 protected:
  std::unique_ptr<ceres::CostFunction> cost(const Vec2& observed) const {
    const CostCase& c = GetParam();
    return make_reprojection_cost(c.parameterization, c.convention, c.camera_model, observed);
  }
};

TEST_P(CostTest, BlockSizesMatchParameterization) {
  const CostCase& c = GetParam();
  const auto f = cost(Vec2::Zero());
  ASSERT_EQ(f->num_residuals(), 2);
  ASSERT_EQ(f->parameter_block_sizes().size(), 3u);
  EXPECT_EQ(f->parameter_block_sizes()[0], pose_ambient_size(c.parameterization));
  EXPECT_EQ(f->parameter_block_sizes()[1], intrinsics_size(c.camera_model));
  EXPECT_EQ(f->parameter_block_sizes()[2], 3);
}

TEST_P(CostTest, ResidualIsPredictedMinusObservedOfTheReferenceModel) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const Config config = random_config(rng, GetParam(), trial);
    const auto f = cost(config.observed);
    const Evaluation e = evaluate(*f, config);
    ASSERT_TRUE(e.ok) << describe(config);
    const Vec2 expected = reference_prediction(GetParam().camera_model, config.T_cam_world,
                                               config.p_world, config.intrinsics) -
                          config.observed;
    ASSERT_LT(testing::relative_error(e.residuals, expected), 1e-9)
        << "trial " << trial << " seed " << kSeed << "\n"
        << describe(config) << "\nresidual=" << e.residuals.transpose()
        << " expected=" << expected.transpose();
  }
}

TEST_P(CostTest, PassesGradientCheckerWithManifold) {
  const CostCase& c = GetParam();
  const std::unique_ptr<ceres::Manifold> manifold =
      make_pose_manifold(c.parameterization, c.update);
  const std::vector<const ceres::Manifold*> manifolds = {manifold.get(), nullptr, nullptr};
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const Config config = random_config(rng, c, trial);
    const auto f = cost(config.observed);
    ceres::NumericDiffOptions numeric_diff_options;
    // Ridders' first step is 2^5 × this × |x|: the default 1e-2 reaches ~1 rad, far enough to
    // swing the point towards P_z = 0 and derail the extrapolation.
    numeric_diff_options.ridders_relative_initial_step_size = 1e-4;
    const ceres::GradientChecker checker(f.get(), &manifolds, numeric_diff_options);
    const double* parameters[3] = {config.pose.data(), config.intrinsics.data(),
                                   config.p_world.data()};
    ceres::GradientChecker::ProbeResults results;
    checker.Probe(parameters, 1e-7, &results);
    ASSERT_TRUE(results.return_value) << describe(config) << "\n" << results.error_log;
    // Probe's own verdict is element-wise relative, which near-zero entries (1e-5 next to 1e3,
    // or 1e-15 from rounding) cannot pass; judge each tangent block relative to its size.
    for (int b = 0; b < 3; ++b) {
      const Eigen::MatrixXd& user = results.local_jacobians[b];
      const Eigen::MatrixXd& numeric = results.local_numeric_jacobians[b];
      ASSERT_LT(testing::relative_error(user, numeric), 1e-7)
          << "block " << b << " trial " << trial << " seed " << kSeed << "\n"
          << describe(config) << "\n"
          << results.error_log;
    }
    ASSERT_EQ(results.local_jacobians[0].cols(), pose_tangent_size(c.parameterization));
  }
}

TEST_P(CostTest, AgreesWithAutodiffTwin) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const Config config = random_config(rng, GetParam(), trial);
    const Evaluation analytic = evaluate(*cost(config.observed), config);
    const Evaluation twin = evaluate(*make_twin(GetParam(), config.observed), config);
    ASSERT_TRUE(analytic.ok && twin.ok) << describe(config);
    ASSERT_LT(testing::relative_error(analytic.residuals, twin.residuals), 1e-10)
        << describe(config);
    for (int b = 0; b < 3; ++b) {
      double worst = 0.0;
      for (size_t i = 0; i < twin.jacobians[b].size(); ++i) {
        worst = std::max(worst, std::abs(analytic.jacobians[b][i] - twin.jacobians[b][i]));
      }
      ASSERT_LT(worst / std::max(1.0, max_abs(twin.jacobians[b])), 1e-10)
          << "block " << b << " trial " << trial << " seed " << kSeed << "\n"
          << describe(config);
    }
  }
}

TEST_P(CostTest, AnySubsetOfJacobiansGivesTheSameValues) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 10; ++trial) {
    const Config config = random_config(rng, GetParam(), trial);
    const auto f = cost(config.observed);
    const Evaluation full = evaluate(*f, config);
    ASSERT_TRUE(full.ok);
    const double* parameters[3] = {config.pose.data(), config.intrinsics.data(),
                                   config.p_world.data()};
    {
      Vec2 r;
      ASSERT_TRUE(f->Evaluate(parameters, r.data(), nullptr));
      ASSERT_LE((r - full.residuals).norm(), 1e-12 * std::max(1.0, full.residuals.norm()));
    }
    for (int mask = 0; mask < 8; ++mask) {
      Evaluation part = full;
      std::vector<double*> J(3, nullptr);
      for (int b = 0; b < 3; ++b) {
        std::fill(part.jacobians[b].begin(), part.jacobians[b].end(),
                  std::numeric_limits<double>::quiet_NaN());
        if (mask & (1 << b)) J[b] = part.jacobians[b].data();
      }
      Vec2 r;
      ASSERT_TRUE(f->Evaluate(parameters, r.data(), J.data()));
      // Autodiff evaluates the residual-only case in plain doubles: same value up to rounding.
      ASSERT_LE((r - full.residuals).norm(), 1e-12 * std::max(1.0, full.residuals.norm()))
          << "mask " << mask;
      for (int b = 0; b < 3; ++b) {
        if (mask & (1 << b)) {
          ASSERT_EQ(part.jacobians[b], full.jacobians[b]) << "mask " << mask;
        }
      }
    }
  }
}

// The joint layout [pose | intrinsics] is the split layout's numbers side by side: residuals and
// every Jacobian entry, for every subset of requested Jacobians (the split cost is the oracle,
// itself checked against the twin and the gradient checker above).
TEST_P(CostTest, JointCameraBlockIsTheSplitJacobianSideBySide) {
  const CostCase& c = GetParam();
  const int P = pose_ambient_size(c.parameterization), K = intrinsics_size(c.camera_model);
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 10; ++trial) {
    const Config config = random_config(rng, c, trial);
    const Evaluation split = evaluate(*cost(config.observed), config);
    ASSERT_TRUE(split.ok);
    const auto joint = make_reprojection_cost(c.parameterization, c.convention, c.camera_model,
                                              config.observed, CameraBlock::kJoint);
    ASSERT_EQ(joint->parameter_block_sizes(), (std::vector<int32_t>{P + K, 3}));
    std::vector<double> camera = config.pose;
    camera.insert(camera.end(), config.intrinsics.begin(), config.intrinsics.end());
    const double* parameters[2] = {camera.data(), config.p_world.data()};
    for (int mask = 0; mask < 4; ++mask) {
      std::vector<double> J_camera(2 * (P + K), std::numeric_limits<double>::quiet_NaN());
      std::vector<double> J_point(6, std::numeric_limits<double>::quiet_NaN());
      double* J[2] = {(mask & 1) ? J_camera.data() : nullptr,
                      (mask & 2) ? J_point.data() : nullptr};
      Vec2 r;
      ASSERT_TRUE(joint->Evaluate(parameters, r.data(), mask == 0 ? nullptr : J));
      ASSERT_LE((r - split.residuals).norm(), 1e-12 * std::max(1.0, split.residuals.norm()))
          << "mask " << mask;
      for (int row = 0; row < 2 && (mask & 1); ++row) {
        for (int col = 0; col < P; ++col) {
          ASSERT_EQ(J_camera[row * (P + K) + col], split.jacobians[0][row * P + col])
              << "pose (" << row << ", " << col << ") trial " << trial;
        }
        for (int col = 0; col < K; ++col) {
          ASSERT_EQ(J_camera[row * (P + K) + P + col], split.jacobians[1][row * K + col])
              << "intrinsics (" << row << ", " << col << ") trial " << trial;
        }
      }
      if (mask & 2) {
        ASSERT_EQ(J_point, split.jacobians[2]) << "trial " << trial;
      }
    }
  }
}

// The joint cost with make_camera_manifold passes ceres::GradientChecker in the tangent space of
// the camera block (pose tangent + intrinsics, or pose tangent alone with fix_intrinsics).
TEST_P(CostTest, JointCameraBlockPassesGradientCheckerWithCameraManifold) {
  const CostCase& c = GetParam();
  const int K = intrinsics_size(c.camera_model);
  for (bool fix_intrinsics : {false, true}) {
    const std::unique_ptr<ceres::Manifold> manifold =
        make_camera_manifold(c.parameterization, c.update, c.camera_model, fix_intrinsics);
    const std::vector<const ceres::Manifold*> manifolds = {manifold.get(), nullptr};
    std::mt19937 rng(kSeed);
    for (int trial = 0; trial < 10; ++trial) {
      const Config config = random_config(rng, c, trial);
      const auto f = make_reprojection_cost(c.parameterization, c.convention, c.camera_model,
                                            config.observed, CameraBlock::kJoint);
      ceres::NumericDiffOptions numeric_diff_options;
      numeric_diff_options.ridders_relative_initial_step_size = 1e-4;
      const ceres::GradientChecker checker(f.get(), &manifolds, numeric_diff_options);
      std::vector<double> camera = config.pose;
      camera.insert(camera.end(), config.intrinsics.begin(), config.intrinsics.end());
      const double* parameters[2] = {camera.data(), config.p_world.data()};
      ceres::GradientChecker::ProbeResults results;
      checker.Probe(parameters, 1e-7, &results);
      ASSERT_TRUE(results.return_value) << describe(config) << "\n" << results.error_log;
      const int tangent = pose_tangent_size(c.parameterization) + (fix_intrinsics ? 0 : K);
      ASSERT_EQ(results.local_jacobians[0].cols(), tangent);
      for (int b = 0; b < 2; ++b) {
        ASSERT_LT(
            testing::relative_error(results.local_jacobians[b], results.local_numeric_jacobians[b]),
            1e-7)
            << "block " << b << " fix_intrinsics " << fix_intrinsics << " trial " << trial << "\n"
            << describe(config);
      }
    }
  }
}

TEST_P(CostTest, PointInTheCameraPlaneFailsToEvaluate) {
  const CostCase& c = GetParam();
  Config config;
  config.T_cam_world = PoseMat::Identity();
  config.p_world = Vec3(1.0, 2.0, 0.0);  // P_z == 0 exactly
  config.intrinsics = c.camera_model == CameraModel::kBal ? std::vector<double>{500, 0.1, 0.01}
                                                          : std::vector<double>{500, 510, 3, 4};
  config.pose.resize(ambient(c.parameterization));
  store_world_to_camera(config.T_cam_world, c.parameterization, c.convention, config.pose.data());
  const auto f = cost(Vec2::Zero());
  const double* parameters[3] = {config.pose.data(), config.intrinsics.data(),
                                 config.p_world.data()};
  Vec2 r;
  EXPECT_FALSE(f->Evaluate(parameters, r.data(), nullptr));
  EXPECT_FALSE(evaluate(*f, config).ok);
  std::vector<double> camera = config.pose;
  camera.insert(camera.end(), config.intrinsics.begin(), config.intrinsics.end());
  const double* joint_parameters[2] = {camera.data(), config.p_world.data()};
  const auto joint = make_reprojection_cost(c.parameterization, c.convention, c.camera_model,
                                            Vec2::Zero(), CameraBlock::kJoint);
  EXPECT_FALSE(joint->Evaluate(joint_parameters, r.data(), nullptr));
}

INSTANTIATE_TEST_SUITE_P(AllCosts, CostTest, ::testing::ValuesIn(all_cases()), case_name);

// Every parameterization composes with every camera model (descriptor cost factory × camera
// model concept): each builds, with the block sizes of the two.
TEST(MakeReprojectionCost, EveryParameterizationWithEveryCameraModel) {
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      for (const CameraModelInfo& model : camera_model_infos()) {
        for (CameraBlock b : {CameraBlock::kSplit, CameraBlock::kJoint}) {
          const auto cost = make_reprojection_cost(p, c, model.model, Vec2::Zero(), b);
          ASSERT_NE(cost, nullptr);
          const std::vector<int32_t> expected =
              b == CameraBlock::kSplit
                  ? std::vector<int32_t>{pose_ambient_size(p), model.num_params, 3}
                  : std::vector<int32_t>{pose_ambient_size(p) + model.num_params, 3};
          EXPECT_EQ(cost->parameter_block_sizes(), expected)
              << to_string(p) << " " << model.name << " " << to_string(b);
          EXPECT_EQ(cost->num_residuals(), 2);
        }
      }
    }
  }
}

TEST(BalAngleAxisError, WorldToCameraIsCeresBundleAdjusterModel) {
  // SnavelyReprojectionError of Ceres' examples, written out: P = R(aa)·X + t, p = −P/P_z,
  // r = 1 + k1·|p|² + k2·|p|⁴, predicted = f·r·p.
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < kTrials; ++trial) {
    const Vec3 aa = testing::random_vec3(rng, 2.0), t = testing::random_vec3(rng, 2.0);
    const Vec3 X = testing::random_vec3(rng, 5.0) + Vec3(0, 0, -12);
    const double camera[6] = {aa[0], aa[1], aa[2], t[0], t[1], t[2]};
    const double k[3] = {700 + 100 * u(rng), 0.1 * u(rng), 0.01 * u(rng)};
    double P[3];
    ceres::AngleAxisRotatePoint(camera, X.data(), P);
    for (int i = 0; i < 3; ++i) P[i] += camera[3 + i];
    const double px = -P[0] / P[2], py = -P[1] / P[2];
    const double r2 = px * px + py * py;
    const double distortion = 1.0 + r2 * (k[1] + k[2] * r2);
    const Vec2 observed(3 * u(rng), 3 * u(rng));
    const Vec2 expected(k[0] * distortion * px - observed[0], k[0] * distortion * py - observed[1]);
    const BalAngleAxisError<Convention::kWorldToCamera> error(observed);
    Vec2 r;
    ASSERT_TRUE(error(camera, k, X.data(), r.data()));
    ASSERT_LT(testing::relative_error(r, expected), 1e-12);
    // The joint block is Ceres' bundle_adjuster camera [aa, t, f, k1, k2].
    const double camera9[9] = {aa[0], aa[1], aa[2], t[0], t[1], t[2], k[0], k[1], k[2]};
    const BalAngleAxisError<Convention::kWorldToCamera, CameraBlock::kJoint> joint(observed);
    Vec2 r_joint;
    ASSERT_TRUE(joint(camera9, X.data(), r_joint.data()));
    ASSERT_LT(testing::relative_error(r_joint, expected), 1e-12);
  }
}

}  // namespace
}  // namespace se3ba
