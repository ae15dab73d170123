// Tests for se3ba/core/matrix_ops.h: vec/unvec, kron, the commutation matrix and the
// matrix-form Jacobians (7.11)-(7.18), each against central differences and Jets.
#include "se3ba/core/matrix_ops.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <random>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/random_poses.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr int kTrials = 100;

// A general 3×4 matrix: the Jacobians hold for any 12 entries, not only for rotations.
PoseMat random_matrix(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  PoseMat m;
  for (int i = 0; i < 12; ++i) m.data()[i] = u(rng);
  return m;
}

// Random poses first, then general matrices: every Jacobian test runs on both.
PoseMat random_input(std::mt19937& rng, int trial) {
  return trial % 2 == 0 ? random_pose(rng) : random_matrix(rng);
}

// ---------------------------------------------------------------- vec / kron / commutation

TEST(Vec, IsColumnMajorAndUnvecInvertsIt) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_matrix(rng);
    const Vec12 v = vec(m);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i) ASSERT_EQ(v[i + 3 * j], m(i, j));
    ASSERT_EQ(unvec(v), m);
    ASSERT_EQ(vec(unvec(v)), v);
  }
  // [r1; r2; r3; t]   [Blanco10, §7.2]
  PoseMat m;
  m << 1, 4, 7, 10,  //
      2, 5, 8, 11,   //
      3, 6, 9, 12;
  Vec12 expected;
  expected << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12;
  EXPECT_EQ(vec(m), expected);
}

TEST(Kron, MatchesTheBlockDefinition) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mat<2, 3> A;
  Mat<3, 2> B;
  for (int i = 0; i < 6; ++i) A.data()[i] = u(rng);
  for (int i = 0; i < 6; ++i) B.data()[i] = u(rng);
  const Mat<6, 6> K = kron(A, B);
  // (7.2): block (i, j) is a_ij·B
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_TRUE((K.block<3, 2>(3 * i, 2 * j) == A(i, j) * B));
  // vec(A·X·B) = (Bᵀ ⊗ A)·vec(X)   [Magnus99]
  Mat<3, 3> X;
  for (int i = 0; i < 9; ++i) X.data()[i] = u(rng);
  const Mat<2, 2> AXB = A * X * B;
  const Vec<4> lhs = Eigen::Map<const Vec<4>>(AXB.data());
  const Vec<4> rhs = kron(Mat<2, 3>(B.transpose()), A) * Eigen::Map<const Vec<9>>(X.data());
  EXPECT_TRUE(near(lhs, rhs, 1e-15));
}

template <int M, int N>
void check_commutation_matrix(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Matrix<double, M * N, M* N> K = commutation_matrix<M, N>();
  // A permutation: one 1 per row and column.
  EXPECT_TRUE(K.rowwise().sum().isOnes(0.0));
  EXPECT_TRUE(K.colwise().sum().isOnes(0.0));
  EXPECT_TRUE((K.array() * (K.array() - 1.0)).isZero(0.0));
  EXPECT_TRUE((commutation_matrix<N, M>() * K).isIdentity(0.0)) << "K_NM·K_MN = I";
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::Matrix<double, M, N> A;
    for (int i = 0; i < M * N; ++i) A.data()[i] = u(rng);
    const Eigen::Matrix<double, N, M> At = A.transpose();
    const Eigen::Matrix<double, M * N, 1> vec_A =
        Eigen::Map<const Eigen::Matrix<double, M * N, 1>>(A.data());
    const Eigen::Matrix<double, M * N, 1> vec_At =
        Eigen::Map<const Eigen::Matrix<double, M * N, 1>>(At.data());
    ASSERT_EQ(K * vec_A, vec_At);
  }
}

TEST(CommutationMatrix, TransposesVec) {
  std::mt19937 rng(kSeed);
  check_commutation_matrix<3, 3>(rng);
  check_commutation_matrix<3, 4>(rng);
  check_commutation_matrix<2, 3>(rng);
  check_commutation_matrix<1, 4>(rng);
}

// ---------------------------------------------------------------- compose

TEST(Compose, MatchesHomogeneousProduct) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat a = random_input(rng, trial), b = random_input(rng, trial);
    const Mat4 ab = to_4x4(a) * to_4x4(b);
    ASSERT_TRUE(near(compose(a, b), ab.topRows<3>(), 1e-15)) << "a =\n" << a << "\nb =\n" << b;
  }
}

TEST(Compose, IsAssociative) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat a = random_pose(rng), b = random_pose(rng), c = random_pose(rng);
    ASSERT_TRUE(near(compose(compose(a, b), c), compose(a, compose(b, c)), 1e-14));
  }
}

TEST(Compose, WithInverseIsIdentity) {
  std::mt19937 rng(kSeed);
  const PoseMat identity = PoseMat::Identity();
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat a = random_pose(rng);
    ASSERT_TRUE(near(compose(a, inverse(a)), identity, 1e-14)) << "a =\n" << a;
    ASSERT_TRUE(near(compose(inverse(a), a), identity, 1e-14)) << "a =\n" << a;
  }
}

TEST(Compose, JacobiansMatchCentralDiffAndJets) {
  // (7.11): d vec(AB)/d vec(A) = T_Bᵀ ⊗ I₃;  (7.12): d vec(AB)/d vec(B) = I₄ ⊗ R_A
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const Vec12T<S> a = x.template head<12>(), b = x.template tail<12>();
    return vec<S>(compose(unvec<S>(a), unvec<S>(b)));
  };
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat a = random_input(rng, trial), b = random_input(rng, trial);
    Mat12 J_AB_A, J_AB_B;
    compose(a, b, &J_AB_A, &J_AB_B);
    Vec<24> x;
    x << vec(a), vec(b);
    const Mat<12, 24> J_num = central_diff<12, 24>(f, x);
    const Mat<12, 24> J_jet = jet_jacobian<12, 24>(f, x);
    ASSERT_TRUE(near(J_AB_A, J_num.leftCols<12>(), 1e-8)) << "a =\n" << a << "\nb =\n" << b;
    ASSERT_TRUE(near(J_AB_B, J_num.rightCols<12>(), 1e-8)) << "a =\n" << a << "\nb =\n" << b;
    ASSERT_TRUE(near(J_AB_A, J_jet.leftCols<12>(), 1e-15)) << "a =\n" << a << "\nb =\n" << b;
    ASSERT_TRUE(near(J_AB_B, J_jet.rightCols<12>(), 1e-15)) << "a =\n" << a << "\nb =\n" << b;
  }
}

// ---------------------------------------------------------------- pose ⊕ point

TEST(ComposePoint, MatchesHomogeneousProduct) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_input(rng, trial);
    const Vec3 a = random_vec3(rng, 10.0);
    const Vec4 p = to_4x4(m) * a.homogeneous();
    ASSERT_TRUE(near(compose_point(m, a), p.head<3>(), 1e-15));
    // Consistent with pose composition: (A⊕B)⊕a = A⊕(B⊕a)
    const PoseMat b = random_input(rng, trial);
    ASSERT_TRUE(
        near(compose_point(compose(m, b), a), compose_point(m, compose_point(b, a)), 1e-14));
  }
}

TEST(ComposePoint, JacobiansMatchCentralDiffAndJets) {
  // (7.13): d/da = R;  (7.14): d/d vec(m) = [aᵀ 1] ⊗ I₃
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const Vec12T<S> m = x.template head<12>();
    const Vec3T<S> a = x.template tail<3>();
    return compose_point(unvec<S>(m), a);
  };
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_input(rng, trial);
    const Vec3 a = random_vec3(rng, 10.0);
    Mat<3, 12> J_out_m;
    Mat3 J_out_a;
    compose_point(m, a, &J_out_m, &J_out_a);
    Vec<15> x;
    x << vec(m), a;
    const Mat<3, 15> J_num = central_diff<3, 15>(f, x);
    const Mat<3, 15> J_jet = jet_jacobian<3, 15>(f, x);
    ASSERT_TRUE(near(J_out_m, J_num.leftCols<12>(), 1e-8)) << "m =\n"
                                                           << m << "\na = " << a.transpose();
    ASSERT_TRUE(near(J_out_a, J_num.rightCols<3>(), 1e-8)) << "m =\n"
                                                           << m << "\na = " << a.transpose();
    ASSERT_TRUE(near(J_out_m, J_jet.leftCols<12>(), 1e-15));
    ASSERT_TRUE(near(J_out_a, J_jet.rightCols<3>(), 1e-15));
  }
}

// ---------------------------------------------------------------- inverse

TEST(Inverse, MatchesMatrixInverseForRigidMotions) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_pose(rng);
    const Mat4 inv = to_4x4(m).inverse();
    ASSERT_TRUE(near(inverse(m), inv.topRows<3>(), 1e-14)) << "m =\n" << m;
    // (6.5): translation column is −[i·t; j·t; k·t]
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(inverse(m)(k, 3), -m.col(k).dot(m.col(3)), 1e-14);
  }
}

TEST(Inverse, JacobianMatchesCentralDiffAndJets) {
  // (7.15): [[T₃,₃, 0₉ₓ₃]; [−(I₃ ⊗ tᵀ), −Rᵀ]] for the fast inverse [Rᵀ | −Rᵀt]
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    return vec<S>(se3ba::inverse<S>(unvec<S>(x)));  // qualified: ADL would find Eigen::inverse
  };
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_input(rng, trial);
    Mat12 J_inv_m;
    inverse(m, &J_inv_m);
    const Vec12 x = vec(m);
    ASSERT_TRUE(matches_both_oracles(J_inv_m, f, x, 1e-8, 1e-15)) << "m =\n" << m;
    // Block structure as printed (with 0 of size 9×3).
    ASSERT_TRUE((J_inv_m.topLeftCorner<9, 9>() == commutation_matrix<3, 3>()));
    ASSERT_TRUE((J_inv_m.topRightCorner<9, 3>().isZero(0.0)));
  }
}

// ---------------------------------------------------------------- point ⊖ pose

TEST(InverseComposePoint, EqualsComposeWithInverse) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_pose(rng);
    const Vec3 a = random_vec3(rng, 10.0);
    ASSERT_TRUE(near(inverse_compose_point(a, m), compose_point(inverse(m), a), 1e-14));
    ASSERT_TRUE(near(compose_point(m, inverse_compose_point(a, m)), a, 1e-14));
  }
}

TEST(InverseComposePoint, JacobiansMatchCentralDiffAndJets) {
  // (7.16): d/da = Rᵀ;  (7.18): d/d vec(m) = [I₃ ⊗ (a − t)ᵀ | −Rᵀ]
  std::mt19937 rng(kSeed);
  auto f = [](const auto& x) {
    using S = typename std::decay_t<decltype(x)>::Scalar;
    const Vec3T<S> a = x.template head<3>();
    const Vec12T<S> m = x.template tail<12>();
    return inverse_compose_point(a, unvec<S>(m));
  };
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_input(rng, trial);
    const Vec3 a = random_vec3(rng, 10.0);
    Mat3 J_out_a;
    Mat<3, 12> J_out_m;
    inverse_compose_point(a, m, &J_out_a, &J_out_m);
    Vec<15> x;
    x << a, vec(m);
    const Mat<3, 15> J_num = central_diff<3, 15>(f, x);
    const Mat<3, 15> J_jet = jet_jacobian<3, 15>(f, x);
    ASSERT_TRUE(near(J_out_a, J_num.leftCols<3>(), 1e-8)) << "m =\n"
                                                          << m << "\na = " << a.transpose();
    ASSERT_TRUE(near(J_out_m, J_num.rightCols<12>(), 1e-8)) << "m =\n"
                                                            << m << "\na = " << a.transpose();
    ASSERT_TRUE(near(J_out_a, J_jet.leftCols<3>(), 1e-15));
    ASSERT_TRUE(near(J_out_m, J_jet.rightCols<12>(), 1e-15));
  }
}

TEST(InverseComposePoint, JacobianIsTheChainRuleOfComposePointAndInverse) {
  // (7.17) = (7.14)·(7.15) evaluated at m⁻¹, equal to the compact (7.18).
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat m = random_input(rng, trial);
    const Vec3 a = random_vec3(rng, 10.0);
    Mat12 J_inv_m;
    const PoseMat m_inv = inverse(m, &J_inv_m);
    Mat<3, 12> J_out_minv, J_out_m;
    compose_point(m_inv, a, &J_out_minv);
    inverse_compose_point(a, m, nullptr, &J_out_m);
    ASSERT_TRUE(near(J_out_minv * J_inv_m, J_out_m, 1e-14)) << "m =\n" << m;
  }
}

}  // namespace
}  // namespace se3ba::testing
