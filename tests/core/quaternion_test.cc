// Tests for quaternion.h: normalization (1.6)-(1.7), canonical sign, Hamilton product,
// rotation <-> quaternion (2.19) and Shepperd's method.
#include "se3ba/core/quaternion.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <sstream>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/random_poses.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr int kTrials = 200;
constexpr double kCentralTol = 1e-8;
constexpr double kJetTol = 1e-12;

// Unit quaternion of a rotation of angle `angle` about unit `axis`.
Quat axis_angle_quat(const Vec3& axis, double angle) {
  Quat q;
  q << std::cos(angle / 2), std::sin(angle / 2) * axis.normalized();
  return q;
}

Quat to_eigen_order(const Eigen::Quaterniond& e) { return Quat(e.w(), e.x(), e.y(), e.z()); }

TEST(QuaternionTest, NormalizeGivesUnitQuaternionWithSameDirection) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat q = random_nonunit_quat(rng);
    const Quat qn = quat_normalize(q);
    ASSERT_NEAR(qn.norm(), 1.0, 1e-15) << str(q);
    ASSERT_NEAR(qn.dot(q), q.norm(), 1e-13 * q.norm()) << str(q);
  }
}

TEST(QuaternionTest, NormalizeJacobianMatchesCentralDiffAndJets) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& q) { return quat_normalize(q); };
  for (int i = 0; i < kTrials; ++i) {
    const Quat q = random_nonunit_quat(rng);
    Mat4 J;
    quat_normalize(q, &J);
    ASSERT_TRUE(matches_both_oracles(J, f, q, kCentralTol, kJetTol));
  }
}

TEST(QuaternionTest, NormalizeJacobianMatchesExpandedEq17) {
  // The expanded (1.7): diagonal Σ_{j≠i} q_j², off-diagonal −q_i·q_j, over |q|³.
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat q = random_nonunit_quat(rng);
    Mat4 expanded;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        expanded(r, c) = r == c ? q.squaredNorm() - q[r] * q[r] : -q[r] * q[c];
      }
    }
    expanded /= std::pow(q.squaredNorm(), 1.5);
    Mat4 J;
    quat_normalize(q, &J);
    ASSERT_TRUE(close(J, expanded, 1e-14, str(q)));
  }
}

TEST(QuaternionTest, CanonicalHasNonNegativeScalarAndItsJacobianFlipsWithIt) {
  std::mt19937 rng(kSeed);
  int flips = 0;
  for (int i = 0; i < kTrials; ++i) {
    const Quat q = random_nonunit_quat(rng);
    Mat4 J;
    const Quat qc = quat_canonical(q, &J);
    ASSERT_GE(qc[0], 0.0) << str(q);
    const double s = q[0] < 0 ? -1.0 : 1.0;
    flips += s < 0;
    ASSERT_EQ(qc, Quat(s * q)) << str(q);
    ASSERT_EQ(J, Mat4(s * Mat4::Identity())) << str(q);
    // Away from qr = 0 the map is locally linear: J is its derivative.
    auto f = [](const auto& x) { return quat_canonical(x); };
    ASSERT_TRUE(close(J, (central_diff<4, 4>(f, q, 1e-9)), 1e-6, str(q)));
  }
  EXPECT_GT(flips, kTrials / 4);
}

TEST(QuaternionTest, MultiplyJacobiansMatchCentralDiffAndJets) {
  std::mt19937 rng(kSeed);
  auto f = [](const auto& ab) {
    using T = typename std::decay_t<decltype(ab)>::Scalar;
    return quat_multiply(QuatT<T>(ab.template head<4>()), QuatT<T>(ab.template tail<4>()));
  };
  for (int i = 0; i < kTrials; ++i) {
    const Quat a = random_nonunit_quat(rng), b = random_nonunit_quat(rng);
    Vec<8> ab;
    ab << a, b;
    Mat4 J_a, J_b;
    quat_multiply(a, b, &J_a, &J_b);
    Mat<4, 8> J;
    J << J_a, J_b;
    ASSERT_TRUE(matches_both_oracles(J, f, ab, kCentralTol, kJetTol));
  }
}

TEST(QuaternionTest, MultiplyJacobiansMatchPrintedEq58And59) {
  // (5.8): ∂(q1·q2)/∂q1 = Q_R(q2);  (5.9): ∂(q1·q2)/∂q2 = Q_L(q1), entries as printed.
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat a = random_nonunit_quat(rng), b = random_nonunit_quat(rng);
    Mat4 eq58, eq59;
    eq58 << b[0], -b[1], -b[2], -b[3], b[1], b[0], b[3], -b[2], b[2], -b[3], b[0], b[1], b[3], b[2],
        -b[1], b[0];
    eq59 << a[0], -a[1], -a[2], -a[3], a[1], a[0], -a[3], a[2], a[2], a[3], a[0], -a[1], a[3],
        -a[2], a[1], a[0];
    Mat4 J_a, J_b;
    quat_multiply(a, b, &J_a, &J_b);
    ASSERT_EQ(J_a, eq58) << str(b);
    ASSERT_EQ(J_b, eq59) << str(a);
  }
}

TEST(QuaternionTest, MultiplyMatchesEigenAndComposesRotations) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat a = random_quat(rng), b = random_quat(rng);
    const Quat ab = quat_multiply(a, b);
    const Eigen::Quaterniond ea(a[0], a[1], a[2], a[3]), eb(b[0], b[1], b[2], b[3]);
    ASSERT_TRUE(close(ab, to_eigen_order(ea * eb), 1e-15, str(ab)));
    ASSERT_TRUE(close(quat_to_rotation(ab), (quat_to_rotation(a) * quat_to_rotation(b)).eval(),
                      1e-14, str(ab)));
  }
}

TEST(QuaternionTest, MultiplyIsAssociativeAndConjugateIsInverse) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat a = random_nonunit_quat(rng), b = random_nonunit_quat(rng),
               c = random_nonunit_quat(rng);
    ASSERT_TRUE(close(quat_multiply(quat_multiply(a, b), c), quat_multiply(a, quat_multiply(b, c)),
                      1e-14, str(a)));
    const Quat expected(a.squaredNorm(), 0, 0, 0);
    ASSERT_TRUE(close(quat_multiply(a, quat_conjugate(a)), expected, 1e-14, str(a)));
    ASSERT_TRUE(close(quat_multiply(quat_conjugate(a), a), expected, 1e-14, str(a)));
  }
}

TEST(QuaternionTest, QuatToRotationMatchesEigenAndIsARotation) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat q = random_quat(rng);
    const Mat3 R = quat_to_rotation(q);
    ASSERT_TRUE(
        close(R, Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix(), 1e-15, str(q)));
    ASSERT_TRUE(close((R.transpose() * R).eval(), Mat3::Identity(), 1e-15, str(q)));
    ASSERT_NEAR(R.determinant(), 1.0, 1e-14) << str(q);
  }
}

TEST(QuaternionTest, QuatRotateMatchesRotationMatrix) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat q = random_quat(rng);
    const Vec3 a = random_vec3(rng, 10.0);
    ASSERT_TRUE(close(quat_rotate(q, a), (quat_to_rotation(q) * a).eval(), 1e-14, str(q)));
  }
}

TEST(QuaternionTest, QuatToRotationToQuatRoundTripsUpToSign) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Quat q = random_quat(rng) * (std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0);
    const Quat back = rotation_to_quat(quat_to_rotation(q));
    ASSERT_GE(back[0], 0.0);
    ASSERT_NEAR(back.norm(), 1.0, 1e-15);
    ASSERT_TRUE(close(back, quat_canonical(q), 1e-15, str(q)));
  }
}

TEST(QuaternionTest, ShepperdIsAccurateNear180DegreesAboutEachAxis) {
  std::mt19937 rng(kSeed);
  std::vector<Vec3> axes = {Vec3::UnitX(),
                            Vec3::UnitY(),
                            Vec3::UnitZ(),
                            -Vec3::UnitX(),
                            Vec3(1, 1, 0).normalized(),
                            Vec3(0, 1, -1).normalized(),
                            Vec3(1, 1, 1).normalized()};
  for (int i = 0; i < 20; ++i) axes.push_back(random_vec3(rng).normalized());
  for (const Vec3& axis : axes) {
    for (const double delta : {0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.1}) {
      for (const double angle : {M_PI - delta, -M_PI + delta, M_PI + delta}) {
        const Quat q = axis_angle_quat(axis, angle);
        const Mat3 R = quat_to_rotation(q);
        const Quat back = rotation_to_quat(R);
        ASSERT_GE(back[0], 0.0);
        // The angle-axis route of Eigen is an independent oracle for R.
        ASSERT_TRUE(close(R, Eigen::AngleAxisd(angle, axis).toRotationMatrix(), 1e-15, str(q)));
        ASSERT_TRUE(close(back, quat_canonical(q), 2e-16 * 8, "axis " + str(axis)))
            << "angle " << angle;
        ASSERT_TRUE(close(quat_to_rotation(back), R, 1e-15, str(q)));
      }
    }
  }
}

TEST(QuaternionTest, ShepperdHandlesEveryPivotBranch) {
  // Each of qr, qx, qy, qz dominant selects a different branch; all must round-trip.
  std::mt19937 rng(kSeed);
  for (int pivot = 0; pivot < 4; ++pivot) {
    for (int i = 0; i < 50; ++i) {
      Quat q = random_quat(rng);
      q[pivot] += 3.0 * (q[pivot] < 0 ? -1.0 : 1.0);
      q.normalize();
      const Quat back = rotation_to_quat(quat_to_rotation(q));
      ASSERT_TRUE(close(back, quat_canonical(q), 1e-15, str(q))) << "pivot " << pivot;
    }
  }
}

TEST(QuaternionTest, ShepperdDerivativesFlowThroughJets) {
  // q ↦ rotation_to_quat(R(q/|q|)) is q/|q| (qr > 0), so its Jet derivative must be (1.7),
  // whichever Shepperd branch is taken.
  std::mt19937 rng(kSeed);
  auto f = [](const auto& q) {
    using T = typename std::decay_t<decltype(q)>::Scalar;
    return rotation_to_quat(quat_to_rotation(quat_normalize(QuatT<T>(q))));
  };
  for (int i = 0; i < kTrials; ++i) {
    Quat q = random_nonunit_quat(rng);
    if (q[0] < 0) q = -q;
    if (q[0] < 1e-3) q[0] = 1e-3;
    Mat4 J_qn_q;
    quat_normalize(q, &J_qn_q);
    ASSERT_TRUE(close((jet_jacobian<4, 4>(f, q)), J_qn_q, 1e-12, str(q)));
  }
}

}  // namespace
}  // namespace se3ba::testing
