// Tests for se3ba/core/lie.h: hat/vee, SO(3)/SE(3) exp/log (incl. θ → 0 and θ → π), left/right
// Jacobians and their inverses, adjoint and orthonormalize.
#include "se3ba/core/lie.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "common/random_poses.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr int kTrials = 100;
constexpr double kPi = 3.14159265358979323846;

// Scalar-generic helpers on 3×4 poses (the tests do not depend on matrix_ops.h).
template <typename T>
PoseMatT<T> mul(const PoseMatT<T>& a, const PoseMatT<T>& b) {
  PoseMatT<T> c;
  c.template leftCols<3>() = a.template leftCols<3>() * b.template leftCols<3>();
  c.col(3) = a.template leftCols<3>() * b.col(3) + a.col(3);
  return c;
}

template <typename T>
PoseMatT<T> inv(const PoseMatT<T>& a) {
  const Mat3T<T> Rt = a.template leftCols<3>().transpose();
  PoseMatT<T> c;
  c.template leftCols<3>() = Rt;
  c.col(3) = -(Rt * a.col(3));
  return c;
}

Mat3 rotation_from_quat(const Quat& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

// Random rotation vector with |ω| uniform in [lo, hi).
Vec3 random_rotvec(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return u(rng) * random_unit(rng);
}

Vec6 random_twist(std::mt19937& rng, double lo = 0.0, double hi = kPi - 0.1) {
  Vec6 v;
  v << random_vec3(rng, 2.0), random_rotvec(rng, lo, hi);
  return v;
}

// Angles used by every "all regimes" test: exactly 0, tiny, around the Taylor threshold
// (θ = 0.5, lie_detail::kTaylorThetaSq = 0.25), generic, and near π.
const std::vector<double>& special_angles() {
  static const std::vector<double> angles = {0.0, 1e-12,     1e-9, 1e-8,      1e-6, 1e-4, 1e-2,
                                             0.1, 0.4999999, 0.5,  0.5000001, 1.5,  2.5,  3.0};
  return angles;
}

// special_angles() about random axes, then kTrials rotation vectors with |ω| uniform in [0, hi).
std::vector<Vec3> so3_points(std::mt19937& rng, double hi) {
  std::vector<Vec3> points;
  for (double angle : special_angles()) points.push_back(angle * random_unit(rng));
  for (int i = 0; i < kTrials; ++i) points.push_back(random_rotvec(rng, 0.0, hi));
  return points;
}

// Twists [ρ; ω]: special_angles() about random axes with random ρ, then kTrials random twists
// with |ω| in [0, hi).
std::vector<Vec6> se3_points(std::mt19937& rng, double hi) {
  std::vector<Vec6> points;
  for (double angle : special_angles()) {
    Vec6 v;
    v << random_vec3(rng, 2.0), angle * random_unit(rng);
    points.push_back(v);
  }
  for (int i = 0; i < kTrials; ++i) points.push_back(random_twist(rng, 0.0, hi));
  return points;
}

const Vec3 kZero3 = Vec3::Zero();
const Vec6 kZero6 = Vec6::Zero();

enum class Side { kLeft, kRight };

// δ ↦ log(exp(ω + δ)·exp(ω)ᵀ) (left) or log(exp(ω)ᵀ·exp(ω + δ)) (right): its derivative at
// δ = 0 is J_l(ω) or J_r(ω).
auto so3_log_exp_delta(const Vec3& w, Side side) {
  return [w, side](const auto& d) {
    using S = typename std::decay_t<decltype(d)>::Scalar;
    const Vec3T<S> wd = w.cast<S>() + d;
    if (side == Side::kLeft) {
      return Vec3T<S>(so3_log<S>(Mat3T<S>(so3_exp<S>(wd) * so3_exp(w).transpose().cast<S>())));
    }
    return Vec3T<S>(so3_log<S>(Mat3T<S>(so3_exp(w).transpose().cast<S>() * so3_exp<S>(wd))));
  };
}

// δ ↦ log(exp(v + δ)·exp(v)⁻¹) (left) or log(exp(v)⁻¹·exp(v + δ)) (right): its derivative at
// δ = 0 is J_l(v) or J_r(v).
auto se3_log_exp_delta(const Vec6& v, Side side) {
  const PoseMat T_inv = inv(se3_exp(v));
  return [v, T_inv, side](const auto& d) {
    using S = typename std::decay_t<decltype(d)>::Scalar;
    const Vec6T<S> vd = v.cast<S>() + d;
    if (side == Side::kLeft) {
      return Vec6T<S>(se3_log<S>(mul<S>(se3_exp<S>(vd), T_inv.cast<S>())));
    }
    return Vec6T<S>(se3_log<S>(mul<S>(T_inv.cast<S>(), se3_exp<S>(vd))));
  };
}

// ---------------------------------------------------------------- hat / vee

TEST(Hat, IsCrossProductMatrix) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 w = random_vec3(rng, 3.0), a = random_vec3(rng, 3.0);
    ASSERT_TRUE(near(hat(w) * a, w.cross(a), 1e-15)) << "w = " << w.transpose();
    ASSERT_TRUE(near(hat(w) + hat(w).transpose(), Mat3::Zero(), 0.0));
  }
}

TEST(Hat, MatchesGeneratorsOfTheTutorial) {
  // [e_i]× = G_i^so(3)   [Blanco10, (9.3)-(9.5)]
  Mat3 G1, G2, G3;
  G1 << 0, 0, 0, 0, 0, -1, 0, 1, 0;
  G2 << 0, 0, 1, 0, 0, 0, -1, 0, 0;
  G3 << 0, -1, 0, 1, 0, 0, 0, 0, 0;
  EXPECT_EQ(hat(Vec3(Vec3::UnitX())), G1);
  EXPECT_EQ(hat(Vec3(Vec3::UnitY())), G2);
  EXPECT_EQ(hat(Vec3(Vec3::UnitZ())), G3);
}

TEST(HatVee, AreInverses) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 w = random_vec3(rng, 3.0);
    ASSERT_EQ(vee(hat(w)), w);
    Vec6 v;
    v << random_vec3(rng, 3.0), w;
    ASSERT_EQ(vee_se3(hat_se3(v)), v);
    const Mat4 X = hat_se3(v);
    ASSERT_EQ(hat_se3(vee_se3(X)), X);
    ASSERT_EQ(Mat3(X.topLeftCorner<3, 3>()), hat(w)) << "rotation part must come from v.tail<3>()";
    ASSERT_EQ(Vec3(X.topRightCorner<3, 1>()), Vec3(v.head<3>())) << "translation first (9.18)";
    ASSERT_TRUE(X.row(3).isZero(0.0));
  }
}

// ---------------------------------------------------------------- SO(3) exp / log

TEST(So3Exp, MatchesAngleAxisInEveryRegime) {
  std::mt19937 rng(kSeed);
  for (double angle : special_angles()) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 n = random_unit(rng);
      const Mat3 R = so3_exp(Vec3(angle * n));
      const Mat3 R_ref = Eigen::AngleAxisd(angle, n).toRotationMatrix();
      ASSERT_TRUE(near(R, R_ref, 1e-15)) << "angle " << angle << " axis " << n.transpose();
    }
  }
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 w = random_vec3(rng, 4.0);
    const Mat3 R_ref = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    ASSERT_TRUE(near(so3_exp(w), R_ref, 1e-14)) << "w = " << w.transpose();
  }
}

TEST(So3Exp, IsARotation) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 w = random_vec3(rng, 10.0);
    const Mat3 R = so3_exp(w);
    ASSERT_TRUE(near(R.transpose() * R, Mat3::Identity(), 1e-14)) << "w = " << w.transpose();
    ASSERT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(So3Exp, MatchesMatrixExponential) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 w = random_vec3(rng, 3.0);
    const Mat3 R_ref = hat(w).exp();
    ASSERT_TRUE(near(so3_exp(w), R_ref, 1e-13)) << "w = " << w.transpose();
  }
}

TEST(So3Log, LogOfExpIsIdentityBelowPi) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Vec3 w = random_rotvec(rng, 0.0, kPi - 1e-3);
    ASSERT_TRUE(near(so3_log(so3_exp(w)), w, 1e-13)) << "w = " << w.transpose();
  }
  for (double angle : special_angles()) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 w = angle * random_unit(rng);
      const Vec3 w_back = so3_log(so3_exp(w));
      // Relative to |ω| where ω is tiny: the log must not lose digits near θ = 0.
      ASSERT_LE((w_back - w).norm(), 1e-15 * std::max(1.0, angle) + 1e-13 * angle)
          << "w = " << w.transpose() << " back " << w_back.transpose();
    }
  }
}

TEST(So3Log, ExpOfLogIsIdentity) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Mat3 R = rotation_from_quat(random_quat(rng));
    const Vec3 w = so3_log(R);
    ASSERT_LE(w.norm(), kPi + 1e-15);
    ASSERT_TRUE(near(so3_exp(w), R, 1e-14)) << "R =\n" << R;
  }
}

TEST(So3Log, TinyAnglesKeepRelativeAccuracy) {
  std::mt19937 rng(kSeed);
  for (double angle : {1e-8, 1e-10, 1e-12, 1e-15}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 n = random_unit(rng);
      const Mat3 R = Eigen::AngleAxisd(angle, n).toRotationMatrix();
      const Vec3 w = so3_log(R);
      ASSERT_TRUE(w.allFinite());
      // R has absolute rounding ~1e-16, so ω is known to ~1e-16 absolutely.
      ASSERT_LE((w - angle * n).norm(), 3e-16) << "angle " << angle << " n " << n.transpose();
    }
  }
  EXPECT_EQ(so3_log(Mat3(Mat3::Identity())), Vec3::Zero());
}

// Rotations by exactly π, and within 1e-6 of π, about random and coordinate axes.
TEST(So3Log, NearAndAtPiHasNoNanAndRoundTrips) {
  std::mt19937 rng(kSeed);
  std::vector<Vec3> axes = {Vec3::UnitX(),
                            Vec3::UnitY(),
                            Vec3::UnitZ(),
                            -Vec3::UnitX(),
                            Vec3(1, 1, 0).normalized(),
                            Vec3(1, -1, 1).normalized()};
  for (int i = 0; i < 50; ++i) axes.push_back(random_unit(rng));
  for (const Vec3& n : axes) {
    for (double eps : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-3}) {
      const double angle = kPi - eps;
      std::vector<Mat3> rotations = {Eigen::AngleAxisd(angle, n).toRotationMatrix(),
                                     so3_exp(Vec3(angle * n))};
      if (eps == 0.0) rotations.push_back(2.0 * n * n.transpose() - Mat3::Identity());
      for (const Mat3& R : rotations) {
        const Vec3 w = so3_log(R);
        ASSERT_TRUE(w.allFinite()) << "angle " << angle << " n " << n.transpose();
        ASSERT_NEAR(w.norm(), angle, 1e-14) << "n " << n.transpose();
        ASSERT_TRUE(near(so3_exp(w), R, 1e-14)) << "angle " << angle << " n " << n.transpose();
        // The axis must be ±n; for θ < π it must be +n exactly (no sign flip).
        const double dot = w.normalized().dot(n);
        ASSERT_NEAR(std::abs(dot), 1.0, 1e-14);
        if (eps >= 1e-9) {
          ASSERT_GT(dot, 0.0) << "sign flipped at angle " << angle << " n " << n.transpose();
          ASSERT_TRUE(near(w, angle * n, 1e-12)) << "n " << n.transpose();
        }
      }
    }
  }
}

TEST(So3Log, JetDerivativeMatchesCentralDiffInEveryRegime) {
  // f(δ) = log(exp(δ)·R0): the Jet flows through both exp and log; at δ = 0 it equals
  // J_l(log R0)⁻¹ [Sola18, App. B], a third, analytic oracle.
  std::mt19937 rng(kSeed);
  const std::vector<Vec3> points = so3_points(rng, kPi - 0.01);
  for (const Vec3& w0 : points) {
    const Mat3 R0 = so3_exp(w0);
    auto f = [&](const auto& d) {
      using S = typename std::decay_t<decltype(d)>::Scalar;
      return Vec3T<S>(so3_log<S>(Mat3T<S>(so3_exp<S>(d) * R0.cast<S>())));
    };
    const Vec3 zero = Vec3::Zero();
    const Mat3 J_jet = jet_jacobian<3, 3>(f, zero);
    const Mat3 J_num = central_diff<3, 3>(f, zero);
    ASSERT_TRUE(near(J_jet, J_num, 1e-7)) << "w0 = " << w0.transpose();
    ASSERT_TRUE(near(J_jet, so3_left_jacobian_inverse(w0), 1e-12)) << "w0 = " << w0.transpose();
  }
}

TEST(So3Exp, JetDerivativeIsCorrectAtZero) {
  // d vec(exp(ω))/dω at ω = 0 = [vec(G1) vec(G2) vec(G3)]   [Blanco10, (9.3)-(9.5)]
  auto f = [](const auto& w) {
    using S = typename std::decay_t<decltype(w)>::Scalar;
    const Mat3T<S> R = so3_exp<S>(w);
    return VecT<S, 9>(Eigen::Map<const VecT<S, 9>>(R.data()));
  };
  const Vec3 zero = Vec3::Zero();
  Mat<9, 3> J_ref;
  for (int k = 0; k < 3; ++k) {
    const Mat3 G = hat(Vec3(Vec3::Unit(k)));
    J_ref.col(k) = Eigen::Map<const Vec<9>>(G.data());
  }
  EXPECT_TRUE(near(jet_jacobian<9, 3>(f, zero), J_ref, 0.0));
  EXPECT_TRUE(near(central_diff<9, 3>(f, zero), J_ref, 1e-9));
}

TEST(So3Exp, JetDerivativeMatchesCentralDiff) {
  std::mt19937 rng(kSeed);
  std::vector<Vec3> points;
  for (double angle : special_angles()) points.push_back(angle * random_unit(rng));
  for (int i = 0; i < kTrials; ++i) points.push_back(random_vec3(rng, 3.0));
  auto f = [](const auto& w) {
    using S = typename std::decay_t<decltype(w)>::Scalar;
    const Mat3T<S> R = so3_exp<S>(w);
    return VecT<S, 9>(Eigen::Map<const VecT<S, 9>>(R.data()));
  };
  for (const Vec3& w : points) {
    ASSERT_TRUE(near(jet_jacobian<9, 3>(f, w), central_diff<9, 3>(f, w), 1e-8))
        << "w = " << w.transpose();
  }
}

// ---------------------------------------------------------------- SO(3) Jacobians

TEST(So3LeftJacobian, MatchesDerivativeOfLogExp) {
  // J_l(ω) = d/dδ log(exp(ω + δ)·exp(ω)ᵀ) at δ = 0
  std::mt19937 rng(kSeed);
  for (const Vec3& w : so3_points(rng, kPi - 0.01)) {
    ASSERT_TRUE(matches_both_oracles(so3_left_jacobian(w), so3_log_exp_delta(w, Side::kLeft),
                                     kZero3, 1e-7, 1e-12))
        << "w = " << w.transpose();
  }
}

TEST(So3RightJacobian, MatchesDerivativeOfLogExp) {
  // J_r(ω) = d/dδ log(exp(ω)ᵀ·exp(ω + δ)) at δ = 0
  std::mt19937 rng(kSeed);
  for (const Vec3& w : so3_points(rng, kPi - 0.01)) {
    ASSERT_TRUE(matches_both_oracles(so3_right_jacobian(w), so3_log_exp_delta(w, Side::kRight),
                                     kZero3, 1e-7, 1e-12))
        << "w = " << w.transpose();
  }
}

TEST(So3Jacobians, InversesAreInverses) {
  std::mt19937 rng(kSeed);
  std::vector<Vec3> points;
  for (double angle : special_angles()) points.push_back(angle * random_unit(rng));
  for (double eps : {1e-9, 1e-6, 0.0}) points.push_back((kPi - eps) * random_unit(rng));
  for (int i = 0; i < kTrials; ++i) points.push_back(random_rotvec(rng, 0.0, 2.0 * kPi - 0.5));
  for (const Vec3& w : points) {
    ASSERT_TRUE(near(so3_left_jacobian(w) * so3_left_jacobian_inverse(w), Mat3::Identity(), 1e-13))
        << "w = " << w.transpose();
    ASSERT_TRUE(
        near(so3_right_jacobian(w) * so3_right_jacobian_inverse(w), Mat3::Identity(), 1e-13))
        << "w = " << w.transpose();
    // J_l = R·J_r   [Sola18, App. B]
    ASSERT_TRUE(near(so3_left_jacobian(w), so3_exp(w) * so3_right_jacobian(w), 1e-14));
  }
}

TEST(So3Jacobians, JetDerivativeMatchesCentralDiff) {
  // The coefficients are Jet-differentiable in every regime (also across the Taylor threshold).
  std::mt19937 rng(kSeed);
  const std::vector<Vec3> points = so3_points(rng, kPi);
  auto flatten = [](const auto& M) {
    using S = typename std::decay_t<decltype(M)>::Scalar;
    return VecT<S, 9>(Eigen::Map<const VecT<S, 9>>(M.data()));
  };
  auto f_l = [&](const auto& w) {
    using S = typename std::decay_t<decltype(w)>::Scalar;
    return flatten(Mat3T<S>(so3_left_jacobian<S>(w)));
  };
  auto f_li = [&](const auto& w) {
    using S = typename std::decay_t<decltype(w)>::Scalar;
    return flatten(Mat3T<S>(so3_left_jacobian_inverse<S>(w)));
  };
  for (const Vec3& w : points) {
    ASSERT_TRUE(near(jet_jacobian<9, 3>(f_l, w), central_diff<9, 3>(f_l, w), 1e-8))
        << "w = " << w.transpose();
    ASSERT_TRUE(near(jet_jacobian<9, 3>(f_li, w), central_diff<9, 3>(f_li, w), 1e-8))
        << "w = " << w.transpose();
  }
}

TEST(So3Jacobians, ContinuousAcrossTaylorThreshold) {
  // Values and Jet derivatives on both sides of the Taylor threshold θ² = kTaylorThetaSq agree.
  const double threshold = std::sqrt(lie_detail::kTaylorThetaSq);
  std::mt19937 rng(kSeed);
  using J3 = ceres::Jet<double, 3>;
  for (int i = 0; i < 20; ++i) {
    const Vec3 n = random_unit(rng);
    // The closest pair of angles on either side of the threshold (true values differ by ~1e-16).
    double s_lo = threshold, s_hi = threshold;
    while ((s_lo * n).squaredNorm() >= lie_detail::kTaylorThetaSq) s_lo = std::nextafter(s_lo, 0.0);
    while ((s_hi * n).squaredNorm() < lie_detail::kTaylorThetaSq) s_hi = std::nextafter(s_hi, 1.0);
    const Vec3 w_lo = s_lo * n, w_hi = s_hi * n;
    ASSERT_TRUE(near(so3_exp(w_lo), so3_exp(w_hi), 1e-15));
    ASSERT_TRUE(near(so3_left_jacobian(w_lo), so3_left_jacobian(w_hi), 1e-15));
    ASSERT_TRUE(near(so3_left_jacobian_inverse(w_lo), so3_left_jacobian_inverse(w_hi), 1e-15));
    Vec6 v_lo, v_hi;
    v_lo << random_vec3(rng, 2.0), w_lo;
    v_hi << v_lo.head<3>(), w_hi;
    ASSERT_TRUE(near(se3_left_jacobian(v_lo), se3_left_jacobian(v_hi), 3e-15));
    ASSERT_TRUE(near(se3_left_jacobian_inverse(v_lo), se3_left_jacobian_inverse(v_hi), 3e-15));
    Vec3T<J3> j_lo, j_hi;
    for (int k = 0; k < 3; ++k) {
      j_lo[k] = J3(w_lo[k], k);
      j_hi[k] = J3(w_hi[k], k);
    }
    const Mat3T<J3> A = so3_left_jacobian_inverse<J3>(j_lo),
                    B = so3_left_jacobian_inverse<J3>(j_hi);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) ASSERT_LT((A(r, c).v - B(r, c).v).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// ---------------------------------------------------------------- SE(3) exp / log

TEST(Se3Exp, MatchesMatrixExponential) {
  std::mt19937 rng(kSeed);
  const std::vector<Vec6> points = se3_points(rng, 4.0);
  for (const Vec6& v : points) {
    const Mat4 T_ref = hat_se3(v).exp();
    ASSERT_TRUE(near(to_4x4(se3_exp(v)), T_ref, 1e-13)) << "v = " << v.transpose();
  }
}

TEST(Se3Exp, JetDerivativeIsCorrectAtZero) {
  // d vec(exp(v))/dv at v = 0 = [vec(G_t) | vec(G_ω)], translation generators first (9.18)
  auto f = [](const auto& v) {
    using S = typename std::decay_t<decltype(v)>::Scalar;
    const PoseMatT<S> m = se3_exp<S>(v);
    return VecT<S, 12>(Eigen::Map<const VecT<S, 12>>(m.data()));
  };
  Mat<12, 6> J_ref;
  for (int k = 0; k < 6; ++k) {
    const Mat4 G = hat_se3(Vec6(Vec6::Unit(k)));
    const PoseMat G34 = G.topRows<3>();
    J_ref.col(k) = Eigen::Map<const Vec12>(G34.data());
  }
  const Vec6 zero = Vec6::Zero();
  EXPECT_TRUE(near(jet_jacobian<12, 6>(f, zero), J_ref, 0.0));
  EXPECT_TRUE(near(central_diff<12, 6>(f, zero), J_ref, 1e-9));
}

TEST(Se3Log, LogOfExpIsIdentityBelowPi) {
  std::mt19937 rng(kSeed);
  const std::vector<Vec6> points = se3_points(rng, kPi - 1e-3);
  for (const Vec6& v : points) {
    ASSERT_TRUE(near(se3_log(se3_exp(v)), v, 1e-13)) << "v = " << v.transpose();
  }
}

TEST(Se3Log, ExpOfLogIsIdentity) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    PoseMat m;
    m << rotation_from_quat(random_quat(rng)), random_vec3(rng, 5.0);
    ASSERT_TRUE(near(se3_exp(se3_log(m)), m, 1e-13)) << "m =\n" << m;
  }
}

TEST(Se3Log, NearAndAtPiHasNoNanAndRoundTrips) {
  std::mt19937 rng(kSeed);
  std::vector<Vec3> axes = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  for (int i = 0; i < 30; ++i) axes.push_back(random_unit(rng));
  for (const Vec3& n : axes) {
    for (double eps : {0.0, 1e-12, 1e-9, 1e-6}) {
      PoseMat m;
      m << Eigen::AngleAxisd(kPi - eps, n).toRotationMatrix(), random_vec3(rng, 3.0);
      const Vec6 v = se3_log(m);
      ASSERT_TRUE(v.allFinite()) << "m =\n" << m;
      ASSERT_TRUE(near(se3_exp(v), m, 1e-12)) << "eps " << eps << " m =\n" << m;
    }
  }
}

TEST(Se3Log, JetDerivativeMatchesCentralDiff) {
  // f(δ) = log(exp(δ)·T0) = J_l(log T0)⁻¹·δ + O(δ²)   [Barfoot17, §7.1.5]
  std::mt19937 rng(kSeed);
  const std::vector<Vec6> points = se3_points(rng, kPi - 0.1);
  for (const Vec6& v0 : points) {
    const PoseMat T0 = se3_exp(v0);
    auto f = [&](const auto& d) {
      using S = typename std::decay_t<decltype(d)>::Scalar;
      return Vec6T<S>(se3_log<S>(mul<S>(se3_exp<S>(d), T0.cast<S>())));
    };
    const Vec6 zero = Vec6::Zero();
    const Mat6 J_jet = jet_jacobian<6, 6>(f, zero);
    ASSERT_TRUE(near(J_jet, central_diff<6, 6>(f, zero), 1e-7)) << "v0 = " << v0.transpose();
    ASSERT_TRUE(near(J_jet, se3_left_jacobian_inverse(v0), 1e-12)) << "v0 = " << v0.transpose();
  }
}

// ---------------------------------------------------------------- SE(3) Jacobians

TEST(Se3LeftJacobian, MatchesDerivativeOfLogExp) {
  // J_l(v) = d/dδ log(exp(v + δ)·exp(v)⁻¹) at δ = 0
  std::mt19937 rng(kSeed);
  for (const Vec6& v : se3_points(rng, kPi - 0.1)) {
    ASSERT_TRUE(matches_both_oracles(se3_left_jacobian(v), se3_log_exp_delta(v, Side::kLeft),
                                     kZero6, 1e-7, 1e-12))
        << "v = " << v.transpose();
  }
}

TEST(Se3RightJacobian, MatchesDerivativeOfLogExp) {
  // J_r(v) = d/dδ log(exp(v)⁻¹·exp(v + δ)) at δ = 0
  std::mt19937 rng(kSeed);
  for (const Vec6& v : se3_points(rng, kPi - 0.1)) {
    ASSERT_TRUE(matches_both_oracles(se3_right_jacobian(v), se3_log_exp_delta(v, Side::kRight),
                                     kZero6, 1e-7, 1e-12))
        << "v = " << v.transpose();
  }
}

TEST(Se3Jacobians, InversesAreInverses) {
  std::mt19937 rng(kSeed);
  const std::vector<Vec6> points = se3_points(rng, kPi);
  for (const Vec6& v : points) {
    ASSERT_TRUE(near(se3_left_jacobian(v) * se3_left_jacobian_inverse(v), Mat6::Identity(), 1e-12))
        << "v = " << v.transpose();
    ASSERT_TRUE(
        near(se3_right_jacobian(v) * se3_right_jacobian_inverse(v), Mat6::Identity(), 1e-12))
        << "v = " << v.transpose();
    // J_l(v) = Ad(exp(v))·J_r(v)   [Barfoot17, §7.1.5]
    ASSERT_TRUE(near(se3_left_jacobian(v), se3_adjoint(se3_exp(v)) * se3_right_jacobian(v), 1e-13))
        << "v = " << v.transpose();
  }
}

TEST(Se3Jacobians, JetDerivativeMatchesCentralDiff) {
  std::mt19937 rng(kSeed);
  const std::vector<Vec6> points = se3_points(rng, kPi);
  auto f = [](const auto& v) {
    using S = typename std::decay_t<decltype(v)>::Scalar;
    const MatT<S, 6, 6> J = se3_left_jacobian<S>(v);
    return VecT<S, 36>(Eigen::Map<const VecT<S, 36>>(J.data()));
  };
  for (const Vec6& v : points) {
    ASSERT_TRUE(near(jet_jacobian<36, 6>(f, v), central_diff<36, 6>(f, v), 1e-7))
        << "v = " << v.transpose();
  }
}

// ---------------------------------------------------------------- adjoint

TEST(Se3Adjoint, ConjugationIdentity) {
  // T·exp(v)·T⁻¹ = exp(Ad_T·v)
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    PoseMat m;
    m << rotation_from_quat(random_quat(rng)), random_vec3(rng, 5.0);
    const Vec6 v = random_twist(rng, 0.0, 3.0);
    const PoseMat lhs = mul<double>(mul<double>(m, se3_exp(v)), inv(m));
    ASSERT_TRUE(near(lhs, se3_exp(Vec6(se3_adjoint(m) * v)), 1e-13))
        << "m =\n"
        << m << "\nv = " << v.transpose();
  }
}

TEST(Se3Adjoint, IsAGroupHomomorphism) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const PoseMat a = se3_exp(random_twist(rng)), b = se3_exp(random_twist(rng));
    ASSERT_TRUE(near(se3_adjoint(mul(a, b)), se3_adjoint(a) * se3_adjoint(b), 1e-13));
    ASSERT_TRUE(near(se3_adjoint(inv(a)), se3_adjoint(a).inverse(), 1e-12));
    // Ad_T·hat(v)·... in the algebra: hat(Ad·v) = T·hat(v)·T⁻¹
    const Vec6 v = random_twist(rng);
    ASSERT_TRUE(near(hat_se3(Vec6(se3_adjoint(a) * v)),
                     to_4x4(a) * hat_se3(v) * to_4x4(a).inverse(), 1e-12));
  }
}

// ---------------------------------------------------------------- orthonormalize

TEST(Orthonormalize, FixesAPerturbedMatrixToTheNearestRotation) {
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (int i = 0; i < kTrials; ++i) {
    const Mat3 R = rotation_from_quat(random_quat(rng));
    PoseMat m;
    m << R, random_vec3(rng, 5.0);
    PoseMat perturbed = m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) perturbed(r, c) += noise(rng);
    const PoseMat fixed = orthonormalize(perturbed);
    const Mat3 Q = fixed.leftCols<3>();
    ASSERT_TRUE(near(Q.transpose() * Q, Mat3::Identity(), 1e-14));
    ASSERT_NEAR(Q.determinant(), 1.0, 1e-14);
    ASSERT_EQ(fixed.col(3), perturbed.col(3)) << "translation must be kept";
    ASSERT_LT((Q - R).norm(), 1e-2);
    // Nearest rotation = polar factor M·(MᵀM)^(−1/2) (independent oracle).
    const Mat3 M = perturbed.leftCols<3>();
    Eigen::SelfAdjointEigenSolver<Mat3> eig(M.transpose() * M);
    const Mat3 polar = M * eig.operatorInverseSqrt();
    ASSERT_TRUE(near(Q, polar, 1e-13)) << "M =\n" << M;
    // Idempotent on rotations.
    ASSERT_TRUE(near(orthonormalize(m), m, 1e-15));
  }
}

TEST(Orthonormalize, ReturnsAProperRotationForAReflectedInput) {
  // A matrix with det < 0 is mapped to the nearest matrix with det = +1.
  PoseMat m = PoseMat::Zero();
  m.leftCols<3>() = Vec3(1.0, 1.0, -1.0).asDiagonal();
  m.col(3) = Vec3(1, 2, 3);
  const Mat3 Q = orthonormalize(m).leftCols<3>();
  EXPECT_NEAR(Q.determinant(), 1.0, 1e-15);
  EXPECT_TRUE(near(Q.transpose() * Q, Mat3::Identity(), 1e-15));
}

}  // namespace
}  // namespace se3ba::testing
