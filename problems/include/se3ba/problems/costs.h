// Reprojection cost functions for bundle adjustment: one hand-written analytic
// ceres::SizedCostFunction per pose parameterization and convention, plus the autodiff baseline
// of Ceres' own bundle_adjuster example.
//
// Every cost has, with CameraBlock::kSplit (the default), three parameter blocks, in this order:
//   pose        the stored camera block (ambient size, parameterization.h),
//   intrinsics  BAL [f, k1, k2] (3) or pinhole [fx, fy, cx, cy] (4),
//   point       [x y z] in the world frame (3);
// with CameraBlock::kJoint two: camera [pose | intrinsics] (one block, the layout of Ceres'
// bundle_adjuster) and point. Either way the residual is a 2-vector r = predicted − observed,
// in pixels, and the values and Jacobians are the same numbers (the joint Jacobian is the split
// pose and intrinsics Jacobians side by side).
// Conventions: kWorldToCamera p_cam = D ⊕ p (10.17); kCameraPose p_cam = p ⊖ D (10.20). [Blanco10]
// Jacobians are with respect to the AMBIENT parameters of each block; for the manifold
// parameterizations Ceres multiplies them by the manifold's PlusJacobian.
// Evaluate allocates nothing, fills any subset of the requested Jacobians (null pointers are
// skipped) and returns false when the point has P_z == 0 (no projection).
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>

#include <memory>
#include <type_traits>

#include "se3ba/core/types.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/chart.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {

// Block sizes: kSplit <pose, intrinsics, point = 3>; kJoint <pose + intrinsics, point = 3>.
template <int kPoseSize, int kIntrinsicsSize, CameraBlock B>
using ReprojectionCostBase =
    std::conditional_t<B == CameraBlock::kSplit,
                       ceres::SizedCostFunction<2, kPoseSize, kIntrinsicsSize, 3>,
                       ceres::SizedCostFunction<2, kPoseSize + kIntrinsicsSize, 3>>;

// Common base: the observation and the block sizes.
template <int kPoseSize, int kIntrinsicsSize, CameraBlock B>
class ReprojectionCost : public ReprojectionCostBase<kPoseSize, kIntrinsicsSize, B> {
 public:
  explicit ReprojectionCost(const Vec2& observed) : observed_(observed) {}
  const Vec2& observed() const { return observed_; }

 protected:
  Vec2 observed_;
};

// BAL model, pose [x y z yaw pitch roll] (x + δ update).
// D ⊕ p: (3.2)-(3.3); p ⊖ D: (4.3).   [Blanco10]
template <Convention C, CameraBlock B = CameraBlock::kSplit>
class BalYPRCost final : public ReprojectionCost<6, 3, B> {
 public:
  using ReprojectionCost<6, 3, B>::ReprojectionCost;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
};

// BAL model, pose [x y z qr qx qy qz] with q normalized inside the cost, so the Jacobian
// includes (1.7); used by `quat` (x + δ) and `quat_manifold`. D ⊕ p: (3.8)-(3.10);
// p ⊖ D: (4.4)-(4.5).   [Blanco10]
template <Convention C, CameraBlock B = CameraBlock::kSplit>
class BalQuatCost final : public ReprojectionCost<7, 3, B> {
 public:
  using ReprojectionCost<7, 3, B>::ReprojectionCost;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
};

// BAL model, pose vec([R|t]) (12, column-major [r1; r2; r3; t]); used by `se3` and
// `se3_decoupled`. d(D⊕p)/d vec(D) = [p_x·I, p_y·I, p_z·I, I] (7.14);
// d(p⊖D)/d vec(D) = [I ⊗ (p − t)ᵀ | −Rᵀ] (7.18).   [Blanco10]
template <Convention C, CameraBlock B = CameraBlock::kSplit>
class BalSE3Cost final : public ReprojectionCost<12, 3, B> {
 public:
  using ReprojectionCost<12, 3, B>::ReprojectionCost;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
};

// BAL model, pose [x y z qr qx qy qz] kept unit by the SE(3) manifold (`se3_quat`): q is NOT
// normalized (cheaper), R(q) is the homogeneous quadratic form (2.19), so the ambient Jacobian
// is (3.9) / (4.5) without the (1.7) factor, e.g. with q = [w; v]:
// d(R(q)·p)/dq = 2·[w·p + v×p | (v·p)·I + v·pᵀ − p·vᵀ − w·[p]×].   [Blanco10]
template <Convention C, CameraBlock B = CameraBlock::kSplit>
class BalSE3QuatCost final : public ReprojectionCost<7, 3, B> {
 public:
  using ReprojectionCost<7, 3, B>::ReprojectionCost;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
};

// Pinhole model of Appendix A (intrinsics [fx, fy, cx, cy], camera looks down +z), pose
// vec([R|t]) (12): h(D⊕p) (A.6)-(A.8) and h(p⊖D) (A.11)-(A.13), w.r.t. vec(D).   [Blanco10]
template <Convention C, CameraBlock B = CameraBlock::kSplit>
class PinholeSE3Cost final : public ReprojectionCost<12, 4, B> {
 public:
  using ReprojectionCost<12, 4, B>::ReprojectionCost;
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
};

// `se3_chart` (chart.h), BAL (kBal) or pinhole (kPinhole) model: pose block ξ = [ρ; ω] (6),
// Euclidean for Ceres, so the Jacobian is already the tangent one:
//   world-to-camera: J_pcam_ξ = [I | −[p_cam − ρ]×·J_l(ω)],   J_pcam_p = R;
//   camera-pose:     J_pcam_ξ = [−Rᵀ | Rᵀ·[p − ρ]×·J_l(ω)],   J_pcam_p = Rᵀ;
// i.e. (10.18) / (10.20) chained with (chart′), and exactly them at ξ = 0. D(ξ) and J_l(ω) come
// from `cached` (the camera's ChartPoint in BaProblem's ChartCache) when it is at ξ, otherwise
// they are computed from `*anchor` (nullptr: the identity, and ξ is then [t; Log R] of D itself).
// Both pointers are borrowed (BaProblem's ChartCache owns them) and must outlive the cost; they
// are pointers so that a problem's million costs do not each carry a copy of their anchor.
template <Convention C, CameraModel M = CameraModel::kBal, CameraBlock B = CameraBlock::kSplit>
class SE3ChartCost final : public ReprojectionCost<6, (M == CameraModel::kPinhole ? 4 : 3), B> {
 public:
  explicit SE3ChartCost(const Vec2& observed, const PoseMat* anchor = nullptr,
                        const ChartPoint* cached = nullptr)
      : ReprojectionCost<6, (M == CameraModel::kPinhole ? 4 : 3), B>(observed),
        anchor_(anchor != nullptr ? anchor : &kIdentityAnchor),
        cached_(cached) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  const PoseMat& anchor() const { return *anchor_; }

 private:
  static inline const PoseMat kIdentityAnchor = PoseMat::Identity();
  const PoseMat* anchor_;
  const ChartPoint* cached_;
};

// The autodiff baseline: Ceres' bundle_adjuster SnavelyReprojectionError. kJoint is that example
// exactly: camera [angle-axis(3), t(3), f, k1, k2] (9), AutoDiffCostFunction<…, 2, 9, 3>. kSplit
// splits the camera into pose [angle-axis(3), t(3)] and intrinsics [f, k1, k2].
// kWorldToCamera: P = R(aa)·X + t (BAL's storage); kCameraPose: the pose part is the camera
// pose, P = R(aa)ᵀ·(X − t).
template <Convention C, CameraBlock B = CameraBlock::kSplit>
class BalAngleAxisError {
 public:
  explicit BalAngleAxisError(const Vec2& observed) : observed_(observed) {}

  template <typename T>
  bool operator()(const T* pose, const T* intrinsics, const T* point, T* residuals) const {
    const Vec3T<T> p_world(point[0], point[1], point[2]);
    Vec3T<T> p_cam;
    if constexpr (C == Convention::kWorldToCamera) {
      p_cam = bal_world_to_camera(pose, p_world);
    } else {
      const T aa_inverse[3] = {-pose[0], -pose[1], -pose[2]};
      const Vec3T<T> d(p_world[0] - pose[3], p_world[1] - pose[4], p_world[2] - pose[5]);
      ceres::AngleAxisRotatePoint(aa_inverse, d.data(), p_cam.data());
    }
    if (p_cam.z() == T(0.0)) return false;
    const Eigen::Matrix<T, 2, 1> uv = bal_project_camera_point(p_cam, intrinsics);
    residuals[0] = uv[0] - T(observed_[0]);
    residuals[1] = uv[1] - T(observed_[1]);
    return true;
  }

  // kJoint: camera = [pose(6) | intrinsics(3)].
  template <typename T>
  bool operator()(const T* camera, const T* point, T* residuals) const {
    return (*this)(camera, camera + 6, point, residuals);
  }

  // AutoDiffCostFunction<BalAngleAxisError, 2, 6, 3, 3> (kSplit) or <…, 2, 9, 3> (kJoint).
  static std::unique_ptr<ceres::CostFunction> create(const Vec2& observed) {
    if constexpr (B == CameraBlock::kSplit) {
      return std::make_unique<ceres::AutoDiffCostFunction<BalAngleAxisError, 2, 6, 3, 3>>(
          new BalAngleAxisError(observed));
    } else {
      return std::make_unique<ceres::AutoDiffCostFunction<BalAngleAxisError, 2, 9, 3>>(
          new BalAngleAxisError(observed));
    }
  }

 private:
  Vec2 observed_;
};

// BalAngleAxisError<C, B>::create for a runtime convention and layout. Defined in its own
// translation unit (costs_autodiff.cc): next to the analytic costs, GCC's unit-growth limit
// stopped inlining the Jet arithmetic and the baseline ran 2× slower than Ceres' example.
std::unique_ptr<ceres::CostFunction> make_angle_axis_autodiff_cost(Convention convention,
                                                                   CameraBlock camera_block,
                                                                   const Vec2& observed);

// The cost of one observation for a parameterization, convention and camera model:
//   se3, se3_decoupled → BalSE3Cost (kBal) / PinholeSE3Cost (kPinhole);  se3_quat → BalSE3QuatCost;
//   quat, quat_manifold → BalQuatCost;  ypr → BalYPRCost;  angle_axis_autodiff → BalAngleAxisError;
//   se3_chart → SE3ChartCost around the identity anchor (see make_chart_reprojection_cost);
// in the block layout `camera_block`.
// Throws InvalidValueError for the pinhole model with a non-matrix parameterization.
std::unique_ptr<ceres::CostFunction> make_reprojection_cost(
    Parameterization parameterization, Convention convention, CameraModel camera_model,
    const Vec2& observed, CameraBlock camera_block = CameraBlock::kSplit);

// SE3ChartCost for a runtime convention, camera model and layout, around `*anchor` (nullptr:
// identity), reading `*cached` (may be null) when it is current; both must outlive the cost.
std::unique_ptr<ceres::CostFunction> make_chart_reprojection_cost(
    Convention convention, CameraModel camera_model, const Vec2& observed, CameraBlock camera_block,
    const PoseMat* anchor, const ChartPoint* cached);

}  // namespace se3ba
