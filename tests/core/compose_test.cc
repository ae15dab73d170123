// Tests for compose.h: pose ⊕ point (§3), point ⊖ pose (§4), pose ⊕ pose (§5), inverse (§6) in
// the 3D+YPR and 3D+Quat forms, every Jacobian against central differences and Jets.
#include "se3ba/core/compose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/random_poses.h"
#include "se3ba/core/conversions.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr int kTrials = 200;
constexpr double kCentralTol = 1e-7;
constexpr double kJetTol = 1e-11;

// Random quaternion pose with |q| in [0.2, 5] and random sign of q (qr < 0 half of the time).
PoseQuat random_quat_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> scale(0.2, 5.0);
  const double sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
  PoseQuat p;
  p << random_vec3(rng, 5.0), sign * scale(rng) * random_quat(rng);
  return p;
}

// A result angle triple is safe for central differences: no ±π wrap, not near gimbal lock.
bool smooth_ypr(const Vec3& ypr) {
  return M_PI - std::abs(ypr[0]) > 1e-3 && M_PI - std::abs(ypr[2]) > 1e-3 &&
         std::cos(ypr[1]) > 1e-3;
}

TEST(ComposeTest, QuatRotateJacobiansAreDerivativesOfEq219WithoutNormalization) {
  std::mt19937 rng(kSeed);
  auto rotate = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return Vec3T<T>(quat_to_rotation(QuatT<T>(x.template head<4>())) * x.template tail<3>());
  };
  auto rotate_inverse = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return Vec3T<T>(quat_to_rotation(QuatT<T>(x.template head<4>())).transpose() *
                    x.template tail<3>());
  };
  for (int i = 0; i < kTrials; ++i) {
    Vec<7> x;
    x << random_quat_pose(rng).tail<4>(), random_vec3(rng, 10.0);
    const Quat q = x.head<4>();
    const Vec3 a = x.tail<3>();
    const Mat<3, 7> J = jet_jacobian<3, 7>(rotate, x),
                    J_inv = jet_jacobian<3, 7>(rotate_inverse, x);
    ASSERT_TRUE(close(quat_rotate_jacobian(q, a), J.leftCols<4>(), kJetTol, str(x)));
    ASSERT_TRUE(close(quat_rotate_inverse_jacobian(q, a), J_inv.leftCols<4>(), kJetTol, str(x)));
    ASSERT_TRUE(close(quat_rotate_jacobian(q, a), (central_diff<3, 7>(rotate, x)).leftCols<4>(),
                      kCentralTol, str(x)));
  }
}

// ---- §3: pose ⊕ point ----

TEST(ComposeTest, ComposePointYprMatchesMatrixForm) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const Vec3 a = random_vec3(rng, 10.0);
    const PoseMat m = to_matrix(p);
    ASSERT_TRUE(close(compose_point(p, a), (m.leftCols<3>() * a + m.col(3)).eval(), 1e-15, str(p)));
  }
}

TEST(ComposeTest, ComposePointYprJacobiansMatchCentralDiffAndJets) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return compose_point(PoseYPRT<T>(x.template head<6>()), Vec3T<T>(x.template tail<3>()));
  };
  for (int i = 0; i < kTrials; ++i) {
    Vec<9> x;
    x << random_ypr_pose(rng, i), random_vec3(rng, 10.0);
    Mat<3, 6> J_p;
    Mat3 J_a;
    compose_point(PoseYPR(x.head<6>()), Vec3(x.tail<3>()), &J_p, &J_a);
    Mat<3, 9> J;
    J << J_p, J_a;
    ASSERT_TRUE(matches_both_oracles(J, f, x, kCentralTol, kJetTol));
  }
}

TEST(ComposeTest, ComposePointYprJacobianMatchesExpandedEq32) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    const Vec3 a = random_vec3(rng, 10.0);
    const double cf = std::cos(p[3]), sf = std::sin(p[3]), cx = std::cos(p[4]), sx = std::sin(p[4]),
                 cp = std::cos(p[5]), sp = std::sin(p[5]);
    const double ax = a[0], ay = a[1], az = a[2];
    Mat<3, 6> printed;
    printed.leftCols<3>().setIdentity();
    printed.rightCols<3>() << -ax * sf * cx + ay * (-sf * sx * sp - cf * cp) +
                                  az * (-sf * sx * cp + cf * sp),
        -ax * cf * sx + ay * (cf * cx * sp) + az * (cf * cx * cp),
        ay * (cf * sx * cp + sf * sp) + az * (-cf * sx * sp + sf * cp),  //
        ax * cf * cx + ay * (cf * sx * sp - sf * cp) + az * (cf * sx * cp + sf * sp),
        -ax * sf * sx + ay * (sf * cx * sp) + az * (sf * cx * cp),
        ay * (sf * sx * cp - cf * sp) + az * (-sf * sx * sp - cf * cp),  //
        0.0, -ax * cx - ay * sx * sp - az * sx * cp, ay * cx * cp - az * cx * sp;
    Mat<3, 6> J;
    compose_point(p, a, &J);
    ASSERT_TRUE(close(J, printed, 1e-14, str(p)));
  }
}

TEST(ComposeTest, ComposePointQuatJacobiansMatchCentralDiffAndJetsForNonUnitQuaternions) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return compose_point(PoseQuatT<T>(x.template head<7>()), Vec3T<T>(x.template tail<3>()));
  };
  for (int i = 0; i < kTrials; ++i) {
    Vec<10> x;
    x << random_quat_pose(rng), random_vec3(rng, 10.0);
    Mat<3, 7> J_p;
    Mat3 J_a;
    const Vec3 out = compose_point(PoseQuat(x.head<7>()), Vec3(x.tail<3>()), &J_p, &J_a);
    ASSERT_TRUE(close(out, (to_matrix(PoseQuat(x.head<7>())) * x.tail<3>().homogeneous()).eval(),
                      1e-14, str(x)));
    Mat<3, 10> J;
    J << J_p, J_a;
    ASSERT_TRUE(matches_both_oracles(J, f, x, kCentralTol, kJetTol));
  }
}

TEST(ComposeTest, ComposePointQuatJacobianMatchesPrintedEq39AtTheNormalizedQuaternion) {
  // (3.9) is right once its left factor is evaluated at q' = q/|q| (the printed text writes q).
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseQuat p = random_quat_pose(rng);
    const Vec3 a = random_vec3(rng, 10.0);
    Mat4 J_n;
    const Quat q = quat_normalize(Quat(p.tail<4>()), &J_n);
    const double r = q[0], x = q[1], y = q[2], z = q[3], ax = a[0], ay = a[1], az = a[2];
    Mat<3, 4> printed;
    printed << -z * ay + y * az, y * ay + z * az, -2 * y * ax + x * ay + r * az,
        -2 * z * ax - r * ay + x * az,  //
        z * ax - x * az, y * ax - 2 * x * ay - r * az, x * ax + z * az,
        r * ax - 2 * z * ay + y * az,  //
        -y * ax + x * ay, z * ax + r * ay - 2 * x * az, -r * ax + z * ay - 2 * y * az,
        x * ax + y * ay;
    printed *= 2.0;
    Mat<3, 7> J;
    compose_point(p, a, &J);
    ASSERT_TRUE(close(J.rightCols<4>(), (printed * J_n).eval(), 1e-13, str(p)));
  }
}

// ---- §4: point ⊖ pose ----

TEST(ComposeTest, InverseComposePointUndoesComposePoint) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR py = random_ypr_pose(rng, i);
    const PoseQuat pq = random_quat_pose(rng);
    const Vec3 a = random_vec3(rng, 10.0);
    ASSERT_TRUE(close(inverse_compose_point(compose_point(py, a), py), a, 1e-14, str(py)));
    ASSERT_TRUE(close(compose_point(py, inverse_compose_point(a, py)), a, 1e-14, str(py)));
    ASSERT_TRUE(close(inverse_compose_point(compose_point(pq, a), pq), a, 1e-14, str(pq)));
    ASSERT_TRUE(close(compose_point(pq, inverse_compose_point(a, pq)), a, 1e-14, str(pq)));
  }
}

TEST(ComposeTest, InverseComposePointYprJacobiansMatchCentralDiffAndJets) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return inverse_compose_point(Vec3T<T>(x.template head<3>()), PoseYPRT<T>(x.template tail<6>()));
  };
  for (int i = 0; i < kTrials; ++i) {
    Vec<9> x;
    x << random_vec3(rng, 10.0), random_ypr_pose(rng, i);
    Mat3 J_a;
    Mat<3, 6> J_p;
    inverse_compose_point(Vec3(x.head<3>()), PoseYPR(x.tail<6>()), &J_a, &J_p);
    Mat<3, 9> J;
    J << J_a, J_p;
    ASSERT_TRUE(matches_both_oracles(J, f, x, kCentralTol, kJetTol));
  }
}

TEST(ComposeTest, InverseComposePointQuatJacobiansMatchCentralDiffAndJetsForNonUnitQuaternions) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return inverse_compose_point(Vec3T<T>(x.template head<3>()),
                                 PoseQuatT<T>(x.template tail<7>()));
  };
  for (int i = 0; i < kTrials; ++i) {
    Vec<10> x;
    x << random_vec3(rng, 10.0), random_quat_pose(rng);
    Mat3 J_a;
    Mat<3, 7> J_p;
    inverse_compose_point(Vec3(x.head<3>()), PoseQuat(x.tail<7>()), &J_a, &J_p);
    Mat<3, 10> J;
    J << J_a, J_p;
    ASSERT_TRUE(matches_both_oracles(J, f, x, kCentralTol, kJetTol));
  }
}

// The printed (4.1) and (4.5), literally (unit q): they use R(q) where R(q)ᵀ is meant.
Vec3 printed_eq41(const Vec3& a, const PoseQuat& p) {
  const double r = p[3], x = p[4], y = p[5], z = p[6];
  const Vec3 d = a - p.head<3>();
  return d + 2 * Vec3(-(y * y + z * z) * d[0] + (x * y - r * z) * d[1] + (r * y + x * z) * d[2],
                      (r * z + x * y) * d[0] - (x * x + z * z) * d[1] + (y * z - r * x) * d[2],
                      (x * z - r * y) * d[0] + (r * x + y * z) * d[1] - (x * x + y * y) * d[2]);
}

Mat<3, 4> printed_eq45_left_factor(const Vec3& a, const PoseQuat& p) {
  const double r = p[3], x = p[4], y = p[5], z = p[6];
  const double dx = a[0] - p[0], dy = a[1] - p[1], dz = a[2] - p[2];
  Mat<3, 4> m;
  m << 2 * y * dz - 2 * z * dy, 2 * y * dy + 2 * z * dz, 2 * x * dy - 4 * y * dx + 2 * r * dz,
      2 * x * dz - 2 * r * dy - 4 * z * dx,  //
      2 * z * dx - 2 * x * dz, 2 * y * dx - 4 * x * dy - 2 * r * dz, 2 * x * dx + 2 * z * dz,
      2 * r * dx - 4 * z * dy + 2 * y * dz,  //
      2 * x * dy - 2 * y * dx, 2 * z * dx + 2 * r * dy - 4 * x * dz,
      2 * z * dy - 2 * r * dx - 4 * y * dz, 2 * x * dx + 2 * y * dy;
  return m;
}

TEST(ComposeTest, PrintedEq41And45RotateTheWrongWayButEq43And44AreRight) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    PoseQuat p = random_quat_pose(rng);
    p.tail<4>().normalize();
    const Vec3 a = random_vec3(rng, 10.0);
    Mat3 J_a;
    Mat<3, 7> J_p;
    const Vec3 ours = inverse_compose_point(a, p, &J_a, &J_p);
    const Mat3 R = quat_to_rotation(Quat(p.tail<4>()));
    // (4.1) as printed computes R·(a − t), i.e. the inverse rotation of the one intended ...
    ASSERT_TRUE(close(printed_eq41(a, p), (R * (a - p.head<3>())).eval(), 1e-13, str(p)));
    ASSERT_GT((printed_eq41(a, p) - ours).norm(), 1e-3) << str(p);
    // ... while (4.3) = Rᵀ and the left block of (4.4) = −Rᵀ agree with a ⊖ p.
    ASSERT_TRUE(close(J_a, R.transpose().eval(), 1e-15, str(p)));
    ASSERT_TRUE(close(J_p.leftCols<3>(), (-R.transpose()).eval(), 1e-15, str(p)));
    // (4.5) as printed is (3.9) with a → a − t: the derivative of the printed (4.1).  The
    // correct factor is it with qr → −qr (the ∂/∂qr column negated).
    Mat4 J_n;
    quat_normalize(Quat(p.tail<4>()), &J_n);
    const Mat<3, 4> printed = printed_eq45_left_factor(a, p);
    ASSERT_GT(relative_error((printed * J_n).eval(), J_p.rightCols<4>()), 1e-3) << str(p);
    PoseQuat p_conj = p;
    p_conj[3] = -p[3];
    Mat<3, 4> corrected = printed_eq45_left_factor(a, p_conj);
    corrected.col(0) *= -1.0;
    ASSERT_TRUE(close((corrected * J_n).eval(), J_p.rightCols<4>(), 1e-13, str(p)));
  }
}

TEST(ComposeTest, InverseComposePointEqualsComposePointWithInversePose) {
  // §4.4: a ⊖ p = (⊖p) ⊕ a.
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR py = random_ypr_pose(rng, i);
    const PoseQuat pq = random_quat_pose(rng);
    const Vec3 a = random_vec3(rng, 10.0);
    ASSERT_TRUE(close(inverse_compose_point(a, py), compose_point(inverse(py), a), 1e-13, str(py)));
    ASSERT_TRUE(close(inverse_compose_point(a, pq), compose_point(inverse(pq), a), 1e-13, str(pq)));
  }
}

// ---- §5: pose ⊕ pose ----

TEST(ComposeTest, ComposeMatchesMatrixProduct) {
  std::mt19937 rng(kSeed);
  auto product = [](const PoseMat& a, const PoseMat& b) {
    return PoseMat((to_homogeneous(a) * to_homogeneous(b)).topRows<3>());
  };
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR y1 = random_ypr_pose(rng, i), y2 = random_ypr_pose(rng, i + 1);
    ASSERT_TRUE(close(to_matrix(compose(y1, y2)), product(to_matrix(y1), to_matrix(y2)), 1e-13,
                      str(y1) + " | " + str(y2)));
    const PoseQuat q1 = random_quat_pose(rng), q2 = random_quat_pose(rng);
    const PoseQuat q = compose(q1, q2);
    ASSERT_GE(q[3], 0.0);
    ASSERT_NEAR(q.tail<4>().norm(), 1.0, 1e-15);
    ASSERT_TRUE(close(to_matrix(q), product(to_matrix(q1), to_matrix(q2)), 1e-13,
                      str(q1) + " | " + str(q2)));
  }
}

TEST(ComposeTest, ComposeYprJacobiansMatchCentralDiffAndJets) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return compose(PoseYPRT<T>(x.template head<6>()), PoseYPRT<T>(x.template tail<6>()));
  };
  int tested = 0;
  for (int i = 0; i < kTrials; ++i) {
    Vec<12> x;
    x << random_ypr_pose(rng, i), random_ypr_pose(rng, i + 2 * (i % 2));
    Mat6 J_1, J_2;
    const PoseYPR out = compose(PoseYPR(x.head<6>()), PoseYPR(x.tail<6>()), &J_1, &J_2);
    if (!smooth_ypr(out.tail<3>())) continue;
    ++tested;
    Mat<6, 12> J;
    J << J_1, J_2;
    ASSERT_TRUE(matches_both_oracles(J, f, x, kCentralTol, kJetTol));
  }
  EXPECT_GT(tested, kTrials * 9 / 10);
}

TEST(ComposeTest, ComposeQuatJacobiansMatchCentralDiffAndJetsIncludingSignFlips) {
  // The result is canonicalized; where q1'·q2' has qr < 0 the quaternion rows of both
  // Jacobians must flip sign with it.
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return compose(PoseQuatT<T>(x.template head<7>()), PoseQuatT<T>(x.template tail<7>()));
  };
  int flips = 0;
  for (int i = 0; i < kTrials; ++i) {
    Vec<14> x;
    x << random_quat_pose(rng), random_quat_pose(rng);
    const Quat raw =
        quat_multiply(Quat(x.segment<4>(3).normalized()), Quat(x.segment<4>(10).normalized()));
    if (std::abs(raw[0]) < 1e-4) continue;  // canonicalization is discontinuous at qr = 0
    flips += raw[0] < 0;
    Mat7 J_1, J_2;
    compose(PoseQuat(x.head<7>()), PoseQuat(x.tail<7>()), &J_1, &J_2);
    Mat<7, 14> J;
    J << J_1, J_2;
    ASSERT_TRUE(matches_both_oracles(J, f, x, kCentralTol, kJetTol));
  }
  EXPECT_GT(flips, kTrials / 4);
}

TEST(ComposeTest, ComposeQuatJacobianNormalizesAtTheProductNotAtTheInputs) {
  // (5.7) as printed applies ∂f_qn/∂p evaluated at p1 (resp. p2) after ∂f_qc/∂p1; the chain rule
  // for p = f_qn(f_qc(p1, p2)) needs it at f_qc(p1, p2).  For non-unit inputs they differ.
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseQuat p1 = random_quat_pose(rng), p2 = random_quat_pose(rng);
    Mat7 J_1;
    const PoseQuat p = compose(p1, p2, &J_1);
    const Quat q1 = p1.tail<4>(), q2 = p2.tail<4>();
    Mat4 J_q_q1, J_n_at_product, J_n_at_q1;
    const Quat raw = quat_multiply(q1, q2, &J_q_q1);
    quat_normalize(raw, &J_n_at_product);
    quat_normalize(q1, &J_n_at_q1);
    const double s = raw[0] < 0 ? -1.0 : 1.0;
    ASSERT_TRUE(
        close(J_1.bottomRightCorner<4, 4>(), (s * J_n_at_product * J_q_q1).eval(), 1e-12, str(p)));
    const double n2 = q2.norm();
    if (std::abs(n2 - 1.0) > 0.1) {
      ASSERT_GT(relative_error((s * J_n_at_q1 * J_q_q1).eval(), J_1.bottomRightCorner<4, 4>()),
                1e-3)
          << str(p1);
    }
  }
}

TEST(ComposeTest, ComposeIsAssociative) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR a = random_ypr_pose(rng, i), b = random_ypr_pose(rng, i + 1),
                  c = random_ypr_pose(rng, i + 2);
    ASSERT_TRUE(close(to_matrix(compose(compose(a, b), c)), to_matrix(compose(a, compose(b, c))),
                      1e-13, str(a)));
    const PoseQuat p = random_quat_pose(rng), q = random_quat_pose(rng), r = random_quat_pose(rng);
    const PoseQuat left = compose(compose(p, q), r), right = compose(p, compose(q, r));
    ASSERT_TRUE(close(left, right, 1e-13, str(p)));  // both canonical: equal, not just ±
  }
}

TEST(ComposeTest, ComposePointOfComposedPoseChains) {
  // compose_point(p1 ⊕ p2, a) = compose_point(p1, compose_point(p2, a)).
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR y1 = random_ypr_pose(rng, i), y2 = random_ypr_pose(rng, i + 1);
    const PoseQuat q1 = random_quat_pose(rng), q2 = random_quat_pose(rng);
    const Vec3 a = random_vec3(rng, 10.0);
    ASSERT_TRUE(close(compose_point(compose(y1, y2), a), compose_point(y1, compose_point(y2, a)),
                      1e-13, str(y1)));
    ASSERT_TRUE(close(compose_point(compose(q1, q2), a), compose_point(q1, compose_point(q2, a)),
                      1e-13, str(q1)));
  }
}

// ---- §6: inverse ----

TEST(ComposeTest, ComposeWithInverseIsIdentity) {
  std::mt19937 rng(kSeed);
  const PoseQuat identity_quat = (PoseQuat() << 0, 0, 0, 1, 0, 0, 0).finished();
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR y = random_ypr_pose(rng, i);
    ASSERT_TRUE(close(to_matrix(compose(y, inverse(y))), to_matrix(PoseYPR(PoseYPR::Zero())), 1e-13,
                      str(y)));
    ASSERT_TRUE(close(to_matrix(compose(inverse(y), y)), to_matrix(PoseYPR(PoseYPR::Zero())), 1e-13,
                      str(y)));
    const PoseQuat q = random_quat_pose(rng);
    ASSERT_TRUE(close(compose(q, inverse(q)), identity_quat, 1e-13, str(q)));
    ASSERT_TRUE(close(compose(inverse(q), q), identity_quat, 1e-13, str(q)));
    ASSERT_GE(inverse(q)[3], 0.0);
    ASSERT_NEAR(inverse(q).tail<4>().norm(), 1.0, 1e-15);
  }
}

TEST(ComposeTest, InverseMatchesMatrixInverse) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR y = random_ypr_pose(rng, i);
    const Mat4 expected = to_homogeneous(to_matrix(y)).inverse();
    ASSERT_TRUE(close(to_homogeneous(to_matrix(inverse(y))), expected, 1e-13, str(y)));
    const PoseQuat q = random_quat_pose(rng);
    ASSERT_TRUE(close(to_homogeneous(to_matrix(inverse(q))),
                      to_homogeneous(to_matrix(q)).inverse().eval(), 1e-13, str(q)));
  }
}

TEST(ComposeTest, InverseYprJacobianMatchesCentralDiffAndJets) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& p) { return inverse(p); };
  int tested = 0;
  for (int i = 0; i < kTrials; ++i) {
    const PoseYPR p = random_ypr_pose(rng, i);
    Mat6 J;
    const PoseYPR out = inverse(p, &J);
    if (!smooth_ypr(out.tail<3>())) continue;
    ++tested;
    ASSERT_TRUE(matches_both_oracles(J, f, p, kCentralTol, kJetTol));
  }
  EXPECT_GT(tested, kTrials * 9 / 10);
}

TEST(ComposeTest, InverseQuatJacobianMatchesCentralDiffAndJetsIncludingSignFlips) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& p) { return inverse(p); };
  int flips = 0;
  for (int i = 0; i < kTrials; ++i) {
    const PoseQuat p = random_quat_pose(rng);
    if (std::abs(p[3]) < 1e-4) continue;
    flips += p[3] < 0;  // conj keeps qr: the result flips exactly when the input has qr < 0
    Mat7 J;
    inverse(p, &J);
    ASSERT_TRUE(matches_both_oracles(J, f, p, kCentralTol, kJetTol));
  }
  EXPECT_GT(flips, kTrials / 4);
}

TEST(ComposeTest, JacobianPointersMayBeNull) {
  // T is deduced from the values, so a plain nullptr selects "no Jacobian" for any argument.
  std::mt19937 rng(kSeed);
  const PoseQuat p = random_quat_pose(rng);
  const Vec3 a = random_vec3(rng);
  Mat3 J_a;
  Mat<3, 7> J_p;
  const Vec3 full = compose_point(p, a, &J_p, &J_a);
  EXPECT_EQ(compose_point(p, a, nullptr, &J_a), full);
  EXPECT_EQ(J_a, quat_to_rotation(Quat(p.tail<4>().normalized())));
  Mat7 J_2;
  EXPECT_EQ(compose(p, p, nullptr, &J_2), compose(p, p));
}

}  // namespace
}  // namespace se3ba::testing
