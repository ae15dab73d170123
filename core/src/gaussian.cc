// First-order propagation of Gaussian poses and points   [Blanco10, §2–§6].
// Every Jacobian comes from conversions.h / compose.h; this file only chains them.
#include "se3ba/core/gaussian.h"

#include <Eigen/Geometry>  // compose.h uses cross() without including it
#include <sstream>
#include <string>

#include "se3ba/core/compose.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"

namespace se3ba {

bool has_negative_variance(const Eigen::Ref<const Eigen::MatrixXd>& cov) {
  if (cov.size() == 0) return false;
  return cov.diagonal().minCoeff() < -1e-12 * cov.cwiseAbs().maxCoeff();
}

namespace {

template <typename Derived>
void check_finite(const Eigen::MatrixBase<Derived>& m, const char* what, const char* where) {
  if (!m.allFinite()) {
    std::ostringstream os;
    os << where << ": " << what << " has a non-finite entry: " << m.transpose();
    throw InvalidValueError(os.str());
  }
}

// Light validation of a covariance: finite, symmetric (relative 1e-9), no negative variance.
template <int N>
void check_cov(const Mat<N, N>& cov, const char* what, const char* where) {
  check_finite(cov.reshaped(), what, where);
  const double scale = cov.cwiseAbs().maxCoeff();
  const double asym = (cov - cov.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-9 * scale) {
    std::ostringstream os;
    os << where << ": " << what << " is not symmetric (max |C - C^T| = " << asym
       << ", max |C| = " << scale << ")";
    throw InvalidValueError(os.str());
  }
  if (has_negative_variance(cov)) {
    std::ostringstream os;
    os << where << ": " << what << " has a negative variance: " << cov.diagonal().transpose();
    throw InvalidValueError(os.str());
  }
}

void check(const GaussianPoseYPR& p, const char* where) {
  check_finite(p.mean, "YPR pose mean", where);
  check_cov<6>(p.cov, "YPR pose covariance", where);
}

void check(const GaussianPoseQuat& p, const char* where) {
  check_finite(p.mean, "quaternion pose mean", where);
  if (p.mean.tail<4>().squaredNorm() == 0.0) {
    throw InvalidValueError(std::string(where) + ": quaternion pose mean has a zero quaternion");
  }
  check_cov<7>(p.cov, "quaternion pose covariance", where);
}

void check(const GaussianPoint& a, const char* where) {
  check_finite(a.mean, "point mean", where);
  check_cov<3>(a.cov, "point covariance", where);
}

// J·C·Jᵀ, symmetrized against round-off.
template <int M, int N>
Mat<M, M> propagate(const Mat<M, N>& J, const Mat<N, N>& C) {
  const Mat<M, M> out = J * C * J.transpose();
  return 0.5 * (out + out.transpose());
}

template <int M>
Mat<M, M> symmetrized(const Mat<M, M>& C) {
  return 0.5 * (C + C.transpose());
}

// Two independent inputs: J_1·C_1·J_1ᵀ + J_2·C_2·J_2ᵀ, symmetrized against round-off.
template <int M, int N1, int N2>
Mat<M, M> propagate(const Mat<M, N1>& J_1, const Mat<N1, N1>& C_1, const Mat<M, N2>& J_2,
                    const Mat<N2, N2>& C_2) {
  return symmetrized<M>(J_1 * C_1 * J_1.transpose() + J_2 * C_2 * J_2.transpose());
}

}  // namespace

GaussianPoseQuat to_quat(const GaussianPoseYPR& p) {
  check(p, "to_quat(GaussianPoseYPR)");
  Mat<7, 6> J_q_ypr;
  GaussianPoseQuat out;
  out.mean = to_quat(p.mean, &J_q_ypr);       // (2.3)-(2.6)
  out.cov = propagate<7, 6>(J_q_ypr, p.cov);  // (2.7)
  return out;
}

GaussianPoseYPR to_ypr(const GaussianPoseQuat& p) {
  check(p, "to_ypr(GaussianPoseQuat)");
  Mat<6, 7> J_ypr_q;
  GaussianPoseYPR out;
  out.mean = to_ypr(p.mean, &J_ypr_q);        // (2.9)-(2.10), J includes (1.7) as in (2.13)
  out.cov = propagate<6, 7>(J_ypr_q, p.cov);  // (2.11)
  return out;
}

GaussianPoseYPR compose(const GaussianPoseYPR& a, const GaussianPoseYPR& b) {
  check(a, "compose(GaussianPoseYPR)");
  check(b, "compose(GaussianPoseYPR)");
  Mat<7, 6> J_qa_a, J_qb_b;
  const PoseQuat qa = to_quat(a.mean, &J_qa_a);
  const PoseQuat qb = to_quat(b.mean, &J_qb_b);
  Mat<7, 7> J_q_qa, J_q_qb;
  const PoseQuat q = compose(qa, qb, &J_q_qa, &J_q_qb);
  Mat<6, 7> J_out_q;
  GaussianPoseYPR out;
  out.mean = to_ypr(q, &J_out_q);
  // (5.3)-(5.4): ∂p₆/∂p₇ at p₇ᴿ · ∂f_qc/∂p · ∂p₇/∂p₆
  const Mat<6, 6> J_out_a = J_out_q * J_q_qa * J_qa_a;
  const Mat<6, 6> J_out_b = J_out_q * J_q_qb * J_qb_b;
  out.cov = propagate(J_out_a, a.cov, J_out_b, b.cov);  // (5.2)
  return out;
}

GaussianPoseQuat compose(const GaussianPoseQuat& a, const GaussianPoseQuat& b) {
  check(a, "compose(GaussianPoseQuat)");
  check(b, "compose(GaussianPoseQuat)");
  Mat<7, 7> J_out_a, J_out_b;  // ∂f_qn/∂p at f_qc(a, b) · ∂f_qc/∂p_i, (5.8)-(5.9)
  GaussianPoseQuat out;
  out.mean = compose(a.mean, b.mean, &J_out_a, &J_out_b);
  out.cov = propagate(J_out_a, a.cov, J_out_b, b.cov);  // (5.7)
  return out;
}

GaussianPoseYPR inverse(const GaussianPoseYPR& p) {
  check(p, "inverse(GaussianPoseYPR)");
  Mat<7, 6> J_q_p;
  const PoseQuat q = to_quat(p.mean, &J_q_p);
  Mat<7, 7> J_qi_q;
  const PoseQuat qi = inverse(q, &J_qi_q);
  Mat<6, 7> J_out_qi;
  GaussianPoseYPR out;
  out.mean = to_ypr(qi, &J_out_qi);
  const Mat<6, 6> J_out_p = J_out_qi * J_qi_q * J_q_p;  // §6.1 chained with (6.4)
  out.cov = propagate<6, 6>(J_out_p, p.cov);            // (6.3)
  return out;
}

GaussianPoseQuat inverse(const GaussianPoseQuat& p) {
  check(p, "inverse(GaussianPoseQuat)");
  Mat<7, 7> J_out_p;  // (6.4), including the normalization Jacobian (1.7)
  GaussianPoseQuat out;
  out.mean = inverse(p.mean, &J_out_p);       // (6.1)
  out.cov = propagate<7, 7>(J_out_p, p.cov);  // (6.3)
  return out;
}

GaussianPoint compose_point(const GaussianPoseYPR& p, const GaussianPoint& a) {
  check(p, "compose_point(GaussianPoseYPR, GaussianPoint)");
  check(a, "compose_point(GaussianPoseYPR, GaussianPoint)");
  Mat<3, 6> J_out_p;
  Mat3 J_out_a;
  GaussianPoint out;
  out.mean = compose_point(p.mean, a.mean, &J_out_p, &J_out_a);  // (3.2)-(3.3)
  out.cov = propagate(J_out_p, p.cov, J_out_a, a.cov);           // (3.1)
  return out;
}

GaussianPoint compose_point(const GaussianPoseQuat& p, const GaussianPoint& a) {
  check(p, "compose_point(GaussianPoseQuat, GaussianPoint)");
  check(a, "compose_point(GaussianPoseQuat, GaussianPoint)");
  Mat<3, 7> J_out_p;
  Mat3 J_out_a;
  GaussianPoint out;
  out.mean = compose_point(p.mean, a.mean, &J_out_p, &J_out_a);  // (3.8)-(3.10)
  out.cov = propagate(J_out_p, p.cov, J_out_a, a.cov);           // (3.7)
  return out;
}

GaussianPoint inverse_compose_point(const GaussianPoint& a, const GaussianPoseYPR& p) {
  check(a, "inverse_compose_point(GaussianPoint, GaussianPoseYPR)");
  check(p, "inverse_compose_point(GaussianPoint, GaussianPoseYPR)");
  Mat<7, 6> J_q_p;
  const PoseQuat q = to_quat(p.mean, &J_q_p);  // §4.1.2: go through the quaternion form
  Mat3 J_out_a;
  Mat<3, 7> J_out_q;
  GaussianPoint out;
  out.mean = inverse_compose_point(a.mean, q, &J_out_a, &J_out_q);  // (4.3)-(4.5)
  const Mat<3, 6> J_out_p = J_out_q * J_q_p;
  out.cov = propagate(J_out_p, p.cov, J_out_a, a.cov);  // (4.2)
  return out;
}

GaussianPoint inverse_compose_point(const GaussianPoint& a, const GaussianPoseQuat& p) {
  check(a, "inverse_compose_point(GaussianPoint, GaussianPoseQuat)");
  check(p, "inverse_compose_point(GaussianPoint, GaussianPoseQuat)");
  Mat3 J_out_a;
  Mat<3, 7> J_out_p;
  GaussianPoint out;
  out.mean = inverse_compose_point(a.mean, p.mean, &J_out_a, &J_out_p);  // (4.3)-(4.5)
  out.cov = propagate(J_out_p, p.cov, J_out_a, a.cov);                   // (4.2)
  return out;
}

Mat<7, 6> d_quat_pose_d_eps(const PoseMat& T) {
  // e^ε·T = e^ε ⊕ T: the composition Jacobian w.r.t. its first argument at the identity, times
  // d(to_quat(e^ε))/dε at ε = 0 (V → I, q(ω) → [1; ω/2]).
  PoseQuat identity;
  identity << 0, 0, 0, 1, 0, 0, 0;
  Mat<7, 7> J_out_id;
  compose(identity, to_quat(T), &J_out_id);
  Mat<7, 6> J_id_eps = Mat<7, 6>::Zero();
  J_id_eps.topLeftCorner<3, 3>().setIdentity();
  J_id_eps.bottomRightCorner<3, 3>() = 0.5 * Mat3::Identity();
  return J_out_id * J_id_eps;
}

Mat<6, 6> d_ypr_pose_d_eps(const PoseMat& T) {
  Mat<6, 7> J_ypr_q;
  to_ypr(to_quat(T), &J_ypr_q);
  return J_ypr_q * d_quat_pose_d_eps(T);
}

GaussianPoseQuat tangent_to_quat(const PoseMat& mean, const Mat6& cov_eps) {
  const PoseMat T = checked_pose_matrix(mean);
  check_cov<6>(cov_eps, "se(3) tangent covariance", "tangent_to_quat");
  GaussianPoseQuat out;
  out.mean = to_quat(T);
  out.cov = propagate<7, 6>(d_quat_pose_d_eps(T), cov_eps);
  return out;
}

GaussianPoseYPR tangent_to_ypr(const PoseMat& mean, const Mat6& cov_eps) {
  const PoseMat T = checked_pose_matrix(mean);
  check_cov<6>(cov_eps, "se(3) tangent covariance", "tangent_to_ypr");
  GaussianPoseYPR out;
  Mat<6, 7> J_ypr_q;
  out.mean = to_ypr(to_quat(T), &J_ypr_q);
  out.cov = propagate<6, 6>(Mat<6, 6>(J_ypr_q * d_quat_pose_d_eps(T)), cov_eps);
  return out;
}

}  // namespace se3ba
