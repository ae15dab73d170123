// Matrix-form pose operations and their Jacobians w.r.t. vec() (§6.3, §7): vec/unvec, the
// Kronecker product (Eigen's unsupported KroneckerProduct module), the transpose permutation
// (commutation) matrix, and pose⊕pose, pose⊕point, inverse and point⊖pose on 3×4 [R | t] with
// their 12-vector Jacobians. Header-only templates on the scalar T (double or ceres::Jet).
//
// vec(PoseMat) = column-major 12-vector [r1; r2; r3; t]   [Blanco10, §7.2]
// The Jacobians treat the 12 entries as free (R need not be orthonormal): the functions are the
// plain matrix expressions, so the derivatives are exact for any input.
//
// Sources:
//   [Blanco10]  J.L. Blanco, "A tutorial on SE(3) transformation parameterizations and
//               on-manifold optimization", Tech. report, Univ. of Malaga, 2010 (rev. 2013).
//   [Magnus99]  J.R. Magnus, H. Neudecker, "Matrix Differential Calculus", Wiley, 1999
//               (vec(A·X·B) = (Bᵀ ⊗ A)·vec(X), commutation matrix K_mn).
#pragma once

#include <Eigen/Core>
#include <unsupported/Eigen/KroneckerProduct>

#include "se3ba/core/conversions.h"  // to_homogeneous, detail::NoDeduce
#include "se3ba/core/types.h"

namespace se3ba {

// vec(m): stacks the columns of the 3×4 [R | t] into [r1; r2; r3; t]   [Blanco10, (7.1), §7.2]
template <typename T>
inline Vec12T<T> vec(const PoseMatT<T>& m) {
  return Eigen::Map<const Vec12T<T>>(m.data());
}

// Inverse of vec   [Blanco10, (7.1)]
template <typename T>
inline PoseMatT<T> unvec(const Vec12T<T>& v) {
  return Eigen::Map<const PoseMatT<T>>(v.data());
}

// A ⊗ B, evaluated into a fixed-size matrix   [Blanco10, (7.2)]
template <typename DerivedA, typename DerivedB>
Eigen::Matrix<typename DerivedA::Scalar, DerivedA::RowsAtCompileTime * DerivedB::RowsAtCompileTime,
              DerivedA::ColsAtCompileTime * DerivedB::ColsAtCompileTime>
kron(const Eigen::MatrixBase<DerivedA>& a, const Eigen::MatrixBase<DerivedB>& b) {
  return Eigen::kroneckerProduct(a.derived().eval(), b.derived().eval());
}

// Transpose permutation for an M×N matrix A: vec(Aᵀ) = K·vec(A) (printed T_{N,M})
// [Blanco10, (7.3)], [Magnus99, K_mn]
template <int M, int N>
inline Eigen::Matrix<double, M * N, M * N> commutation_matrix() {
  Eigen::Matrix<double, M * N, M* N> K = Eigen::Matrix<double, M * N, M * N>::Zero();
  // A(i, j) sits at i + j·M in vec(A) and at j + i·N in vec(Aᵀ).
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < N; ++j) K(j + i * N, i + j * M) = 1.0;
  return K;
}

// A ⊕ B = [R_A·R_B | R_A·t_B + t_A]   [Blanco10, §7.3.1]
// d vec(AB)/d vec(A) = T_Bᵀ ⊗ I₃ (T_B the 4×4 of B)   [Blanco10, (7.11)]
// d vec(AB)/d vec(B) = I₄ ⊗ R_A                       [Blanco10, (7.12)]
template <typename T>
inline PoseMatT<T> compose(const PoseMatT<T>& A, const PoseMatT<T>& B,
                           detail::NoDeduce<MatT<T, 12, 12>>* J_AB_A = nullptr,
                           detail::NoDeduce<MatT<T, 12, 12>>* J_AB_B = nullptr) {
  const Mat3T<T> R_A = A.template leftCols<3>();
  if (J_AB_A) {
    *J_AB_A = kron(to_homogeneous<T>(B).transpose(), Mat3T<T>::Identity());
  }
  if (J_AB_B) *J_AB_B = kron(Mat4T<T>::Identity(), R_A);
  PoseMatT<T> AB;
  AB.template leftCols<3>() = R_A * B.template leftCols<3>();
  AB.col(3) = R_A * B.col(3) + A.col(3);
  return AB;
}

// m ⊕ a = R·a + t   [Blanco10, §7.3.2]
// d/d vec(m) = [aᵀ 1] ⊗ I₃ (7.14);  d/da = R (7.13)   [Blanco10]
template <typename T>
inline Vec3T<T> compose_point(const PoseMatT<T>& m, const Vec3T<T>& a,
                              detail::NoDeduce<MatT<T, 3, 12>>* J_out_m = nullptr,
                              detail::NoDeduce<Mat3T<T>>* J_out_a = nullptr) {
  const Mat3T<T> R = m.template leftCols<3>();
  if (J_out_m) {
    MatT<T, 1, 4> a_h;
    a_h << a[0], a[1], a[2], T(1.0);
    *J_out_m = kron(a_h, Mat3T<T>::Identity());
  }
  if (J_out_a) *J_out_a = R;
  return R * a + m.col(3);
}

// Fast inverse m⁻¹ = [Rᵀ | −Rᵀ·t]   [Blanco10, (6.5)]
// Call it as inverse(m) or se3ba::inverse<T>(m): an unqualified inverse<T>(m) also finds
// Eigen::inverse(const ArrayBase<T>&) by ADL, which fails to instantiate.
// d vec(m⁻¹)/d vec(m) = [[T₃,₃, 0₉ₓ₃]; [−(I₃ ⊗ tᵀ), −Rᵀ]]   [Blanco10, (7.15)] (block size fixed)
template <typename T>
inline PoseMatT<T> inverse(const PoseMatT<T>& m,
                           detail::NoDeduce<MatT<T, 12, 12>>* J_inv_m = nullptr) {
  const Mat3T<T> R = m.template leftCols<3>();
  const Vec3T<T> t = m.col(3);
  if (J_inv_m) {
    J_inv_m->setZero();
    J_inv_m->template topLeftCorner<9, 9>() = commutation_matrix<3, 3>().template cast<T>();
    J_inv_m->template block<3, 9>(9, 0) = -kron(Mat3T<T>::Identity(), t.transpose());
    J_inv_m->template bottomRightCorner<3, 3>() = -R.transpose();
  }
  PoseMatT<T> inv;
  inv.template leftCols<3>() = R.transpose();
  inv.col(3) = -R.transpose() * t;
  return inv;
}

// a ⊖ m = Rᵀ·(a − t)   [Blanco10, §7.3.4]
// d/da = Rᵀ (7.16);  d/d vec(m) = [I₃ ⊗ (a − t)ᵀ | −Rᵀ] (7.17)-(7.18)   [Blanco10]
template <typename T>
inline Vec3T<T> inverse_compose_point(const Vec3T<T>& a, const PoseMatT<T>& m,
                                      detail::NoDeduce<Mat3T<T>>* J_out_a = nullptr,
                                      detail::NoDeduce<MatT<T, 3, 12>>* J_out_m = nullptr) {
  const Mat3T<T> R = m.template leftCols<3>();
  const Vec3T<T> d = a - m.col(3);
  if (J_out_a) *J_out_a = R.transpose();
  if (J_out_m) {
    J_out_m->template leftCols<9>() = kron(Mat3T<T>::Identity(), d.transpose());
    J_out_m->template rightCols<3>() = -R.transpose();
  }
  return R.transpose() * d;
}

}  // namespace se3ba
