// Tests of the camera models (camera_models.h): for every model, the analytic project() against
// the templated one, its Jacobians against central differences and Jet autodiff, the row stride
// of J_uv_params, P_z == 0; the COLMAP models against COLMAP's formulas written out here, BAL
// against bal_project_camera_point, the distortion-free models against the pinhole; the runtime
// table, the COLMAP id/name look-ups, check_camera_params and visit_camera_model.
#include "se3ba/problems/camera_models.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/colmap_formulas.h"
#include "common/numeric_diff.h"
#include "se3ba/core/errors.h"

namespace se3ba {
namespace {

using testing::kSeed;
using testing::relative_error;
using testing::ScalarOf;

constexpr int kTrials = 200;

template <class M>
using Params = Vec<M::kNumParams>;
template <class M>
using ParamsJacobian = Eigen::Matrix<double, 2, M::kNumParams, Eigen::RowMajor>;

// Focal lengths in [200, 2000] px, principal point in [100, 1000] px, distortion in
// [−distortion, distortion] (0.5: far more than any real lens).
template <class M>
Params<M> random_params(std::mt19937& rng, double distortion) {
  std::uniform_real_distribution<double> f(200.0, 2000.0), c(100.0, 1000.0);
  std::uniform_real_distribution<double> d(-distortion, distortion);
  Params<M> k;
  for (int i : M::kFocal) k[i] = f(rng);
  for (int i : M::kPrincipalPoint) k[i] = c(rng);
  for (int i : M::kExtra) k[i] = d(rng);
  // FULL_OPENCV's denominator 1 + k4·r² + k5·r⁴ + k6·r⁶ stays ≥ 1 (a pole is no real lens).
  if constexpr (M::kModel == CameraModel::kFullOpenCV) {
    for (int i : {9, 10, 11}) k[i] = std::abs(k[i]);
  }
  return k;
}

// A point in front of the camera (BAL looks down −z) at depth [0.5, 20] whose normalized
// coordinates lie in [−0.9, 0.9]²; three in four on the border of that square (edges, corners).
template <class M>
Vec3 random_point(std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> q(-0.9, 0.9), depth(0.5, 20.0);
  double u = q(rng), v = q(rng);
  if (i % 4 == 1 || i % 4 == 3) u = std::copysign(0.9, u);
  if (i % 4 == 2 || i % 4 == 3) v = std::copysign(0.9, v);
  const double z = depth(rng);
  const double sign_z = M::kModel == CameraModel::kBal ? -1.0 : 1.0;
  return Vec3(u * z, v * z, sign_z * z);
}

// The templated project of x = [p_cam; params], for doubles and Jets.
template <class M>
struct TemplatedUv {
  template <typename V>
  Vec2T<ScalarOf<V>> operator()(const V& x) const {
    using T = ScalarOf<V>;
    const Vec3T<T> p_cam = x.template head<3>();
    const VecT<T, M::kNumParams> params = x.template tail<M::kNumParams>();
    Vec2T<T> uv;
    EXPECT_TRUE(M::project(p_cam, params.data(), &uv));
    return uv;
  }
};

template <class M>
struct Analytic {
  bool ok;
  Vec2 uv;
  Mat<2, 3> J_uv_pcam;
  ParamsJacobian<M> J_uv_params;
};

template <class M>
Analytic<M> analytic(const Vec3& p_cam, const Params<M>& params) {
  Analytic<M> a;
  a.ok = M::project(p_cam, params.data(), &a.uv, &a.J_uv_pcam, a.J_uv_params.data());
  return a;
}

template <class M>
Vec<3 + M::kNumParams> stacked(const Vec3& p_cam, const Params<M>& params) {
  Vec<3 + M::kNumParams> x;
  x << p_cam, params;
  return x;
}

template <class M>
class CameraModelTest : public ::testing::Test {};

using Models = ::testing::Types<BalCameraModel, PinholeCameraModel, SimplePinholeCameraModel,
                                SimpleRadialCameraModel, RadialCameraModel, OpenCVCameraModel,
                                OpenCVFisheyeCameraModel, FullOpenCVCameraModel>;

class ModelNames {
 public:
  template <class M>
  static std::string GetName(int) {
    return M::kName;
  }
};

TYPED_TEST_SUITE(CameraModelTest, Models, ModelNames);

TYPED_TEST(CameraModelTest, AnalyticUvMatchesTemplatedWithAnyJacobianSubset) {
  using M = TypeParam;
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, i % 2 == 0 ? 0.05 : 0.5);
    const Analytic<M> a = analytic<M>(p, k);
    ASSERT_TRUE(a.ok);
    const Vec2 uv = TemplatedUv<M>{}(stacked<M>(p, k));
    ASSERT_LT(relative_error(a.uv, uv), 1e-14) << "p " << p.transpose() << " k " << k.transpose();

    Vec2 uv_none, uv_pcam, uv_params;
    Mat<2, 3> J_uv_pcam;
    ParamsJacobian<M> J_uv_params;
    ASSERT_TRUE(M::project(p, k.data(), &uv_none, nullptr, nullptr));
    ASSERT_TRUE(M::project(p, k.data(), &uv_pcam, &J_uv_pcam, nullptr));
    ASSERT_TRUE(M::project(p, k.data(), &uv_params, nullptr, J_uv_params.data()));
    ASSERT_EQ(uv_none, a.uv);
    ASSERT_EQ(uv_pcam, a.uv);
    ASSERT_EQ(uv_params, a.uv);
    ASSERT_EQ(J_uv_pcam, a.J_uv_pcam);
    ASSERT_EQ(J_uv_params, a.J_uv_params);
  }
}

TYPED_TEST(CameraModelTest, JacobiansMatchCentralDifferencesAndJetAutodiff) {
  using M = TypeParam;
  constexpr int kN = M::kNumParams;
  std::mt19937 rng(kSeed + 1);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, i % 2 == 0 ? 0.05 : 0.5);
    const Analytic<M> a = analytic<M>(p, k);
    ASSERT_TRUE(a.ok);
    const Vec<3 + kN> x = stacked<M>(p, k);
    const Eigen::Matrix<double, 2, 3 + kN> J_numeric =
        testing::central_diff<2, 3 + kN>(TemplatedUv<M>{}, x);
    const Eigen::Matrix<double, 2, 3 + kN> J_jet =
        testing::jet_jacobian<2, 3 + kN>(TemplatedUv<M>{}, x);
    const std::string where = "p " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
                              std::to_string(p.z()) + ", trial " + std::to_string(i);
    ASSERT_LT(relative_error(a.J_uv_pcam, J_numeric.template leftCols<3>()), 1e-6) << where;
    ASSERT_LT(relative_error(a.J_uv_params, J_numeric.template rightCols<kN>()), 1e-6) << where;
    ASSERT_LT(relative_error(a.J_uv_pcam, J_jet.template leftCols<3>()), 1e-12) << where;
    ASSERT_LT(relative_error(a.J_uv_params, J_jet.template rightCols<kN>()), 1e-12) << where;
  }
}

TYPED_TEST(CameraModelTest, RowStrideWritesOnlyTheModelsColumns) {
  using M = TypeParam;
  constexpr int kN = M::kNumParams;
  constexpr int kStride = kN + 5;
  constexpr double kSentinel = 12345.678;
  std::mt19937 rng(kSeed + 2);
  for (int i = 0; i < 20; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, 0.5);
    const Analytic<M> a = analytic<M>(p, k);
    Eigen::Matrix<double, 2, kStride, Eigen::RowMajor> buffer;
    buffer.setConstant(kSentinel);
    Vec2 uv;
    Mat<2, 3> J_uv_pcam;
    ASSERT_TRUE(M::template project<kStride>(p, k.data(), &uv, &J_uv_pcam, buffer.data()));
    ASSERT_EQ(uv, a.uv);
    ASSERT_EQ(J_uv_pcam, a.J_uv_pcam);
    ASSERT_EQ(ParamsJacobian<M>(buffer.template leftCols<kN>()), a.J_uv_params);
    ASSERT_TRUE((buffer.template rightCols<kStride - kN>().array() == kSentinel).all());
  }
}

TYPED_TEST(CameraModelTest, PointOnTheFocalPlaneIsRejectedAndNothingWritten) {
  using M = TypeParam;
  std::mt19937 rng(kSeed + 3);
  const Params<M> k = random_params<M>(rng, 0.1);
  for (const Vec3& p : {Vec3(1.0, 2.0, 0.0), Vec3(-3.0, 0.5, -0.0), Vec3(0.0, 0.0, 0.0)}) {
    const Vec2 untouched(-7.0, 9.0);
    Vec2 uv = untouched;
    Mat<2, 3> J_uv_pcam = Mat<2, 3>::Constant(5.0);
    ParamsJacobian<M> J_uv_params = ParamsJacobian<M>::Constant(5.0);
    EXPECT_FALSE(M::project(p, k.data(), &uv, &J_uv_pcam, J_uv_params.data()));
    EXPECT_EQ(uv, untouched);
    EXPECT_TRUE((J_uv_pcam.array() == 5.0).all());
    EXPECT_TRUE((J_uv_params.array() == 5.0).all());
    EXPECT_FALSE(M::project(p, k.data(), &uv));
    EXPECT_EQ(uv, untouched);
    using Jet = ceres::Jet<double, 3>;
    const Vec3T<Jet> p_jet(Jet(p.x(), 0), Jet(p.y(), 1), Jet(p.z(), 2));
    VecT<Jet, M::kNumParams> k_jet = k.template cast<Jet>();
    Vec2T<Jet> uv_jet;
    EXPECT_FALSE(M::project(p_jet, k_jet.data(), &uv_jet));
  }
}

TYPED_TEST(CameraModelTest, RuntimeTableHoldsTheStructsFacts) {
  using M = TypeParam;
  const CameraModelInfo& info = camera_model_info(M::kModel);
  EXPECT_EQ(info.model, M::kModel);
  EXPECT_STREQ(info.name, M::kName);
  EXPECT_EQ(info.colmap_id, M::kColmapId);
  if (M::kColmapName == nullptr) {
    EXPECT_EQ(info.colmap_name, nullptr);
  } else {
    EXPECT_STREQ(info.colmap_name, M::kColmapName);
  }
  EXPECT_EQ(info.num_params, M::kNumParams);
  ASSERT_EQ(info.param_names.size(), M::kParamNames.size());
  for (int i = 0; i < M::kNumParams; ++i) EXPECT_EQ(info.param_names[i], M::kParamNames[i]);
  EXPECT_EQ(info.focal, std::vector<int>(M::kFocal.begin(), M::kFocal.end()));
  EXPECT_EQ(info.principal_point,
            std::vector<int>(M::kPrincipalPoint.begin(), M::kPrincipalPoint.end()));
  EXPECT_EQ(info.extra, std::vector<int>(M::kExtra.begin(), M::kExtra.end()));
  // Focal, principal point and extra partition [0, kNumParams), each group ascending.
  std::vector<int> all(info.focal);
  all.insert(all.end(), info.principal_point.begin(), info.principal_point.end());
  all.insert(all.end(), info.extra.begin(), info.extra.end());
  std::vector<int> expected(M::kNumParams);
  for (int i = 0; i < M::kNumParams; ++i) expected[i] = i;
  std::vector<int> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, expected);
  EXPECT_TRUE(std::is_sorted(info.focal.begin(), info.focal.end()));
  EXPECT_TRUE(std::is_sorted(info.extra.begin(), info.extra.end()));
  EXPECT_TRUE(M::kColmapId < 0 || info.principal_point.size() == 2);
  EXPECT_EQ(M::kColmapId < 0, M::kColmapName == nullptr);
}

TYPED_TEST(CameraModelTest, VisitCallsTheModelsStruct) {
  using M = TypeParam;
  const bool same =
      visit_camera_model(M::kModel, [](auto m) { return std::is_same_v<decltype(m), M>; });
  EXPECT_TRUE(same);
  EXPECT_STREQ(visit_camera_model(M::kModel, [](auto m) { return decltype(m)::kName; }), M::kName);
  static_assert(
      std::is_same_v<std::tuple_element_t<static_cast<int>(M::kModel), CameraModelTypes>, M>);
}

// ---- COLMAP's formulas, written out as COLMAP's camera_models.h does -------------------------

// COLMAP's CamToImg of p_cam (common/colmap_formulas.h).
Vec2 colmap_cam_to_img(int colmap_id, const std::vector<double>& params, const Vec3& p_cam) {
  Vec2 uv;
  testing::colmap_cam_to_img(colmap_id, params.data(), p_cam.data(), uv.data());
  return uv;
}

template <class M>
void expect_matches_colmap(std::mt19937& rng) {
  static_assert(M::kColmapId >= 0);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, i % 2 == 0 ? 0.05 : 0.5);
    const Vec2 expected = colmap_cam_to_img(M::kColmapId, {k.data(), k.data() + k.size()}, p);
    const Analytic<M> a = analytic<M>(p, k);
    Vec2 uv;
    ASSERT_TRUE(M::project(p, k.data(), &uv));
    ASSERT_LT(relative_error(a.uv, expected), 1e-14) << M::kName << " p " << p.transpose();
    ASSERT_LT(relative_error(uv, expected), 1e-14) << M::kName << " p " << p.transpose();
  }
}

TEST(ColmapCameraModels, MatchColmapsCamToImg) {
  std::mt19937 rng(kSeed + 4);
  expect_matches_colmap<SimplePinholeCameraModel>(rng);
  expect_matches_colmap<PinholeCameraModel>(rng);
  expect_matches_colmap<SimpleRadialCameraModel>(rng);
  expect_matches_colmap<RadialCameraModel>(rng);
  expect_matches_colmap<OpenCVCameraModel>(rng);
  expect_matches_colmap<OpenCVFisheyeCameraModel>(rng);
  expect_matches_colmap<FullOpenCVCameraModel>(rng);
}

// A hand-computed OPENCV point: u = 0.2, v = −0.1, r² = 0.05, k1 = 0.1, k2 = 0.01, p1 = 0.001,
// p2 = 0.002: radial = 0.005025, du = 0.001005 − 0.00004 + 0.00026 = 0.001225,
// dv = −0.0005025 − 0.00008 + 0.00007 = −0.0005125.
TEST(ColmapCameraModels, OpenCVMatchesAHandComputedPoint) {
  const double k[8] = {500.0, 600.0, 320.0, 240.0, 0.1, 0.01, 0.001, 0.002};
  Vec2 uv;
  ASSERT_TRUE(OpenCVCameraModel::project(Vec3(0.4, -0.2, 2.0), k, &uv, nullptr, nullptr));
  EXPECT_NEAR(uv.x(), 500.0 * (0.2 + 0.001225) + 320.0, 1e-10);
  EXPECT_NEAR(uv.y(), 600.0 * (-0.1 - 0.0005125) + 240.0, 1e-10);
}

// A hand-computed OPENCV_FISHEYE point: u = 0.3, v = 0.4, r = 0.5, θ = atan(0.5) = 0.4636476090,
// θ² = 0.2149691, with k1 = 0.1, k2..k4 = 0: θ_d = θ·(1 + 0.02149691) = 0.4736146, s = θ_d / r =
// 0.9472292, so (u, v)·s = (0.2841688, 0.3788917).
TEST(ColmapCameraModels, OpenCVFisheyeMatchesAHandComputedPoint) {
  const double k[8] = {400.0, 410.0, 320.0, 240.0, 0.1, 0.0, 0.0, 0.0};
  Vec2 uv;
  ASSERT_TRUE(OpenCVFisheyeCameraModel::project(Vec3(0.6, 0.8, 2.0), k, &uv, nullptr, nullptr));
  EXPECT_NEAR(uv.x(), 400.0 * 0.2841688 + 320.0, 1e-4);
  EXPECT_NEAR(uv.y(), 410.0 * 0.3788917 + 240.0, 1e-4);
}

// On the optical axis (r ≤ ε, COLMAP's branch) OPENCV_FISHEYE is the pinhole: uv = (cx, cy),
// J_uv_q = diag(fx, fy), no distortion column; just off it (r = 1e-9) the analytic Jacobians stay
// those of the Jet twin, and continuous with the axis.
TEST(ColmapCameraModels, OpenCVFisheyeOnAndNearTheOpticalAxis) {
  using M = OpenCVFisheyeCameraModel;
  const Params<M> k =
      (Params<M>() << 400.0, 410.0, 320.0, 240.0, 0.1, -0.02, 0.003, -4e-4).finished();
  const Analytic<M> on = analytic<M>(Vec3(0.0, 0.0, 2.0), k);
  ASSERT_TRUE(on.ok);
  EXPECT_EQ(on.uv, Vec2(320.0, 240.0));
  Mat<2, 3> J_pinhole;
  J_pinhole << 200.0, 0.0, 0.0, 0.0, 205.0, 0.0;
  EXPECT_LT(relative_error(on.J_uv_pcam, J_pinhole), 1e-15);
  EXPECT_TRUE(on.J_uv_params.template rightCols<4>().isZero(0.0));
  for (const Vec3& p : {Vec3(2e-9, -1e-9, 2.0), Vec3(1e-5, 3e-5, 1.5)}) {
    const Analytic<M> a = analytic<M>(p, k);
    ASSERT_TRUE(a.ok);
    const Vec<3 + 8> x = stacked<M>(p, k);
    const Eigen::Matrix<double, 2, 11> J_jet = testing::jet_jacobian<2, 11>(TemplatedUv<M>{}, x);
    EXPECT_LT(relative_error(a.J_uv_pcam, J_jet.leftCols<3>()), 1e-12) << p.transpose();
    EXPECT_LT(relative_error(a.J_uv_params, J_jet.rightCols<8>()), 1e-12) << p.transpose();
    EXPECT_LT(relative_error(a.J_uv_pcam, on.J_uv_pcam * (2.0 / p.z())), 1e-4) << p.transpose();
  }
}

// A hand-computed FULL_OPENCV point: u = 0.2, v = −0.1, r² = 0.05, k1 = 0.1, k4 = 0.2, the rest 0:
// ρ = (1 + 0.005) / (1 + 0.01) = 0.995049505, so (u, v)·ρ = (0.199009901, −0.0995049505).
TEST(ColmapCameraModels, FullOpenCVMatchesAHandComputedPoint) {
  const double k[12] = {500.0, 600.0, 320.0, 240.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0};
  Vec2 uv;
  ASSERT_TRUE(FullOpenCVCameraModel::project(Vec3(0.4, -0.2, 2.0), k, &uv, nullptr, nullptr));
  EXPECT_NEAR(uv.x(), 500.0 * 0.199009901 + 320.0, 1e-6);
  EXPECT_NEAR(uv.y(), 600.0 * -0.0995049505 + 240.0, 1e-6);
}

// FULL_OPENCV with k3..k6 = 0 is OPENCV: same uv, J_uv_pcam and the shared parameters' columns.
TEST(ColmapCameraModels, FullOpenCVWithoutItsRationalTermsIsOpenCV) {
  std::mt19937 rng(kSeed + 7);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<OpenCVCameraModel>(rng, i);
    const Params<OpenCVCameraModel> k = random_params<OpenCVCameraModel>(rng, 0.5);
    Params<FullOpenCVCameraModel> full = Params<FullOpenCVCameraModel>::Zero();
    full.head<8>() = k;
    const Analytic<OpenCVCameraModel> a = analytic<OpenCVCameraModel>(p, k);
    const Analytic<FullOpenCVCameraModel> b = analytic<FullOpenCVCameraModel>(p, full);
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_LT(relative_error(a.uv, b.uv), 1e-14);
    ASSERT_LT(relative_error(a.J_uv_pcam, b.J_uv_pcam), 1e-13);
    ASSERT_LT(relative_error(a.J_uv_params, b.J_uv_params.leftCols<8>()), 1e-13);
  }
}

// ---- BAL and the distortion-free models ------------------------------------------------------

TEST(BalCameraModel, TemplatedIsBalProjectCameraPointBitForBitAndAnalyticAgrees) {
  std::mt19937 rng(kSeed + 5);
  using Jet = ceres::Jet<double, 6>;
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<BalCameraModel>(rng, i);
    const Params<BalCameraModel> k = random_params<BalCameraModel>(rng, 0.5);
    Vec2 uv;
    ASSERT_TRUE(BalCameraModel::project(p, k.data(), &uv));
    const Vec2 reference = bal_project_camera_point(p, k.data());
    ASSERT_EQ(uv, reference);
    Vec2 uv_analytic;
    ASSERT_TRUE(BalCameraModel::project(p, k.data(), &uv_analytic, nullptr, nullptr));
    ASSERT_LT(relative_error(uv_analytic, reference), 1e-14);  // 1/P_z·x vs x/P_z

    Vec3T<Jet> p_jet;
    Vec3T<Jet> k_jet;
    for (int j = 0; j < 3; ++j) {
      p_jet[j] = Jet(p[j], j);
      k_jet[j] = Jet(k[j], 3 + j);
    }
    Vec2T<Jet> uv_jet;
    ASSERT_TRUE(BalCameraModel::project(p_jet, k_jet.data(), &uv_jet));
    const Vec2T<Jet> reference_jet = bal_project_camera_point(p_jet, k_jet.data());
    for (int r = 0; r < 2; ++r) {
      ASSERT_EQ(uv_jet[r].a, reference_jet[r].a);
      ASSERT_EQ(uv_jet[r].v, reference_jet[r].v);
    }
  }
}

// SIMPLE_PINHOLE, SIMPLE_RADIAL and RADIAL with zero distortion, and OPENCV and FULL_OPENCV with
// zero distortion, are the pinhole with fx = fy = f: same uv and J_uv_pcam; J_uv_f = J_uv_fx +
// J_uv_fy.
template <class M>
void expect_pinhole_without_distortion(std::mt19937& rng) {
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    Params<M> k = random_params<M>(rng, 0.0);
    for (int j : M::kExtra) k[j] = 0.0;
    Vec4 pinhole_k;
    if constexpr (M::kFocal.size() == 1) {
      pinhole_k << k[0], k[0], k[1], k[2];
    } else {
      k[1] = k[0];
      pinhole_k = k.template head<4>();
    }
    const Analytic<M> a = analytic<M>(p, k);
    const Analytic<PinholeCameraModel> b = analytic<PinholeCameraModel>(p, pinhole_k);
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_LT(relative_error(a.uv, b.uv), 1e-15) << M::kName;
    ASSERT_LT(relative_error(a.J_uv_pcam, b.J_uv_pcam), 1e-15) << M::kName;
    if constexpr (M::kFocal.size() == 1) {
      ASSERT_LT(relative_error(a.J_uv_params.col(0), b.J_uv_params.col(0) + b.J_uv_params.col(1)),
                1e-15);
      ASSERT_EQ(a.J_uv_params.template middleCols<2>(1), b.J_uv_params.template rightCols<2>());
    } else {
      ASSERT_LT(relative_error(a.J_uv_params.template leftCols<4>(), b.J_uv_params), 1e-15);
    }
    Vec2 uv;
    ASSERT_TRUE(M::project(p, k.data(), &uv));
    ASSERT_LT(relative_error(uv, b.uv), 1e-14) << M::kName;
  }
}

TEST(CameraModels, DistortionFreeModelsArePinholeWithEqualFocalLengths) {
  std::mt19937 rng(kSeed + 6);
  expect_pinhole_without_distortion<SimplePinholeCameraModel>(rng);
  expect_pinhole_without_distortion<SimpleRadialCameraModel>(rng);
  expect_pinhole_without_distortion<RadialCameraModel>(rng);
  expect_pinhole_without_distortion<OpenCVCameraModel>(rng);
  expect_pinhole_without_distortion<FullOpenCVCameraModel>(rng);
}

// ---- the runtime table -----------------------------------------------------------------------

TEST(CameraModelInfos, ListEveryModelInEnumOrderWithUniqueNames) {
  const std::vector<CameraModelInfo>& infos = camera_model_infos();
  ASSERT_EQ(static_cast<int>(infos.size()), kNumCameraModels);
  ASSERT_EQ(kNumCameraModels, 8);
  std::set<std::string> names, colmap_names;
  std::set<int> colmap_ids;
  for (int i = 0; i < kNumCameraModels; ++i) {
    EXPECT_EQ(infos[i].model, static_cast<CameraModel>(i));
    EXPECT_EQ(&camera_model_info(static_cast<CameraModel>(i)), &infos[i]);
    names.insert(infos[i].name);
    if (infos[i].colmap_name != nullptr) {
      colmap_names.insert(infos[i].colmap_name);
      colmap_ids.insert(infos[i].colmap_id);
    }
  }
  EXPECT_EQ(names, (std::set<std::string>{"bal", "pinhole", "simple_pinhole", "simple_radial",
                                          "radial", "opencv", "opencv_fisheye", "full_opencv"}));
  EXPECT_EQ(colmap_names,
            (std::set<std::string>{"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV",
                                   "OPENCV_FISHEYE", "FULL_OPENCV"}));
  EXPECT_EQ(colmap_ids, (std::set<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(camera_model_info(CameraModel::kBal).param_names,
            (std::vector<std::string>{"f", "k1", "k2"}));
  EXPECT_EQ(camera_model_info(CameraModel::kOpenCV).param_names,
            (std::vector<std::string>{"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"}));
  EXPECT_THROW(camera_model_info(static_cast<CameraModel>(kNumCameraModels)),
               std::invalid_argument);
  EXPECT_THROW(camera_model_info(static_cast<CameraModel>(-1)), std::invalid_argument);
}

// COLMAP's ids and names (camera_models.h): 0..6 are supported, 7..10 are not.
TEST(CameraModelInfos, ColmapIdsAndNamesMapToModels) {
  const std::vector<std::pair<const char*, std::optional<CameraModel>>> colmap = {
      {"SIMPLE_PINHOLE", CameraModel::kSimplePinhole},
      {"PINHOLE", CameraModel::kPinhole},
      {"SIMPLE_RADIAL", CameraModel::kSimpleRadial},
      {"RADIAL", CameraModel::kRadial},
      {"OPENCV", CameraModel::kOpenCV},
      {"OPENCV_FISHEYE", CameraModel::kOpenCVFisheye},
      {"FULL_OPENCV", CameraModel::kFullOpenCV},
      {"FOV", std::nullopt},
      {"SIMPLE_RADIAL_FISHEYE", std::nullopt},
      {"RADIAL_FISHEYE", std::nullopt},
      {"THIN_PRISM_FISHEYE", std::nullopt}};
  for (int id = 0; id < static_cast<int>(colmap.size()); ++id) {
    EXPECT_EQ(camera_model_from_colmap_id(id), colmap[id].second) << id;
    EXPECT_EQ(camera_model_from_colmap_name(colmap[id].first), colmap[id].second)
        << colmap[id].first;
    if (colmap[id].second) {
      EXPECT_EQ(camera_model_info(*colmap[id].second).colmap_id, id);
      EXPECT_STREQ(camera_model_info(*colmap[id].second).colmap_name, colmap[id].first);
    }
  }
  for (int id : {-1, 11, 1000}) EXPECT_EQ(camera_model_from_colmap_id(id), std::nullopt) << id;
  for (const char* name : {"", "bal", "pinhole", "simple_radial", "Pinhole", "PINHOLE ", "BAL"}) {
    EXPECT_EQ(camera_model_from_colmap_name(name), std::nullopt) << name;
  }
  EXPECT_EQ(supported_colmap_camera_models(),
            "SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE, FULL_OPENCV");
}

// ---- check_camera_params ---------------------------------------------------------------------

std::string message_of(CameraModel model, const std::vector<double>& params) {
  try {
    check_camera_params(model, params.data(), static_cast<int>(params.size()), "cameras.txt:3");
  } catch (const InvalidValueError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(CheckCameraParams, AcceptsFiniteParamsWithPositiveFocalLengths) {
  EXPECT_NO_THROW(
      check_camera_params(CameraModel::kBal, std::vector<double>{500, -0.1, 0.01}.data(), 3, "x"));
  const std::vector<double> opencv = {500, 510, -3, 240, -0.3, 0.1, -0.001, 0.002};
  EXPECT_NO_THROW(check_camera_params(CameraModel::kOpenCV, opencv.data(), 8, "x"));
  const std::vector<double> radial = {1e-9, 0, 0, 0, 0};
  EXPECT_NO_THROW(check_camera_params(CameraModel::kRadial, radial.data(), 5, "x"));
}

TEST(CheckCameraParams, RejectsWrongCount) {
  const std::string m = message_of(CameraModel::kSimpleRadial, {500, 320, 240});
  EXPECT_TRUE(contains(m, "cameras.txt:3: ")) << m;
  EXPECT_TRUE(contains(m, "simple_radial expects 4 parameters (f, cx, cy, k), got 3")) << m;
  EXPECT_FALSE(message_of(CameraModel::kPinhole, {500, 500, 320, 240, 0}).empty());
  EXPECT_FALSE(message_of(CameraModel::kBal, {}).empty());
  EXPECT_THROW(check_camera_params(CameraModel::kBal, nullptr, 3, "x"), InvalidValueError);
}

TEST(CheckCameraParams, RejectsNonFiniteValues) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const CameraModelInfo& info : camera_model_infos()) {
    for (int i = 0; i < info.num_params; ++i) {
      for (double bad : {kNaN, kInf, -kInf}) {
        std::vector<double> params(info.num_params, 0.0);
        for (int j : info.focal) params[j] = 500.0;
        params[i] = bad;
        const std::string m = message_of(info.model, params);
        EXPECT_TRUE(contains(m, "cameras.txt:3: camera parameter " + info.param_names[i] + " = "))
            << info.name << " " << i << ": " << m;
        EXPECT_TRUE(contains(m, "is not finite")) << m;
      }
    }
  }
}

TEST(CheckCameraParams, RejectsNonPositiveFocalLengths) {
  for (const CameraModelInfo& info : camera_model_infos()) {
    for (int i : info.focal) {
      for (double bad : {0.0, -0.0, -1.0, -500.0}) {
        std::vector<double> params(info.num_params, 0.0);
        for (int j : info.focal) params[j] = 500.0;
        params[i] = bad;
        const std::string m = message_of(info.model, params);
        EXPECT_TRUE(contains(m, "cameras.txt:3: focal length " + info.param_names[i] + " = "))
            << info.name << " " << i << ": " << m;
        EXPECT_TRUE(contains(m, "must be > 0")) << m;
      }
    }
  }
}

// ---- visit_camera_model ----------------------------------------------------------------------

TEST(VisitCameraModel, DispatchesEveryEnumValueAndRejectsOthers) {
  for (int i = 0; i < kNumCameraModels; ++i) {
    const CameraModel model = static_cast<CameraModel>(i);
    EXPECT_EQ(visit_camera_model(model, [](auto m) { return decltype(m)::kModel; }), model);
    EXPECT_EQ(visit_camera_model(model, [](auto m) { return decltype(m)::kNumParams; }),
              camera_model_info(model).num_params);
    int calls = 0;
    visit_camera_model(model, [&calls](auto) { ++calls; });  // void result
    EXPECT_EQ(calls, 1);
  }
  int x = 0;
  int& r = visit_camera_model(CameraModel::kRadial, [&x](auto) -> int& { return x; });
  EXPECT_EQ(&r, &x);  // decltype(auto) keeps references
  EXPECT_THROW(visit_camera_model(static_cast<CameraModel>(kNumCameraModels), [](auto) {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace se3ba
