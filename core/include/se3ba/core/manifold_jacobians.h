// Manifold Jacobians of §10.3 [Blanco10]: derivatives w.r.t. an SE(3) increment ε at ε = 0.
//
// Conventions (docs/design.md): ε = [t; ω] (translation first, (9.18)); e^ε is se3_exp(ε) (9.21);
// poses are 3×4 [R|t]; a 12-row Jacobian is w.r.t. vec(·) = [r1; r2; r3; t] column-major (§7.2);
// p ⊖ X = X⁻¹·p. Left update e^ε·D (10.6) unless the name says D·e^ε (right update, (10.8)).
// Every function returns the compact closed form (small 3×3 blocks, no Kronecker products);
// each is checked against central differences through se3_exp and Jet autodiff
// (tests/core/manifold_jacobians_test.cc). Printed-formula errata: notes/errata-mjac.md.
#pragma once

#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/types.h"

namespace se3ba {

namespace manifold_jacobians_detail {
// Unit vector e_i as a Vec3T<T>.
template <typename T>
inline Vec3T<T> unit(int i) {
  Vec3T<T> e = Vec3T<T>::Zero();
  e[i] = T(1);
  return e;
}
}  // namespace manifold_jacobians_detail

// d vec(e^ε)/dε at ε=0 = [0 −[e1]×; 0 −[e2]×; 0 −[e3]×; I 0]   [Blanco10, (10.10)]
inline Mat<12, 6> d_exp_d_eps_at_zero() {
  Mat<12, 6> J_exp_eps = Mat<12, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    J_exp_eps.block<3, 3>(3 * i, 3) = -hat(manifold_jacobians_detail::unit<double>(i));
  }
  J_exp_eps.block<3, 3>(9, 0).setIdentity();
  return J_exp_eps;
}

// d vec(e^ε·D)/dε at ε=0 = [0 −[d_c1]×; 0 −[d_c2]×; 0 −[d_c3]×; I −[d_t]×]   [Blanco10, (10.14)]
// (d_ci: columns of R_D, d_t: translation of D.)
template <typename T>
inline MatT<T, 12, 6> d_exp_D_d_eps(const PoseMatT<T>& D) {
  MatT<T, 12, 6> J_expD_eps = MatT<T, 12, 6>::Zero();
  for (int i = 0; i < 4; ++i) {
    const Vec3T<T> d_ci = D.col(i);
    J_expD_eps.template block<3, 3>(3 * i, 3) = -hat(d_ci);
  }
  J_expD_eps.template block<3, 3>(9, 0).setIdentity();
  return J_expD_eps;
}

// d(e^ε·D⊕p)/dε at ε=0 = [I₃ | −[D⊕p]×]   [Blanco10, (10.17)-(10.18)]
template <typename T>
inline MatT<T, 3, 6> d_exp_D_p_d_eps(const PoseMatT<T>& D, const Vec3T<T>& p) {
  const Vec3T<T> g = compose_point(D, p);
  MatT<T, 3, 6> J_pout_eps;
  J_pout_eps.template leftCols<3>().setIdentity();
  J_pout_eps.template rightCols<3>() = -hat(g);
  return J_pout_eps;
}

// d(p ⊖ (e^ε·D))/dε at ε=0 = [−R_Dᵀ | R_Dᵀ·[p]×]   [Blanco10, (10.20), compact form]
// The printed expansion of (10.20) is R_Dᵀ·[p + d_t]× in the ω block: wrong (errata-mjac).
template <typename T>
inline MatT<T, 3, 6> d_p_minus_exp_D_d_eps(const Vec3T<T>& p, const PoseMatT<T>& D) {
  const Mat3T<T> Rt = D.template leftCols<3>().transpose();
  MatT<T, 3, 6> J_pout_eps;
  J_pout_eps.template leftCols<3>() = -Rt;
  J_pout_eps.template rightCols<3>() = Rt * hat(p);
  return J_pout_eps;
}

// d vec(A·e^ε·D)/dε at ε=0 = (I₄ ⊗ R_A)·(10.14)
//   = [0 −R_A[d_c1]×; 0 −R_A[d_c2]×; 0 −R_A[d_c3]×; R_A −R_A[d_t]×]   [Blanco10, (10.21)-(10.23)]
template <typename T>
inline MatT<T, 12, 6> d_A_exp_D_d_eps(const PoseMatT<T>& A, const PoseMatT<T>& D) {
  const Mat3T<T> R_A = A.template leftCols<3>();
  MatT<T, 12, 6> J_AexpD_eps = MatT<T, 12, 6>::Zero();
  for (int i = 0; i < 4; ++i) {
    const Vec3T<T> d_ci = D.col(i);
    J_AexpD_eps.template block<3, 3>(3 * i, 3) = -R_A * hat(d_ci);
  }
  J_AexpD_eps.template block<3, 3>(9, 0) = R_A;
  return J_AexpD_eps;
}

// d(A·e^ε·D⊕p)/dε at ε=0 = R_A·[I₃ | −[D⊕p]×]   [Blanco10, (10.25)]
template <typename T>
inline MatT<T, 3, 6> d_A_exp_D_p_d_eps(const PoseMatT<T>& A, const PoseMatT<T>& D,
                                       const Vec3T<T>& p) {
  const Mat3T<T> R_A = A.template leftCols<3>();
  const Vec3T<T> g = compose_point(D, p);
  MatT<T, 3, 6> J_pout_eps;
  J_pout_eps.template leftCols<3>() = R_A;
  J_pout_eps.template rightCols<3>() = -R_A * hat(g);
  return J_pout_eps;
}

// Approximation printed after (10.25), for A and D both near the identity:
//   d(A·e^ε·D⊕p)/dε ≈ [I₃ | −[p + d_t]×]   [Blanco10, §10.3.6]
// Error (max-abs entry) ≤ θ_A·(1 + θ_A/2 + |D⊕p|) + θ_D·|p| (θ = rotation angle): first order,
// e.g. mean 5.5e-4, max 1.9e-3 for θ_A, θ_D ≤ 1e-3 and |p| ≤ √3. t_A does not enter.
template <typename T>
inline MatT<T, 3, 6> d_A_exp_D_p_d_eps_small_pose_approx(const PoseMatT<T>& A, const PoseMatT<T>& D,
                                                         const Vec3T<T>& p) {
  (void)A;  // the approximation takes R_A ≈ I₃
  const Vec3T<T> g = p + D.col(3);
  MatT<T, 3, 6> J_pout_eps;
  J_pout_eps.template leftCols<3>().setIdentity();
  J_pout_eps.template rightCols<3>() = -hat(g);
  return J_pout_eps;
}

// d(p ⊖ (A·e^ε·D))/dε at ε=0 = [−R_Dᵀ | R_Dᵀ·[p ⊖ A]×]   [Blanco10, §10.3.7 (after (10.26))]
// The printed product uses R(AD) where (10.23) has R(A), and t_AB for t_AD (errata-mjac).
template <typename T>
inline MatT<T, 3, 6> d_p_minus_A_exp_D_d_eps(const Vec3T<T>& p, const PoseMatT<T>& A,
                                             const PoseMatT<T>& D) {
  const Vec3T<T> q = inverse_compose_point(p, A);
  const Mat3T<T> R_Dt = D.template leftCols<3>().transpose();
  MatT<T, 3, 6> J_pout_eps;
  J_pout_eps.template leftCols<3>() = -R_Dt;
  J_pout_eps.template rightCols<3>() = R_Dt * hat(q);
  return J_pout_eps;
}

// ---- Right-multiplicative update D·e^ε (10.8) ----

// d vec(D·e^ε)/dε at ε=0 = (I₄ ⊗ R_D)·(10.10) = [0 −R_D[e1]×; 0 −R_D[e2]×; 0 −R_D[e3]×; R_D 0]
// [Blanco10, (7.12) with (10.10)]
template <typename T>
inline MatT<T, 12, 6> d_D_exp_d_eps(const PoseMatT<T>& D) {
  const Mat3T<T> R_D = D.template leftCols<3>();
  MatT<T, 12, 6> J_Dexp_eps = MatT<T, 12, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    J_Dexp_eps.template block<3, 3>(3 * i, 3) = -R_D * hat(manifold_jacobians_detail::unit<T>(i));
  }
  J_Dexp_eps.template block<3, 3>(9, 0) = R_D;
  return J_Dexp_eps;
}

// d(D·e^ε⊕p)/dε at ε=0 = R_D·[I₃ | −[p]×]   [Blanco10, (7.13)-(7.14) with (10.10)]
template <typename T>
inline MatT<T, 3, 6> d_D_exp_p_d_eps(const PoseMatT<T>& D, const Vec3T<T>& p) {
  const Mat3T<T> R_D = D.template leftCols<3>();
  MatT<T, 3, 6> J_pout_eps;
  J_pout_eps.template leftCols<3>() = R_D;
  J_pout_eps.template rightCols<3>() = -R_D * hat(p);
  return J_pout_eps;
}

// d(p ⊖ (D·e^ε))/dε at ε=0 = [−I₃ | [p ⊖ D]×]   [Blanco10, (7.18) with (10.10)]
template <typename T>
inline MatT<T, 3, 6> d_p_minus_D_exp_d_eps(const Vec3T<T>& p, const PoseMatT<T>& D) {
  const Vec3T<T> q = inverse_compose_point(p, D);
  MatT<T, 3, 6> J_pout_eps;
  J_pout_eps.template leftCols<3>() = -Mat3T<T>::Identity();
  J_pout_eps.template rightCols<3>() = hat(q);
  return J_pout_eps;
}

}  // namespace se3ba
