// Gaussian poses and points: mean + covariance, converted and composed by first-order
// propagation  ȳ = f(x̄),  Σ_y = J·Σ_x·Jᵀ with J = ∂f/∂x at x̄   [Blanco10, (2.1)-(2.2)].
//
// Component order of every covariance is the storage order of its mean (types.h):
//   GaussianPoseYPR  : 6×6 over [x y z yaw pitch roll]          (angles in radians)
//   GaussianPoseQuat : 7×7 over [x y z qr qx qy qz]
//   GaussianPoint    : 3×3 over [x y z]
//   se(3) tangent    : 6×6 over ε = [t; ω] of the LEFT perturbation e^ε·T (translation first;
//                      ε acts in the output frame of T, the frame T maps points into).
// Translations are in the parent frame of the pose (p ⊕ a = R·a + t).
//
// Assumptions (documented, checked only lightly): covariances are symmetric positive
// semi-definite, inputs are independent (no cross-covariance), and small enough for a
// linearization to hold. Every function throws InvalidValueError (errors.h) if a mean or
// covariance entry is not finite, a covariance is not symmetric (relative tolerance 1e-9) or
// has a negative diagonal entry (has_negative_variance), or a quaternion mean has zero norm.
// PSD-ness is not checked.
//
// Quaternion form: the mean quaternion need not be unit; every function normalizes it through
// (1.6) and its Jacobian (1.7) is part of the propagation, so a covariance with a radial
// (norm-changing) component is handled. Quaternion outputs have a unit, canonical (qr ≥ 0)
// mean, and their 7×7 covariance is rank ≤ 6: it has no component along the mean quaternion
// (the unit-norm constraint). Near qr = 0 the canonical sign flip makes a Gaussian over the
// quaternion meaningless; near pitch = ±90° (gimbal lock, (2.10)) the YPR covariance is.
#pragma once

#include <Eigen/Core>

#include "se3ba/core/types.h"

namespace se3ba {

// The negative-variance rule of every function here: a diagonal entry of `cov` below −1e-12 of
// its largest entry in magnitude (rounding cannot give more in a propagation J·Σ·Jᵀ of a valid
// Σ, short of cancellation at extreme scales).
bool has_negative_variance(const Eigen::Ref<const Eigen::MatrixXd>& cov);

// N(mean, cov) over a 3D+YPR pose [x y z yaw pitch roll]; cov is 6×6 in that order.
struct GaussianPoseYPR {
  PoseYPR mean;
  Mat6 cov;
};

// N(mean, cov) over a 3D+Quat pose [x y z qr qx qy qz]; cov is 7×7 in that order.
struct GaussianPoseQuat {
  PoseQuat mean;
  Mat7 cov;
};

// N(mean, cov) over a 3D point [x y z]; cov is 3×3.
struct GaussianPoint {
  Vec3 mean;
  Mat3 cov;
};

// YPR → Quat: cov₇ = J·cov₆·Jᵀ, J = ∂p₇/∂p₆ (7×6, (2.8))   [Blanco10, (2.7)]
GaussianPoseQuat to_quat(const GaussianPoseYPR& p);

// Quat → YPR: cov₆ = J·cov₇·Jᵀ, J = ∂p₆/∂p₇ (6×7, (2.12)) including the normalization
// Jacobian (1.7) of (2.13)   [Blanco10, (2.11)]
GaussianPoseYPR to_ypr(const GaussianPoseQuat& p);

// p₆ᴿ = a ⊕ b for independent a, b: cov = J_a·cov_a·J_aᵀ + J_b·cov_b·J_bᵀ, with the YPR
// Jacobians chained through the quaternion form (to_ypr ∘ compose ∘ to_quat)
// [Blanco10, (5.2)-(5.4)]
GaussianPoseYPR compose(const GaussianPoseYPR& a, const GaussianPoseYPR& b);

// p = f_qn(f_qc(a, b)) for independent a, b; the normalization Jacobian is taken at the
// composed quaternion f_qc(a, b) (not at a and b as printed)   [Blanco10, (5.7)]
GaussianPoseQuat compose(const GaussianPoseQuat& a, const GaussianPoseQuat& b);

// ⊖p, through the quaternion form (§6.1): to_ypr ∘ inverse ∘ to_quat   [Blanco10, (6.3)]
GaussianPoseYPR inverse(const GaussianPoseYPR& p);

// ⊖p = [f_qri(0, p); q*]: cov = J·cov·Jᵀ, J = ∂f_qi/∂p (7×7, (6.4))   [Blanco10, (6.3)]
GaussianPoseQuat inverse(const GaussianPoseQuat& p);

// p ⊕ a for independent p, a: cov = J_p·cov_p·J_pᵀ + R·cov_a·Rᵀ   [Blanco10, (3.1)-(3.3)]
GaussianPoint compose_point(const GaussianPoseYPR& p, const GaussianPoint& a);

// p ⊕ a for independent p, a (q normalized inside, (3.8)-(3.10))   [Blanco10, (3.7)]
GaussianPoint compose_point(const GaussianPoseQuat& p, const GaussianPoint& a);

// a ⊖ p for independent a, p, through the quaternion form (§4.1.2)   [Blanco10, (4.2)]
GaussianPoint inverse_compose_point(const GaussianPoint& a, const GaussianPoseYPR& p);

// a ⊖ p for independent a, p (q normalized inside, (4.3)-(4.5))   [Blanco10, (4.2)]
GaussianPoint inverse_compose_point(const GaussianPoint& a, const GaussianPoseQuat& p);

// d(3D+Quat parameters of e^ε·T)/dε at ε = 0, ε = [t; ω] (7×6). Chains the quaternion pose
// composition Jacobian (5.8) at p₁ = identity with d(to_quat(e^ε))/dε|₀ = [I₃ 0; 0 0; 0 ½I₃]
// (q(ω) = [cos(θ/2); sin(θ/2)·ω/θ]). Rows follow the canonical quaternion of T (qr ≥ 0).
Mat<7, 6> d_quat_pose_d_eps(const PoseMat& T);

// d(3D+YPR parameters of e^ε·T)/dε at ε = 0 (6×6) = ∂p₆/∂p₇ (2.12) · d_quat_pose_d_eps(T).
Mat<6, 6> d_ypr_pose_d_eps(const PoseMat& T);

// A covariance cov_eps of the left se(3) perturbation ε = [t; ω] of e^ε·mean (the tangent Ceres
// reports for SE3Manifold / SE3QuatManifold with UpdateSide::kLeft), expressed over the YPR
// parameters: mean₆ = to_ypr(mean), cov₆ = J·cov_eps·Jᵀ, J = d_ypr_pose_d_eps(mean).
// mean must be a rotation (|RᵀR − I| ≤ 1e-6, det > 0), else InvalidValueError.
GaussianPoseYPR tangent_to_ypr(const PoseMat& mean, const Mat6& cov_eps);

// Same over the 3D+Quat parameters: mean₇ = to_quat(mean) (canonical), cov₇ = J·cov_eps·Jᵀ,
// J = d_quat_pose_d_eps(mean); cov₇ has no component along the mean quaternion.
GaussianPoseQuat tangent_to_quat(const PoseMat& mean, const Mat6& cov_eps);

}  // namespace se3ba
