// SO(3) and SE(3) as Lie groups: hat/vee, exp/log, left/right Jacobians, adjoint, and
// re-orthonormalization. Header-only templates on the scalar T (double or ceres::Jet).
//
// Conventions:
//   so(3) vector ω ∈ R³, [ω]× as in [Blanco10, (9.7)]; θ = |ω|.
//   se(3) vector v = [t; ω] ∈ R⁶, translation FIRST   [Blanco10, (9.18)]
//   hat_se3(v) = A(v) = [[ω]× t; 0 0]                  [Blanco10, (9.19)]
//   Left Jacobian:  exp(v + δ) ≈ exp(J_l(v)·δ)·exp(v);  right: exp(v + δ) ≈ exp(v)·exp(J_r(v)·δ).
//   J_r(v) = J_l(−v).
// Every θ-dependent coefficient (sinθ/θ, (1−cosθ)/θ², (θ−sinθ)/θ³, ...) is evaluated from θ²,
// by its Taylor series for θ < 0.5, so values are accurate to ~1e-16 for every θ and Jets keep
// correct first derivatives at θ = 0 (no sqrt of 0 on the Taylor path). so3_log uses the symmetric
// part of R for θ > π/2, so it stays accurate (and NaN-free) up to and including θ = π.
//
// Sources:
//   [Blanco10]  J.L. Blanco, "A tutorial on SE(3) transformation parameterizations and
//               on-manifold optimization", Tech. report, Univ. of Malaga, 2010 (rev. 2013).
//   [Barfoot17] T.D. Barfoot, "State Estimation for Robotics", Cambridge Univ. Press, 2017,
//               §7.1.4 (adjoint) and §7.1.5 (SO(3)/SE(3) Jacobians, the Q block of SE(3)'s).
//   [Sola18]    J. Solà, J. Deray, D. Atchuthan, "A micro Lie theory for state estimation in
//               robotics", arXiv:1812.01537, 2018, App. B (SO(3) Jacobians and inverses).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <cstddef>

#include "se3ba/core/types.h"

namespace se3ba {

namespace lie_detail {

// θ² below which every coefficient uses its Taylor series in x = θ² (θ < 0.5). Each series keeps
// enough terms that the first omitted one is < 1e-18 at the threshold; above it the closed forms
// lose at most ~2e-16 to cancellation (checked against 40-digit arithmetic).
constexpr double kTaylorThetaSq = 0.25;

// c[0] + x·(c[1] + x·(c[2] + …))
template <typename T, std::size_t N>
inline T horner(const T& x, const std::array<double, N>& c) {
  T r(c[N - 1]);
  for (std::size_t i = N - 1; i-- > 0;) r = r * x + c[i];
  return r;
}

// sinθ/θ = Σ (−1)^k x^k/(2k+1)!   [Blanco10, (9.15)]
template <typename T>
inline T sinc(const T& theta_sq) {
  using std::sin;
  using std::sqrt;
  static constexpr std::array<double, 8> kC = {1.0,
                                               -1.0 / 6.0,
                                               1.0 / 120.0,
                                               -1.0 / 5040.0,
                                               1.0 / 362880.0,
                                               -1.0 / 39916800.0,
                                               1.0 / 6227020800.0,
                                               -1.0 / 1307674368000.0};
  if (theta_sq < kTaylorThetaSq) return horner(theta_sq, kC);
  const T theta = sqrt(theta_sq);
  return sin(theta) / theta;
}

// (1 − cosθ)/θ² = Σ (−1)^k x^k/(2k+2)!   [Blanco10, (9.15), (9.22)]
template <typename T>
inline T one_minus_cos_over_sq(const T& theta_sq) {
  using std::sin;
  using std::sqrt;
  static constexpr std::array<double, 8> kC = {
      1.0 / 2.0,       -1.0 / 24.0,        1.0 / 720.0,         -1.0 / 40320.0,
      1.0 / 3628800.0, -1.0 / 479001600.0, 1.0 / 87178291200.0, -1.0 / 20922789888000.0};
  if (theta_sq < kTaylorThetaSq) return horner(theta_sq, kC);
  const T theta = sqrt(theta_sq);
  const T s = sin(theta / 2.0);
  return T(2.0) * s * s / theta_sq;  // 1 − cosθ = 2 sin²(θ/2): no cancellation
}

// (θ − sinθ)/θ³ = Σ_{k≥1} (−1)^(k+1) x^(k−1)/(2k+1)!   [Blanco10, (9.22)]
template <typename T>
inline T theta_minus_sin_over_cube(const T& theta_sq) {
  using std::sin;
  using std::sqrt;
  static constexpr std::array<double, 7> kC = {
      1.0 / 6.0,        -1.0 / 120.0,        1.0 / 5040.0,         -1.0 / 362880.0,
      1.0 / 39916800.0, -1.0 / 6227020800.0, 1.0 / 1307674368000.0};
  if (theta_sq < kTaylorThetaSq) return horner(theta_sq, kC);
  const T theta = sqrt(theta_sq);
  return (theta - sin(theta)) / (theta_sq * theta);
}

// (1 − (θ/2)·cot(θ/2))/θ² = Σ_{k≥1} |B_2k|/(2k)!·x^(k−1) (Bernoulli numbers), the [ω]×²
// coefficient of J_l⁻¹. Valid for θ < 2π.   [Sola18, App. B], [Barfoot17, §7.1.5]
template <typename T>
inline T jl_inverse_coeff(const T& theta_sq) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  static constexpr std::array<double, 8> kC = {1.0 / 12.0,          1.0 / 720.0,
                                               1.0 / 30240.0,       1.0 / 1209600.0,
                                               1.0 / 47900160.0,    691.0 / 1307674368000.0,
                                               1.0 / 74724249600.0, 3617.0 / 10670622842880000.0};
  if (theta_sq < kTaylorThetaSq) return horner(theta_sq, kC);
  const T theta = sqrt(theta_sq);
  const T half = theta / 2.0;
  return (T(1.0) - half * cos(half) / sin(half)) / theta_sq;
}

// (θ² + 2cosθ − 2)/(2θ⁴) = Σ_{k≥2} (−1)^k x^(k−2)/(2k)!   [Barfoot17, §7.1.5]
template <typename T>
inline T q_coeff3(const T& theta_sq) {
  using std::cos;
  using std::sqrt;
  static constexpr std::array<double, 7> kC = {
      1.0 / 24.0,        -1.0 / 720.0,         1.0 / 40320.0,         -1.0 / 3628800.0,
      1.0 / 479001600.0, -1.0 / 87178291200.0, 1.0 / 20922789888000.0};
  if (theta_sq < kTaylorThetaSq) return horner(theta_sq, kC);
  const T theta = sqrt(theta_sq);
  return (theta_sq + T(2.0) * cos(theta) - T(2.0)) / (T(2.0) * theta_sq * theta_sq);
}

// (2θ + θcosθ − 3sinθ)/(2θ⁵) = Σ_{k≥2} (−1)^k (k−1) x^(k−2)/(2k+1)!   [Barfoot17, §7.1.5]
template <typename T>
inline T q_coeff4(const T& theta_sq) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  static constexpr std::array<double, 7> kC = {
      1.0 / 120.0,        -1.0 / 2520.0,         1.0 / 120960.0,        -1.0 / 9979200.0,
      1.0 / 1245404160.0, -1.0 / 217945728000.0, 1.0 / 50812489728000.0};
  if (theta_sq < kTaylorThetaSq) return horner(theta_sq, kC);
  const T theta = sqrt(theta_sq);
  return (T(2.0) * theta + theta * cos(theta) - T(3.0) * sin(theta)) /
         (T(2.0) * theta_sq * theta_sq * theta);
}

// asin(x)/x = 1 + x²/6 + 3x⁴/40 + 5x⁶/112 + 35x⁸/1152 (used by so3_log for θ → 0, x = sinθ).
template <typename T>
inline T asin_over_x(const T& x_sq) {
  const T& y = x_sq;
  return T(1.0) +
         y * (T(1.0 / 6.0) + y * (T(3.0 / 40.0) + y * (T(5.0 / 112.0) + y * T(35.0 / 1152.0))));
}

}  // namespace lie_detail

// [w]× : the skew-symmetric matrix with [w]×·a = w × a   [Blanco10, (9.7)]
template <typename T>
inline Mat3T<T> hat(const Vec3T<T>& w) {
  Mat3T<T> W;
  W << T(0.0), -w[2], w[1],  //
      w[2], T(0.0), -w[0],   //
      -w[1], w[0], T(0.0);
  return W;
}

// Inverse of hat (reads the lower-triangle entries; W must be skew-symmetric)   [Blanco10, (9.7)]
template <typename T>
inline Vec3T<T> vee(const Mat3T<T>& W) {
  return Vec3T<T>(W(2, 1), W(0, 2), W(1, 0));
}

// A(v) = [[ω]× t; 0 0] for v = [t; ω]   [Blanco10, (9.18)-(9.19)]
template <typename T>
inline Mat4T<T> hat_se3(const Vec6T<T>& v) {
  Mat4T<T> X = Mat4T<T>::Zero();
  X.template topLeftCorner<3, 3>() = hat<T>(v.template tail<3>());
  X.template topRightCorner<3, 1>() = v.template head<3>();
  return X;
}

// Inverse of hat_se3: v = [t; ω]   [Blanco10, (9.18)-(9.19)]
template <typename T>
inline Vec6T<T> vee_se3(const Mat4T<T>& X) {
  Vec6T<T> v;
  v.template head<3>() = X.template topRightCorner<3, 1>();
  v.template tail<3>() = vee<T>(Mat3T<T>(X.template topLeftCorner<3, 3>()));
  return v;
}

// Rodrigues: e^[ω]× = I + (sinθ/θ)[ω]× + ((1−cosθ)/θ²)[ω]×²   [Blanco10, (9.15)]
template <typename T>
inline Mat3T<T> so3_exp(const Vec3T<T>& w) {
  const T theta_sq = w.squaredNorm();
  const Mat3T<T> W = hat<T>(w);
  return Mat3T<T>::Identity() + lie_detail::sinc(theta_sq) * W +
         lie_detail::one_minus_cos_over_sq(theta_sq) * (W * W);
}

// ln: SO(3) → so(3), θ ∈ [0, π]   [Blanco10, (9.16)-(9.17)]
// With s = vee(R − Rᵀ)/2 = sinθ·n and c = (tr R − 1)/2 = cosθ:
//   θ ≤ π/2: ω = (θ/sinθ)·s, θ = atan2(|s|, c) (Taylor of asin(x)/x near θ = 0);
//   θ > π/2: n from the symmetric part, (R + Rᵀ)/2 − c·I = (1 − c)·n·nᵀ (largest diagonal),
//            sign from n·s ≥ 0, θ = atan2(n·s, c). At θ = π either sign is correct.
template <typename T>
inline Vec3T<T> so3_log(const Mat3T<T>& R) {
  using std::atan2;
  using std::sqrt;
  const Vec3T<T> s(T(0.5) * (R(2, 1) - R(1, 2)), T(0.5) * (R(0, 2) - R(2, 0)),
                   T(0.5) * (R(1, 0) - R(0, 1)));
  const T c = T(0.5) * (R.trace() - T(1.0));
  if (c > T(0.0)) {
    const T x_sq = s.squaredNorm();
    if (x_sq < T(1e-4)) return lie_detail::asin_over_x(x_sq) * s;
    const T x = sqrt(x_sq);
    return (atan2(x, c) / x) * s;
  }
  const Mat3T<T> B = (T(0.5) * (R + R.transpose()) - c * Mat3T<T>::Identity()) / (T(1.0) - c);
  int k = 0;
  if (B(1, 1) > B(k, k)) k = 1;
  if (B(2, 2) > B(k, k)) k = 2;
  Vec3T<T> n = B.col(k) / sqrt(B(k, k));
  n.normalize();
  T sin_theta = n.dot(s);
  if (sin_theta < T(0.0)) {
    n = -n;
    sin_theta = -sin_theta;
  }
  return atan2(sin_theta, c) * n;
}

// J_l(ω) = I + ((1−cosθ)/θ²)[ω]× + ((θ−sinθ)/θ³)[ω]×²  (= V of [Blanco10, (9.22)])
// exp(ω + δ) ≈ exp(J_l(ω)·δ)·exp(ω)   [Sola18, App. B], [Barfoot17, §7.1.5]
template <typename T>
inline Mat3T<T> so3_left_jacobian(const Vec3T<T>& w) {
  const T theta_sq = w.squaredNorm();
  const Mat3T<T> W = hat<T>(w);
  return Mat3T<T>::Identity() + lie_detail::one_minus_cos_over_sq(theta_sq) * W +
         lie_detail::theta_minus_sin_over_cube(theta_sq) * (W * W);
}

// J_l(ω)⁻¹ = I − ½[ω]× + ((1 − (θ/2)cot(θ/2))/θ²)[ω]×², θ < 2π   [Sola18, App. B]
template <typename T>
inline Mat3T<T> so3_left_jacobian_inverse(const Vec3T<T>& w) {
  const T theta_sq = w.squaredNorm();
  const Mat3T<T> W = hat<T>(w);
  return Mat3T<T>::Identity() - T(0.5) * W + lie_detail::jl_inverse_coeff(theta_sq) * (W * W);
}

// J_r(ω) = J_l(−ω) = I − ((1−cosθ)/θ²)[ω]× + ((θ−sinθ)/θ³)[ω]×²   [Sola18, App. B]
template <typename T>
inline Mat3T<T> so3_right_jacobian(const Vec3T<T>& w) {
  return so3_left_jacobian<T>(Vec3T<T>(-w));
}

// J_r(ω)⁻¹ = J_l(−ω)⁻¹ = I + ½[ω]× + ((1 − (θ/2)cot(θ/2))/θ²)[ω]×²   [Sola18, App. B]
template <typename T>
inline Mat3T<T> so3_right_jacobian_inverse(const Vec3T<T>& w) {
  return so3_left_jacobian_inverse<T>(Vec3T<T>(-w));
}

// e^v = [e^[ω]× | V·t], V = J_l(ω)   [Blanco10, (9.21)-(9.22)]
template <typename T>
inline PoseMatT<T> se3_exp(const Vec6T<T>& v) {
  const Vec3T<T> t = v.template head<3>();
  const Vec3T<T> w = v.template tail<3>();
  const T theta_sq = w.squaredNorm();
  const Mat3T<T> W = hat<T>(w);
  const Mat3T<T> W2 = W * W;
  const T b = lie_detail::one_minus_cos_over_sq(theta_sq);
  PoseMatT<T> m;
  m.template leftCols<3>() = Mat3T<T>::Identity() + lie_detail::sinc(theta_sq) * W + b * W2;
  m.col(3) =
      (Mat3T<T>::Identity() + b * W + lie_detail::theta_minus_sin_over_cube(theta_sq) * W2) * t;
  return m;
}

// ln: SE(3) → se(3): ω = ln(R), t = V(ω)⁻¹·m.col(3), v = [t; ω]   [Blanco10, (9.21)-(9.23)]
template <typename T>
inline Vec6T<T> se3_log(const PoseMatT<T>& m) {
  const Vec3T<T> w = so3_log<T>(Mat3T<T>(m.template leftCols<3>()));
  Vec6T<T> v;
  v.template head<3>() = so3_left_jacobian_inverse<T>(w) * m.col(3);
  v.template tail<3>() = w;
  return v;
}

namespace lie_detail {

// Q(ρ, φ) block of the SE(3) left Jacobian, ρ = t, φ = ω   [Barfoot17, §7.1.5]
template <typename T>
inline Mat3T<T> se3_q_block(const Vec3T<T>& rho, const Vec3T<T>& phi) {
  const T theta_sq = phi.squaredNorm();
  const Mat3T<T> P = hat<T>(phi);
  const Mat3T<T> Rh = hat<T>(rho);
  const Mat3T<T> PR = P * Rh;
  const Mat3T<T> RP = Rh * P;
  const Mat3T<T> PRP = PR * P;
  const Mat3T<T> PPR = P * PR;
  const Mat3T<T> RPP = RP * P;
  return T(0.5) * Rh + theta_minus_sin_over_cube(theta_sq) * (PR + RP + PRP) +
         q_coeff3(theta_sq) * (PPR + RPP - T(3.0) * PRP) + q_coeff4(theta_sq) * (PRP * P + P * PRP);
}

}  // namespace lie_detail

// J_l(v) = [[J_l(ω), Q(t, ω)]; [0, J_l(ω)]] for v = [t; ω]:
// exp(v + δ) ≈ exp(J_l(v)·δ)·exp(v)   [Barfoot17, §7.1.5]
template <typename T>
inline MatT<T, 6, 6> se3_left_jacobian(const Vec6T<T>& v) {
  const Vec3T<T> t = v.template head<3>();
  const Vec3T<T> w = v.template tail<3>();
  const Mat3T<T> J = so3_left_jacobian<T>(w);
  MatT<T, 6, 6> J_l;
  J_l.template topLeftCorner<3, 3>() = J;
  J_l.template topRightCorner<3, 3>() = lie_detail::se3_q_block<T>(t, w);
  J_l.template bottomLeftCorner<3, 3>().setZero();
  J_l.template bottomRightCorner<3, 3>() = J;
  return J_l;
}

// J_l(v)⁻¹ = [[J⁻¹, −J⁻¹·Q·J⁻¹]; [0, J⁻¹]], J = J_l(ω)   [Barfoot17, §7.1.5]
template <typename T>
inline MatT<T, 6, 6> se3_left_jacobian_inverse(const Vec6T<T>& v) {
  const Vec3T<T> t = v.template head<3>();
  const Vec3T<T> w = v.template tail<3>();
  const Mat3T<T> J_inv = so3_left_jacobian_inverse<T>(w);
  MatT<T, 6, 6> J_l_inv;
  J_l_inv.template topLeftCorner<3, 3>() = J_inv;
  J_l_inv.template topRightCorner<3, 3>() = -J_inv * lie_detail::se3_q_block<T>(t, w) * J_inv;
  J_l_inv.template bottomLeftCorner<3, 3>().setZero();
  J_l_inv.template bottomRightCorner<3, 3>() = J_inv;
  return J_l_inv;
}

// J_r(v) = J_l(−v): exp(v + δ) ≈ exp(v)·exp(J_r(v)·δ)   [Barfoot17, §7.1.5]
template <typename T>
inline MatT<T, 6, 6> se3_right_jacobian(const Vec6T<T>& v) {
  return se3_left_jacobian<T>(Vec6T<T>(-v));
}

// J_r(v)⁻¹ = J_l(−v)⁻¹   [Barfoot17, §7.1.5]
template <typename T>
inline MatT<T, 6, 6> se3_right_jacobian_inverse(const Vec6T<T>& v) {
  return se3_left_jacobian_inverse<T>(Vec6T<T>(-v));
}

// Ad_T = [[R, [t]×·R]; [0, R]] for v = [t; ω]: T·e^v·T⁻¹ = e^(Ad_T·v)   [Barfoot17, §7.1.4]
template <typename T>
inline MatT<T, 6, 6> se3_adjoint(const PoseMatT<T>& m) {
  const Mat3T<T> R = m.template leftCols<3>();
  const Vec3T<T> t = m.col(3);
  MatT<T, 6, 6> Ad;
  Ad.template topLeftCorner<3, 3>() = R;
  Ad.template topRightCorner<3, 3>() = hat<T>(t) * R;
  Ad.template bottomLeftCorner<3, 3>().setZero();
  Ad.template bottomRightCorner<3, 3>() = R;
  return Ad;
}

// Replaces the R block by the nearest rotation in the Frobenius norm, U·diag(1,1,det(U·Vᵀ))·Vᵀ
// from the SVD R = U·S·Vᵀ; the translation is kept. Precondition: R not rank-deficient.
template <typename T>
inline PoseMatT<T> orthonormalize(const PoseMatT<T>& m) {
  const Mat3T<T> R = m.template leftCols<3>();
  const Eigen::JacobiSVD<Mat3T<T>> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3T<T> U = svd.matrixU();
  const Mat3T<T>& V = svd.matrixV();
  if ((U * V.transpose()).determinant() < T(0.0)) U.col(2) = -U.col(2);
  PoseMatT<T> out;
  out.template leftCols<3>() = U * V.transpose();
  out.col(3) = m.col(3);
  return out;
}

}  // namespace se3ba
