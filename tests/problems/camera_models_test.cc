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
  // The division models need 1 − 4k·r² > 0 on the whole square (r² ≤ 1.62): k ≤ 0.1.
  if constexpr (M::kModel == CameraModel::kSimpleDivision || M::kModel == CameraModel::kDivision) {
    if (k[M::kExtra[0]] > 0.0) k[M::kExtra[0]] *= 0.2;
  }
  // EUCM as COLMAP estimates it: α in [0, 1], β > 0 (here [0.5, 1.5] at distortion 0.5).
  if constexpr (M::kModel == CameraModel::kEucm) {
    k[4] = 0.5 + k[4];
    k[5] = 1.0 + k[5];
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

using Models = ::testing::Types<
    BalCameraModel, PinholeCameraModel, SimplePinholeCameraModel, SimpleRadialCameraModel,
    RadialCameraModel, OpenCVCameraModel, OpenCVFisheyeCameraModel, FullOpenCVCameraModel,
    FovCameraModel, SimpleRadialFisheyeCameraModel, RadialFisheyeCameraModel,
    ThinPrismFisheyeCameraModel, RadTanThinPrismFisheyeCameraModel, SimpleDivisionCameraModel,
    DivisionCameraModel, SimpleFisheyeCameraModel, FisheyeCameraModel, EucmCameraModel>;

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

// FOV's ∂F/∂ω cancels as ω nears COLMAP's series threshold 0.01 (F − (1 + t²)/(1 + a²) is
// O(ω²)): at ω = 0.0101, r = 1.27 the analytic form is 1.3e-12 off a 40-digit derivative, and the
// Jet's chain rule through atan(2r·tan(ω/2)) / (r·ω) about 1e-11.
template <class M>
constexpr double kJetParamsTolerance = M::kModel == CameraModel::kFov ? 1e-10 : 1e-12;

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
    ASSERT_LT(relative_error(a.J_uv_params, J_jet.template rightCols<kN>()), kJetParamsTolerance<M>)
        << where;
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
  expect_matches_colmap<FovCameraModel>(rng);
  expect_matches_colmap<SimpleRadialFisheyeCameraModel>(rng);
  expect_matches_colmap<RadialFisheyeCameraModel>(rng);
  expect_matches_colmap<ThinPrismFisheyeCameraModel>(rng);
  expect_matches_colmap<RadTanThinPrismFisheyeCameraModel>(rng);
  expect_matches_colmap<SimpleDivisionCameraModel>(rng);
  expect_matches_colmap<DivisionCameraModel>(rng);
  expect_matches_colmap<SimpleFisheyeCameraModel>(rng);
  expect_matches_colmap<FisheyeCameraModel>(rng);
  expect_matches_colmap<EucmCameraModel>(rng);
}

// uv of a point whose distorted normalized coordinates q_d were computed by hand:
// uv = diag(f_x, f_y)·q_d + (c_x, c_y).
template <class M>
void expect_hand_computed(const Params<M>& k, const Vec3& p_cam, const Vec2& q_d, double tol) {
  const double fx = k[M::kFocal.front()], fy = k[M::kFocal.back()];
  Vec2 uv;
  ASSERT_TRUE(M::project(p_cam, k.data(), &uv, nullptr, nullptr));
  EXPECT_NEAR(uv.x(), fx * q_d.x() + k[M::kPrincipalPoint[0]], tol) << M::kName;
  EXPECT_NEAR(uv.y(), fy * q_d.y() + k[M::kPrincipalPoint[1]], tol) << M::kName;
}

// On the optical axis a fisheye model is the pinhole: uv = (c_x, c_y), J_uv_pcam = diag(f_x,
// f_y)/Z, and no distortion column (P_z = 2).
template <class M>
void expect_pinhole_on_the_axis(const Params<M>& k) {
  const Analytic<M> on = analytic<M>(Vec3(0.0, 0.0, 2.0), k);
  ASSERT_TRUE(on.ok);
  EXPECT_EQ(on.uv, Vec2(k[M::kPrincipalPoint[0]], k[M::kPrincipalPoint[1]]));
  Mat<2, 3> J_pinhole = Mat<2, 3>::Zero();
  J_pinhole(0, 0) = k[M::kFocal.front()] / 2.0;
  J_pinhole(1, 1) = k[M::kFocal.back()] / 2.0;
  EXPECT_LT(relative_error(on.J_uv_pcam, J_pinhole), 1e-15);
  for (int i : M::kExtra) EXPECT_TRUE(on.J_uv_params.col(i).isZero(0.0)) << M::kName << " " << i;
}

// A hand-computed OPENCV point: u = 0.2, v = −0.1, r² = 0.05, k1 = 0.1, k2 = 0.01, p1 = 0.001,
// p2 = 0.002: radial = 0.005025, du = 0.001005 − 0.00004 + 0.00026 = 0.001225,
// dv = −0.0005025 − 0.00008 + 0.00007 = −0.0005125.
TEST(ColmapCameraModels, OpenCVMatchesAHandComputedPoint) {
  expect_hand_computed<OpenCVCameraModel>(
      (Params<OpenCVCameraModel>() << 500.0, 600.0, 320.0, 240.0, 0.1, 0.01, 0.001, 0.002)
          .finished(),
      Vec3(0.4, -0.2, 2.0), Vec2(0.2 + 0.001225, -0.1 - 0.0005125), 1e-10);
}

// A hand-computed OPENCV_FISHEYE point: u = 0.3, v = 0.4, r = 0.5, θ = atan(0.5) = 0.4636476090,
// θ² = 0.2149691, with k1 = 0.1, k2..k4 = 0: θ_d = θ·(1 + 0.02149691) = 0.4736146, s = θ_d / r =
// 0.9472292, so (u, v)·s = (0.2841688, 0.3788917).
TEST(ColmapCameraModels, OpenCVFisheyeMatchesAHandComputedPoint) {
  expect_hand_computed<OpenCVFisheyeCameraModel>(
      (Params<OpenCVFisheyeCameraModel>() << 400.0, 410.0, 320.0, 240.0, 0.1, 0.0, 0.0, 0.0)
          .finished(),
      Vec3(0.6, 0.8, 2.0), Vec2(0.2841688, 0.3788917), 1e-4);
}

// On the optical axis (r ≤ ε, COLMAP's branch) OPENCV_FISHEYE is the pinhole: uv = (cx, cy),
// J_uv_q = diag(fx, fy), no distortion column; just off it (r = 1e-9) the analytic Jacobians stay
// those of the Jet twin, and continuous with the axis.
TEST(ColmapCameraModels, OpenCVFisheyeOnAndNearTheOpticalAxis) {
  using M = OpenCVFisheyeCameraModel;
  const Params<M> k =
      (Params<M>() << 400.0, 410.0, 320.0, 240.0, 0.1, -0.02, 0.003, -4e-4).finished();
  expect_pinhole_on_the_axis<M>(k);
  const Analytic<M> on = analytic<M>(Vec3(0.0, 0.0, 2.0), k);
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
  Params<FullOpenCVCameraModel> k = Params<FullOpenCVCameraModel>::Zero();
  k.head<5>() << 500.0, 600.0, 320.0, 240.0, 0.1;
  k[9] = 0.2;
  expect_hand_computed<FullOpenCVCameraModel>(k, Vec3(0.4, -0.2, 2.0),
                                              Vec2(0.199009901, -0.0995049505), 1e-6);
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

// A hand-computed FOV point: u = 0.6, v = 0.8, r = 1, ω = 0.8: tan(ω/2) = 0.4227932,
// F = atan(2·0.4227932) / 0.8 = 0.7019262 / 0.8 = 0.8774077, so (u, v)·F = (0.5264446, 0.7019262).
TEST(ColmapCameraModels, FovMatchesAHandComputedPoint) {
  expect_hand_computed<FovCameraModel>(
      (Params<FovCameraModel>() << 400.0, 410.0, 320.0, 240.0, 0.8).finished(), Vec3(1.2, 1.6, 2.0),
      Vec2(0.5264446, 0.7019262), 1e-4);
}

// Each of FOV's three branches (ω² < 1e-4, r² < 1e-4, the closed form): the analytic Jacobians
// are the Jet twin's, and at the branch boundaries the value is continuous to the series' order.
TEST(ColmapCameraModels, FovBranchesHaveTheirJetJacobiansAndMeetContinuously) {
  using M = FovCameraModel;
  struct Case {
    double omega;
    Vec3 p;
  };
  const std::vector<Case> cases = {{0.005, Vec3(0.5, -0.4, 1.0)},    // ω² < ε, COLMAP's series
                                   {-0.009, Vec3(0.0, 0.0, 2.0)},    // ω² < ε on the axis
                                   {0.8, Vec3(0.004, -0.006, 1.0)},  // r² < ε
                                   {0.8, Vec3(0.0, 0.0, 3.0)},       // r² < ε on the axis
                                   {-1.1, Vec3(0.007, 0.002, 0.5)},  // r² < ε, ω < 0
                                   {0.8, Vec3(0.9, 0.3, 1.5)},       // the closed form
                                   {0.011, Vec3(-0.6, 0.8, 1.0)}};   // closed form, small ω
  for (const Case& c : cases) {
    const Params<M> k = (Params<M>() << 400.0, 410.0, 320.0, 240.0, c.omega).finished();
    const Analytic<M> a = analytic<M>(c.p, k);
    ASSERT_TRUE(a.ok);
    const Eigen::Matrix<double, 2, 8> J_jet =
        testing::jet_jacobian<2, 8>(TemplatedUv<M>{}, stacked<M>(c.p, k));
    EXPECT_LT(relative_error(a.J_uv_pcam, J_jet.leftCols<3>()), 1e-12) << c.omega;
    EXPECT_LT(relative_error(a.J_uv_params, J_jet.rightCols<5>()), 1e-12) << c.omega;
  }
  // r² = 1e-4 from either side (ω = 0.8): the r² series is exact to O(r⁴·tan⁵(ω/2)) ≈ 1e-9.
  const double k[5] = {400.0, 400.0, 0.0, 0.0, 0.8};
  const double r_edge = 1e-2;
  Vec2 below, above;
  ASSERT_TRUE(M::project(Vec3(r_edge * (1.0 - 1e-12), 0.0, 1.0), k, &below, nullptr, nullptr));
  ASSERT_TRUE(M::project(Vec3(r_edge * (1.0 + 1e-12), 0.0, 1.0), k, &above, nullptr, nullptr));
  EXPECT_NEAR(below.x() / (400.0 * r_edge), above.x() / (400.0 * r_edge), 1e-8);
}

// Below ω² = 1e-4 FOV uses COLMAP 3.8's series F = 1 − ω²/12 + ω²·r²/3, not the series of its own
// closed form (1 + ω²/12 − ω²·r²/3): se3ba's cost is COLMAP's, 4e-6 relative off the closed form
// at ω = 0.005, r = 0.7.
TEST(ColmapCameraModels, FovKeepsColmapsSeriesForSmallOmega) {
  const double omega = 0.005, r = 0.7;
  const double k[5] = {1.0, 1.0, 0.0, 0.0, omega};
  Vec2 uv;
  ASSERT_TRUE(FovCameraModel::project(Vec3(r, 0.0, 1.0), k, &uv, nullptr, nullptr));
  const double colmap_series = 1.0 - omega * omega / 12.0 + omega * omega * r * r / 3.0;
  const double closed_form = std::atan(2.0 * r * std::tan(omega / 2.0)) / (r * omega);
  EXPECT_NEAR(uv.x() / r, colmap_series, 1e-15);
  EXPECT_NEAR(uv.x() / r - closed_form, 2.0 * omega * omega * (r * r / 3.0 - 1.0 / 12.0), 1e-10);
}

// A hand-computed RADIAL_FISHEYE point: u = 0.3, v = 0.4, θ = 0.4636476, θ² = 0.2149691, with
// k1 = 0.1, k2 = −0.05: θ_d = θ·(1 + 0.0214969 − 0.0023106) = 0.4725433, s = 0.9450866, so
// (u, v)·s = (0.2835260, 0.3780346).
TEST(ColmapCameraModels, RadialFisheyeMatchesAHandComputedPoint) {
  using M = RadialFisheyeCameraModel;
  const Params<M> k = (Params<M>() << 400.0, 320.0, 240.0, 0.1, -0.05).finished();
  expect_hand_computed<M>(k, Vec3(0.6, 0.8, 2.0), Vec2(0.2835260, 0.3780346), 1e-4);
  expect_pinhole_on_the_axis<M>(k);
}

// SIMPLE_RADIAL_FISHEYE [f, cx, cy, k] and RADIAL_FISHEYE [f, cx, cy, k1, k2] are OPENCV_FISHEYE
// [f, f, cx, cy, k1, k2, 0, 0]: same uv and J_uv_pcam; J_uv_f = J_uv_fx + J_uv_fy, and the
// principal point's and the k's columns are OPENCV_FISHEYE's.
template <class M>
void expect_opencv_fisheye_with_one_focal_length(std::mt19937& rng) {
  using Full = OpenCVFisheyeCameraModel;
  constexpr int kNumK = M::kNumParams - 3;
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, 0.5);
    Params<Full> full = Params<Full>::Zero();
    full << k[0], k[0], k[1], k[2], 0.0, 0.0, 0.0, 0.0;
    full.segment<kNumK>(4) = k.template tail<kNumK>();
    const Analytic<M> a = analytic<M>(p, k);
    const Analytic<Full> b = analytic<Full>(p, full);
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_LT(relative_error(a.uv, b.uv), 1e-15) << M::kName;
    ASSERT_LT(relative_error(a.J_uv_pcam, b.J_uv_pcam), 1e-15) << M::kName;
    ASSERT_LT(relative_error(a.J_uv_params.col(0), b.J_uv_params.col(0) + b.J_uv_params.col(1)),
              1e-15);
    ASSERT_EQ(a.J_uv_params.template middleCols<2>(1), b.J_uv_params.template middleCols<2>(2));
    ASSERT_LT(relative_error(a.J_uv_params.template rightCols<kNumK>(),
                             b.J_uv_params.template middleCols<kNumK>(4)),
              1e-15);
  }
}

TEST(ColmapCameraModels, RadialFisheyeModelsAreOpenCVFisheyeWithOneFocalLength) {
  std::mt19937 rng(kSeed + 8);
  expect_opencv_fisheye_with_one_focal_length<SimpleRadialFisheyeCameraModel>(rng);
  expect_opencv_fisheye_with_one_focal_length<RadialFisheyeCameraModel>(rng);
}

// A hand-computed THIN_PRISM_FISHEYE point: u = 0.3, v = 0.4, r = 0.5, θ = 0.4636476, w =
// (θ/r)·(u, v) = (0.2781886, 0.3709181), ρ² = θ² = 0.2149691; k1 = 0.1, k2 = 0.01, p1 = 0.001,
// p2 = 0.002, sx1 = 0.003, sy1 = −0.002, k3 = k4 = 0: κ = 0.0219590, du = 0.0076995,
// dv = 0.0086179, so w + (du, dv) = (0.2858881, 0.3795360).
TEST(ColmapCameraModels, ThinPrismFisheyeMatchesAHandComputedPoint) {
  using M = ThinPrismFisheyeCameraModel;
  const Params<M> k =
      (Params<M>() << 400.0, 410.0, 320.0, 240.0, 0.1, 0.01, 0.001, 0.002, 0.0, 0.0, 0.003, -0.002)
          .finished();
  expect_hand_computed<M>(k, Vec3(0.6, 0.8, 2.0), Vec2(0.2858881, 0.3795360), 1e-4);
}

// THIN_PRISM_FISHEYE without k3, k4, sx1, sy1 is OPENCV at the warped point w = (θ/r)·(u, v): the
// same uv; and on the optical axis it is the pinhole, uv = (cx, cy), J_uv_pcam = diag(fx, fy)/Z.
TEST(ColmapCameraModels, ThinPrismFisheyeIsOpenCVAtTheWarpedPoint) {
  using M = ThinPrismFisheyeCameraModel;
  std::mt19937 rng(kSeed + 9);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<OpenCVCameraModel> k = random_params<OpenCVCameraModel>(rng, 0.5);
    Params<M> thin = Params<M>::Zero();
    thin.head<8>() = k;
    const double u = p.x() / p.z(), v = p.y() / p.z(), r = std::hypot(u, v);
    const Vec3 warped(u * std::atan(r) / r, v * std::atan(r) / r, 1.0);
    Vec2 uv_thin, uv_opencv;
    ASSERT_TRUE(M::project(p, thin.data(), &uv_thin, nullptr, nullptr));
    ASSERT_TRUE(OpenCVCameraModel::project(warped, k.data(), &uv_opencv, nullptr, nullptr));
    ASSERT_LT(relative_error(uv_thin, uv_opencv), 1e-14);
  }
  expect_pinhole_on_the_axis<M>((Params<M>() << 400.0, 410.0, 320.0, 240.0, 0.1, 0.01, 0.001, 0.002,
                                 0.01, -0.01, 0.003, -0.002)
                                    .finished());
}

// RAD_TAN_THIN_PRISM_FISHEYE with k4 = k5 = 0 and no tangential or thin-prism terms is
// OPENCV_FISHEYE with k1..k4 = k0..k3 (both scale w = (θ/r)·q by 1 + Σ kᵢ·θ²⁽ⁱ⁺¹⁾); with no k and
// s1 = s3 = 0 it is THIN_PRISM_FISHEYE with (p1, p2) = (p1, p0) and (sx1, sy1) = (s0, s2).
TEST(ColmapCameraModels, RadTanThinPrismFisheyeReducesToOpenCVFisheyeAndThinPrismFisheye) {
  using M = RadTanThinPrismFisheyeCameraModel;
  std::mt19937 rng(kSeed + 10);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, 0.5);
    Params<M> radial = k;
    radial.segment<8>(8).setZero();  // k4, k5, p0, p1, s0..s3
    Params<OpenCVFisheyeCameraModel> fisheye = k.head<8>();
    const Analytic<M> a = analytic<M>(p, radial);
    const Analytic<OpenCVFisheyeCameraModel> b = analytic<OpenCVFisheyeCameraModel>(p, fisheye);
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_LT(relative_error(a.uv, b.uv), 1e-14);
    ASSERT_LT(relative_error(a.J_uv_pcam, b.J_uv_pcam), 1e-13);
    ASSERT_LT(relative_error(a.J_uv_params.leftCols<8>(), b.J_uv_params), 1e-13);

    Params<M> prism = k;
    prism.segment<6>(4).setZero();  // k0..k5
    prism[13] = prism[15] = 0.0;    // s1, s3
    Params<ThinPrismFisheyeCameraModel> thin = Params<ThinPrismFisheyeCameraModel>::Zero();
    thin.head<4>() = k.head<4>();
    thin[6] = k[11];   // p1
    thin[7] = k[10];   // p2 = p0
    thin[10] = k[12];  // sx1 = s0
    thin[11] = k[14];  // sy1 = s2
    const Analytic<M> c = analytic<M>(p, prism);
    const Analytic<ThinPrismFisheyeCameraModel> d = analytic<ThinPrismFisheyeCameraModel>(p, thin);
    ASSERT_TRUE(c.ok && d.ok);
    ASSERT_LT(relative_error(c.uv, d.uv), 1e-14);
    ASSERT_LT(relative_error(c.J_uv_pcam, d.J_uv_pcam), 1e-13);
  }
  expect_pinhole_on_the_axis<M>(random_params<M>(rng, 0.1));
}

// SIMPLE_FISHEYE [f, cx, cy] and FISHEYE [fx, fy, cx, cy] are OPENCV_FISHEYE without its k: the
// same uv and J_uv_pcam, and the pinhole on the optical axis.
template <class M>
void expect_opencv_fisheye_without_distortion(std::mt19937& rng) {
  using Full = OpenCVFisheyeCameraModel;
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, 0.0);
    Params<Full> full = Params<Full>::Zero();
    if constexpr (M::kFocal.size() == 1) {
      full.head<4>() << k[0], k[0], k[1], k[2];
    } else {
      full.head<4>() = k;
    }
    const Analytic<M> a = analytic<M>(p, k);
    const Analytic<Full> b = analytic<Full>(p, full);
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_LT(relative_error(a.uv, b.uv), 1e-15) << M::kName;
    ASSERT_LT(relative_error(a.J_uv_pcam, b.J_uv_pcam), 1e-15) << M::kName;
  }
  expect_pinhole_on_the_axis<M>(random_params<M>(rng, 0.0));
}

TEST(ColmapCameraModels, EquidistantModelsAreOpenCVFisheyeWithoutDistortion) {
  std::mt19937 rng(kSeed + 11);
  expect_opencv_fisheye_without_distortion<SimpleFisheyeCameraModel>(rng);
  expect_opencv_fisheye_without_distortion<FisheyeCameraModel>(rng);
}

// The division model is defined by its undistortion q = q_d / (1 + k·|q_d|²) (Fitzgibbon 2001,
// COLMAP's closed-form CamFromImg): the projection inverts it.
template <class M>
void expect_division_inverts_its_undistortion(std::mt19937& rng) {
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 p = random_point<M>(rng, i);
    const Params<M> k = random_params<M>(rng, 0.5);
    Vec2 uv;
    ASSERT_TRUE(M::project(p, k.data(), &uv, nullptr, nullptr));
    const double fx = k[M::kFocal.front()], fy = k[M::kFocal.back()];
    const Vec2 q_d((uv.x() - k[M::kPrincipalPoint[0]]) / fx,
                   (uv.y() - k[M::kPrincipalPoint[1]]) / fy);
    const Vec2 q = q_d / (1.0 + k[M::kExtra[0]] * q_d.squaredNorm());
    ASSERT_LT(relative_error(q, Vec2(p.x() / p.z(), p.y() / p.z())), 1e-14) << M::kName;
  }
}

TEST(ColmapCameraModels, DivisionModelsInvertTheirUndistortion) {
  std::mt19937 rng(kSeed + 12);
  expect_division_inverts_its_undistortion<SimpleDivisionCameraModel>(rng);
  expect_division_inverts_its_undistortion<DivisionCameraModel>(rng);
}

// A hand-computed DIVISION point: u = 0.3, v = 0.4, r² = 0.25, k = −0.1: D = 1.1, √D = 1.0488088,
// s = 2 / 2.0488088 = 0.9761769, so (u, v)·s = (0.2928531, 0.3904708).
TEST(ColmapCameraModels, DivisionMatchesAHandComputedPoint) {
  expect_hand_computed<DivisionCameraModel>(
      (Params<DivisionCameraModel>() << 400.0, 410.0, 320.0, 240.0, -0.1).finished(),
      Vec3(0.6, 0.8, 2.0), Vec2(0.2928531, 0.3904708), 1e-4);
  expect_hand_computed<SimpleDivisionCameraModel>(
      (Params<SimpleDivisionCameraModel>() << 400.0, 320.0, 240.0, -0.1).finished(),
      Vec3(0.6, 0.8, 2.0), Vec2(0.2928531, 0.3904708), 1e-4);
}

// A hand-computed EUCM point: u = 0.3, v = 0.4, α = 0.5, β = 1: ρ = √1.25 = 1.1180340,
// d = 0.5590170 + 0.5 = 1.0590170, so (u, v) / d = (0.2832816, 0.3777088).
TEST(ColmapCameraModels, EucmMatchesAHandComputedPoint) {
  using M = EucmCameraModel;
  expect_hand_computed<M>((Params<M>() << 400.0, 410.0, 320.0, 240.0, 0.5, 1.0).finished(),
                          Vec3(0.6, 0.8, 2.0), Vec2(0.2832816, 0.3777088), 1e-4);
}

// Where the formula has no image (D = 1 − 4k·r² ≤ 0; β·r² + 1 ≤ 0 or α·ρ + 1 − α ≤ 0) project()
// returns false and writes nothing, as on the focal plane.
template <class M>
void expect_no_image(const Params<M>& k, const Vec3& p) {
  const Vec2 untouched(-7.0, 9.0);
  Vec2 uv = untouched;
  Mat<2, 3> J_uv_pcam = Mat<2, 3>::Constant(5.0);
  ParamsJacobian<M> J_uv_params = ParamsJacobian<M>::Constant(5.0);
  EXPECT_FALSE(M::project(p, k.data(), &uv, &J_uv_pcam, J_uv_params.data())) << p.transpose();
  EXPECT_EQ(uv, untouched);
  EXPECT_TRUE((J_uv_pcam.array() == 5.0).all());
  EXPECT_TRUE((J_uv_params.array() == 5.0).all());
  EXPECT_FALSE(M::project(p, k.data(), &uv));
  EXPECT_EQ(uv, untouched);
}

TEST(ColmapCameraModels, DivisionAndEucmRefusePointsTheyCannotProject) {
  using D = DivisionCameraModel;
  const Params<D> division = (Params<D>() << 400.0, 410.0, 320.0, 240.0, 1.0).finished();
  expect_no_image<D>(division, Vec3(0.6, 0.8, 1.0));  // D = 1 − 4 < 0
  expect_no_image<D>(division, Vec3(0.5, 0.0, 1.0));  // D = 0: s is finite, ds/dr² is not
  Vec2 uv;
  EXPECT_TRUE(D::project(Vec3(0.49, 0.0, 1.0), division.data(), &uv, nullptr, nullptr));
  using E = EucmCameraModel;
  expect_no_image<E>((Params<E>() << 400.0, 410.0, 320.0, 240.0, 0.5, -1.0).finished(),
                     Vec3(1.0, 1.0, 1.0));  // β·r² + 1 = −1
  expect_no_image<E>((Params<E>() << 400.0, 410.0, 320.0, 240.0, -1.0, 1.0).finished(),
                     Vec3(1.5, 1.5, 1.0));  // d = 2 − ρ < 0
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

// SIMPLE_PINHOLE, SIMPLE_RADIAL and RADIAL with zero distortion, and OPENCV, FULL_OPENCV and FOV
// with zero distortion, are the pinhole with fx = fy = f: same uv and J_uv_pcam; J_uv_f = J_uv_fx +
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
  expect_pinhole_without_distortion<FovCameraModel>(rng);  // ω = 0: COLMAP's series, F = 1
  expect_pinhole_without_distortion<SimpleDivisionCameraModel>(rng);  // k = 0: s = 1
  expect_pinhole_without_distortion<DivisionCameraModel>(rng);
  expect_pinhole_without_distortion<EucmCameraModel>(rng);  // α = 0: d = 1
}

// ---- the runtime table -----------------------------------------------------------------------

TEST(CameraModelInfos, ListEveryModelInEnumOrderWithUniqueNames) {
  const std::vector<CameraModelInfo>& infos = camera_model_infos();
  ASSERT_EQ(static_cast<int>(infos.size()), kNumCameraModels);
  ASSERT_EQ(kNumCameraModels, 18);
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
  EXPECT_EQ(names, (std::set<std::string>{
                       "bal", "pinhole", "simple_pinhole", "simple_radial", "radial", "opencv",
                       "opencv_fisheye", "full_opencv", "fov", "simple_radial_fisheye",
                       "radial_fisheye", "thin_prism_fisheye", "rad_tan_thin_prism_fisheye",
                       "simple_division", "division", "simple_fisheye", "fisheye", "eucm"}));
  EXPECT_EQ(colmap_names, (std::set<std::string>{
                              "SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV",
                              "OPENCV_FISHEYE", "FULL_OPENCV", "FOV", "SIMPLE_RADIAL_FISHEYE",
                              "RADIAL_FISHEYE", "THIN_PRISM_FISHEYE", "RAD_TAN_THIN_PRISM_FISHEYE",
                              "SIMPLE_DIVISION", "DIVISION", "SIMPLE_FISHEYE", "FISHEYE", "EUCM"}));
  EXPECT_EQ(colmap_ids, (std::set<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}));
  EXPECT_EQ(camera_model_info(CameraModel::kBal).param_names,
            (std::vector<std::string>{"f", "k1", "k2"}));
  EXPECT_EQ(camera_model_info(CameraModel::kOpenCV).param_names,
            (std::vector<std::string>{"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"}));
  EXPECT_THROW(camera_model_info(static_cast<CameraModel>(kNumCameraModels)),
               std::invalid_argument);
  EXPECT_THROW(camera_model_info(static_cast<CameraModel>(-1)), std::invalid_argument);
}

// COLMAP's ids and names (camera_models.h): every model of COLMAP 3.8, 0..10, and the later
// 11..16 are supported; EQUIRECTANGULAR (17) is not.
TEST(CameraModelInfos, ColmapIdsAndNamesMapToModels) {
  const std::vector<std::pair<const char*, std::optional<CameraModel>>> colmap = {
      {"SIMPLE_PINHOLE", CameraModel::kSimplePinhole},
      {"PINHOLE", CameraModel::kPinhole},
      {"SIMPLE_RADIAL", CameraModel::kSimpleRadial},
      {"RADIAL", CameraModel::kRadial},
      {"OPENCV", CameraModel::kOpenCV},
      {"OPENCV_FISHEYE", CameraModel::kOpenCVFisheye},
      {"FULL_OPENCV", CameraModel::kFullOpenCV},
      {"FOV", CameraModel::kFov},
      {"SIMPLE_RADIAL_FISHEYE", CameraModel::kSimpleRadialFisheye},
      {"RADIAL_FISHEYE", CameraModel::kRadialFisheye},
      {"THIN_PRISM_FISHEYE", CameraModel::kThinPrismFisheye},
      {"RAD_TAN_THIN_PRISM_FISHEYE", CameraModel::kRadTanThinPrismFisheye},
      {"SIMPLE_DIVISION", CameraModel::kSimpleDivision},
      {"DIVISION", CameraModel::kDivision},
      {"SIMPLE_FISHEYE", CameraModel::kSimpleFisheye},
      {"FISHEYE", CameraModel::kFisheye},
      {"EUCM", CameraModel::kEucm},
      {"EQUIRECTANGULAR", std::nullopt}};
  for (int id = 0; id < static_cast<int>(colmap.size()); ++id) {
    EXPECT_EQ(camera_model_from_colmap_id(id), colmap[id].second) << id;
    EXPECT_EQ(camera_model_from_colmap_name(colmap[id].first), colmap[id].second)
        << colmap[id].first;
    if (colmap[id].second) {
      EXPECT_EQ(camera_model_info(*colmap[id].second).colmap_id, id);
      EXPECT_STREQ(camera_model_info(*colmap[id].second).colmap_name, colmap[id].first);
    }
  }
  for (int id : {-1, 18, 1000}) EXPECT_EQ(camera_model_from_colmap_id(id), std::nullopt) << id;
  for (const char* name : {"", "bal", "pinhole", "simple_radial", "Pinhole", "PINHOLE ", "BAL"}) {
    EXPECT_EQ(camera_model_from_colmap_name(name), std::nullopt) << name;
  }
  EXPECT_EQ(supported_colmap_camera_models(),
            "SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE, FULL_OPENCV, "
            "FOV, SIMPLE_RADIAL_FISHEYE, RADIAL_FISHEYE, THIN_PRISM_FISHEYE, "
            "RAD_TAN_THIN_PRISM_FISHEYE, SIMPLE_DIVISION, DIVISION, SIMPLE_FISHEYE, FISHEYE, EUCM");
  EXPECT_EQ(supported_colmap_camera_model_names(),
            "simple_pinhole, pinhole, simple_radial, radial, opencv, opencv_fisheye, full_opencv, "
            "fov, simple_radial_fisheye, radial_fisheye, thin_prism_fisheye, "
            "rad_tan_thin_prism_fisheye, simple_division, division, simple_fisheye, fisheye, eucm");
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
