// Tests of core/manifold_jacobians.h: every §10.3 Jacobian [Blanco10] against central differences
// THROUGH se3_exp (f(ε) = vec(se3_exp(ε)·D), ...) and against Jet autodiff of the same function;
// plus checks of the tutorial's printed expansions (errata: notes/errata-mjac.md).
#include "se3ba/core/manifold_jacobians.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <unsupported/Eigen/KroneckerProduct>
#include <vector>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/random_poses.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr double kTolDiff = 1e-7;  // analytic vs central differences (relative)
constexpr double kTolJet = 1e-10;  // analytic vs Jet autodiff (relative)

// An analytic M×6 Jacobian against both oracles of f at ε = 0 (f generic in the scalar:
// f(Vec6T<T>) -> VecT<T, M>).
template <typename D, typename F>
::testing::AssertionResult matches_oracles(const Eigen::MatrixBase<D>& J_analytic, F&& f) {
  return matches_both_oracles(J_analytic, f, Vec6(Vec6::Zero()), kTolDiff, kTolJet);
}

// A·e^ε·D with ε of any scalar type.
template <typename V>
PoseMatT<ScalarOf<V>> a_exp_d(const PoseMat& A, const V& eps, const PoseMat& D) {
  using T = ScalarOf<V>;
  return compose(compose(PoseMatT<T>(A.cast<T>()), se3_exp(eps)), PoseMatT<T>(D.cast<T>()));
}

// A, D and p of a failing case.
std::string poses_and_point(const PoseMat& A, const PoseMat& D, const Vec3& p) {
  return "A =\n" + matrix_str(A) + "\nD =\n" + matrix_str(D) + "\np = " + matrix_str(p.transpose());
}

class ManifoldJacobiansTest : public ::testing::Test {
 protected:
  std::mt19937 rng_{kSeed};
  std::vector<PoseMat> poses_ = test_poses(rng_);
  // A second pose paired with poses_[i], from a different category most of the time.
  const PoseMat& other(size_t i) const { return poses_[(7 * i + 3) % poses_.size()]; }
};

TEST_F(ManifoldJacobiansTest, ExpGeneratorAtZeroMatchesDifferences) {  // (10.10)
  const Mat<12, 6> J = d_exp_d_eps_at_zero();
  ASSERT_TRUE(matches_oracles(J, [](const auto& eps) { return vec(se3_exp(eps)); }));
  // (10.10) is (10.14) at D = I.
  EXPECT_EQ(J, d_exp_D_d_eps<double>(make_pose(Mat3::Identity(), Vec3::Zero())));
}

TEST_F(ManifoldJacobiansTest, ExpTimesPoseMatchesDifferences) {  // (10.14)
  for (const PoseMat& D : poses_) {
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return vec(compose(se3_exp(eps), PoseMatT<T>(D.cast<T>())));
    };
    ASSERT_TRUE(matches_oracles(d_exp_D_d_eps(D), f)) << "D =\n" << matrix_str(D);
  }
}

TEST_F(ManifoldJacobiansTest, ExpTimesPoseTimesPointMatchesDifferences) {  // (10.17)-(10.18)
  for (const PoseMat& D : poses_) {
    const Vec3 p = random_vec3(rng_, 10.0);
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return compose_point(compose(se3_exp(eps), PoseMatT<T>(D.cast<T>())), Vec3T<T>(p.cast<T>()));
    };
    ASSERT_TRUE(matches_oracles(d_exp_D_p_d_eps(D, p), f))
        << "D =\n"
        << matrix_str(D) << "\np = " << matrix_str(p.transpose());
  }
}

TEST_F(ManifoldJacobiansTest, PointMinusExpTimesPoseMatchesDifferences) {  // (10.20)
  for (const PoseMat& D : poses_) {
    const Vec3 p = random_vec3(rng_, 10.0);
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return inverse_compose_point(Vec3T<T>(p.cast<T>()),
                                   compose(se3_exp(eps), PoseMatT<T>(D.cast<T>())));
    };
    ASSERT_TRUE(matches_oracles(d_p_minus_exp_D_d_eps(p, D), f))
        << "D =\n"
        << matrix_str(D) << "\np = " << matrix_str(p.transpose());
  }
}

TEST_F(ManifoldJacobiansTest, PoseTimesExpTimesPoseMatchesDifferences) {  // (10.23)
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const PoseMat& D = other(i);
    const auto f = [&](const auto& eps) { return vec(a_exp_d(A, eps, D)); };
    ASSERT_TRUE(matches_oracles(d_A_exp_D_d_eps(A, D), f)) << "A =\n"
                                                           << matrix_str(A) << "\nD =\n"
                                                           << matrix_str(D);
  }
}

TEST_F(ManifoldJacobiansTest, PoseTimesExpTimesPoseTimesPointMatchesDifferences) {  // (10.25)
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const PoseMat& D = other(i);
    const Vec3 p = random_vec3(rng_, 10.0);
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return compose_point(a_exp_d(A, eps, D), Vec3T<T>(p.cast<T>()));
    };
    ASSERT_TRUE(matches_oracles(d_A_exp_D_p_d_eps(A, D, p), f)) << poses_and_point(A, D, p);
  }
}

TEST_F(ManifoldJacobiansTest, PointMinusPoseTimesExpTimesPoseMatchesDifferences) {  // §10.3.7
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const PoseMat& D = other(i);
    const Vec3 p = random_vec3(rng_, 10.0);
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return inverse_compose_point(Vec3T<T>(p.cast<T>()), a_exp_d(A, eps, D));
    };
    ASSERT_TRUE(matches_oracles(d_p_minus_A_exp_D_d_eps(p, A, D), f)) << poses_and_point(A, D, p);
  }
}

TEST_F(ManifoldJacobiansTest, PoseTimesExpMatchesDifferences) {  // right update, vec
  for (const PoseMat& D : poses_) {
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return vec(compose(PoseMatT<T>(D.cast<T>()), se3_exp(eps)));
    };
    ASSERT_TRUE(matches_oracles(d_D_exp_d_eps(D), f)) << "D =\n" << matrix_str(D);
  }
}

TEST_F(ManifoldJacobiansTest, PoseTimesExpTimesPointMatchesDifferences) {  // right update, D·e^ε⊕p
  for (const PoseMat& D : poses_) {
    const Vec3 p = random_vec3(rng_, 10.0);
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return compose_point(compose(PoseMatT<T>(D.cast<T>()), se3_exp(eps)), Vec3T<T>(p.cast<T>()));
    };
    ASSERT_TRUE(matches_oracles(d_D_exp_p_d_eps(D, p), f))
        << "D =\n"
        << matrix_str(D) << "\np = " << matrix_str(p.transpose());
  }
}

TEST_F(ManifoldJacobiansTest,
       PointMinusPoseTimesExpMatchesDifferences) {  // right update, p⊖(D·e^ε)
  for (const PoseMat& D : poses_) {
    const Vec3 p = random_vec3(rng_, 10.0);
    const auto f = [&](const auto& eps) {
      using T = ScalarOf<decltype(eps)>;
      return inverse_compose_point(Vec3T<T>(p.cast<T>()),
                                   compose(PoseMatT<T>(D.cast<T>()), se3_exp(eps)));
    };
    ASSERT_TRUE(matches_oracles(d_p_minus_D_exp_d_eps(p, D), f))
        << "D =\n"
        << matrix_str(D) << "\np = " << matrix_str(p.transpose());
  }
}

// D·e^ε = e^(Ad_D·ε)·D, so every right-update Jacobian is the left one times Ad_D.
TEST_F(ManifoldJacobiansTest, RightUpdateIsLeftUpdateTimesAdjoint) {
  for (const PoseMat& D : poses_) {
    const Vec3 p = random_vec3(rng_, 10.0);
    const Mat6 Ad = se3_adjoint(D);
    ASSERT_LT(relative_error(d_D_exp_d_eps(D), d_exp_D_d_eps(D) * Ad), 1e-12) << matrix_str(D);
    ASSERT_LT(relative_error(d_D_exp_p_d_eps(D, p), d_exp_D_p_d_eps(D, p) * Ad), 1e-12)
        << matrix_str(D);
    ASSERT_LT(relative_error(d_p_minus_D_exp_d_eps(p, D), d_p_minus_exp_D_d_eps(p, D) * Ad), 1e-12)
        << matrix_str(D);
  }
}

TEST_F(ManifoldJacobiansTest, TemplatesAcceptJets) {
  using J6 = ceres::Jet<double, 6>;
  const PoseMat A = poses_[0];
  const PoseMat D = poses_[1];
  const Vec3 p(0.3, -1.2, 2.5);
  const PoseMatT<J6> Aj = A.cast<J6>();
  const PoseMatT<J6> Dj = D.cast<J6>();
  const Vec3T<J6> pj = p.cast<J6>();
  // Jet values equal the double results (up to rounding from a different evaluation order).
  const auto same = [](const auto& jets, const auto& doubles) {
    return relative_error(jets.unaryExpr([](const J6& x) { return x.a; }), doubles) < 1e-14;
  };
  EXPECT_TRUE(same(d_exp_D_d_eps(Dj), d_exp_D_d_eps(D)));
  EXPECT_TRUE(same(d_exp_D_p_d_eps(Dj, pj), d_exp_D_p_d_eps(D, p)));
  EXPECT_TRUE(same(d_p_minus_exp_D_d_eps(pj, Dj), d_p_minus_exp_D_d_eps(p, D)));
  EXPECT_TRUE(same(d_A_exp_D_d_eps(Aj, Dj), d_A_exp_D_d_eps(A, D)));
  EXPECT_TRUE(same(d_A_exp_D_p_d_eps(Aj, Dj, pj), d_A_exp_D_p_d_eps(A, D, p)));
  EXPECT_TRUE(same(d_A_exp_D_p_d_eps_small_pose_approx(Aj, Dj, pj),
                   d_A_exp_D_p_d_eps_small_pose_approx(A, D, p)));
  EXPECT_TRUE(same(d_p_minus_A_exp_D_d_eps(pj, Aj, Dj), d_p_minus_A_exp_D_d_eps(p, A, D)));
  EXPECT_TRUE(same(d_D_exp_d_eps(Dj), d_D_exp_d_eps(D)));
  EXPECT_TRUE(same(d_D_exp_p_d_eps(Dj, pj), d_D_exp_p_d_eps(D, p)));
  EXPECT_TRUE(same(d_p_minus_D_exp_d_eps(pj, Dj), d_p_minus_D_exp_d_eps(p, D)));
}

// ---- Small-pose approximation after (10.25) ----

// Random pose with rotation angle in (0, delta] and translation components in [−delta, delta].
PoseMat small_pose(std::mt19937& rng, double delta, double* angle) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  *angle = delta * (1.0 - u(rng));
  return make_pose(rotation_about(random_vec3(rng), *angle), random_vec3(rng, delta));
}

double rotation_angle(const PoseMat& m) { return Eigen::AngleAxisd(Mat3(m.leftCols<3>())).angle(); }

// Bound: |approx − exact|_max ≤ θ_A·(1 + θ_A/2 + |D⊕p|) + θ_D·|p|, and the error is first order
// (shrinks ~10× when the poses get 10× closer to the identity).
TEST_F(ManifoldJacobiansTest, SmallPoseApproximationErrorIsFirstOrderInTheRotations) {
  double previous_mean = 0.0;
  for (const double delta : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5}) {
    double sum = 0.0;
    constexpr int kTrials = 200;
    for (int i = 0; i < kTrials; ++i) {
      double theta_A = 0.0, theta_D = 0.0;
      const PoseMat A = small_pose(rng_, delta, &theta_A);
      const PoseMat D = small_pose(rng_, delta, &theta_D);
      const Vec3 p = random_vec3(rng_, 5.0);
      const Mat<3, 6> exact = d_A_exp_D_p_d_eps(A, D, p);
      const Mat<3, 6> approx = d_A_exp_D_p_d_eps_small_pose_approx(A, D, p);
      const double err = (exact - approx).cwiseAbs().maxCoeff();
      const double bound =
          theta_A * (1.0 + theta_A / 2.0 + compose_point(D, p).norm()) + theta_D * p.norm();
      ASSERT_LE(err, bound * (1.0 + 1e-9) + 1e-15)
          << "delta " << delta << "\nA =\n"
          << matrix_str(A) << "\nD =\n"
          << matrix_str(D) << "\np = " << matrix_str(p.transpose());
      sum += err;
    }
    const double mean = sum / kTrials;
    if (previous_mean > 0.0) {
      const double ratio = previous_mean / mean;
      EXPECT_GT(ratio, 5.0) << "delta " << delta;
      EXPECT_LT(ratio, 20.0) << "delta " << delta;
    }
    previous_mean = mean;
  }
}

TEST_F(ManifoldJacobiansTest, SmallPoseApproximationIsExactAtIdentityRotations) {
  for (size_t i = 0; i < 100; ++i) {
    const PoseMat A = make_pose(Mat3::Identity(), random_vec3(rng_, 5.0));
    const PoseMat D = make_pose(Mat3::Identity(), random_vec3(rng_, 5.0));
    const Vec3 p = random_vec3(rng_, 5.0);
    ASSERT_LT(
        relative_error(d_A_exp_D_p_d_eps_small_pose_approx(A, D, p), d_A_exp_D_p_d_eps(A, D, p)),
        1e-14);
  }
  // ... and not for a general pose (the approximation is not the exact Jacobian).
  const PoseMat& A = poses_[0];
  const PoseMat& D = poses_[1];
  EXPECT_GT(relative_error(d_A_exp_D_p_d_eps_small_pose_approx(A, D, Vec3(1, 2, 3)),
                           d_A_exp_D_p_d_eps(A, D, Vec3(1, 2, 3))),
            1e-2);
  EXPECT_GT(rotation_angle(A), 1e-2);
}

// ---- The tutorial's printed formulas, entry by entry, against the numbers ----

// The expanded 3×6 matrix printed under (10.20), transcribed term by term
// (row r uses column r of R_D: c = d_cr = [d_1r d_2r d_3r]).
Mat<3, 6> printed_10_20_expansion(const Vec3& p, const PoseMat& D) {
  const double d_tx = D(0, 3), d_ty = D(1, 3), d_tz = D(2, 3);
  const double p_x = p.x(), p_y = p.y(), p_z = p.z();
  Mat<3, 6> J;
  J.leftCols<3>() = -D.leftCols<3>().transpose();
  for (int r = 0; r < 3; ++r) {
    const double c1 = D(0, r), c2 = D(1, r), c3 = D(2, r);
    J(r, 3) = d_tz * c2 - d_ty * c3 + c2 * p_z - c3 * p_y;
    J(r, 4) = d_tx * c3 - d_tz * c1 - c1 * p_z + c3 * p_x;
    J(r, 5) = d_ty * c1 - d_tx * c2 + c1 * p_y - c2 * p_x;
  }
  return J;
}

TEST_F(ManifoldJacobiansTest, PrintedCompactFormOf10_20IsCorrect) {
  // (I₃ ⊗ (p − d_t)ᵀ | −R_Dᵀ)·(10.14), i.e. (7.18) times (10.14).
  for (const PoseMat& D : poses_) {
    const Vec3 p = random_vec3(rng_, 10.0);
    const Vec3 d_t = D.col(3);
    Mat<3, 12> J_l_D;
    J_l_D.leftCols<9>() = Eigen::kroneckerProduct(Mat3::Identity(), (p - d_t).transpose());
    J_l_D.rightCols<3>() = -D.leftCols<3>().transpose();
    ASSERT_LT(relative_error(Mat<3, 6>(J_l_D * d_exp_D_d_eps(D)), d_p_minus_exp_D_d_eps(p, D)),
              1e-12)
        << matrix_str(D);
  }
}

// Erratum: the expansion printed under (10.20) has ω block R_Dᵀ·[p + d_t]×; the right one
// (its own compact form, and the numbers) is R_Dᵀ·[p]×. They agree only when d_t = 0.
TEST_F(ManifoldJacobiansTest, PrintedExpansionOf10_20IsWrongUnlessTranslationIsZero) {
  int wrong = 0;
  for (const PoseMat& D : poses_) {
    const Vec3 p = random_vec3(rng_, 10.0);
    const Mat<3, 6> printed = printed_10_20_expansion(p, D);
    const Mat<3, 6> correct = d_p_minus_exp_D_d_eps(p, D);
    // What the printed matrix actually is:
    Mat<3, 6> shifted = correct;
    shifted.rightCols<3>() = D.leftCols<3>().transpose() * hat(Vec3(p + D.col(3)));
    ASSERT_LT(relative_error(printed, shifted), 1e-12) << matrix_str(D);
    if (D.col(3).norm() > 1e-3) {
      ASSERT_GT(relative_error(printed, correct), 1e-4) << matrix_str(D);
      ++wrong;
    }
    // With d_t = 0 the printed expansion is right.
    PoseMat D0 = D;
    D0.col(3).setZero();
    ASSERT_LT(relative_error(printed_10_20_expansion(p, D0), d_p_minus_exp_D_d_eps(p, D0)), 1e-12);
  }
  EXPECT_GT(wrong, 100);
}

// (10.25) as printed (OCR'd: row 2 carries a stray 0), read as R(A)·[I₃ | M] with
// M = [0 g_z −g_y; −g_z 0 g_x; g_y −g_x 0], g_k = p·d_rk + d_tk: M = −[D⊕p]×, correct.
TEST_F(ManifoldJacobiansTest, PrintedMatrixOf10_25IsCorrect) {
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const PoseMat& D = other(i);
    const Vec3 p = random_vec3(rng_, 10.0);
    const Vec3 g(p.dot(D.row(0).head<3>()) + D(0, 3), p.dot(D.row(1).head<3>()) + D(1, 3),
                 p.dot(D.row(2).head<3>()) + D(2, 3));
    Mat<3, 6> inner;
    inner.leftCols<3>().setIdentity();
    inner.rightCols<3>() << 0, g.z(), -g.y(),  //
        -g.z(), 0, g.x(),                      //
        g.y(), -g.x(), 0;
    const Mat<3, 6> printed = A.leftCols<3>() * inner;
    ASSERT_LT(relative_error(printed, d_A_exp_D_p_d_eps(A, D, p)), 1e-12)
        << matrix_str(A) << matrix_str(D);
  }
}

// The product printed in §10.3.7:
//   [I₃ ⊗ (p − t_AB)ᵀ | −R(AD)ᵀ]·[0 −R(A)[d_ci]×; R(AD) −R(A)[d_t]×]
// with t_AB read as t_AD. Its bottom-left block must be R(A) (as in (10.23)), not R(AD).
Mat<3, 6> printed_10_3_7_product(const Vec3& p, const PoseMat& A, const PoseMat& D,
                                 bool bottom_left_is_R_AD) {
  const PoseMat AD = compose(A, D);
  const Mat3 R_AD = AD.leftCols<3>();
  Mat<3, 12> J_l_X;
  J_l_X.leftCols<9>() = Eigen::kroneckerProduct(Mat3::Identity(), (p - AD.col(3)).transpose());
  J_l_X.rightCols<3>() = -R_AD.transpose();
  Mat<12, 6> J_X_eps = d_A_exp_D_d_eps(A, D);
  if (bottom_left_is_R_AD) J_X_eps.block<3, 3>(9, 0) = R_AD;
  return J_l_X * J_X_eps;
}

TEST_F(ManifoldJacobiansTest, PrintedProductOf10_3_7NeedsRAInsteadOfRAD) {
  int wrong = 0;
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const PoseMat& D = other(i);
    const Vec3 p = random_vec3(rng_, 10.0);
    const Mat<3, 6> correct = d_p_minus_A_exp_D_d_eps(p, A, D);
    ASSERT_LT(relative_error(printed_10_3_7_product(p, A, D, false), correct), 1e-12);
    // As printed, the translation block comes out −I₃ instead of −R_Dᵀ.
    const Mat<3, 6> printed = printed_10_3_7_product(p, A, D, true);
    ASSERT_LT(relative_error(Mat3(printed.leftCols<3>()), Mat3(-Mat3::Identity())), 1e-12);
    if (rotation_angle(D) > 1e-3) {
      ASSERT_GT(relative_error(printed, correct), 1e-4);
      ++wrong;
    }
  }
  EXPECT_GT(wrong, 100);
}

// (10.10), (10.14), (10.23) are printed as the implementation; check the block identities that
// link them: (10.14) = (T(D)ᵀ ⊗ I₃)·(10.10) (10.13), (10.23) = (I₄ ⊗ R(A))·(10.14) (10.22).
TEST_F(ManifoldJacobiansTest, PrintedChainRulesOf10_13And10_22Hold) {
  for (size_t i = 0; i < poses_.size(); ++i) {
    const PoseMat& A = poses_[i];
    const PoseMat& D = other(i);
    Mat4 T_D = Mat4::Identity();  // T(D), (10.11)
    T_D.topRows<3>() = D;
    const Mat<12, 12> J_AD_A = Eigen::kroneckerProduct(Mat4(T_D.transpose()), Mat3::Identity());
    ASSERT_LT(relative_error(Mat<12, 6>(J_AD_A * d_exp_d_eps_at_zero()), d_exp_D_d_eps(D)), 1e-12);
    const Mat3 R_A = A.leftCols<3>();
    const Mat<12, 12> J_AD_D = Eigen::kroneckerProduct(Mat4::Identity(), R_A);
    ASSERT_LT(relative_error(Mat<12, 6>(J_AD_D * d_exp_D_d_eps(D)), d_A_exp_D_d_eps(A, D)), 1e-12);
  }
}

}  // namespace
}  // namespace se3ba::testing
