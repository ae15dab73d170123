// Conversions between the 3D+YPR, 3D+Quat and matrix pose forms, with Jacobians, and the
// checked entry points for untrusted poses.   [Blanco10, §2]
// Angles: yaw φ about Z, pitch χ about Y, roll ψ about X, R = Rz(φ)·Ry(χ)·Rx(ψ) (2.18).
// Gimbal lock: pitch = ±90° (cos χ below kGimbalLockCos) takes the special branches
// (2.10) / (2.21), (2.23), which set roll = 0 and pitch = ±π/2 exactly.
// Header-only templates on the scalar T (double or ceres::Jet), except checked_* (double).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "se3ba/core/quaternion.h"
#include "se3ba/core/types.h"

namespace se3ba {

// Below this cos(pitch) a rotation is treated as gimbal-locked (|pitch| = 90°).  Above it the
// regular formulas stay accurate (the reconstructed rotation to ~ε), so the threshold is small;
// the lock branch moves the rotation by at most ~π·kGimbalLockCos.
constexpr double kGimbalLockCos = 1e-12;

namespace detail {

template <typename T>
inline T wrap_angle(T a) {  // (−2π, 2π] → (−π, π]; the inputs here are sums of two atan2 values
  const T pi(M_PI);
  if (a > pi) a -= T(2) * pi;
  if (a <= -pi) a += T(2) * pi;
  return a;
}

}  // namespace detail

// R = Rz(yaw)·Ry(pitch)·Rx(roll).   [Blanco10, (2.15)-(2.18)]
template <typename T>
inline Mat3T<T> ypr_to_rotation(const T& yaw, const T& pitch, const T& roll) {
  using std::cos;
  using std::sin;
  const T cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll),
          sr = sin(roll);
  Mat3T<T> R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

// ∂R/∂yaw, ∂R/∂pitch, ∂R/∂roll of (2.18), each filled only if non-null.
template <typename T>
inline void ypr_to_rotation_derivatives(const T& yaw, const T& pitch, const T& roll,
                                        detail::NoDeduce<Mat3T<T>>* dR_dyaw,
                                        detail::NoDeduce<Mat3T<T>>* dR_dpitch = nullptr,
                                        detail::NoDeduce<Mat3T<T>>* dR_droll = nullptr) {
  using std::cos;
  using std::sin;
  const T cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch), cr = cos(roll),
          sr = sin(roll);
  Mat3T<T> Rz, Ry, Rx, dRz, dRy, dRx;
  Rz << cy, -sy, T(0), sy, cy, T(0), T(0), T(0), T(1);
  Ry << cp, T(0), sp, T(0), T(1), T(0), -sp, T(0), cp;
  Rx << T(1), T(0), T(0), T(0), cr, -sr, T(0), sr, cr;
  dRz << -sy, -cy, T(0), cy, -sy, T(0), T(0), T(0), T(0);
  dRy << -sp, T(0), cp, T(0), T(0), T(0), -cp, T(0), -sp;
  dRx << T(0), T(0), T(0), T(0), -sr, -cr, T(0), cr, -sr;
  if (dR_dyaw) *dR_dyaw = dRz * Ry * Rx;
  if (dR_dpitch) *dR_dpitch = Rz * dRy * Rx;
  if (dR_droll) *dR_droll = Rz * Ry * dRx;
}

// Quaternion of yaw-pitch-roll angles (no sign change: qr may be < 0).   [Blanco10, (2.3)-(2.6)]
template <typename T>
inline QuatT<T> ypr_to_quat(const T& yaw, const T& pitch, const T& roll) {
  using std::cos;
  using std::sin;
  const T cy = cos(yaw / T(2)), sy = sin(yaw / T(2)), cp = cos(pitch / T(2)),
          sp = sin(pitch / T(2)), cr = cos(roll / T(2)), sr = sin(roll / T(2));
  return QuatT<T>(cr * cp * cy + sr * sp * sy,   // (2.3)
                  sr * cp * cy - cr * sp * sy,   // (2.4)
                  cr * sp * cy + sr * cp * sy,   // (2.5)
                  cr * cp * sy - sr * sp * cy);  // (2.6)
}

// ∂q/∂[yaw pitch roll] of ypr_to_quat (4×3): the lower-right block of (2.8).
template <typename T>
inline MatT<T, 4, 3> ypr_to_quat_jacobian(const T& yaw, const T& pitch, const T& roll) {
  using std::cos;
  using std::sin;
  const T cy = cos(yaw / T(2)), sy = sin(yaw / T(2)), cp = cos(pitch / T(2)),
          sp = sin(pitch / T(2)), cr = cos(roll / T(2)), sr = sin(roll / T(2));
  const T h(0.5);
  MatT<T, 4, 3> J;
  J << h * (sr * sp * cy - cr * cp * sy), h * (sr * cp * sy - cr * sp * cy),
      h * (cr * sp * sy - sr * cp * cy),  //
      -h * (sr * cp * sy + cr * sp * cy), -h * (sr * sp * cy + cr * cp * sy),
      h * (cr * cp * cy + sr * sp * sy),  //
      h * (sr * cp * cy - cr * sp * sy), h * (cr * cp * cy - sr * sp * sy),
      h * (cr * cp * sy - sr * sp * cy),  //
      h * (cr * cp * cy + sr * sp * sy), -h * (cr * sp * sy + sr * cp * cy),
      -h * (sr * cp * sy + cr * sp * cy);
  return J;
}

// [yaw pitch roll] of a quaternion, normalized first; yaw, roll in (−π, π], pitch in [−π/2, π/2].
// Equal on unit q to (2.9)-(2.10) (φ = atan2(2(qr·qz + qx·qy), 1 − 2(qy² + qz²)), χ = asin(2Δ),
// ψ = atan2(2(qr·qx + qy·qz), 1 − 2(qx² + qy²))), but evaluated by half-angle sums, which are
// well conditioned up to gimbal lock: from (2.3)-(2.6),
//   (qr − qy) + i(qz + qx) = √2·cos(χ/2 + π/4)·e^{i(φ+ψ)/2} = A·e^{iθ₊},
//   (qr + qy) + i(qz − qx) = √2·sin(χ/2 + π/4)·e^{i(φ−ψ)/2} = B·e^{iθ₋},
// so φ = θ₊ + θ₋, ψ = θ₊ − θ₋, χ = 2·atan2(B, A) − π/2, cos χ = 2AB / (A² + B²).
// Gimbal lock (cos χ < kGimbalLockCos), (2.10): roll = 0, pitch = ±π/2, yaw = 2θ₋ (pitch +90°)
// or 2θ₊ (pitch −90°), i.e. ∓2·atan(qx/qr) as printed.
// J_ypr_q (3×4) is the derivative of exactly this function and includes the normalization
// Jacobian (1.7), as (2.13) prescribes.  At gimbal lock the map is not differentiable; there
// J_ypr_q is the derivative of the branch formula: yaw row d(2θ∓)/dq·(1.7), pitch and roll rows
// zero.  Near lock the yaw and roll rows grow like 1/cos χ.
template <typename T>
inline Vec3T<T> quat_to_ypr(const QuatT<T>& q_in,
                            detail::NoDeduce<MatT<T, 3, 4>>* J_ypr_q = nullptr) {
  using std::atan2;
  using std::sqrt;
  using Row4 = MatT<T, 1, 4>;
  Mat4T<T> J_qn_q;
  const QuatT<T> q = quat_normalize(q_in, J_ypr_q ? &J_qn_q : nullptr);
  const T &r = q[0], &x = q[1], &y = q[2], &z = q[3];
  const T np = z + x, dp = r - y;  // A·e^{iθ₊}
  const T nm = z - x, dm = r + y;  // B·e^{iθ₋}
  const T A2 = np * np + dp * dp, B2 = nm * nm + dm * dm;
  const T A = sqrt(A2), B = sqrt(B2);
  const T theta_p = atan2(np, dp), theta_m = atan2(nm, dm);
  const T cos_pitch = T(2) * A * B / (A2 + B2);
  // dθ₊ = (dp·dnp − np·ddp) / A², dnp = [0 1 0 1], ddp = [1 0 −1 0]; likewise θ₋.
  auto d_theta_p = [&]() -> Row4 { return Row4(-np, dp, np, dp) / A2; };
  auto d_theta_m = [&]() -> Row4 { return Row4(-nm, -dm, -nm, dm) / B2; };
  Vec3T<T> ypr;
  if (cos_pitch < T(kGimbalLockCos)) {  // (2.10)
    const bool up = A < B;
    ypr << detail::wrap_angle(T(2) * (up ? theta_m : theta_p)), T(up ? M_PI / 2 : -M_PI / 2), T(0);
    if (J_ypr_q) {
      MatT<T, 3, 4> J = MatT<T, 3, 4>::Zero();
      J.row(0) = T(2) * (up ? d_theta_m() : d_theta_p());
      *J_ypr_q = J * J_qn_q;
    }
    return ypr;
  }
  ypr << detail::wrap_angle(theta_p + theta_m), T(2) * atan2(B, A) - T(M_PI / 2),
      detail::wrap_angle(theta_p - theta_m);
  if (J_ypr_q) {
    const Row4 dtp = d_theta_p(), dtm = d_theta_m();
    // dA = (np·dnp + dp·ddp) / A,  dB = (nm·dnm + dm·ddm) / B
    const Row4 dA = Row4(dp, np, -dp, np) / A, dB = Row4(dm, -nm, dm, nm) / B;
    MatT<T, 3, 4> J;
    J.row(0) = dtp + dtm;
    J.row(1) = T(2) * (A * dB - B * dA) / (A2 + B2);
    J.row(2) = dtp - dtm;
    *J_ypr_q = J * J_qn_q;
  }
  return ypr;
}

// [yaw pitch roll] of a rotation matrix, each in (−π, π], pitch in [−π/2, π/2].
// Same result as (2.20)-(2.23) — (2.20) χ = atan2(−r31, √(r11² + r21²)); (2.22) φ = atan2(r21,
// r11), ψ = atan2(r32, r33); gimbal lock (2.23) χ = +90°: φ = atan2(r23, r13), ψ = 0, (2.21)
// χ = −90°: φ = atan2(−r23, −r13), ψ = 0 — but computed as quat_to_ypr(Shepperd(R)): the
// printed branches lose accuracy near ±90° (yaw and roll errors ~ε/cos χ, uncorrelated, so the
// reconstructed matrix is off by ~ε/cos χ), the half-angle form does not.
// Precondition: R a rotation (use checked_pose_matrix for untrusted input).
template <typename T>
inline Vec3T<T> rotation_to_ypr(const Mat3T<T>& R) {
  return quat_to_ypr(rotation_to_quat(R));
}

// 3D+YPR → 3D+Quat, canonical (qr >= 0).  J_q_ypr (7×6) = [I₃ 0; 0 ±∂q/∂ypr] (2.8), its
// sign following the canonicalization.   [Blanco10, (2.3)-(2.8)]
template <typename T>
inline PoseQuatT<T> to_quat(const PoseYPRT<T>& p,
                            detail::NoDeduce<MatT<T, 7, 6>>* J_q_ypr = nullptr) {
  const QuatT<T> q_raw = ypr_to_quat(p[3], p[4], p[5]);
  Mat4T<T> J_qc_q;
  const QuatT<T> q = quat_canonical(q_raw, &J_qc_q);
  PoseQuatT<T> out;
  out << p.template head<3>(), q;
  if (J_q_ypr) {
    J_q_ypr->setZero();
    J_q_ypr->template block<3, 3>(0, 0).setIdentity();
    J_q_ypr->template block<4, 3>(3, 3) = J_qc_q * ypr_to_quat_jacobian(p[3], p[4], p[5]);
  }
  return out;
}

// 3D+Quat → 3D+YPR (q normalized first).  J_ypr_q (6×7) = [I₃ 0; 0 ∂ypr/∂q·(1.7)]
// (2.12)-(2.13); see quat_to_ypr for the gimbal-lock case.   [Blanco10, (2.9)-(2.13)]
template <typename T>
inline PoseYPRT<T> to_ypr(const PoseQuatT<T>& p,
                          detail::NoDeduce<MatT<T, 6, 7>>* J_ypr_q = nullptr) {
  MatT<T, 3, 4> J_ang_q;
  const Vec3T<T> ypr = quat_to_ypr(QuatT<T>(p.template tail<4>()), J_ypr_q ? &J_ang_q : nullptr);
  PoseYPRT<T> out;
  out << p.template head<3>(), ypr;
  if (J_ypr_q) {
    J_ypr_q->setZero();
    J_ypr_q->template block<3, 3>(0, 0).setIdentity();
    J_ypr_q->template block<3, 4>(3, 3) = J_ang_q;
  }
  return out;
}

// [R(yaw, pitch, roll) | t].   [Blanco10, (2.14), (2.18)]
template <typename T>
inline PoseMatT<T> to_matrix(const PoseYPRT<T>& p) {
  PoseMatT<T> m;
  m << ypr_to_rotation(p[3], p[4], p[5]), p.template head<3>();
  return m;
}

// [R(q/|q|) | t].   [Blanco10, (2.19)]
template <typename T>
inline PoseMatT<T> to_matrix(const PoseQuatT<T>& p) {
  PoseMatT<T> m;
  m << quat_to_rotation(quat_normalize(QuatT<T>(p.template tail<4>()))), p.template head<3>();
  return m;
}

// [t; rotation_to_ypr(R)].   [Blanco10, (2.20)-(2.23)]
template <typename T>
inline PoseYPRT<T> to_ypr(const PoseMatT<T>& m) {
  PoseYPRT<T> out;
  out << m.template block<3, 1>(0, 3), rotation_to_ypr(Mat3T<T>(m.template block<3, 3>(0, 0)));
  return out;
}

// [t; Shepperd quaternion of R], qr >= 0.
template <typename T>
inline PoseQuatT<T> to_quat(const PoseMatT<T>& m) {
  PoseQuatT<T> out;
  out << m.template block<3, 1>(0, 3), rotation_to_quat(Mat3T<T>(m.template block<3, 3>(0, 0)));
  return out;
}

// The 4×4 homogeneous matrix [R t; 0 0 0 1].   [Blanco10, (2.14)]
template <typename T>
inline Mat4T<T> to_homogeneous(const PoseMatT<T>& m) {
  Mat4T<T> h = Mat4T<T>::Identity();
  h.template topRows<3>() = m;
  return h;
}

// Checked entry points for untrusted poses (files, flags, user input).  Each throws
// se3ba::InvalidValueError with a message naming the offending value; otherwise:
// checked_ypr_pose: returns p unchanged if all six entries are finite.
PoseYPR checked_ypr_pose(const PoseYPR& p);
// checked_quat_pose: requires all seven entries finite and |q| > 0 (a norm so small that 1/|q|
// overflows counts as zero); returns the pose with q normalized and canonical (qr >= 0).
PoseQuat checked_quat_pose(const PoseQuat& p);
// checked_pose_matrix: requires all twelve entries finite, max|RᵀR − I| <= tol and det R > 0;
// returns m unchanged (it does not re-orthonormalize).  tol must be finite and >= 0.
PoseMat checked_pose_matrix(const PoseMat& m, double tol = 1e-6);

}  // namespace se3ba
