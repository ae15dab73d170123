// SE(3) ceres::Manifold implementations (formulas documented in se3ba/ceres/manifolds.h).
#include "se3ba/ceres/manifolds.h"

#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross(), used by quaternion.h too

#include "se3ba/core/errors.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/manifold_jacobians.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/core/types.h"

namespace se3ba {
namespace {

using RowMat12x6 = Eigen::Matrix<double, 12, 6, Eigen::RowMajor>;
using RowMat6x12 = Eigen::Matrix<double, 6, 12, Eigen::RowMajor>;
using RowMat7x6 = Eigen::Matrix<double, 7, 6, Eigen::RowMajor>;
using RowMat6x7 = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;

constexpr bool kLeft(UpdateSide s) { return s == UpdateSide::kLeft; }

PoseMat load_pose(const double* x) { return Eigen::Map<const PoseMat>(x); }

bool store_pose(const PoseMat& m, double* x) {
  Eigen::Map<PoseMat> x_map(x);
  x_map = m;
  return m.allFinite();
}

bool store_tangent(const Vec6& eps, double* out) {
  Eigen::Map<Vec6> out_map(out);
  out_map = eps;
  return eps.allFinite();
}

// π(y) for the 12-storage: nearest rotation (SVD), translation kept.
PoseMat project_pose(const double* x) { return orthonormalize(load_pose(x)); }

// ω-rows of MinusJacobian on vec(R): left ½[rᵢ]× (ω = ½Σ rᵢ×drᵢ), right ½[eᵢ]×Rᵀ
// (ω = ½Σ eᵢ×Rᵀdrᵢ). Both from ω = vee(skew(dR·Rᵀ)) resp. vee(skew(Rᵀ·dR)).
template <UpdateSide S>
Mat<3, 9> rotation_minus_rows(const Mat3& R) {
  Mat<3, 9> J_w_r;
  for (int i = 0; i < 3; ++i) {
    if constexpr (kLeft(S)) {
      J_w_r.block<3, 3>(0, 3 * i) = 0.5 * hat<double>(R.col(i));
    } else {
      J_w_r.block<3, 3>(0, 3 * i) = 0.5 * hat<double>(Vec3::Unit(i)) * R.transpose();
    }
  }
  return J_w_r;
}

// Row a (ambient 9 of vec(R)) times the ω-columns of PlusJacobian:
// left  aᵢᵀ(−[rᵢ]×)   = (rᵢ × aᵢ)ᵀ,   right aᵢᵀ(−R[eᵢ]×) = (eᵢ × Rᵀaᵢ)ᵀ.
template <UpdateSide S>
Vec3 rotation_times_plus_jacobian(const Mat3& R, const double* a) {
  const Eigen::Map<const Mat3> A(a);  // columns a1 a2 a3
  if constexpr (kLeft(S)) {
    return R.col(0).cross(A.col(0)) + R.col(1).cross(A.col(1)) + R.col(2).cross(A.col(2));
  } else {
    const Mat3 B = R.transpose() * A;                                      // columns Rᵀaᵢ
    return Vec3(B(2, 1) - B(1, 2), B(0, 2) - B(2, 0), B(1, 0) - B(0, 1));  // Σ eᵢ × bᵢ
  }
}

// Quaternion storage helpers: ambient index of q[k] (q = [qr qx qy qz]) for a layout.
template <QuatLayout L>
constexpr int quat_index(int k) {
  if constexpr (L == QuatLayout::kScalarFirst) {
    return 3 + k;
  } else {
    return k == 0 ? 6 : 2 + k;
  }
}

template <QuatLayout L>
Quat load_quat(const double* x) {
  return Quat(x[quat_index<L>(0)], x[quat_index<L>(1)], x[quat_index<L>(2)], x[quat_index<L>(3)]);
}

template <QuatLayout L>
void store_quat(const Quat& q, double* x) {
  for (int k = 0; k < 4; ++k) x[quat_index<L>(k)] = q[k];
}

// G = ½·Q_R(q)·[0; I₃] (left: d(Exp(ω)·q)/dω) or H = ½·Q_L(q)·[0; I₃] (right: d(q·Exp(ω))/dω).
template <UpdateSide S>
Mat<4, 3> quat_plus_jacobian(const Quat& q) {
  if constexpr (kLeft(S)) {
    return 0.5 * quat_right_matrix(q).rightCols<3>();
  } else {
    return 0.5 * quat_left_matrix(q).rightCols<3>();
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// SE3MatrixManifoldT

template <UpdateSide S>
bool SE3MatrixManifoldT<S>::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const PoseMat m = load_pose(x);
  const PoseMat e = se3_exp<double>(Eigen::Map<const Vec6>(delta));  // (9.21)
  const Mat3 dR = e.leftCols<3>();
  PoseMat out;
  if constexpr (kLeft(S)) {  // e^ε·x  (10.6)
    out.leftCols<3>() = dR * m.leftCols<3>();
    out.col(3) = dR * m.col(3) + e.col(3);
  } else {  // x·e^ε  (10.8)
    out.leftCols<3>() = m.leftCols<3>() * dR;
    out.col(3) = m.leftCols<3>() * e.col(3) + m.col(3);
  }
  if (!out.allFinite()) return false;  // (the SVD would turn NaN into a finite matrix)
  return store_pose(orthonormalize(out), x_plus_delta);
}

template <UpdateSide S>
bool SE3MatrixManifoldT<S>::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMat12x6> J_x_eps(jacobian);
  if constexpr (kLeft(S)) {
    J_x_eps = d_exp_D_d_eps(load_pose(x));  // (10.14)
  } else {
    J_x_eps = d_D_exp_d_eps(load_pose(x));  // (7.12) with (10.10)
  }
  return true;
}

template <UpdateSide S>
bool SE3MatrixManifoldT<S>::RightMultiplyByPlusJacobian(const double* x, const int num_rows,
                                                        const double* ambient_matrix,
                                                        double* tangent_matrix) const {
  const PoseMat m = load_pose(x);
  const Mat3 R = m.leftCols<3>();
  const Vec3 t = m.col(3);
  for (int row = 0; row < num_rows; ++row) {
    const double* a = ambient_matrix + 12 * row;
    const Eigen::Map<const Vec3> a_t(a + 9);
    Eigen::Map<Vec3> out_t(tangent_matrix + 6 * row);
    Eigen::Map<Vec3> out_w(tangent_matrix + 6 * row + 3);
    if constexpr (kLeft(S)) {  // [a_t, Σ rᵢ×aᵢ + t×a_t]
      out_t = a_t;
      out_w = rotation_times_plus_jacobian<S>(R, a) + t.cross(a_t);
    } else {  // [Rᵀa_t, Σ eᵢ×Rᵀaᵢ]
      out_t = R.transpose() * a_t;
      out_w = rotation_times_plus_jacobian<S>(R, a);
    }
  }
  return true;
}

template <UpdateSide S>
bool SE3MatrixManifoldT<S>::Minus(const double* y, const double* x, double* y_minus_x) const {
  if (!load_pose(y).allFinite() || !load_pose(x).allFinite()) return false;
  const PoseMat my = project_pose(y);
  const PoseMat mx = project_pose(x);
  PoseMat rel;
  if constexpr (kLeft(S)) {  // y·x⁻¹ = [R_y·R_xᵀ | t_y − R_y·R_xᵀ·t_x]
    rel.leftCols<3>() = my.leftCols<3>() * mx.leftCols<3>().transpose();
    rel.col(3) = my.col(3) - rel.leftCols<3>() * mx.col(3);
  } else {  // x⁻¹·y = [R_xᵀ·R_y | R_xᵀ·(t_y − t_x)]
    rel.leftCols<3>() = mx.leftCols<3>().transpose() * my.leftCols<3>();
    rel.col(3) = mx.leftCols<3>().transpose() * (my.col(3) - mx.col(3));
  }
  return store_tangent(se3_log(rel), y_minus_x);  // (9.23)
}

template <UpdateSide S>
bool SE3MatrixManifoldT<S>::MinusJacobian(const double* x, double* jacobian) const {
  const PoseMat m = load_pose(x);
  const Mat3 R = m.leftCols<3>();
  Eigen::Map<RowMat6x12> J_eps_y(jacobian);
  J_eps_y.setZero();
  const Mat<3, 9> J_w_r = rotation_minus_rows<S>(R);
  J_eps_y.block<3, 9>(3, 0) = J_w_r;
  if constexpr (kLeft(S)) {  // t-rows: dt + [t]×ω
    J_eps_y.block<3, 9>(0, 0) = hat<double>(m.col(3)) * J_w_r;
    J_eps_y.block<3, 3>(0, 9).setIdentity();
  } else {  // t-rows: Rᵀ·dt
    J_eps_y.block<3, 3>(0, 9) = R.transpose();
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// SE3QuatManifoldBase

namespace internal {

template <UpdateSide S, QuatLayout L>
bool SE3QuatManifoldBase<S, L>::Plus(const double* x, const double* delta,
                                     double* x_plus_delta) const {
  const Eigen::Map<const Vec6> eps(delta);
  const Vec3 t(x[0], x[1], x[2]);
  const Quat q = load_quat<L>(x);
  const PoseMat e = se3_exp<double>(eps);  // (9.21)
  Quat dq;
  ceres::AngleAxisToQuaternion(eps.data() + 3, dq.data());  // Exp(ω), [qr qx qy qz]
  Quat q_out;
  Eigen::Map<Vec3> t_out(x_plus_delta);
  if constexpr (kLeft(S)) {  // e^ε·x  (10.6)
    q_out = quat_multiply(dq, q);
    t_out = e.leftCols<3>() * t + e.col(3);
  } else {  // x·e^ε  (10.8)
    q_out = quat_multiply(q, dq);
    t_out = t + quat_rotate(quat_normalize(q), Vec3(e.col(3)));
  }
  q_out = quat_normalize(q_out);
  store_quat<L>(q_out, x_plus_delta);
  return q_out.allFinite() && t_out.allFinite();
}

template <UpdateSide S, QuatLayout L>
bool SE3QuatManifoldBase<S, L>::PlusJacobian(const double* x, double* jacobian) const {
  // Plus normalizes, so off the unit sphere its derivative is taken at q̂ = q/|q|.
  const Quat q = quat_normalize(load_quat<L>(x));
  Eigen::Map<RowMat7x6> J_x_eps(jacobian);
  J_x_eps.setZero();
  if constexpr (kLeft(S)) {  // [I −[t]×; 0 G]
    J_x_eps.block<3, 3>(0, 0).setIdentity();
    J_x_eps.block<3, 3>(0, 3) = -hat<double>(Vec3(x[0], x[1], x[2]));
  } else {  // [R 0; 0 H]
    J_x_eps.block<3, 3>(0, 0) = quat_to_rotation(q);
  }
  const Mat<4, 3> J_q_w = quat_plus_jacobian<S>(q);
  for (int k = 0; k < 4; ++k) J_x_eps.block<1, 3>(quat_index<L>(k), 3) = J_q_w.row(k);
  return true;
}

template <UpdateSide S, QuatLayout L>
bool SE3QuatManifoldBase<S, L>::RightMultiplyByPlusJacobian(const double* x, const int num_rows,
                                                            const double* ambient_matrix,
                                                            double* tangent_matrix) const {
  const Vec3 t(x[0], x[1], x[2]);
  const Quat q = quat_normalize(load_quat<L>(x));  // as in PlusJacobian
  const Mat<4, 3> J_q_w = quat_plus_jacobian<S>(q);
  Mat3 Rt;
  if constexpr (!kLeft(S)) Rt = quat_to_rotation(q).transpose();
  for (int row = 0; row < num_rows; ++row) {
    const double* a = ambient_matrix + 7 * row;
    const Eigen::Map<const Vec3> a_t(a);
    const Vec4 a_q = load_quat<L>(a);
    Eigen::Map<Vec3> out_t(tangent_matrix + 6 * row);
    Eigen::Map<Vec3> out_w(tangent_matrix + 6 * row + 3);
    if constexpr (kLeft(S)) {  // [a_t, t×a_t + Gᵀa_q]
      out_t = a_t;
      out_w = t.cross(a_t) + J_q_w.transpose() * a_q;
    } else {  // [Rᵀa_t, Hᵀa_q]
      out_t = Rt * a_t;
      out_w = J_q_w.transpose() * a_q;
    }
  }
  return true;
}

template <UpdateSide S, QuatLayout L>
bool SE3QuatManifoldBase<S, L>::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Quat qy = quat_normalize(load_quat<L>(y));
  const Quat qx = quat_normalize(load_quat<L>(x));
  const Vec3 ty(y[0], y[1], y[2]);
  const Vec3 tx(x[0], x[1], x[2]);
  PoseMat rel;
  if constexpr (kLeft(S)) {  // y·x⁻¹
    const Mat3 R_rel = quat_to_rotation(quat_multiply(qy, quat_conjugate(qx)));
    rel.leftCols<3>() = R_rel;
    rel.col(3) = ty - R_rel * tx;
  } else {  // x⁻¹·y
    rel.leftCols<3>() = quat_to_rotation(quat_multiply(quat_conjugate(qx), qy));
    rel.col(3) = quat_rotate(quat_conjugate(qx), Vec3(ty - tx));
  }
  return store_tangent(se3_log(rel), y_minus_x);  // (9.23)
}

template <UpdateSide S, QuatLayout L>
bool SE3QuatManifoldBase<S, L>::MinusJacobian(const double* x, double* jacobian) const {
  // Minus normalizes y: dq̂/dq = (I − q̂q̂ᵀ)/|q|, and Gᵀ(q̂)q̂ = 0, so D_1 = 4Gᵀ(q̂)/|q| (4Hᵀ right).
  const Quat q_raw = load_quat<L>(x);
  const Quat q = quat_normalize(q_raw);
  const Mat<3, 4> J_w_q = (4.0 / q_raw.norm()) * quat_plus_jacobian<S>(q).transpose();
  Eigen::Map<RowMat6x7> J_eps_y(jacobian);
  J_eps_y.setZero();
  Mat<3, 4> J_t_q = Mat<3, 4>::Zero();
  if constexpr (kLeft(S)) {  // [I 4[t]×Gᵀ; 0 4Gᵀ]
    J_eps_y.block<3, 3>(0, 0).setIdentity();
    J_t_q = hat<double>(Vec3(x[0], x[1], x[2])) * J_w_q;
  } else {  // [Rᵀ 0; 0 4Hᵀ]
    J_eps_y.block<3, 3>(0, 0) = quat_to_rotation(q).transpose();
  }
  for (int k = 0; k < 4; ++k) {
    J_eps_y.block<3, 1>(0, quat_index<L>(k)) = J_t_q.col(k);
    J_eps_y.block<3, 1>(3, quat_index<L>(k)) = J_w_q.col(k);
  }
  return true;
}

template class SE3QuatManifoldBase<UpdateSide::kLeft, QuatLayout::kScalarFirst>;
template class SE3QuatManifoldBase<UpdateSide::kRight, QuatLayout::kScalarFirst>;
template class SE3QuatManifoldBase<UpdateSide::kLeft, QuatLayout::kEigen>;
template class SE3QuatManifoldBase<UpdateSide::kRight, QuatLayout::kEigen>;

}  // namespace internal

// ---------------------------------------------------------------------------------------------
// SE3DecoupledManifoldT

template <UpdateSide S>
bool SE3DecoupledManifoldT<S>::Plus(const double* x, const double* delta,
                                    double* x_plus_delta) const {
  const PoseMat m = load_pose(x);
  const Mat3 dR = so3_exp<double>(Eigen::Map<const Vec3>(delta + 3));  // (9.15)
  PoseMat out;
  if constexpr (kLeft(S)) {
    out.leftCols<3>() = dR * m.leftCols<3>();
  } else {
    out.leftCols<3>() = m.leftCols<3>() * dR;
  }
  out.col(3) = m.col(3) + Eigen::Map<const Vec3>(delta);
  if (!out.allFinite()) return false;  // (the SVD would turn NaN into a finite matrix)
  return store_pose(orthonormalize(out), x_plus_delta);
}

template <UpdateSide S>
bool SE3DecoupledManifoldT<S>::PlusJacobian(const double* x, double* jacobian) const {
  const PoseMat m = load_pose(x);
  Eigen::Map<RowMat12x6> J_x_eps(jacobian);
  J_x_eps.setZero();
  for (int i = 0; i < 3; ++i) {
    if constexpr (kLeft(S)) {
      J_x_eps.block<3, 3>(3 * i, 3) = -hat<double>(m.col(i));
    } else {
      J_x_eps.block<3, 3>(3 * i, 3) = -m.leftCols<3>() * hat<double>(Vec3::Unit(i));
    }
  }
  J_x_eps.block<3, 3>(9, 0).setIdentity();
  return true;
}

template <UpdateSide S>
bool SE3DecoupledManifoldT<S>::RightMultiplyByPlusJacobian(const double* x, const int num_rows,
                                                           const double* ambient_matrix,
                                                           double* tangent_matrix) const {
  const Mat3 R = load_pose(x).leftCols<3>();
  for (int row = 0; row < num_rows; ++row) {
    const double* a = ambient_matrix + 12 * row;
    Eigen::Map<Vec3> out_t(tangent_matrix + 6 * row);
    Eigen::Map<Vec3> out_w(tangent_matrix + 6 * row + 3);
    out_t = Eigen::Map<const Vec3>(a + 9);
    out_w = rotation_times_plus_jacobian<S>(R, a);
  }
  return true;
}

template <UpdateSide S>
bool SE3DecoupledManifoldT<S>::Minus(const double* y, const double* x, double* y_minus_x) const {
  if (!load_pose(y).allFinite() || !load_pose(x).allFinite()) return false;
  const PoseMat my = project_pose(y);
  const PoseMat mx = project_pose(x);
  Vec6 eps;
  eps.head<3>() = my.col(3) - mx.col(3);
  if constexpr (kLeft(S)) {
    eps.tail<3>() = so3_log<double>(my.leftCols<3>() * mx.leftCols<3>().transpose());
  } else {
    eps.tail<3>() = so3_log<double>(mx.leftCols<3>().transpose() * my.leftCols<3>());
  }
  return store_tangent(eps, y_minus_x);
}

template <UpdateSide S>
bool SE3DecoupledManifoldT<S>::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMat6x12> J_eps_y(jacobian);
  J_eps_y.setZero();
  J_eps_y.block<3, 3>(0, 9).setIdentity();
  J_eps_y.block<3, 9>(3, 0) = rotation_minus_rows<S>(load_pose(x).leftCols<3>());
  return true;
}

template class SE3MatrixManifoldT<UpdateSide::kLeft>;
template class SE3MatrixManifoldT<UpdateSide::kRight>;
template class SE3DecoupledManifoldT<UpdateSide::kLeft>;
template class SE3DecoupledManifoldT<UpdateSide::kRight>;

// ---------------------------------------------------------------------------------------------

std::unique_ptr<ceres::Manifold> make_se3_manifold(const std::string& storage, UpdateSide side) {
  const bool left = side == UpdateSide::kLeft;
  if (storage == "matrix") {
    if (left) return std::make_unique<SE3Manifold>();
    return std::make_unique<SE3RightManifold>();
  }
  if (storage == "quat") {
    if (left) return std::make_unique<SE3QuatManifold>();
    return std::make_unique<SE3QuatRightManifold>();
  }
  if (storage == "eigen_quat") {
    if (left) return std::make_unique<SE3EigenQuatManifold>();
    return std::make_unique<SE3EigenQuatRightManifold>();
  }
  if (storage == "decoupled") {
    if (left) return std::make_unique<SE3DecoupledManifold>();
    return std::make_unique<SE3DecoupledRightManifold>();
  }
  throw InvalidValueError("make_se3_manifold: unknown storage \"" + storage +
                          "\"; expected one of: matrix, quat, eigen_quat, decoupled");
}

}  // namespace se3ba
