// ceres::Manifold classes for SE(3) (Ceres >= 2.1 API), ready to plug into any ceres::Problem:
//
//   class                    ambient storage                         update (tangent ε = [t; ω])
//   SE3MatrixManifoldT<S>    12: vec([R | t]) = [r1; r2; r3; t]      e^ε·x or x·e^ε  (SE(3) exp)
//   SE3QuatManifoldT<S>       7: [x y z qr qx qy qz]                 e^ε·x or x·e^ε  (SE(3) exp)
//   SE3EigenQuatManifoldT<S>  7: [x y z qx qy qz qw]                 e^ε·x or x·e^ε  (SE(3) exp)
//   SE3DecoupledManifoldT<S> 12: vec([R | t]) = [r1; r2; r3; t]      R ← Exp(ω)·R or R·Exp(ω),
//                                                                     t ← t + δt
//
// S = UpdateSide::kLeft (the tutorial's default, x' = e^ε·x, [Blanco10, (10.6)]) or
// UpdateSide::kRight (x' = x·e^ε, [Blanco10, (10.8)]). Aliases: SE3Manifold, SE3RightManifold,
// SE3QuatManifold, SE3QuatRightManifold, SE3EigenQuatManifold, SE3EigenQuatRightManifold,
// SE3DecoupledManifold, SE3DecoupledRightManifold; make_se3_manifold() picks one by name.
//
// Example:
//
//   double pose[12];   // vec([R | t]), column-major
//   ...
//   problem.AddParameterBlock(pose, 12, new se3ba::SE3Manifold);
//
// Conventions shared by every class:
//  - Tangent vectors are 6-vectors ε = [t; ω], translation FIRST   [Blanco10, (9.18)].
//  - Plus re-projects its result onto the manifold (nearest rotation by SVD for the 3×3 block,
//    q/|q| for quaternions), so storage stays on SE(3) over any number of updates.
//  - Minus is EXACT (the group logarithm, not a first-order difference) and first projects both
//    arguments onto the manifold (π = nearest rotation / q/|q|), so it is defined and smooth for
//    every ambient vector near the manifold:
//        left:  Minus(y, x) = log(π(y)·π(x)⁻¹)      right: Minus(y, x) = log(π(x)⁻¹·π(y)).
//  - MinusJacobian = D_1 Minus(x, x). Because the projection's derivative at x is the orthogonal
//    projector onto the tangent space, it equals the Moore-Penrose pseudo-inverse of PlusJacobian:
//        MinusJacobian(x) = (JᵀJ)⁻¹·Jᵀ,  J = PlusJacobian(x),  so MinusJacobian·J = I₆.
//    The closed forms are written at each class. Off the unit sphere (|q| ≠ 1) both Jacobians
//    are still the derivatives of the normalizing Plus and Minus: PlusJacobian is the one at
//    q/|q|, and MinusJacobian's quaternion columns are 1/|q| times those at q/|q|.
//  - RightMultiplyByPlusJacobian is implemented directly (a few cross products per row), not by
//    forming the dense ambient × tangent product.
//  - Plus and Minus return false when the result is not finite.
//
// Quaternions are Hamilton, unit norm; their sign is not canonicalized by Plus (q and −q are the
// same pose; keeping the sign keeps Plus continuous).
//
// Sources:
//   [Blanco10]  J.L. Blanco, "A tutorial on SE(3) transformation parameterizations and
//               on-manifold optimization", Tech. report, Univ. of Malaga, 2010 (rev. 2013).
//   [Hertzberg13] C. Hertzberg et al., "Integrating generic sensor fusion algorithms with sound
//               state representations through encapsulation of manifolds", Inf. Fusion, 2013.
#pragma once

#include <ceres/manifold.h>

#include <memory>
#include <string>

namespace se3ba {

// Which side of the stored pose x the increment e^ε multiplies.
enum class UpdateSide {
  kLeft,   // x' = e^ε·x   [Blanco10, (10.6)]; ε is expressed in the frame x maps INTO.
  kRight,  // x' = x·e^ε   [Blanco10, (10.8)]; ε is expressed in the frame x maps FROM.
};

// How a 7-parameter pose stores its quaternion.
enum class QuatLayout {
  kScalarFirst,  // [x y z qr qx qy qz]  (se3ba's PoseQuat, docs/design.md)
  kEigen,        // [x y z qx qy qz qw]  (Eigen::Vector3d + Eigen::Quaterniond::coeffs())
};

// SE(3) on the 12-vector vec([R | t]) = [r1; r2; r3; t] (column-major 3×4, §7.2), with the
// group exponential of [Blanco10, (9.21)-(9.22)].
//
// kLeft:
//   Plus(x, ε)    = e^ε·x                                              [Blanco10, (10.6)]
//   PlusJacobian  = [0 −[r1]×; 0 −[r2]×; 0 −[r3]×; I −[t]×]   (12×6)  [Blanco10, (10.14)]
//   Minus(y, x)   = log(y·x⁻¹)
//   MinusJacobian = [ ½[t]×[r1]×  ½[t]×[r2]×  ½[t]×[r3]×  I ]          (6×12, rows [t; ω])
//                   [ ½[r1]×      ½[r2]×      ½[r3]×      0 ]
//     (ω = vee(skew(dR·Rᵀ)) = ½Σ rᵢ×drᵢ, t = dt − [ω]×t, from d(π(y)·x⁻¹) at y = x.)
// kRight:
//   Plus(x, ε)    = x·e^ε                                              [Blanco10, (10.8)]
//   PlusJacobian  = [0 −R[e1]×; 0 −R[e2]×; 0 −R[e3]×; R 0]
//   Minus(y, x)   = log(x⁻¹·y)
//   MinusJacobian = [ 0           0           0           Rᵀ ]
//                   [ ½[e1]×Rᵀ    ½[e2]×Rᵀ    ½[e3]×Rᵀ    0  ]
template <UpdateSide S>
class SE3MatrixManifoldT final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 12; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool RightMultiplyByPlusJacobian(const double* x, int num_rows, const double* ambient_matrix,
                                   double* tangent_matrix) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

namespace internal {

// SE(3) on translation + unit quaternion (7 ambient), in either QuatLayout. With q the
// quaternion [qr qx qy qz] (whatever the layout), R = R(q) (2.19), Q_L/Q_R its left/right
// product matrices (a·b = Q_L(a)·b = Q_R(b)·a) and Exp(ω) the unit quaternion of the rotation
// vector ω:
//
// kLeft:  Plus:  q ← Exp(ω)·q,  t ← ΔR·t + Δt,  [ΔR | Δt] = e^ε          [Blanco10, (10.6)]
//         PlusJacobian  = [I −[t]×; 0 G],      G = ½·Q_R(q)·[0; I₃]   (4×3, GᵀG = ¼I)
//         Minus(y, x)   = log(y·x⁻¹)
//         MinusJacobian = [I 4[t]×Gᵀ; 0 4Gᵀ]
// kRight: Plus:  q ← q·Exp(ω),  t ← t + R·Δt                                [Blanco10, (10.8)]
//         PlusJacobian  = [R 0; 0 H],          H = ½·Q_L(q)·[0; I₃]
//         Minus(y, x)   = log(x⁻¹·y)
//         MinusJacobian = [Rᵀ 0; 0 4Hᵀ]
// (Rows/columns of the quaternion part are placed in the storage order of the layout.)
// The storage is a double cover (q and −q are one pose). Minus depends only on the poses, so
// Minus(−y, x) = Minus(y, x), and Plus(x, Minus(y, x)) returns the representative ±q_y nearest
// q_x (for a relative rotation of exactly π both are equally near).
template <UpdateSide S, QuatLayout L>
class SE3QuatManifoldBase : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool RightMultiplyByPlusJacobian(const double* x, int num_rows, const double* ambient_matrix,
                                   double* tangent_matrix) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace internal

// SE(3) on [x y z qr qx qy qz] (se3ba's PoseQuat); see internal::SE3QuatManifoldBase.
template <UpdateSide S>
class SE3QuatManifoldT final : public internal::SE3QuatManifoldBase<S, QuatLayout::kScalarFirst> {};

// SE(3) on [x y z qx qy qz qw]: an Eigen::Vector3d followed by Eigen::Quaterniond::coeffs(), the
// layout many Ceres projects store; see internal::SE3QuatManifoldBase.
template <UpdateSide S>
class SE3EigenQuatManifoldT final : public internal::SE3QuatManifoldBase<S, QuatLayout::kEigen> {};

// The "pseudo-exponential" on vec([R | t]): rotation and translation updated independently,
// rotation by the SO(3) exponential (9.15), translation by plain addition (no V(ω) coupling).
//
// kLeft:  Plus:  R ← Exp(ω)·R,  t ← t + δt
//         PlusJacobian  = [0 −[r1]×; 0 −[r2]×; 0 −[r3]×; I 0]
//         Minus(y, x)   = [t_y − t_x; log(R_y·R_xᵀ)]
//         MinusJacobian = [0 0 0 I; ½[r1]× ½[r2]× ½[r3]× 0]
// kRight: Plus:  R ← R·Exp(ω),  t ← t + δt
//         PlusJacobian  = [0 −R[e1]×; 0 −R[e2]×; 0 −R[e3]×; I 0]
//         Minus(y, x)   = [t_y − t_x; log(R_xᵀ·R_y)]
//         MinusJacobian = [0 0 0 I; ½[e1]×Rᵀ ½[e2]×Rᵀ ½[e3]×Rᵀ 0]
template <UpdateSide S>
class SE3DecoupledManifoldT final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 12; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool RightMultiplyByPlusJacobian(const double* x, int num_rows, const double* ambient_matrix,
                                   double* tangent_matrix) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

using SE3Manifold = SE3MatrixManifoldT<UpdateSide::kLeft>;
using SE3RightManifold = SE3MatrixManifoldT<UpdateSide::kRight>;
using SE3QuatManifold = SE3QuatManifoldT<UpdateSide::kLeft>;
using SE3QuatRightManifold = SE3QuatManifoldT<UpdateSide::kRight>;
using SE3EigenQuatManifold = SE3EigenQuatManifoldT<UpdateSide::kLeft>;
using SE3EigenQuatRightManifold = SE3EigenQuatManifoldT<UpdateSide::kRight>;
using SE3DecoupledManifold = SE3DecoupledManifoldT<UpdateSide::kLeft>;
using SE3DecoupledRightManifold = SE3DecoupledManifoldT<UpdateSide::kRight>;

// A new manifold for storage "matrix" | "quat" | "eigen_quat" | "decoupled" and the given side.
// Throws InvalidValueError (se3ba/core/errors.h) naming the valid storages for any other string.
std::unique_ptr<ceres::Manifold> make_se3_manifold(const std::string& storage, UpdateSide side);

// Explicit instantiations live in manifolds.cc.
extern template class SE3MatrixManifoldT<UpdateSide::kLeft>;
extern template class SE3MatrixManifoldT<UpdateSide::kRight>;
extern template class internal::SE3QuatManifoldBase<UpdateSide::kLeft, QuatLayout::kScalarFirst>;
extern template class internal::SE3QuatManifoldBase<UpdateSide::kRight, QuatLayout::kScalarFirst>;
extern template class internal::SE3QuatManifoldBase<UpdateSide::kLeft, QuatLayout::kEigen>;
extern template class internal::SE3QuatManifoldBase<UpdateSide::kRight, QuatLayout::kEigen>;
extern template class SE3DecoupledManifoldT<UpdateSide::kLeft>;
extern template class SE3DecoupledManifoldT<UpdateSide::kRight>;

}  // namespace se3ba
