// Tests for gaussian.h: every first-order covariance against a Monte-Carlo estimate.
//
// Monte-Carlo oracle: draw kSamples inputs from the input Gaussian (fixed seed), push each one
// through the exact nonlinear function (conversions.h / compose.h / lie.h), and compare the
// sample covariance with the propagated one entry by entry, each error scaled by
// sqrt(Σ_ii·Σ_jj) (so near-zero entries are judged against the spread of their row/column).
// Angles of YPR outputs are wrapped to (−π, π] around the propagated mean before averaging.
//
// Quaternion inputs: a unit-quaternion Gaussian has a rank-6 7×7 covariance (no spread along
// the mean quaternion), which cannot be sampled directly as a 7-D Gaussian. Those tests sample
// the YPR pose and convert each sample with to_quat (the 7×7 input covariance is then
// to_quat(GaussianPoseYPR).cov, consistent with that sampling to first order). A second set
// samples a full-rank 7-D Gaussian around a NON-unit mean: every function normalizes the
// quaternion inside, so this checks that the normalization Jacobian (1.7) is in the chain.
#include "se3ba/core/gaussian.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "se3ba/core/compose.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/lie.h"

namespace se3ba {
namespace {

using testing::central_diff;
using testing::kSeed;
using testing::random_vec3;

constexpr int kSamples = 100000;  // per Monte-Carlo estimate
constexpr double kCovTol = 0.04;  // max |Σ_lin − Σ_mc|_ij / sqrt(Σ_ii·Σ_jj)
constexpr double kMeanTol = 0.1;  // max |μ_lin − μ_mc|_i / sqrt(Σ_ii)
constexpr double kPi = 3.14159265358979323846;

double wrap_angle(double a) { return std::remainder(a, 2.0 * kPi); }

// y − ref, with the YPR angles wrapped.
template <int M>
Vec<M> diff_plain(const Vec<M>& y, const Vec<M>& ref) {
  return y - ref;
}
Vec6 diff_ypr(const Vec6& y, const Vec6& ref) {
  Vec6 d = y - ref;
  for (int i = 3; i < 6; ++i) d[i] = wrap_angle(d[i]);
  return d;
}

// Covariance with the given standard deviations and a random correlation structure.
template <int N>
Mat<N, N> random_cov(std::mt19937& rng, const Vec<N>& sigmas) {
  std::normal_distribution<double> n(0.0, 1.0);
  Mat<N, N> A;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) A(i, j) = n(rng);
  Mat<N, N> M = A * A.transpose() + 0.5 * N * Mat<N, N>::Identity();
  const Vec<N> d = M.diagonal().cwiseSqrt().cwiseInverse();
  const Mat<N, N> corr = d.asDiagonal() * M * d.asDiagonal();
  return sigmas.asDiagonal() * corr * sigmas.asDiagonal();
}

Vec6 ypr_sigmas(double sigma_t, double sigma_angle) {
  Vec6 s;
  s << sigma_t, 1.3 * sigma_t, 0.7 * sigma_t, sigma_angle, 0.8 * sigma_angle, 1.2 * sigma_angle;
  return s;
}

PoseYPR random_ypr(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PoseYPR p;
  p << random_vec3(rng, 2.0), 2.5 * u(rng), 1.0 * u(rng), 2.5 * u(rng);
  return p;
}

GaussianPoseYPR random_gaussian_ypr(std::mt19937& rng, double sigma_t = 0.1,
                                    double sigma_angle = 0.03) {
  return {random_ypr(rng), random_cov<6>(rng, ypr_sigmas(sigma_t, sigma_angle))};
}

GaussianPoint random_gaussian_point(std::mt19937& rng, double sigma = 0.1) {
  Vec3 s(sigma, 0.6 * sigma, 1.4 * sigma);
  return {random_vec3(rng, 3.0), random_cov<3>(rng, s)};
}

// A full-rank Gaussian over [t; q] around a non-unit quaternion mean (|q| = 1.5).
GaussianPoseQuat random_gaussian_quat_full_rank(std::mt19937& rng) {
  GaussianPoseQuat g;
  g.mean << random_vec3(rng, 2.0), 1.5 * testing::random_quat(rng);
  Vec7 s;
  s << 0.1, 0.13, 0.07, 0.03, 0.025, 0.035, 0.03;
  g.cov = random_cov<7>(rng, s);
  return g;
}

// Draws from N(mean, cov) for a PSD cov (eigen-decomposition, so semi-definite is fine).
template <int N>
class GaussianSampler {
 public:
  GaussianSampler(const Vec<N>& mean, const Mat<N, N>& cov) : mean_(mean) {
    Eigen::SelfAdjointEigenSolver<Mat<N, N>> eig(cov);
    sqrt_cov_ = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  Vec<N> operator()(std::mt19937& rng) {
    Vec<N> z;
    for (int i = 0; i < N; ++i) z[i] = normal_(rng);
    return mean_ + sqrt_cov_ * z;
  }

 private:
  Vec<N> mean_;
  Mat<N, N> sqrt_cov_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

template <int M>
struct Moments {
  Vec<M> mean_offset;  // sample mean − ref (angles wrapped)
  Mat<M, M> cov;       // sample covariance
};

// Sample moments of y = f(x), x ~ N(mean, cov); offsets taken from ref by diff(y, ref).
template <int M, int N, typename F, typename D>
Moments<M> monte_carlo(const Vec<N>& mean, const Mat<N, N>& cov, F&& f, const Vec<M>& ref, D&& diff,
                       unsigned seed) {
  std::mt19937 rng(seed);
  GaussianSampler<N> sample(mean, cov);
  Vec<M> sum = Vec<M>::Zero();
  Mat<M, M> sum_sq = Mat<M, M>::Zero();
  for (int k = 0; k < kSamples; ++k) {
    const Vec<M> d = diff(Vec<M>(f(sample(rng))), ref);
    sum += d;
    sum_sq.noalias() += d * d.transpose();
  }
  Moments<M> m;
  m.mean_offset = sum / kSamples;
  m.cov = (sum_sq - sum * sum.transpose() / kSamples) / (kSamples - 1);
  return m;
}

template <int M>
Vec<M> variance_scale(const Mat<M, M>& lin, const Mat<M, M>& mc, double floor_fraction) {
  const double floor =
      floor_fraction * std::max(lin.diagonal().maxCoeff(), mc.diagonal().maxCoeff());
  return lin.diagonal().cwiseMax(mc.diagonal()).cwiseMax(floor);
}

// Propagated (lin) vs Monte-Carlo (mc) moments, errors scaled by the spread of each entry.
template <int M>
::testing::AssertionResult moments_agree(const Mat<M, M>& lin_cov, const Moments<M>& mc) {
  const Vec<M> s = variance_scale<M>(lin_cov, mc.cov, 1e-3);
  double cov_err = 0.0;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j)
      cov_err = std::max(cov_err, std::abs(lin_cov(i, j) - mc.cov(i, j)) / std::sqrt(s[i] * s[j]));
  const Vec<M> s_mean = variance_scale<M>(lin_cov, mc.cov, 1e-2);
  const double mean_err = (mc.mean_offset.array() / s_mean.array().sqrt()).abs().maxCoeff();
  const double frob = (lin_cov - mc.cov).norm() / mc.cov.norm();
  if (cov_err <= kCovTol && mean_err <= kMeanTol && frob <= kCovTol) {
    return ::testing::AssertionSuccess();
  }
  Eigen::IOFormat fmt(4, 0, " ", "\n", "  [", "]");
  return ::testing::AssertionFailure()
         << "scaled cov error " << cov_err << " (tol " << kCovTol << "), relative Frobenius "
         << frob << ", scaled mean error " << mean_err << " (tol " << kMeanTol << ")\n"
         << "propagated cov:\n"
         << lin_cov.format(fmt) << "\nMonte-Carlo cov:\n"
         << mc.cov.format(fmt)
         << "\nMonte-Carlo mean - propagated mean: " << mc.mean_offset.transpose();
}

template <int N1, int N2>
Mat<N1 + N2, N1 + N2> block_diag(const Mat<N1, N1>& a, const Mat<N2, N2>& b) {
  Mat<N1 + N2, N1 + N2> m = Mat<N1 + N2, N1 + N2>::Zero();
  m.template topLeftCorner<N1, N1>() = a;
  m.template bottomRightCorner<N2, N2>() = b;
  return m;
}

template <int N1, int N2>
Vec<N1 + N2> stack(const Vec<N1>& a, const Vec<N2>& b) {
  Vec<N1 + N2> v;
  v << a, b;
  return v;
}

std::string describe(const GaussianPoseYPR& g) {
  std::ostringstream os;
  os << "YPR mean " << g.mean.transpose() << "\ncov\n" << g.cov;
  return os.str();
}
std::string describe(const GaussianPoseQuat& g) {
  std::ostringstream os;
  os << "Quat mean " << g.mean.transpose() << "\ncov\n" << g.cov;
  return os.str();
}
std::string describe(const GaussianPoint& g) {
  std::ostringstream os;
  os << "point mean " << g.mean.transpose() << "\ncov\n" << g.cov;
  return os.str();
}

bool away_from_gimbal_lock(const PoseYPR& p) { return std::abs(p[4]) < 1.2; }
bool away_from_sign_flip(const PoseQuat& p) { return p[3] > 0.3; }

PoseMat exp_times(const Vec6& eps, const PoseMat& T) {  // e^ε·T
  const PoseMat E = se3_exp(eps);
  PoseMat out;
  out.leftCols<3>() = E.leftCols<3>() * T.leftCols<3>();
  out.col(3) = E.leftCols<3>() * T.col(3) + E.col(3);
  return out;
}

constexpr int kTrials = 3;  // random means per Monte-Carlo test

// ---------------------------------------------------------------------------------------------
// Conversions (2.7), (2.11)

TEST(GaussianTest, ToQuatMatchesMonteCarlo) {
  std::mt19937 rng(kSeed);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR g = random_gaussian_ypr(rng);
    const GaussianPoseQuat out = to_quat(g);
    if (!away_from_sign_flip(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<7, 6>(
        g.mean, g.cov, [](const Vec6& x) { return to_quat(PoseYPR(x)); }, out.mean, diff_plain<7>,
        kSeed + trial);
    ASSERT_TRUE(moments_agree<7>(out.cov, mc)) << describe(g);
    // The unit-norm direction carries no variance.
    const Vec4 q = out.mean.tail<4>();
    ASSERT_NEAR(q.norm(), 1.0, 1e-12);
    ASSERT_LT(std::abs(q.dot(out.cov.bottomRightCorner<4, 4>() * q)), 1e-12 * out.cov.norm());
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, ToYprMatchesMonteCarloWithNonUnitQuaternion) {
  std::mt19937 rng(kSeed + 10);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseQuat g = random_gaussian_quat_full_rank(rng);
    const GaussianPoseYPR out = to_ypr(g);
    if (!away_from_gimbal_lock(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<6, 7>(
        g.mean, g.cov, [](const Vec7& x) { return to_ypr(PoseQuat(x)); }, out.mean, diff_ypr,
        kSeed + trial);
    ASSERT_TRUE(moments_agree<6>(out.cov, mc)) << describe(g);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, YprQuatRoundTripPreservesCovariance) {
  std::mt19937 rng(kSeed + 20);
  for (int trial = 0; trial < 20; ++trial) {
    const GaussianPoseYPR g = random_gaussian_ypr(rng);
    const GaussianPoseYPR back = to_ypr(to_quat(g));
    ASSERT_LT((back.mean - g.mean).norm(), 1e-9) << describe(g);
    ASSERT_LT((back.cov - g.cov).norm(), 1e-9 * g.cov.norm()) << describe(g);
  }
}

// ---------------------------------------------------------------------------------------------
// Pose composition (5.2)-(5.4), (5.7)

TEST(GaussianTest, ComposeYprMatchesMonteCarlo) {
  std::mt19937 rng(kSeed + 30);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR a = random_gaussian_ypr(rng);
    const GaussianPoseYPR b = random_gaussian_ypr(rng, 0.2, 0.02);
    const GaussianPoseYPR out = compose(a, b);
    if (!away_from_gimbal_lock(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<6, 12>(
        stack<6, 6>(a.mean, b.mean), block_diag<6, 6>(a.cov, b.cov),
        [](const Vec<12>& x) { return compose(PoseYPR(x.head<6>()), PoseYPR(x.tail<6>())); },
        out.mean, diff_ypr, kSeed + trial);
    ASSERT_TRUE(moments_agree<6>(out.cov, mc)) << describe(a) << "\n" << describe(b);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, ComposeYprEqualsDirectYprJacobians) {
  // (5.3)-(5.4) chained through the quaternion form equal compose(PoseYPR)'s own Jacobians.
  std::mt19937 rng(kSeed + 35);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const GaussianPoseYPR a = random_gaussian_ypr(rng);
    const GaussianPoseYPR b = random_gaussian_ypr(rng);
    Mat6 J_p_a, J_p_b;
    const PoseYPR mean = compose(a.mean, b.mean, &J_p_a, &J_p_b);
    if (!away_from_gimbal_lock(mean)) continue;
    ++checked;
    const Mat6 cov = J_p_a * a.cov * J_p_a.transpose() + J_p_b * b.cov * J_p_b.transpose();
    const GaussianPoseYPR out = compose(a, b);
    ASSERT_LT(diff_ypr(out.mean, mean).norm(), 1e-9) << describe(a) << "\n" << describe(b);
    ASSERT_LT((out.cov - cov).norm(), 1e-8 * cov.norm()) << describe(a) << "\n" << describe(b);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, ComposeQuatMatchesMonteCarloOnUnitSphere) {
  std::mt19937 rng(kSeed + 40);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR a6 = random_gaussian_ypr(rng);
    const GaussianPoseYPR b6 = random_gaussian_ypr(rng, 0.2, 0.02);
    const GaussianPoseQuat out = compose(to_quat(a6), to_quat(b6));
    if (!away_from_sign_flip(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<7, 12>(
        stack<6, 6>(a6.mean, b6.mean), block_diag<6, 6>(a6.cov, b6.cov),
        [](const Vec<12>& x) {
          return compose(to_quat(PoseYPR(x.head<6>())), to_quat(PoseYPR(x.tail<6>())));
        },
        out.mean, diff_plain<7>, kSeed + trial);
    ASSERT_TRUE(moments_agree<7>(out.cov, mc)) << describe(a6) << "\n" << describe(b6);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, ComposeQuatMatchesMonteCarloWithNonUnitQuaternions) {
  std::mt19937 rng(kSeed + 45);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseQuat a = random_gaussian_quat_full_rank(rng);
    const GaussianPoseQuat b = random_gaussian_quat_full_rank(rng);
    const GaussianPoseQuat out = compose(a, b);
    if (!away_from_sign_flip(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<7, 14>(
        stack<7, 7>(a.mean, b.mean), block_diag<7, 7>(a.cov, b.cov),
        [](const Vec<14>& x) { return compose(PoseQuat(x.head<7>()), PoseQuat(x.tail<7>())); },
        out.mean, diff_plain<7>, kSeed + trial);
    ASSERT_TRUE(moments_agree<7>(out.cov, mc)) << describe(a) << "\n" << describe(b);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, ComposeWithExactIdentityKeepsTheOtherPose) {
  std::mt19937 rng(kSeed + 50);
  const GaussianPoseYPR identity{PoseYPR::Zero(), Mat6::Zero()};
  for (int trial = 0; trial < 10; ++trial) {
    const GaussianPoseYPR g = random_gaussian_ypr(rng);
    for (const GaussianPoseYPR& out : {compose(identity, g), compose(g, identity)}) {
      ASSERT_LT(diff_ypr(out.mean, g.mean).norm(), 1e-9) << describe(g);
      ASSERT_LT((out.cov - g.cov).norm(), 1e-9 * g.cov.norm()) << describe(g);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Inverse (6.3)

TEST(GaussianTest, InverseYprMatchesMonteCarlo) {
  std::mt19937 rng(kSeed + 60);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR g = random_gaussian_ypr(rng);
    const GaussianPoseYPR out = inverse(g);
    if (!away_from_gimbal_lock(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<6, 6>(
        g.mean, g.cov, [](const Vec6& x) { return inverse(PoseYPR(x)); }, out.mean, diff_ypr,
        kSeed + trial);
    ASSERT_TRUE(moments_agree<6>(out.cov, mc)) << describe(g);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, InverseQuatMatchesMonteCarloOnUnitSphere) {
  std::mt19937 rng(kSeed + 70);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR g6 = random_gaussian_ypr(rng);
    const GaussianPoseQuat out = inverse(to_quat(g6));
    if (!away_from_sign_flip(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<7, 6>(
        g6.mean, g6.cov, [](const Vec6& x) { return inverse(to_quat(PoseYPR(x))); }, out.mean,
        diff_plain<7>, kSeed + trial);
    ASSERT_TRUE(moments_agree<7>(out.cov, mc)) << describe(g6);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, InverseQuatMatchesMonteCarloWithNonUnitQuaternion) {
  std::mt19937 rng(kSeed + 75);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseQuat g = random_gaussian_quat_full_rank(rng);
    const GaussianPoseQuat out = inverse(g);
    if (!away_from_sign_flip(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<7, 7>(
        g.mean, g.cov, [](const Vec7& x) { return inverse(PoseQuat(x)); }, out.mean, diff_plain<7>,
        kSeed + trial);
    ASSERT_TRUE(moments_agree<7>(out.cov, mc)) << describe(g);
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, InverseOfInverseGivesBackThePose) {
  std::mt19937 rng(kSeed + 80);
  for (int trial = 0; trial < 20; ++trial) {
    const GaussianPoseYPR g = random_gaussian_ypr(rng);
    const GaussianPoseYPR back = inverse(inverse(g));
    ASSERT_LT(diff_ypr(back.mean, g.mean).norm(), 1e-9) << describe(g);
    ASSERT_LT((back.cov - g.cov).norm(), 1e-8 * g.cov.norm()) << describe(g);
    const GaussianPoseQuat q = to_quat(g);
    const GaussianPoseQuat q_back = inverse(inverse(q));
    ASSERT_LT((q_back.mean - q.mean).norm(), 1e-9) << describe(q);
    ASSERT_LT((q_back.cov - q.cov).norm(), 1e-8 * q.cov.norm()) << describe(q);
  }
}

// ---------------------------------------------------------------------------------------------
// Pose ⊕ point (3.1), (3.7); point ⊖ pose (4.2)

TEST(GaussianTest, ComposePointYprMatchesMonteCarlo) {
  std::mt19937 rng(kSeed + 90);
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR p = random_gaussian_ypr(rng);
    const GaussianPoint a = random_gaussian_point(rng);
    const GaussianPoint out = compose_point(p, a);
    const auto mc = monte_carlo<3, 9>(
        stack<6, 3>(p.mean, a.mean), block_diag<6, 3>(p.cov, a.cov),
        [](const Vec<9>& x) { return compose_point(PoseYPR(x.head<6>()), Vec3(x.tail<3>())); },
        out.mean, diff_plain<3>, kSeed + trial);
    ASSERT_TRUE(moments_agree<3>(out.cov, mc)) << describe(p) << "\n" << describe(a);
  }
}

TEST(GaussianTest, ComposePointQuatMatchesMonteCarloOnUnitSphere) {
  std::mt19937 rng(kSeed + 100);
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR p6 = random_gaussian_ypr(rng);
    const GaussianPoint a = random_gaussian_point(rng);
    const GaussianPoint out = compose_point(to_quat(p6), a);
    const auto mc = monte_carlo<3, 9>(
        stack<6, 3>(p6.mean, a.mean), block_diag<6, 3>(p6.cov, a.cov),
        [](const Vec<9>& x) {
          return compose_point(to_quat(PoseYPR(x.head<6>())), Vec3(x.tail<3>()));
        },
        out.mean, diff_plain<3>, kSeed + trial);
    ASSERT_TRUE(moments_agree<3>(out.cov, mc)) << describe(p6) << "\n" << describe(a);
  }
}

TEST(GaussianTest, ComposePointQuatMatchesMonteCarloWithNonUnitQuaternion) {
  std::mt19937 rng(kSeed + 105);
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseQuat p = random_gaussian_quat_full_rank(rng);
    const GaussianPoint a = random_gaussian_point(rng);
    const GaussianPoint out = compose_point(p, a);
    const auto mc = monte_carlo<3, 10>(
        stack<7, 3>(p.mean, a.mean), block_diag<7, 3>(p.cov, a.cov),
        [](const Vec<10>& x) { return compose_point(PoseQuat(x.head<7>()), Vec3(x.tail<3>())); },
        out.mean, diff_plain<3>, kSeed + trial);
    ASSERT_TRUE(moments_agree<3>(out.cov, mc)) << describe(p) << "\n" << describe(a);
  }
}

TEST(GaussianTest, InverseComposePointYprMatchesMonteCarlo) {
  std::mt19937 rng(kSeed + 110);
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR p = random_gaussian_ypr(rng);
    const GaussianPoint a = random_gaussian_point(rng);
    const GaussianPoint out = inverse_compose_point(a, p);
    const auto mc = monte_carlo<3, 9>(
        stack<3, 6>(a.mean, p.mean), block_diag<3, 6>(a.cov, p.cov),
        [](const Vec<9>& x) {
          return inverse_compose_point(Vec3(x.head<3>()), PoseYPR(x.tail<6>()));
        },
        out.mean, diff_plain<3>, kSeed + trial);
    ASSERT_TRUE(moments_agree<3>(out.cov, mc)) << describe(a) << "\n" << describe(p);
  }
}

TEST(GaussianTest, InverseComposePointQuatMatchesMonteCarloOnUnitSphere) {
  std::mt19937 rng(kSeed + 120);
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseYPR p6 = random_gaussian_ypr(rng);
    const GaussianPoint a = random_gaussian_point(rng);
    const GaussianPoint out = inverse_compose_point(a, to_quat(p6));
    const auto mc = monte_carlo<3, 9>(
        stack<3, 6>(a.mean, p6.mean), block_diag<3, 6>(a.cov, p6.cov),
        [](const Vec<9>& x) {
          return inverse_compose_point(Vec3(x.head<3>()), to_quat(PoseYPR(x.tail<6>())));
        },
        out.mean, diff_plain<3>, kSeed + trial);
    ASSERT_TRUE(moments_agree<3>(out.cov, mc)) << describe(a) << "\n" << describe(p6);
  }
}

TEST(GaussianTest, InverseComposePointQuatMatchesMonteCarloWithNonUnitQuaternion) {
  std::mt19937 rng(kSeed + 125);
  for (int trial = 0; trial < kTrials; ++trial) {
    const GaussianPoseQuat p = random_gaussian_quat_full_rank(rng);
    const GaussianPoint a = random_gaussian_point(rng);
    const GaussianPoint out = inverse_compose_point(a, p);
    const auto mc = monte_carlo<3, 10>(
        stack<3, 7>(a.mean, p.mean), block_diag<3, 7>(a.cov, p.cov),
        [](const Vec<10>& x) {
          return inverse_compose_point(Vec3(x.head<3>()), PoseQuat(x.tail<7>()));
        },
        out.mean, diff_plain<3>, kSeed + trial);
    ASSERT_TRUE(moments_agree<3>(out.cov, mc)) << describe(a) << "\n" << describe(p);
  }
}

TEST(GaussianTest, ComposePointInverseComposePointAgreeForExactPose) {
  // With a certain pose, a ⊖ p has cov Rᵀ·cov_a·R and (p ⊕ (a ⊖ p)) gives back cov_a.
  std::mt19937 rng(kSeed + 130);
  for (int trial = 0; trial < 10; ++trial) {
    GaussianPoseYPR p = random_gaussian_ypr(rng);
    p.cov.setZero();
    const GaussianPoint a = random_gaussian_point(rng);
    const GaussianPoint back = compose_point(p, inverse_compose_point(a, p));
    ASSERT_LT((back.mean - a.mean).norm(), 1e-9) << describe(p) << "\n" << describe(a);
    ASSERT_LT((back.cov - a.cov).norm(), 1e-9 * a.cov.norm()) << describe(p) << "\n" << describe(a);
  }
}

// ---------------------------------------------------------------------------------------------
// se(3) tangent covariance → YPR / Quat

PoseMat random_pose_matrix(std::mt19937& rng) { return to_matrix(random_ypr(rng)); }

TEST(GaussianTest, DQuatPoseDEpsMatchesCentralDifferencesAndJets) {
  std::mt19937 rng(kSeed + 140);
  for (int trial = 0; trial < 20; ++trial) {
    const PoseMat T = random_pose_matrix(rng);
    const Mat<7, 6> J = d_quat_pose_d_eps(T);
    const auto library = [&](const Vec6& eps) { return to_quat(exp_times(eps, T)); };
    const auto written_out = [&](const auto& eps) {
      using JetT = typename std::decay_t<decltype(eps)>::Scalar;
      const PoseMatT<JetT> Tj = T.cast<JetT>();
      const PoseMatT<JetT> E = se3_exp(Vec6T<JetT>(eps));
      PoseMatT<JetT> out;
      out.template leftCols<3>() = E.template leftCols<3>() * Tj.template leftCols<3>();
      out.col(3) = E.template leftCols<3>() * Tj.col(3) + E.col(3);
      return Vec7T<JetT>(to_quat(out));
    };
    ASSERT_TRUE(
        testing::matches_both_oracles(J, library, written_out, Vec6(Vec6::Zero()), 1e-7, 1e-12))
        << "T =\n"
        << T;
  }
}

TEST(GaussianTest, DYprPoseDEpsMatchesCentralDifferences) {
  std::mt19937 rng(kSeed + 150);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const PoseMat T = random_pose_matrix(rng);
    const PoseYPR ypr = to_ypr(T);
    if (!away_from_gimbal_lock(ypr)) continue;
    ++checked;
    const Mat6 J = d_ypr_pose_d_eps(T);
    const Mat6 J_num = central_diff<6, 6>(
        [&](const Vec6& eps) { return diff_ypr(to_ypr(exp_times(eps, T)), ypr); }, Vec6::Zero());
    ASSERT_LT(testing::relative_error(J, J_num), 1e-7) << "T =\n" << T;
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

Vec6 tangent_sigmas() {
  Vec6 s;
  s << 0.08, 0.05, 0.1, 0.02, 0.03, 0.025;
  return s;
}

TEST(GaussianTest, TangentToQuatMatchesMonteCarlo) {
  std::mt19937 rng(kSeed + 160);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat T = random_pose_matrix(rng);
    const Mat6 cov_eps = random_cov<6>(rng, tangent_sigmas());
    const GaussianPoseQuat out = tangent_to_quat(T, cov_eps);
    if (!away_from_sign_flip(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<7, 6>(
        Vec6::Zero(), cov_eps, [&](const Vec6& eps) { return to_quat(exp_times(eps, T)); },
        out.mean, diff_plain<7>, kSeed + trial);
    ASSERT_TRUE(moments_agree<7>(out.cov, mc)) << "T =\n" << T << "\ncov_eps\n" << cov_eps;
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, TangentToYprMatchesMonteCarlo) {
  std::mt19937 rng(kSeed + 170);
  int checked = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const PoseMat T = random_pose_matrix(rng);
    const Mat6 cov_eps = random_cov<6>(rng, tangent_sigmas());
    const GaussianPoseYPR out = tangent_to_ypr(T, cov_eps);
    if (!away_from_gimbal_lock(out.mean)) continue;
    ++checked;
    const auto mc = monte_carlo<6, 6>(
        Vec6::Zero(), cov_eps, [&](const Vec6& eps) { return to_ypr(exp_times(eps, T)); }, out.mean,
        diff_ypr, kSeed + trial);
    ASSERT_TRUE(moments_agree<6>(out.cov, mc)) << "T =\n" << T << "\ncov_eps\n" << cov_eps;
  }
  EXPECT_GT(checked, 0) << "every trial was skipped";
}

TEST(GaussianTest, TangentToYprEqualsToYprOfTangentToQuat) {
  std::mt19937 rng(kSeed + 180);
  for (int trial = 0; trial < 20; ++trial) {
    const PoseMat T = random_pose_matrix(rng);
    const Mat6 cov_eps = random_cov<6>(rng, tangent_sigmas());
    const GaussianPoseYPR direct = tangent_to_ypr(T, cov_eps);
    const GaussianPoseYPR via_quat = to_ypr(tangent_to_quat(T, cov_eps));
    ASSERT_LT(diff_ypr(direct.mean, via_quat.mean).norm(), 1e-9) << "T =\n" << T;
    ASSERT_LT((direct.cov - via_quat.cov).norm(), 1e-9 * direct.cov.norm()) << "T =\n" << T;
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(GaussianTest, RejectsNonFiniteAsymmetricOrNegativeInputs) {
  std::mt19937 rng(kSeed + 190);
  const GaussianPoseYPR good = random_gaussian_ypr(rng);
  const GaussianPoint point = random_gaussian_point(rng);
  EXPECT_NO_THROW(to_quat(good));

  GaussianPoseYPR nan_mean = good;
  nan_mean.mean[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(to_quat(nan_mean), InvalidValueError);

  GaussianPoseYPR asymmetric = good;
  asymmetric.cov(0, 5) += 1e-3;
  EXPECT_THROW(compose(good, asymmetric), InvalidValueError);

  GaussianPoseYPR negative = good;
  negative.cov(2, 2) = -1e-3;
  EXPECT_THROW(inverse(negative), InvalidValueError);

  GaussianPoint inf_point = point;
  inf_point.cov(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(compose_point(good, inf_point), InvalidValueError);

  GaussianPoseQuat zero_quat = to_quat(good);
  zero_quat.mean.tail<4>().setZero();
  EXPECT_THROW(to_ypr(zero_quat), InvalidValueError);
  EXPECT_THROW(inverse_compose_point(point, zero_quat), InvalidValueError);

  PoseMat not_rotation = to_matrix(good.mean);
  not_rotation(0, 0) += 0.1;
  EXPECT_THROW(tangent_to_ypr(not_rotation, good.cov), InvalidValueError);
  EXPECT_THROW(tangent_to_quat(to_matrix(good.mean), asymmetric.cov), InvalidValueError);
}

TEST(GaussianTest, HasNegativeVarianceBelowMinusOneInATrillionOfTheLargestEntry) {
  Eigen::MatrixXd cov = Eigen::Vector3d(4.0, 1e-6, 2.0).asDiagonal();
  cov(0, 2) = cov(2, 0) = 9.0;  // the largest entry in magnitude, off the diagonal
  EXPECT_FALSE(has_negative_variance(cov));
  cov(1, 1) = -8.9e-12;  // above −1e-12 · 9: rounding
  EXPECT_FALSE(has_negative_variance(cov));
  cov(1, 1) = -9.1e-12;
  EXPECT_TRUE(has_negative_variance(cov));
  cov(1, 1) = -1e-300;  // relative to the largest entry, not absolute
  EXPECT_FALSE(has_negative_variance(cov));
  EXPECT_FALSE(has_negative_variance(Eigen::MatrixXd(0, 0)));
  // The rule of every function here: tangent_to_ypr refuses what it flags.
  Mat6 tangent = Mat6::Identity();
  EXPECT_NO_THROW(tangent_to_ypr(PoseMat::Identity(), tangent));
  tangent(4, 4) = -1e-11;
  ASSERT_TRUE(has_negative_variance(tangent));
  EXPECT_THROW(tangent_to_ypr(PoseMat::Identity(), tangent), InvalidValueError);
}

}  // namespace
}  // namespace se3ba
