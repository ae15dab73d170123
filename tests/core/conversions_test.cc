// Tests for conversions.h: YPR <-> Quat <-> matrix (§2) with Jacobians (2.8), (2.12)-(2.13),
// gimbal-lock branches (2.10), (2.21)-(2.23), and the checked entry points.
#include "se3ba/core/conversions.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/random_poses.h"
#include "se3ba/core/errors.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr int kTrials = 200;
constexpr double kCentralTol = 1e-7;
constexpr double kJetTol = 1e-11;

// Quaternion pose: random non-unit q; every 4th one near gimbal lock (pitch 1e-6..1e-4 from ±90°).
PoseQuat random_quat_pose(std::mt19937& rng, int trial) {
  PoseQuat p;
  if (trial % 4 == 0) {
    const PoseYPR y = random_ypr_pose(rng, 0);
    std::uniform_real_distribution<double> scale(0.2, 5.0);
    const double sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
    p << y.head<3>(), sign * scale(rng) * ypr_to_quat(y[3], y[4], y[5]);
  } else {
    p << random_vec3(rng, 5.0), random_nonunit_quat(rng);
  }
  return p;
}

double angle_diff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

// Near gimbal lock yaw and roll carry rounding noise ~ε/cos(pitch) while their derivatives are
// ~1/cos(pitch) and their n-th derivatives ~1/cosⁿ.  Plain central differences are then limited
// to ~(ε/cos)^(2/3); one Richardson step (error O(h⁴)) at h ≈ (ε·cos⁴)^(1/5) gets ~(ε/cos)^(4/5).
template <int M, int N, typename F>
Mat<M, N> richardson_diff(F&& f, const Vec<N>& x, double h) {
  return (4.0 * central_diff<M, N>(f, x, h / 2) - central_diff<M, N>(f, x, h)) / 3.0;
}
double step_for(double cos_pitch) {
  return std::min(1e-4, 2.0 * std::pow(2.2e-16 * std::pow(cos_pitch, 4), 0.2));
}
double central_tol_for(double cos_pitch) { return cos_pitch < 1e-3 ? 1e-6 : kCentralTol; }
// Analytic and Jet Jacobians round differently; near lock both are conditioned like 1/cos(pitch).
double jet_tol_for(double cos_pitch) { return std::max(kJetTol, 1e-15 / cos_pitch); }

TEST(ConversionsTest, YprToRotationIsTheProductOfAxisRotations) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const Mat3 expected =
        (Eigen::AngleAxisd(p[3], Vec3::UnitZ()) * Eigen::AngleAxisd(p[4], Vec3::UnitY()) *
         Eigen::AngleAxisd(p[5], Vec3::UnitX()))
            .toRotationMatrix();
    ASSERT_TRUE(close(ypr_to_rotation(p[3], p[4], p[5]), expected, 1e-15, str(p)));
    ASSERT_TRUE(close(to_matrix(p).leftCols<3>(), expected, 1e-15, str(p)));
    ASSERT_EQ(to_matrix(p).col(3), p.head<3>()) << str(p);
  }
}

TEST(ConversionsTest, YprToRotationDerivativesMatchCentralDiffAndJets) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& ypr) {
    using T = typename std::decay_t<decltype(ypr)>::Scalar;
    const Mat3T<T> R = ypr_to_rotation(ypr[0], ypr[1], ypr[2]);
    return VecT<T, 9>(Eigen::Map<const VecT<T, 9>>(R.data()));
  };
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 ypr = random_ypr_pose(rng, i).tail<3>();
    Mat3 dy, dp, dr;
    ypr_to_rotation_derivatives(ypr[0], ypr[1], ypr[2], &dy, &dp, &dr);
    Mat<9, 3> J;
    J << Eigen::Map<Vec<9>>(dy.data()), Eigen::Map<Vec<9>>(dp.data()),
        Eigen::Map<Vec<9>>(dr.data());
    ASSERT_TRUE(matches_both_oracles(J, f, ypr, kCentralTol, kJetTol));
  }
}

TEST(ConversionsTest, YprToQuatGivesTheSameRotationAsEq218) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const Quat q = ypr_to_quat(p[3], p[4], p[5]);
    ASSERT_NEAR(q.norm(), 1.0, 1e-15) << str(p);
    ASSERT_TRUE(close(quat_to_rotation(q), ypr_to_rotation(p[3], p[4], p[5]), 1e-15, str(p)));
    const PoseQuat pq = to_quat(p);
    ASSERT_GE(pq[3], 0.0) << str(p);
    ASSERT_EQ(pq.head<3>(), p.head<3>());
    ASSERT_TRUE(close(to_matrix(pq), to_matrix(p), 1e-15, str(p)));
  }
}

TEST(ConversionsTest, ToQuatJacobianMatchesCentralDiffAndJetsIncludingSignFlips) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& p) { return to_quat(p); };
  int flips = 0;
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const Quat raw = ypr_to_quat(p[3], p[4], p[5]);
    if (std::abs(raw[0]) < 1e-5) continue;  // canonicalization is discontinuous at qr = 0
    flips += raw[0] < 0;
    Mat<7, 6> J;
    to_quat(p, &J);
    ASSERT_TRUE(matches_both_oracles(J, f, p, kCentralTol, kJetTol));
  }
  EXPECT_GT(flips, 10);  // the flip branch was exercised
}

TEST(ConversionsTest, YprToQuatJacobianMatchesExpandedEq28) {
  // The printed (2.8), with ccc = cos(ψ/2)cos(χ/2)cos(φ/2) etc. (ψ roll, χ pitch, φ yaw).
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 a = random_ypr_pose(rng, i).tail<3>();
    const double cf = std::cos(a[0] / 2), sf = std::sin(a[0] / 2), cx = std::cos(a[1] / 2),
                 sx = std::sin(a[1] / 2), cp = std::cos(a[2] / 2), sp = std::sin(a[2] / 2);
    auto t = [](double r, double p, double y) { return r * p * y; };
    const double ccc = t(cp, cx, cf), ccs = t(cp, cx, sf), csc = t(cp, sx, cf), css = t(cp, sx, sf),
                 scc = t(sp, cx, cf), scs = t(sp, cx, sf), ssc = t(sp, sx, cf), sss = t(sp, sx, sf);
    Mat<4, 3> printed;
    printed << (ssc - ccs) / 2, (scs - csc) / 2, (css - scc) / 2,  //
        -(csc + scs) / 2, -(ssc + ccs) / 2, (ccc + sss) / 2,       //
        (scc - css) / 2, (ccc - sss) / 2, (ccs - ssc) / 2,         //
        (ccc + sss) / 2, -(css + scc) / 2, -(csc + scs) / 2;
    ASSERT_TRUE(close(ypr_to_quat_jacobian(a[0], a[1], a[2]), printed, 1e-15, str(a)));
  }
}

TEST(ConversionsTest, ToYprJacobianMatchesCentralDiffAndJetsForNonUnitQuaternions) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& p) { return to_ypr(p); };
  int near_lock = 0;
  for (int i = 0; i < kTrials; ++i) {
    const PoseQuat p = random_quat_pose(rng, i);
    Mat<6, 7> J;
    const PoseYPR y = to_ypr(p, &J);
    const double cos_pitch = std::cos(y[4]);
    near_lock += cos_pitch < 1e-4;
    // Skip yaw/roll wrap-around at ±π, where central differences jump by 2π.
    if (M_PI - std::abs(y[3]) < 1e-3 || M_PI - std::abs(y[5]) < 1e-3) continue;
    const Mat<6, 7> J_cd = richardson_diff<6, 7>(f, p, step_for(cos_pitch));
    ASSERT_TRUE(close(J, J_cd, central_tol_for(cos_pitch), "central " + str(p)));
    ASSERT_TRUE(close(J, (jet_jacobian<6, 7>(f, p)), jet_tol_for(cos_pitch), "jet " + str(p)));
  }
  EXPECT_GT(near_lock, kTrials / 8);
}

TEST(ConversionsTest, ToYprAtExactGimbalLockReturnsTheBranchDerivative) {
  // At |Δ| = 1/2 the map is not differentiable; J is that of the branch formula:
  // yaw = 2·atan2(qz − qx, qr + qy) at +90°, 2·atan2(qz + qx, qr − qy) at −90° (with (1.7)),
  // pitch and roll rows zero.  On the lock set these equal (2.10)'s ∓2·atan(qx/qr).
  std::mt19937 rng(kSeed);
  auto f = [](const auto& p) { return to_ypr(p); };
  std::uniform_real_distribution<double> angle(-3.0, 3.0), scale(0.2, 5.0);
  for (int i = 0; i < kTrials; ++i) {
    const double sign = i % 2 ? 1.0 : -1.0;
    const double yaw = angle(rng);
    PoseQuat p;
    p << random_vec3(rng), scale(rng) * ypr_to_quat(yaw, sign * M_PI / 2, 0.0);
    Mat<6, 7> J;
    const PoseYPR y = to_ypr(p, &J);
    ASSERT_EQ(y[4], sign * M_PI / 2) << str(p);
    ASSERT_EQ(y[5], 0.0) << str(p);
    ASSERT_NEAR(angle_diff(y[3], yaw), 0.0, 1e-14) << str(p);
    ASSERT_TRUE(J.row(4).isZero() && J.row(5).isZero()) << J;
    ASSERT_TRUE(close(J, (jet_jacobian<6, 7>(f, p)), kJetTol, "jet " + str(p)));
    const Quat qn = p.tail<4>().normalized();
    ASSERT_NEAR(angle_diff(y[3], -2.0 * sign * std::atan(qn[1] / qn[0])), 0.0, 1e-14);  // (2.10)
    auto lock_yaw = [sign](const Vec7& x) {
      const Quat q = x.tail<4>().normalized();
      return Vec<1>(sign > 0 ? 2.0 * std::atan2(q[3] - q[1], q[0] + q[2])
                             : 2.0 * std::atan2(q[3] + q[1], q[0] - q[2]));
    };
    ASSERT_TRUE(close(J.row(3), (central_diff<1, 7>(lock_yaw, p)), kCentralTol, str(p)));
  }
}

TEST(ConversionsTest, YprToQuatToYprRoundTrips) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const PoseYPR back = to_ypr(to_quat(p));
    ASSERT_EQ(back.head<3>(), p.head<3>());
    // Near lock yaw and roll are individually ill-conditioned (error ~ ε / cos(pitch)).
    const double tol = 1e-14 / std::cos(p[4]);
    for (int k = 3; k < 6; ++k) ASSERT_NEAR(angle_diff(back[k], p[k]), 0.0, tol) << str(p);
  }
}

TEST(ConversionsTest, QuatToYprToQuatRoundTripsUpToSign) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseQuat p = random_quat_pose(rng, i);
    const PoseQuat back = to_quat(to_ypr(p));
    const Quat expected = quat_canonical(Quat(p.tail<4>().normalized()));
    ASSERT_TRUE(close(back.tail<4>(), expected, 1e-13, str(p)));
  }
}

TEST(ConversionsTest, MatrixToYprRoundTripsAndMatchesQuaternionRoute) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const PoseMat m = to_matrix(p);
    const PoseYPR back = to_ypr(m);
    const double tol = 1e-14 / std::cos(p[4]);
    for (int k = 3; k < 6; ++k) ASSERT_NEAR(angle_diff(back[k], p[k]), 0.0, tol) << str(p);
    const PoseYPR via_quat = to_ypr(to_quat(m));
    for (int k = 3; k < 6; ++k) ASSERT_NEAR(angle_diff(via_quat[k], back[k]), 0.0, tol) << str(p);
  }
}

TEST(ConversionsTest, YprNearAndAtGimbalLockReconstructsTheMatrix) {
  // Whatever branch is taken, matrix -> YPR -> matrix and quat -> YPR -> quat reproduce the input.
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (const double offset : {0.0, 1e-15, 1e-12, 1e-10, 1e-9, 1e-8, 1e-6, 1e-4}) {
    for (const double sign : {1.0, -1.0}) {
      for (int i = 0; i < 20; ++i) {
        PoseYPR p;
        p << random_vec3(rng), angle(rng), sign * (M_PI / 2 - offset), angle(rng);
        const PoseMat m = to_matrix(p);
        const PoseYPR from_m = to_ypr(m);
        // The lock branch (cos pitch < kGimbalLockCos) moves R by up to ~π·cos(pitch).
        const double tol = 1e-14 + 4 * offset;
        ASSERT_TRUE(close(to_matrix(from_m), m, tol, str(p)))
            << "offset " << offset << " got " << str(from_m);
        const PoseQuat pq = to_quat(p);
        const PoseYPR from_q = to_ypr(pq);
        ASSERT_TRUE(close(to_matrix(from_q), m, tol, str(p)))
            << "offset " << offset << " got " << str(from_q);
        ASSERT_TRUE(std::abs(from_m[4]) <= M_PI / 2 && std::abs(from_q[4]) <= M_PI / 2);
      }
    }
  }
}

TEST(ConversionsTest, RotationToYprUsesGimbalLockBranches) {
  // (2.21)/(2.23): at pitch = ∓90° roll is 0 and yaw absorbs yaw ∓ roll.
  for (const double yaw : {-2.5, -0.3, 0.0, 1.0, 3.0}) {
    for (const double roll : {-1.0, 0.0, 0.7}) {
      const Vec3 up = rotation_to_ypr(ypr_to_rotation(yaw, M_PI / 2, roll));
      EXPECT_EQ(up[1], M_PI / 2);
      EXPECT_EQ(up[2], 0.0);
      EXPECT_NEAR(angle_diff(up[0], yaw - roll), 0.0, 1e-15);
      const Vec3 down = rotation_to_ypr(ypr_to_rotation(yaw, -M_PI / 2, roll));
      EXPECT_EQ(down[1], -M_PI / 2);
      EXPECT_EQ(down[2], 0.0);
      EXPECT_NEAR(angle_diff(down[0], yaw + roll), 0.0, 1e-15);
    }
  }
}

TEST(ConversionsTest, QuatToYprUsesGimbalLockBranches) {
  // (2.10): Δ = ±1/2 → pitch = ±90°, roll = 0, yaw = ∓2·atan(qx/qr) (= yaw ∓ roll).
  for (const double yaw : {-2.5, -0.3, 0.0, 1.0, 3.0}) {
    for (const double roll : {-1.0, 0.0, 0.7}) {
      const Vec3 up = quat_to_ypr(ypr_to_quat(yaw, M_PI / 2, roll));
      EXPECT_EQ(up[1], M_PI / 2);
      EXPECT_EQ(up[2], 0.0);
      EXPECT_NEAR(angle_diff(up[0], yaw - roll), 0.0, 1e-15);
      const Vec3 down = quat_to_ypr(ypr_to_quat(yaw, -M_PI / 2, roll));
      EXPECT_EQ(down[1], -M_PI / 2);
      EXPECT_EQ(down[2], 0.0);
      EXPECT_NEAR(angle_diff(down[0], yaw + roll), 0.0, 1e-15);
    }
  }
}

// The printed (2.20)-(2.23), literally: the oracle for rotation_to_ypr.
Vec3 printed_rotation_to_ypr(const Mat3& p) {
  const double pitch = std::atan2(-p(2, 0), std::hypot(p(0, 0), p(1, 0)));  // (2.20)
  if (std::abs(pitch - M_PI / 2) < 1e-12) return Vec3(std::atan2(p(1, 2), p(0, 2)), pitch, 0);
  if (std::abs(pitch + M_PI / 2) < 1e-12) return Vec3(std::atan2(-p(1, 2), -p(0, 2)), pitch, 0);
  return Vec3(std::atan2(p(1, 0), p(0, 0)), pitch, std::atan2(p(2, 1), p(2, 2)));  // (2.22)
}

// The printed (2.9) for unit q, with atan2 in place of the printed tan⁻¹ of a ratio.
Vec3 printed_quat_to_ypr(const Quat& q) {
  const double r = q[0], x = q[1], y = q[2], z = q[3];
  return Vec3(std::atan2(2 * (r * z + x * y), 1 - 2 * (y * y + z * z)),
              std::asin(2 * (r * y - x * z)),
              std::atan2(2 * (r * x + y * z), 1 - 2 * (x * x + y * y)));
}

TEST(ConversionsTest, RotationToYprAgreesWithPrintedEq220To223) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const Mat3 R = ypr_to_rotation(p[3], p[4], p[5]);
    // The printed branches are accurate to ~ε/cos(pitch).
    const double tol = 1e-15 / std::cos(p[4]);
    const Vec3 got = rotation_to_ypr(R), expected = printed_rotation_to_ypr(R);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(angle_diff(got[k], expected[k]), 0.0, tol) << str(p);
    const Vec3 from_q = printed_quat_to_ypr(ypr_to_quat(p[3], p[4], p[5]));
    if (std::cos(p[4]) > 1e-2) {  // asin(2Δ) is accurate only away from lock
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(angle_diff(got[k], from_q[k]), 0.0, 1e-13) << str(p);
    }
  }
  for (const double sign : {1.0, -1.0}) {  // exact lock: (2.21), (2.23)
    for (int i = 0; i < 20; ++i) {
      const Mat3 R = ypr_to_rotation(angle(rng), sign * M_PI / 2, angle(rng));
      const Vec3 got = rotation_to_ypr(R), expected = printed_rotation_to_ypr(R);
      ASSERT_EQ(got[1], sign * M_PI / 2);
      ASSERT_EQ(got[2], 0.0);
      ASSERT_NEAR(angle_diff(got[0], expected[0]), 0.0, 1e-15);
    }
  }
}

TEST(ConversionsTest, NearGimbalLockHalfAngleFormIsMoreAccurateThanPrintedBranches) {
  // Documents why rotation_to_ypr does not evaluate (2.22) literally: for a rotation matrix with
  // rounding errors ~ε in its entries (here from (2.19)), 1e-7 from +90° the printed formulas
  // reconstruct R only to ~ε/1e-7, the half-angle form to ~ε.
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  double worst_printed = 0, worst_ours = 0;
  for (int i = 0; i < 200; ++i) {
    const Mat3 R = quat_to_rotation(ypr_to_quat(angle(rng), M_PI / 2 - 1e-7, angle(rng)));
    const Vec3 a = printed_rotation_to_ypr(R), b = rotation_to_ypr(R);
    worst_printed =
        std::max(worst_printed, (ypr_to_rotation(a[0], a[1], a[2]) - R).cwiseAbs().maxCoeff());
    worst_ours =
        std::max(worst_ours, (ypr_to_rotation(b[0], b[1], b[2]) - R).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_ours, 2e-15);
  EXPECT_GT(worst_printed, 100 * worst_ours);
}

TEST(ConversionsTest, MatrixToQuatIsShepperdAndRoundTrips) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseQuat p = random_quat_pose(rng, i);
    const PoseMat m = to_matrix(p);
    ASSERT_TRUE(close((m.leftCols<3>().transpose() * m.leftCols<3>()).eval(), Mat3::Identity(),
                      4e-15, str(p)));
    const PoseQuat back = to_quat(m);
    ASSERT_GE(back[3], 0.0);
    ASSERT_EQ(back.head<3>(), p.head<3>());
    ASSERT_TRUE(
        close(back.tail<4>(), quat_canonical(Quat(p.tail<4>().normalized())), 1e-15, str(p)));
  }
}

TEST(ConversionsTest, ToHomogeneousAppendsTheUnitRow) {
  std::mt19937 rng(kSeed);
  const PoseMat m = to_matrix(PoseYPR(random_ypr_pose(rng, 1)));
  const Mat4 h = to_homogeneous(m);
  EXPECT_EQ(h.topRows<3>(), m);
  EXPECT_EQ(h.row(3), Eigen::RowVector4d(0, 0, 0, 1));
}

// ---- checked entry points ----

TEST(ConversionsTest, CheckedYprPoseAcceptsFiniteAndRejectsNonFinite) {
  const PoseYPR good = (PoseYPR() << 1, 2, 3, 0.1, -0.2, 3.0).finished();
  EXPECT_EQ(checked_ypr_pose(good), good);
  for (int k = 0; k < 6; ++k) {
    for (const double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()}) {
      PoseYPR p = good;
      p[k] = bad;
      EXPECT_THROW(checked_ypr_pose(p), InvalidValueError) << k;
    }
  }
}

TEST(ConversionsTest, CheckedQuatPoseNormalizesAndCanonicalizes) {
  PoseQuat p;
  p << 1, 2, 3, -2, 0.4, -0.6, 1.0;
  const PoseQuat out = checked_quat_pose(p);
  EXPECT_EQ(out.head<3>(), p.head<3>());
  EXPECT_NEAR(out.tail<4>().norm(), 1.0, 1e-15);
  EXPECT_GE(out[3], 0.0);
  EXPECT_TRUE(close(out.tail<4>(), (-p.tail<4>().normalized()).eval(), 1e-15, "canonical"));
  // Tiny but representable quaternions are fine.
  p.tail<4>() << 1e-200, 0, 0, 1e-200;
  EXPECT_NEAR(checked_quat_pose(p).tail<4>().norm(), 1.0, 1e-15);
}

TEST(ConversionsTest, CheckedQuatPoseRejectsZeroAndNonFinite) {
  PoseQuat p;
  p << 1, 2, 3, 0, 0, 0, 0;
  EXPECT_THROW(checked_quat_pose(p), InvalidValueError);
  try {
    checked_quat_pose(p);
  } catch (const InvalidValueError& e) {
    EXPECT_NE(std::string(e.what()).find("zero"), std::string::npos) << e.what();
  }
  const PoseQuat good = (PoseQuat() << 1, 2, 3, 1, 0, 0, 0).finished();
  for (int k = 0; k < 7; ++k) {
    for (const double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      PoseQuat q = good;
      q[k] = bad;
      EXPECT_THROW(checked_quat_pose(q), InvalidValueError) << k;
    }
  }
  // InvalidValueError is an InputError: callers may catch the base.
  EXPECT_THROW(checked_quat_pose(p), InputError);
}

TEST(ConversionsTest, CheckedPoseMatrixAcceptsRotationsAndRejectsBadMatrices) {
  std::mt19937 rng(kSeed);
  const PoseMat good = to_matrix(PoseQuat(random_quat_pose(rng, 1)));
  EXPECT_EQ(checked_pose_matrix(good), good);

  PoseMat scaled = good;
  scaled.leftCols<3>() *= 1.01;  // not orthonormal
  EXPECT_THROW(checked_pose_matrix(scaled), InvalidValueError);
  EXPECT_NO_THROW(checked_pose_matrix(scaled, 0.05));  // within a loose tolerance

  PoseMat reflected = good;
  reflected.col(0) *= -1.0;  // orthonormal, det = −1
  EXPECT_THROW(checked_pose_matrix(reflected), InvalidValueError);
  try {
    checked_pose_matrix(reflected);
  } catch (const InvalidValueError& e) {
    EXPECT_NE(std::string(e.what()).find("det"), std::string::npos) << e.what();
  }

  PoseMat sheared = good;
  sheared(0, 1) += 1e-3;
  EXPECT_THROW(checked_pose_matrix(sheared), InvalidValueError);

  for (int k = 0; k < 12; ++k) {
    PoseMat m = good;
    m.data()[k] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(checked_pose_matrix(m), InvalidValueError) << k;
    m.data()[k] = std::numeric_limits<double>::infinity();
    EXPECT_THROW(checked_pose_matrix(m), InvalidValueError) << k;
  }
  EXPECT_THROW(checked_pose_matrix(good, -1.0), InvalidValueError);
  EXPECT_THROW(checked_pose_matrix(good, std::numeric_limits<double>::quiet_NaN()),
               InvalidValueError);
  EXPECT_THROW(checked_pose_matrix(PoseMat::Zero()), InvalidValueError);
}

}  // namespace
}  // namespace se3ba::testing
