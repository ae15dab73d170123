// The pieces every reprojection cost is composed of (private to problems/src): pose models
// (p_cam from a pose block and a world point, and the chain J_uv_pcam·J_pcam_{pose,point}) and
// evaluate_reprojection, which composes a pose model with a camera model of camera_models.h:
//   r = uv(p_cam(pose, point), intrinsics) − observed.
// A pose model has kSize (its block's ambient size), transform(pose, p_world, with_jacobians)
// (sets p_cam) and jacobians<kStride>(J_uv_pcam, J_uv_pose, J_uv_point) writing row-major 2×kSize
// (row stride kStride) and 2×3 buffers, either of which may be null.
#pragma once

#include <Eigen/Geometry>  // cross()
#include <optional>

#include "se3ba/core/compose.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/chart.h"
#include "se3ba/problems/parameterization.h"

// The per-residual pieces below are small; GCC's inliner gave up on some of them once the
// translation unit held every cost (perf showed the camera projection out of line), so force it.
#ifndef SE3BA_HOT_INLINE
#define SE3BA_HOT_INLINE inline __attribute__((always_inline))
#endif

namespace se3ba {
namespace reprojection {

template <int N>
using RowMat2 = Eigen::Matrix<double, 2, N, Eigen::RowMajor>;

// A 2×N row-major Jacobian inside a 2×kStride one (the joint camera block: pose columns, then
// intrinsics columns).
template <int N, int kStride>
using RowMap2 = Eigen::Map<RowMat2<N>, 0, Eigen::OuterStride<kStride>>;

// ---- pose models: p_cam and the chain J_uv_pcam·J_pcam_{pose,point} ----------------------
// transform() computes p_cam (and what the Jacobians need when with_jacobians);
// jacobians<kStride>() writes J_uv_pose (2×ambient, row stride kStride) and J_uv_point (2×3),
// row-major; either may be null.

// Pose blocks whose Jacobians come from core (YPR, normalized quaternion).
template <typename PoseT, Convention C>
struct CorePose {
  static constexpr int kSize = PoseT::RowsAtCompileTime;
  Vec3 p_cam;
  Mat<3, kSize> J_pcam_pose;
  Mat3 J_pcam_point;

  void transform(const double* pose, const Vec3& p_world, bool with_jacobians) {
    const PoseT D = Eigen::Map<const PoseT>(pose);
    if constexpr (C == Convention::kWorldToCamera) {
      // D ⊕ p
      p_cam = compose_point(D, p_world, with_jacobians ? &J_pcam_pose : nullptr,
                            with_jacobians ? &J_pcam_point : nullptr);
    } else {
      // p ⊖ D
      p_cam = inverse_compose_point(p_world, D, with_jacobians ? &J_pcam_point : nullptr,
                                    with_jacobians ? &J_pcam_pose : nullptr);
    }
  }

  template <int kStride>
  void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose, double* J_uv_point) const {
    if (J_uv_pose != nullptr) RowMap2<kSize, kStride>{J_uv_pose} = J_uv_pcam * J_pcam_pose;
    if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_pcam * J_pcam_point;
  }
};

// vec([R|t]) storage, inline: p_cam = R·p + t or Rᵀ·(p − t); no trigonometry.
template <Convention C>
struct MatrixPose {
  static constexpr int kSize = 12;
  Vec3 p_cam;
  Mat3 R;
  Vec3 a;  // world-to-camera: p;  camera-pose: p − t

  void transform(const double* pose, const Vec3& p_world, bool /*with_jacobians*/) {
    R = Eigen::Map<const Mat3>(pose);
    const Eigen::Map<const Vec3> t(pose + 9);
    if constexpr (C == Convention::kWorldToCamera) {
      a = p_world;
      p_cam = R * a + t;
    } else {
      a = p_world - t;
      p_cam = R.transpose() * a;
    }
  }

  template <int kStride>
  void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose, double* J_uv_point) const {
    if constexpr (C == Convention::kWorldToCamera) {
      // (7.14): d(D⊕p)/d vec(D) = [p_x·I, p_y·I, p_z·I, I];  (7.13): d/dp = R
      if (J_uv_pose != nullptr) {
        RowMap2<12, kStride> J(J_uv_pose);
        for (int k = 0; k < 3; ++k) J.template block<2, 3>(0, 3 * k) = a[k] * J_uv_pcam;
        J.template block<2, 3>(0, 9) = J_uv_pcam;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_pcam * R;
    } else {
      // (7.18): d(p⊖D)/d vec(D) = [I ⊗ (p − t)ᵀ | −Rᵀ];  (7.16): d/dp = Rᵀ
      const Mat<2, 3> J_uv_p = J_uv_pcam * R.transpose();
      if (J_uv_pose != nullptr) {
        RowMap2<12, kStride> J(J_uv_pose);
        for (int k = 0; k < 3; ++k)
          J.template block<2, 3>(0, 3 * k) = J_uv_pcam.col(k) * a.transpose();
        J.template block<2, 3>(0, 9) = -J_uv_p;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_p;
    }
  }
};

// [t; q] with q unit (kept so by the manifold): R(q) is the quadratic form (2.19), not
// normalized, so d(R(q)·a)/dq is (3.9) and d(R(q)ᵀ·a)/dq is (4.5) without the (1.7) factor.
template <Convention C>
struct UnitQuatPose {
  static constexpr int kSize = 7;
  Vec3 p_cam;
  Mat3 R;
  Mat<3, 4> J_pcam_q;

  void transform(const double* pose, const Vec3& p_world, bool with_jacobians) {
    const Eigen::Map<const Vec3> t(pose);
    const Quat q(pose[3], pose[4], pose[5], pose[6]);
    R = quat_to_rotation(q);
    if constexpr (C == Convention::kWorldToCamera) {
      p_cam = R * p_world + t;
      if (with_jacobians) J_pcam_q = quat_rotate_jacobian(q, p_world);
    } else {
      const Vec3 a = p_world - t;
      p_cam = R.transpose() * a;
      if (with_jacobians) J_pcam_q = quat_rotate_inverse_jacobian(q, a);
    }
  }

  template <int kStride>
  void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose, double* J_uv_point) const {
    const Mat<2, 3> J_uv_p = C == Convention::kWorldToCamera ? Mat<2, 3>(J_uv_pcam * R)
                                                             : Mat<2, 3>(J_uv_pcam * R.transpose());
    if (J_uv_pose != nullptr) {
      RowMap2<7, kStride> J(J_uv_pose);
      J.template leftCols<3>() =
          C == Convention::kWorldToCamera ? Mat<2, 3>(J_uv_pcam) : Mat<2, 3>(-J_uv_p);
      J.template rightCols<4>() = J_uv_pcam * J_pcam_q;
    }
    if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_p;
  }
};

// se3_chart: ξ = [ρ; ω] around an anchor (chart.h); D(ξ) and J_l(ω) from the camera's cached
// ChartPoint when current, else computed here (no trigonometry on the cached path).
template <Convention C>
struct ChartPose {
  static constexpr int kSize = 6;
  const ChartAnchor* anchor = nullptr;
  const ChartPoint* cached = nullptr;
  std::optional<ChartPoint> local;  // computed here when `cached` is not current
  const ChartPoint* c = nullptr;
  Vec3 p_cam;
  Vec3 b;  // world-to-camera: p_cam − ρ − c = Exp(ω)·(A ⊕ p − c);  camera-pose: p − ρ − c

  SE3BA_HOT_INLINE void transform(const double* xi, const Vec3& p_world, bool /*with_jacobians*/) {
    c = cached;
    if (c == nullptr || !c->at(xi)) {
      local = chart_point(*anchor, xi);
      c = &*local;
    }
    if constexpr (C == Convention::kWorldToCamera) {
      p_cam = c->R * p_world + c->t;
      b = p_cam - c->rho_plus_pivot;
    } else {
      b = p_world - c->rho_plus_pivot;
      p_cam = c->R.transpose() * (p_world - c->t);
    }
  }

  template <int kStride>
  SE3BA_HOT_INLINE void jacobians(const Mat<2, 3>& J_uv_pcam, double* J_uv_pose,
                                  double* J_uv_point) const {
    if constexpr (C == Convention::kWorldToCamera) {
      // (10.18) chained with (chart′): J_pcam_ξ = [I | −[p_cam − ρ − c]×·J_l(ω)];  d/dp = R
      if (J_uv_pose != nullptr) {
        RowMap2<6, kStride> J(J_uv_pose);
        J.template leftCols<3>() = J_uv_pcam;
        J.template rightCols<3>() = -(J_uv_pcam * hat(b)) * c->J_l;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_pcam * c->R;
    } else {
      // (10.20) chained with (chart′): J_pcam_ξ = [−Rᵀ | Rᵀ·[p − ρ − c]×·J_l(ω)];  d/dp = Rᵀ
      const Mat<2, 3> J_uv_p = J_uv_pcam * c->R.transpose();
      if (J_uv_pose != nullptr) {
        RowMap2<6, kStride> J(J_uv_pose);
        J.template leftCols<3>() = -J_uv_p;
        J.template rightCols<3>() = (J_uv_p * hat(b)) * c->J_l;
      }
      if (J_uv_point != nullptr) Eigen::Map<RowMat2<3>>{J_uv_point} = J_uv_p;
    }
  }
};

// r = h(p_cam(pose, point), intrinsics) − observed, with the requested Jacobians. kSplit:
// parameters = {pose, intrinsics, point}; kJoint: {[pose | intrinsics], point}, and the camera
// Jacobian is [J_uv_pose | J_uv_intrinsics] (row stride pose + intrinsics size).
template <class Pose, class Camera, CameraBlock B>
bool evaluate_reprojection(const Vec2& observed, double const* const* parameters, double* residuals,
                           double** jacobians, Pose& pose) {
  constexpr bool kJoint = B == CameraBlock::kJoint;
  constexpr int kCameraSize = Pose::kSize + Camera::kNumParams;
  constexpr int kPoseStride = kJoint ? kCameraSize : Pose::kSize;
  constexpr int kIntrinsicsStride = kJoint ? kCameraSize : Camera::kNumParams;
  const double* pose_params = parameters[0];
  const double* intrinsics = kJoint ? parameters[0] + Pose::kSize : parameters[1];
  const double* point = parameters[kJoint ? 1 : 2];
  double* J_uv_pose = jacobians != nullptr ? jacobians[0] : nullptr;
  double* J_uv_k = nullptr;
  if (jacobians != nullptr) {
    if constexpr (kJoint) {
      J_uv_k = J_uv_pose != nullptr ? J_uv_pose + Pose::kSize : nullptr;
    } else {
      J_uv_k = jacobians[1];
    }
  }
  double* J_uv_point = jacobians != nullptr ? jacobians[kJoint ? 1 : 2] : nullptr;
  const bool chain = J_uv_pose != nullptr || J_uv_point != nullptr;

  pose.transform(pose_params, Vec3(point[0], point[1], point[2]), chain);
  Vec2 uv;
  Mat<2, 3> J_uv_pcam;
  if (!Camera::template project<kIntrinsicsStride>(pose.p_cam, intrinsics, &uv,
                                                   chain ? &J_uv_pcam : nullptr, J_uv_k)) {
    return false;
  }
  residuals[0] = uv[0] - observed[0];
  residuals[1] = uv[1] - observed[1];
  if (chain) pose.template jacobians<kPoseStride>(J_uv_pcam, J_uv_pose, J_uv_point);
  return true;
}

// The same with a default-constructed pose model (all but se3_chart's, which carries pointers).
template <class Pose, class Camera, CameraBlock B>
bool evaluate_reprojection(const Vec2& observed, double const* const* parameters, double* residuals,
                           double** jacobians) {
  Pose pose;
  return evaluate_reprojection<Pose, Camera, B>(observed, parameters, residuals, jacobians, pose);
}

// An image of a rig: r = h(p_cam, intrinsics) − observed with p_rig from the frame's pose model
// and p_cam from the sensor's at p_rig. Parameters {sensor, frame, intrinsics, point}; the
// sensor's J_uv_point is J_uv_prig, the input of the frame's chain.
template <class Pose, class Camera>
bool evaluate_rig_reprojection(const Vec2& observed, double const* const* parameters,
                               double* residuals, double** jacobians, Pose& sensor, Pose& frame) {
  double* J_uv_sensor = jacobians != nullptr ? jacobians[0] : nullptr;
  double* J_uv_frame = jacobians != nullptr ? jacobians[1] : nullptr;
  double* J_uv_k = jacobians != nullptr ? jacobians[2] : nullptr;
  double* J_uv_point = jacobians != nullptr ? jacobians[3] : nullptr;
  const bool chain_frame = J_uv_frame != nullptr || J_uv_point != nullptr;
  const bool chain = chain_frame || J_uv_sensor != nullptr;
  const double* point = parameters[3];
  frame.transform(parameters[1], Vec3(point[0], point[1], point[2]), chain_frame);
  sensor.transform(parameters[0], frame.p_cam, chain);
  Vec2 uv;
  Mat<2, 3> J_uv_pcam;
  if (!Camera::template project<Camera::kNumParams>(sensor.p_cam, parameters[2], &uv,
                                                    chain ? &J_uv_pcam : nullptr, J_uv_k)) {
    return false;
  }
  residuals[0] = uv[0] - observed[0];
  residuals[1] = uv[1] - observed[1];
  if (!chain) return true;
  RowMat2<3> J_uv_prig;
  sensor.template jacobians<Pose::kSize>(J_uv_pcam, J_uv_sensor,
                                         chain_frame ? J_uv_prig.data() : nullptr);
  if (chain_frame) {
    frame.template jacobians<Pose::kSize>(Mat<2, 3>(J_uv_prig), J_uv_frame, J_uv_point);
  }
  return true;
}

// The pose model of each parameterization's pose block (the descriptor's cost factory picks it):
// ypr → (3.2)/(4.3); quat, quat_manifold → normalized quaternion (3.8)/(4.4) with (1.7);
// se3, se3_decoupled → vec([R|t]); se3_quat → unit quaternion; se3_chart → chart coordinates.
template <Parameterization P, Convention C>
struct PoseModelOf;
template <Convention C>
struct PoseModelOf<Parameterization::kYPR, C> {
  using type = CorePose<PoseYPR, C>;
};
template <Convention C>
struct PoseModelOf<Parameterization::kQuat, C> {
  using type = CorePose<PoseQuat, C>;
};
template <Convention C>
struct PoseModelOf<Parameterization::kQuatManifold, C> {
  using type = CorePose<PoseQuat, C>;
};
template <Convention C>
struct PoseModelOf<Parameterization::kSE3, C> {
  using type = MatrixPose<C>;
};
template <Convention C>
struct PoseModelOf<Parameterization::kSE3Decoupled, C> {
  using type = MatrixPose<C>;
};
template <Convention C>
struct PoseModelOf<Parameterization::kSE3Quat, C> {
  using type = UnitQuatPose<C>;
};
template <Convention C>
struct PoseModelOf<Parameterization::kSE3Chart, C> {
  using type = ChartPose<C>;
};

}  // namespace reprojection
}  // namespace se3ba
