// Reprojection cost functions for bundle adjustment. A cost is a pose model (how a
// parameterization's pose block maps a world point into the camera) composed with a camera model
// (camera_models.h: how a camera-frame point becomes a pixel):
//
//   r = uv_M(p_cam(pose, point), intrinsics) − observed        (2-vector, pixels)
//
// ReprojectionCostOf<P, C, M, B> is that composition for parameterization P, convention C,
// camera model M and block layout B, with hand-written analytic Jacobians; for
// angle_axis_autodiff the same model goes through Ceres autodiff (AngleAxisError, the formulation
// of Ceres' own bundle_adjuster example and the baseline every speed figure is compared with).
//
// Parameter blocks: with CameraBlock::kSplit three, in this order:
//   pose        the stored pose block (the parameterization's ambient size, parameterization.h),
//   intrinsics  the camera model's parameters (camera_models.h),
//   point       [x y z] in the world frame (3);
// with CameraBlock::kJoint two: camera [pose | intrinsics] (one block, the layout of Ceres'
// bundle_adjuster) and point. Either way the values and Jacobians are the same numbers (the
// joint Jacobian is the split pose and intrinsics Jacobians side by side).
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

// The analytic cost of parameterization P (any but kAngleAxisAutodiff), convention C, camera
// model M, layout B. Pose models and their Jacobians:
//   ypr            [x y z yaw pitch roll]: D ⊕ p (3.2)-(3.3); p ⊖ D (4.3).
//   quat,          [x y z qr qx qy qz], q normalized inside the cost, so the Jacobian includes
//   quat_manifold  (1.7): D ⊕ p (3.8)-(3.10); p ⊖ D (4.4)-(4.5).
//   se3,           vec([R|t]) (12, column-major [r1; r2; r3; t]):
//   se3_decoupled  d(D⊕p)/d vec(D) = [p_x·I, p_y·I, p_z·I, I] (7.14);
//                  d(p⊖D)/d vec(D) = [I ⊗ (p − t)ᵀ | −Rᵀ] (7.18).
//   se3_quat       [x y z qr qx qy qz] kept unit by the SE(3) manifold: q is not normalized, R(q)
//                  is the quadratic form (2.19), so the Jacobian is (3.9) / (4.5) without (1.7).
//   se3_chart      ξ = [ρ; ω] around an anchor A with pivot c (chart.h), Euclidean for Ceres:
//                  world-to-camera J_pcam_ξ = [I | −[p_cam − ρ − c]×·J_l(ω)], J_pcam_p = R;
//                  camera-pose     J_pcam_ξ = [−Rᵀ | Rᵀ·[p − ρ − c]×·J_l(ω)], J_pcam_p = Rᵀ;
//                  i.e. (10.18) / (10.20) chained with (chart′), exactly them at ξ = 0 for
//                  c = 0. D(ξ) and
//                  J_l(ω) come from `cached` (the camera's ChartPoint in BaProblem's ChartCache)
//                  when it is at ξ, else they are computed from `*anchor` (nullptr: identity).
//                  Both pointers are borrowed and must outlive the cost.   [Blanco10]
namespace internal {
// se3_chart's borrowed anchor and cached chart point; nothing for the other parameterizations
// (an empty base: their costs stay as small as before).
template <bool kChart>
class ChartRefs {
 public:
  ChartRefs(const ChartAnchor* /*anchor*/, const ChartPoint* /*cached*/) {}
  const ChartAnchor& anchor() const { return kIdentity; }
  const ChartPoint* cached() const { return nullptr; }

 private:
  static inline const ChartAnchor kIdentity{};
};
template <>
class ChartRefs<true> {
 public:
  ChartRefs(const ChartAnchor* anchor, const ChartPoint* cached)
      : anchor_(anchor != nullptr ? anchor : &kIdentity), cached_(cached) {}
  const ChartAnchor& anchor() const { return *anchor_; }
  const ChartPoint* cached() const { return cached_; }

 private:
  static inline const ChartAnchor kIdentity{};
  const ChartAnchor* anchor_;
  const ChartPoint* cached_;
};
}  // namespace internal

template <Parameterization P, Convention C, class M, CameraBlock B = CameraBlock::kSplit>
class ReprojectionCostOf final
    : public ReprojectionCost<ParameterizationTraits<P>::kAmbientSize, M::kNumParams, B>,
      private internal::ChartRefs<P == Parameterization::kSE3Chart> {
 public:
  using Base = ReprojectionCost<ParameterizationTraits<P>::kAmbientSize, M::kNumParams, B>;
  using Refs = internal::ChartRefs<P == Parameterization::kSE3Chart>;
  explicit ReprojectionCostOf(const Vec2& observed, const ChartAnchor* anchor = nullptr,
                              const ChartPoint* cached = nullptr)
      : Base(observed), Refs(anchor, cached) {
    static_assert(P != Parameterization::kAngleAxisAutodiff, "use AngleAxisError");
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  // se3_chart: the chart's anchor (identity for the other parameterizations).
  using Refs::anchor;
};

// One image of a multi-camera rig (COLMAP ≥ 3.12 rigs and frames): its pose is the rig's pose
// (the frame) composed with the camera's pose in the rig (the sensor), two blocks of
// parameterization P (any but kAngleAxisAutodiff: RigAngleAxisError):
//   world-to-camera  p_cam = S ⊕ (T ⊕ p),  S = T_cam_rig,  T = T_rig_world;
//   camera-pose      p_cam = (p ⊖ T) ⊖ S,  S = T_rig_cam,  T = T_world_rig.
// Parameter blocks {sensor S, frame T, intrinsics, point}. Each block's Jacobian is its pose
// model's (above): S's at the rig-frame point p_rig, then T's chained through
// J_uv_prig = J_uv_pcam·∂p_cam/∂p_rig. se3_chart: each block has its own anchor and cached chart
// point (borrowed, may be null).
template <Parameterization P, Convention C, class M>
class RigReprojectionCostOf final
    : public ceres::SizedCostFunction<2, ParameterizationTraits<P>::kAmbientSize,
                                      ParameterizationTraits<P>::kAmbientSize, M::kNumParams, 3> {
 public:
  using Refs = internal::ChartRefs<P == Parameterization::kSE3Chart>;
  explicit RigReprojectionCostOf(const Vec2& observed, const ChartAnchor* frame_anchor = nullptr,
                                 const ChartPoint* frame_cached = nullptr,
                                 const ChartAnchor* sensor_anchor = nullptr,
                                 const ChartPoint* sensor_cached = nullptr)
      : observed_(observed),
        frame_(frame_anchor, frame_cached),
        sensor_(sensor_anchor, sensor_cached) {
    static_assert(P != Parameterization::kAngleAxisAutodiff, "use RigAngleAxisError");
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  const Vec2& observed() const { return observed_; }

 private:
  Vec2 observed_;
  Refs frame_, sensor_;
};

// The BAL-model costs by their names.
template <Convention C, CameraBlock B = CameraBlock::kSplit>
using BalYPRCost = ReprojectionCostOf<Parameterization::kYPR, C, BalCameraModel, B>;
template <Convention C, CameraBlock B = CameraBlock::kSplit>
using BalQuatCost = ReprojectionCostOf<Parameterization::kQuat, C, BalCameraModel, B>;
template <Convention C, CameraBlock B = CameraBlock::kSplit>
using BalSE3Cost = ReprojectionCostOf<Parameterization::kSE3, C, BalCameraModel, B>;
template <Convention C, CameraBlock B = CameraBlock::kSplit>
using BalSE3QuatCost = ReprojectionCostOf<Parameterization::kSE3Quat, C, BalCameraModel, B>;
// Pinhole model of Appendix A (COLMAP's PINHOLE) with vec([R|t]): h(D⊕p) (A.6)-(A.8),
// h(p⊖D) (A.11)-(A.13).   [Blanco10]
template <Convention C, CameraBlock B = CameraBlock::kSplit>
using PinholeSE3Cost = ReprojectionCostOf<Parameterization::kSE3, C, PinholeCameraModel, B>;
// se3_chart with the BAL (kBal) or pinhole (kPinhole) model.
template <Convention C, CameraModel K = CameraModel::kBal, CameraBlock B = CameraBlock::kSplit>
using SE3ChartCost = ReprojectionCostOf<
    Parameterization::kSE3Chart, C,
    std::conditional_t<K == CameraModel::kPinhole, PinholeCameraModel, BalCameraModel>, B>;

// The autodiff baseline: the angle-axis pose of Ceres' bundle_adjuster example (world-to-camera
// P = R(aa)·X + t; camera-pose P = R(aa)ᵀ·(X − t)) with camera model M's templated projection.
// With the BAL model and kJoint it is Ceres' SnavelyReprojectionError exactly: camera
// [angle-axis(3), t(3), f, k1, k2] (9), AutoDiffCostFunction<…, 2, 9, 3>.
template <class M, Convention C, CameraBlock B = CameraBlock::kSplit>
class AngleAxisError {
 public:
  explicit AngleAxisError(const Vec2& observed) : observed_(observed) {}

  // p_cam of the convention's angle-axis pose [aa(3), t(3)].
  template <typename T>
  static Vec3T<T> transform(const T* pose, const Vec3T<T>& p) {
    if constexpr (C == Convention::kWorldToCamera) {
      return bal_world_to_camera(pose, p);
    } else {
      const T aa_inverse[3] = {-pose[0], -pose[1], -pose[2]};
      const Vec3T<T> d(p[0] - pose[3], p[1] - pose[4], p[2] - pose[5]);
      Vec3T<T> p_cam;
      ceres::AngleAxisRotatePoint(aa_inverse, d.data(), p_cam.data());
      return p_cam;
    }
  }

  // r = uv_M(p_cam, intrinsics) − observed; false where p_cam cannot be projected.
  template <typename T>
  static bool project_residual(const Vec3T<T>& p_cam, const T* intrinsics, const Vec2& observed,
                               T* residuals) {
    if (p_cam.z() == T(0.0)) return false;
    Eigen::Matrix<T, 2, 1> uv;
    if (!M::project(p_cam, intrinsics, &uv)) return false;
    residuals[0] = uv[0] - T(observed[0]);
    residuals[1] = uv[1] - T(observed[1]);
    return true;
  }

  template <typename T>
  bool operator()(const T* pose, const T* intrinsics, const T* point, T* residuals) const {
    const Vec3T<T> p_world(point[0], point[1], point[2]);
    return project_residual(transform(pose, p_world), intrinsics, observed_, residuals);
  }

  // kJoint: camera = [pose(6) | intrinsics].
  template <typename T>
  bool operator()(const T* camera, const T* point, T* residuals) const {
    return (*this)(camera, camera + 6, point, residuals);
  }

  // AutoDiffCostFunction<AngleAxisError, 2, 6, K, 3> (kSplit) or <…, 2, 6 + K, 3> (kJoint).
  static std::unique_ptr<ceres::CostFunction> create(const Vec2& observed) {
    if constexpr (B == CameraBlock::kSplit) {
      return std::make_unique<ceres::AutoDiffCostFunction<AngleAxisError, 2, 6, M::kNumParams, 3>>(
          new AngleAxisError(observed));
    } else {
      return std::make_unique<ceres::AutoDiffCostFunction<AngleAxisError, 2, 6 + M::kNumParams, 3>>(
          new AngleAxisError(observed));
    }
  }

 private:
  Vec2 observed_;
};

// The autodiff twin of RigReprojectionCostOf with angle-axis blocks: world-to-camera
// p_cam = S ⊕ (T ⊕ p), camera-pose (p ⊖ T) ⊖ S; blocks {sensor (6), frame (6), intrinsics,
// point}.
template <class M, Convention C>
class RigAngleAxisError {
 public:
  explicit RigAngleAxisError(const Vec2& observed) : observed_(observed) {}

  template <typename T>
  bool operator()(const T* sensor, const T* frame, const T* intrinsics, const T* point,
                  T* residuals) const {
    using Single = AngleAxisError<M, C>;
    const Vec3T<T> p_rig = Single::transform(frame, Vec3T<T>(point[0], point[1], point[2]));
    return Single::project_residual(Single::transform(sensor, p_rig), intrinsics, observed_,
                                    residuals);
  }

  static std::unique_ptr<ceres::CostFunction> create(const Vec2& observed) {
    return std::make_unique<
        ceres::AutoDiffCostFunction<RigAngleAxisError, 2, 6, 6, M::kNumParams, 3>>(
        new RigAngleAxisError(observed));
  }

 private:
  Vec2 observed_;
};

// Ceres' bundle_adjuster SnavelyReprojectionError (the BAL model).
template <Convention C, CameraBlock B = CameraBlock::kSplit>
using BalAngleAxisError = AngleAxisError<BalCameraModel, C, B>;

// What a cost is built from: the observation, and for se3_chart the camera's anchor and cached
// chart point (borrowed; nullptr: identity anchor, nothing cached).
struct CostArgs {
  Convention convention = Convention::kWorldToCamera;
  CameraModel camera_model = CameraModel::kBal;
  CameraBlock camera_block = CameraBlock::kSplit;
  Vec2 observed = Vec2::Zero();
  const ChartAnchor* anchor = nullptr;
  const ChartPoint* cached = nullptr;
  // An image of a multi-camera rig: RigReprojectionCostOf (RigAngleAxisError for
  // angle_axis_autodiff), split blocks only; `anchor` and `cached` are the frame's, these the
  // sensor's. Any camera model but kBal.
  bool rig = false;
  const ChartAnchor* sensor_anchor = nullptr;
  const ChartPoint* sensor_cached = nullptr;
};

// The cost of one observation for a parameterization (its descriptor's cost factory):
// ReprojectionCostOf<P, C, M, B>, or AngleAxisError<M, C, B> for angle_axis_autodiff; with
// args.rig RigReprojectionCostOf<P, C, M> or RigAngleAxisError<M, C> (InvalidValueError for
// kBal).
std::unique_ptr<ceres::CostFunction> make_reprojection_cost(Parameterization parameterization,
                                                            const CostArgs& args);

// The same, from the arguments one by one (se3_chart around the identity anchor).
std::unique_ptr<ceres::CostFunction> make_reprojection_cost(
    Parameterization parameterization, Convention convention, CameraModel camera_model,
    const Vec2& observed, CameraBlock camera_block = CameraBlock::kSplit);

// se3_chart around `*anchor` (nullptr: identity), reading `*cached` (may be null) when current.
std::unique_ptr<ceres::CostFunction> make_chart_reprojection_cost(
    Convention convention, CameraModel camera_model, const Vec2& observed, CameraBlock camera_block,
    const ChartAnchor* anchor, const ChartPoint* cached);

// The cost factories of the descriptor table (parameterization.cc), one per parameterization;
// each is a template over the pose model, instantiated for every camera model × convention ×
// layout in costs_*.cc.
template <Parameterization P>
std::unique_ptr<ceres::CostFunction> make_cost_for(const CostArgs& args);

}  // namespace se3ba
