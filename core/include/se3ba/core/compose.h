// Pose ⊕ point, point ⊖ pose, pose ⊕ pose and pose inverse for the 3D+YPR and 3D+Quat forms,
// with Jacobians w.r.t. every input.   [Blanco10, §3-§6]
// Quaternion inputs need not be unit: they are normalized inside and every Jacobian includes
// the normalization Jacobian (1.7).  Quaternion results are canonical (qr >= 0) and their
// Jacobians flip sign together with them.
// Header-only templates on the scalar T (double or ceres::Jet).
#pragma once

#include <Eigen/Core>

#include "se3ba/core/conversions.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/core/types.h"

namespace se3ba {

// ∂(R(q)·a)/∂q (3×4) of the (2.19) matrix at q, without normalization:
// 2·[qr·a + v×a | (vᵀa)·I + v·aᵀ − a·vᵀ − qr·[a]×],  v = [qx qy qz].   [Blanco10, (3.9)]
template <typename T>
inline MatT<T, 3, 4> quat_rotate_jacobian(const QuatT<T>& q, const Vec3T<T>& a) {
  const Vec3T<T> v = q.template tail<3>();
  MatT<T, 3, 4> J;
  J.col(0) = T(2) * (q[0] * a + v.cross(a));
  J.template rightCols<3>() = T(2) * (Mat3T<T>::Identity() * v.dot(a) + v * a.transpose() -
                                      a * v.transpose() - q[0] * hat<T>(a));
  return J;
}

// ∂(R(q)ᵀ·b)/∂q (3×4) of the (2.19) matrix at q, without normalization:
// 2·[qr·b − v×b | (vᵀb)·I + v·bᵀ − b·vᵀ + qr·[b]×].   [Blanco10, (4.5) corrected: see errata]
template <typename T>
inline MatT<T, 3, 4> quat_rotate_inverse_jacobian(const QuatT<T>& q, const Vec3T<T>& b) {
  const Vec3T<T> v = q.template tail<3>();
  MatT<T, 3, 4> J;
  J.col(0) = T(2) * (q[0] * b - v.cross(b));
  J.template rightCols<3>() = T(2) * (Mat3T<T>::Identity() * v.dot(b) + v * b.transpose() -
                                      b * v.transpose() + q[0] * hat<T>(b));
  return J;
}

// p ⊕ a = R(yaw, pitch, roll)·a + t.  J_out_p = [I₃ | ∂R/∂yaw·a  ∂R/∂pitch·a  ∂R/∂roll·a] (3.2),
// J_out_a = R (3.3).   [Blanco10, (3.2)-(3.3)]
template <typename T>
inline Vec3T<T> compose_point(const PoseYPRT<T>& p, const Vec3T<T>& a,
                              detail::NoDeduce<MatT<T, 3, 6>>* J_out_p = nullptr,
                              detail::NoDeduce<Mat3T<T>>* J_out_a = nullptr) {
  const Mat3T<T> R = ypr_to_rotation(p[3], p[4], p[5]);
  if (J_out_p) {
    Mat3T<T> dy, dp, dr;
    ypr_to_rotation_derivatives(p[3], p[4], p[5], &dy, &dp, &dr);
    J_out_p->template leftCols<3>().setIdentity();
    J_out_p->col(3) = dy * a;
    J_out_p->col(4) = dp * a;
    J_out_p->col(5) = dr * a;
  }
  if (J_out_a) *J_out_a = R;
  return R * a + p.template head<3>();
}

// p ⊕ a = R(q/|q|)·a + t.  J_out_p = [I₃ | ∂(R(q')a)/∂q'·(1.7)] (3.8)-(3.9), J_out_a = R (3.10).
template <typename T>
inline Vec3T<T> compose_point(const PoseQuatT<T>& p, const Vec3T<T>& a,
                              detail::NoDeduce<MatT<T, 3, 7>>* J_out_p = nullptr,
                              detail::NoDeduce<Mat3T<T>>* J_out_a = nullptr) {
  Mat4T<T> J_qn_q;
  const QuatT<T> q = quat_normalize(QuatT<T>(p.template tail<4>()), J_out_p ? &J_qn_q : nullptr);
  const Mat3T<T> R = quat_to_rotation(q);
  if (J_out_p) {
    J_out_p->template leftCols<3>().setIdentity();
    J_out_p->template rightCols<4>() = quat_rotate_jacobian(q, a) * J_qn_q;
  }
  if (J_out_a) *J_out_a = R;
  return R * a + p.template head<3>();
}

// a ⊖ p = Rᵀ·(a − t).  J_out_a = Rᵀ, J_out_p = [−Rᵀ | ∂Rᵀ/∂ang·(a − t)].   [Blanco10, (4.3)]
template <typename T>
inline Vec3T<T> inverse_compose_point(const Vec3T<T>& a, const PoseYPRT<T>& p,
                                      detail::NoDeduce<Mat3T<T>>* J_out_a = nullptr,
                                      detail::NoDeduce<MatT<T, 3, 6>>* J_out_p = nullptr) {
  const Mat3T<T> R = ypr_to_rotation(p[3], p[4], p[5]);
  const Vec3T<T> d = a - p.template head<3>();
  if (J_out_p) {
    Mat3T<T> dy, dp, dr;
    ypr_to_rotation_derivatives(p[3], p[4], p[5], &dy, &dp, &dr);
    J_out_p->template leftCols<3>() = -R.transpose();
    J_out_p->col(3) = dy.transpose() * d;
    J_out_p->col(4) = dp.transpose() * d;
    J_out_p->col(5) = dr.transpose() * d;
  }
  if (J_out_a) *J_out_a = R.transpose();
  return R.transpose() * d;
}

// a ⊖ p = R(q/|q|)ᵀ·(a − t).  J_out_a = Rᵀ, J_out_p = [−Rᵀ | ∂(R(q')ᵀ(a−t))/∂q'·(1.7)].
// [Blanco10, (4.4)-(4.5)]
template <typename T>
inline Vec3T<T> inverse_compose_point(const Vec3T<T>& a, const PoseQuatT<T>& p,
                                      detail::NoDeduce<Mat3T<T>>* J_out_a = nullptr,
                                      detail::NoDeduce<MatT<T, 3, 7>>* J_out_p = nullptr) {
  Mat4T<T> J_qn_q;
  const QuatT<T> q = quat_normalize(QuatT<T>(p.template tail<4>()), J_out_p ? &J_qn_q : nullptr);
  const Mat3T<T> R = quat_to_rotation(q);
  const Vec3T<T> d = a - p.template head<3>();
  if (J_out_p) {
    J_out_p->template leftCols<3>() = -R.transpose();
    J_out_p->template rightCols<4>() = quat_rotate_inverse_jacobian(q, d) * J_qn_q;
  }
  if (J_out_a) *J_out_a = R.transpose();
  return R.transpose() * d;
}

// p1 ⊕ p2 = [t1 + R1·t2; ypr(R1·R2)].  The angle block of the Jacobians is chained through
// quaternions, (5.2)-(5.4) via (2.8), (5.8)-(5.9), (2.12):
// ∂ypr/∂ypr1 = ∂ypr/∂q·Q_R(q2)·∂q1/∂ypr1,  ∂ypr/∂ypr2 = ∂ypr/∂q·Q_L(q1)·∂q2/∂ypr2.
// Not differentiable where the result is gimbal-locked (see quat_to_ypr).   [Blanco10, §5.1]
template <typename T>
inline PoseYPRT<T> compose(const PoseYPRT<T>& p1, const PoseYPRT<T>& p2,
                           detail::NoDeduce<MatT<T, 6, 6>>* J_p_p1 = nullptr,
                           detail::NoDeduce<MatT<T, 6, 6>>* J_p_p2 = nullptr) {
  const QuatT<T> q1 = ypr_to_quat(p1[3], p1[4], p1[5]);
  const QuatT<T> q2 = ypr_to_quat(p2[3], p2[4], p2[5]);
  Mat4T<T> J_q_q1, J_q_q2;
  const QuatT<T> q = quat_multiply(q1, q2, &J_q_q1, &J_q_q2);
  const bool want_j = J_p_p1 || J_p_p2;
  MatT<T, 3, 4> J_ang_q;
  PoseYPRT<T> out;
  MatT<T, 3, 6> J_t_p1;
  Mat3T<T> J_t_t2;
  out.template head<3>() = compose_point(p1, Vec3T<T>(p2.template head<3>()),
                                         J_p_p1 ? &J_t_p1 : nullptr, J_p_p2 ? &J_t_t2 : nullptr);
  out.template tail<3>() = quat_to_ypr(q, want_j ? &J_ang_q : nullptr);
  if (J_p_p1) {
    J_p_p1->setZero();
    J_p_p1->template topRows<3>() = J_t_p1;
    J_p_p1->template block<3, 3>(3, 3) =
        J_ang_q * J_q_q1 * ypr_to_quat_jacobian(p1[3], p1[4], p1[5]);
  }
  if (J_p_p2) {
    J_p_p2->setZero();
    J_p_p2->template block<3, 3>(0, 0) = J_t_t2;
    J_p_p2->template block<3, 3>(3, 3) =
        J_ang_q * J_q_q2 * ypr_to_quat_jacobian(p2[3], p2[4], p2[5]);
  }
  return out;
}

// p1 ⊕ p2 = [t1 + R(q1')·t2; canonical(q1'·q2')], q' = q/|q|.   [Blanco10, (5.7)-(5.9)]
// J_p_p1 = [I₃ ∂(R(q1')t2)/∂q1'·(1.7); 0 ±Q_R(q2')·(1.7)],
// J_p_p2 = [0 R(q1') 0 ; 0 0 ±Q_L(q1')·(1.7)] (columns t2, q2), sign of the canonicalization.
template <typename T>
inline PoseQuatT<T> compose(const PoseQuatT<T>& p1, const PoseQuatT<T>& p2,
                            detail::NoDeduce<MatT<T, 7, 7>>* J_p_p1 = nullptr,
                            detail::NoDeduce<MatT<T, 7, 7>>* J_p_p2 = nullptr) {
  Mat4T<T> J_q1n, J_q2n;
  const QuatT<T> q1 = quat_normalize(QuatT<T>(p1.template tail<4>()), &J_q1n);
  const QuatT<T> q2 = quat_normalize(QuatT<T>(p2.template tail<4>()), &J_q2n);
  Mat4T<T> J_q_q1, J_q_q2, J_qc_q;
  const QuatT<T> q = quat_canonical(quat_multiply(q1, q2, &J_q_q1, &J_q_q2), &J_qc_q);
  const Vec3T<T> t2 = p2.template head<3>();
  const Mat3T<T> R1 = quat_to_rotation(q1);
  PoseQuatT<T> out;
  out << R1 * t2 + p1.template head<3>(), q;
  if (J_p_p1) {
    J_p_p1->setZero();
    J_p_p1->template block<3, 3>(0, 0).setIdentity();
    J_p_p1->template block<3, 4>(0, 3) = quat_rotate_jacobian(q1, t2) * J_q1n;
    J_p_p1->template block<4, 4>(3, 3) = J_qc_q * J_q_q1 * J_q1n;
  }
  if (J_p_p2) {
    J_p_p2->setZero();
    J_p_p2->template block<3, 3>(0, 0) = R1;
    J_p_p2->template block<4, 4>(3, 3) = J_qc_q * J_q_q2 * J_q2n;
  }
  return out;
}

// ⊖p = [−Rᵀ·t; ypr(Rᵀ)].  Angle block chained through quaternions: ∂ypr/∂q·diag(1,−1,−1,−1)·
// ∂q/∂ypr (2.12), (6.3)-(6.4), (2.8); translation block [−Rᵀ | −∂Rᵀ/∂ang·t].  [Blanco10, §6.1]
template <typename T>
inline PoseYPRT<T> inverse(const PoseYPRT<T>& p,
                           detail::NoDeduce<MatT<T, 6, 6>>* J_inv_p = nullptr) {
  MatT<T, 3, 6> J_t_p;
  const Vec3T<T> t_inv = inverse_compose_point(
      Vec3T<T>(Vec3T<T>::Zero()), p, static_cast<Mat3T<T>*>(nullptr), J_inv_p ? &J_t_p : nullptr);
  const QuatT<T> q_inv = quat_conjugate(ypr_to_quat(p[3], p[4], p[5]));
  MatT<T, 3, 4> J_ang_q;
  PoseYPRT<T> out;
  out << t_inv, quat_to_ypr(q_inv, J_inv_p ? &J_ang_q : nullptr);
  if (J_inv_p) {
    J_inv_p->setZero();
    J_inv_p->template topRows<3>() = J_t_p;
    const Vec4T<T> conj_diag(T(1), T(-1), T(-1), T(-1));
    J_inv_p->template block<3, 3>(3, 3) =
        J_ang_q * conj_diag.asDiagonal() * ypr_to_quat_jacobian(p[3], p[4], p[5]);
  }
  return out;
}

// ⊖p = [−R(q')ᵀ·t; canonical(q'*)], q' = q/|q|.   [Blanco10, (6.3)-(6.4)]
// J_inv_p = [−Rᵀ  −∂(R(q')ᵀt)/∂q'·(1.7); 0  ±diag(1,−1,−1,−1)·(1.7)].
template <typename T>
inline PoseQuatT<T> inverse(const PoseQuatT<T>& p,
                            detail::NoDeduce<MatT<T, 7, 7>>* J_inv_p = nullptr) {
  Mat4T<T> J_qn_q, J_qc_q;
  const QuatT<T> q = quat_normalize(QuatT<T>(p.template tail<4>()), &J_qn_q);
  const QuatT<T> q_inv = quat_canonical(quat_conjugate(q), &J_qc_q);
  const Mat3T<T> R = quat_to_rotation(q);
  const Vec3T<T> t = p.template head<3>();
  PoseQuatT<T> out;
  out << -(R.transpose() * t), q_inv;
  if (J_inv_p) {
    J_inv_p->setZero();
    J_inv_p->template block<3, 3>(0, 0) = -R.transpose();
    J_inv_p->template block<3, 4>(0, 3) = -quat_rotate_inverse_jacobian(q, t) * J_qn_q;
    const Vec4T<T> conj_diag(T(1), T(-1), T(-1), T(-1));
    J_inv_p->template block<4, 4>(3, 3) = J_qc_q * conj_diag.asDiagonal() * J_qn_q;
  }
  return out;
}

}  // namespace se3ba
