// Unit quaternions [qr qx qy qz] (Hamilton convention): normalization and its Jacobian,
// canonical sign, product, conjugate, rotation matrix <-> quaternion.   [Blanco10, §1.2.2, §2.4]
// Header-only templates on the scalar T (double or ceres::Jet).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "se3ba/core/types.h"

namespace se3ba {

namespace detail {
// Keeps a Jacobian pointer parameter out of template argument deduction, so callers may pass
// a plain nullptr for it (T is deduced from the value arguments).
template <typename X>
struct NoDeduceImpl {
  using type = X;
};
template <typename X>
using NoDeduce = typename NoDeduceImpl<X>::type;
}  // namespace detail

// q / |q|;  (1.7): d(q/|q|)/dq = (|q|²·I₄ − q·qᵀ) / |q|³.  Precondition |q| > 0.  [Blanco10,
// (1.6)-(1.7)]
template <typename T>
inline QuatT<T> quat_normalize(const QuatT<T>& q, detail::NoDeduce<Mat4T<T>>* J_qn_q = nullptr) {
  using std::abs;
  using std::sqrt;
  const T n2 = q.squaredNorm();
  if (n2 > T(1e-290) && n2 < T(1e290)) {
    const T n = sqrt(n2);
    if (J_qn_q) *J_qn_q = (Mat4T<T>::Identity() * n2 - q * q.transpose()) / (n2 * n);
    return q / n;
  }
  // |q|² would over- or underflow: scale by the largest |entry| s first. q/|q| is scale-invariant
  // and J(q) = J(q/s)/s, so Jets stay exact.
  T s = abs(q[0]);
  for (int i = 1; i < 4; ++i) {
    if (abs(q[i]) > s) s = abs(q[i]);
  }
  const QuatT<T> qs = q / s;
  const T ns2 = qs.squaredNorm();
  const T ns = sqrt(ns2);
  if (J_qn_q) *J_qn_q = (Mat4T<T>::Identity() * ns2 - qs * qs.transpose()) / (ns2 * ns * s);
  return qs / ns;
}

// q or −q so that qr >= 0 (both are the same rotation).  J = +I₄ or −I₄, flipping with the result.
template <typename T>
inline QuatT<T> quat_canonical(const QuatT<T>& q, detail::NoDeduce<Mat4T<T>>* J_qc_q = nullptr) {
  const bool flip = q[0] < T(0);
  if (J_qc_q) *J_qc_q = flip ? Mat4T<T>(-Mat4T<T>::Identity()) : Mat4T<T>(Mat4T<T>::Identity());
  return flip ? QuatT<T>(-q) : q;
}

// Left-multiplication matrix: a·b = Q_L(a)·b.
template <typename T>
inline Mat4T<T> quat_left_matrix(const QuatT<T>& a) {
  Mat4T<T> m;
  m << a[0], -a[1], -a[2], -a[3],  //
      a[1], a[0], -a[3], a[2],     //
      a[2], a[3], a[0], -a[1],     //
      a[3], -a[2], a[1], a[0];
  return m;
}

// Right-multiplication matrix: a·b = Q_R(b)·a.
template <typename T>
inline Mat4T<T> quat_right_matrix(const QuatT<T>& b) {
  Mat4T<T> m;
  m << b[0], -b[1], -b[2], -b[3],  //
      b[1], b[0], b[3], -b[2],     //
      b[2], -b[3], b[0], b[1],     //
      b[3], b[2], -b[1], b[0];
  return m;
}

// Hamilton product a·b = [ar·br − av·bv;  ar·bv + br·av + av×bv].  Bilinear, so
// d(a·b)/da = Q_R(b), d(a·b)/db = Q_L(a).  No normalization.   [Blanco10, (5.8)-(5.9)]
template <typename T>
inline QuatT<T> quat_multiply(const QuatT<T>& a, const QuatT<T>& b,
                              detail::NoDeduce<Mat4T<T>>* J_ab_a = nullptr,
                              detail::NoDeduce<Mat4T<T>>* J_ab_b = nullptr) {
  if (J_ab_a) *J_ab_a = quat_right_matrix(b);
  if (J_ab_b) *J_ab_b = quat_left_matrix(a);
  return quat_left_matrix(a) * b;
}

// q* = [qr −qx −qy −qz]: the inverse rotation for a unit q.   [Blanco10, (6.3)]
template <typename T>
inline QuatT<T> quat_conjugate(const QuatT<T>& q) {
  return QuatT<T>(q[0], -q[1], -q[2], -q[3]);
}

// Rotation matrix of a unit quaternion (not normalized here).   [Blanco10, (2.19)]
template <typename T>
inline Mat3T<T> quat_to_rotation(const QuatT<T>& q) {
  const T &r = q[0], &x = q[1], &y = q[2], &z = q[3];
  Mat3T<T> R;
  R << r * r + x * x - y * y - z * z, T(2) * (x * y - r * z), T(2) * (z * x + r * y),  //
      T(2) * (x * y + r * z), r * r - x * x + y * y - z * z, T(2) * (y * z - r * x),   //
      T(2) * (z * x - r * y), T(2) * (y * z + r * x), r * r - x * x - y * y + z * z;
  return R;
}

// Unit quaternion (qr >= 0) of a rotation matrix by Shepperd's method: the largest of
// 4qr², 4qx², 4qy², 4qz² (from the trace and diagonal of (2.19)) is taken as the pivot, so the
// square root never sees a small argument; accurate for every angle including 180°.
// Precondition: R orthonormal with det +1 (use checked_pose_matrix for untrusted input).
template <typename T>
inline QuatT<T> rotation_to_quat(const Mat3T<T>& R) {
  using std::sqrt;
  const T tr = R(0, 0) + R(1, 1) + R(2, 2);
  QuatT<T> q;
  if (tr >= R(0, 0) && tr >= R(1, 1) && tr >= R(2, 2)) {
    const T s = sqrt(T(1) + tr) * T(2);  // 4·qr
    q << T(0.25) * s, (R(2, 1) - R(1, 2)) / s, (R(0, 2) - R(2, 0)) / s, (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    const T s = sqrt(T(1) + R(0, 0) - R(1, 1) - R(2, 2)) * T(2);  // 4·qx
    q << (R(2, 1) - R(1, 2)) / s, T(0.25) * s, (R(0, 1) + R(1, 0)) / s, (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) >= R(2, 2)) {
    const T s = sqrt(T(1) + R(1, 1) - R(0, 0) - R(2, 2)) * T(2);  // 4·qy
    q << (R(0, 2) - R(2, 0)) / s, (R(0, 1) + R(1, 0)) / s, T(0.25) * s, (R(1, 2) + R(2, 1)) / s;
  } else {
    const T s = sqrt(T(1) + R(2, 2) - R(0, 0) - R(1, 1)) * T(2);  // 4·qz
    q << (R(1, 0) - R(0, 1)) / s, (R(0, 2) + R(2, 0)) / s, (R(1, 2) + R(2, 1)) / s, T(0.25) * s;
  }
  return quat_canonical(q);
}

// q·[0;a]·q* for a unit q: a + 2qr(v×a) + 2v×(v×a), v = [qx qy qz].
template <typename T>
inline Vec3T<T> quat_rotate(const QuatT<T>& q, const Vec3T<T>& a) {
  const Vec3T<T> v = q.template tail<3>();
  const Vec3T<T> va = v.cross(a);
  return a + T(2) * (q[0] * va + v.cross(va));
}

}  // namespace se3ba
