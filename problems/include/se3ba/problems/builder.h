// BaProblem: a BAL scene turned into a ceres::Problem for one parameterization, convention,
// update side, camera model and robust loss, with the parameter storage it owns; and the pose
// storage conversions it uses (world-to-camera 3×4 ↔ the stored pose block).
//
// Pinhole model from a BAL scene. BAL cameras look down −z and project q = −P/P_z; the pinhole
// camera of Appendix A looks down +z. The pinhole camera frame is the BAL frame rotated by π about
// x, F = diag(1, −1, −1) (a rotation, so every parameterization stays valid):
//   T_pin = F·T_bal,  fx = fy = f,  cx = cy = 0,  observations (u, v) → (u, −v).
// With k1 = k2 = 0 this gives u_pin = u_bal, v_pin = −v_bal, so r_pin = diag(1, −1)·r_bal: the
// same |r| and the same cost. (No rotation makes v keep its sign: BAL's x, y, −z is a reflection.)
#pragma once

#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <memory>
#include <string>
#include <vector>

#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/types.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/costs.h"
#include "se3ba/problems/parameterization.h"
#include "se3ba/problems/scene.h"

namespace se3ba {

struct BuildOptions {
  Parameterization parameterization = Parameterization::kSE3;
  Convention convention = Convention::kWorldToCamera;
  UpdateSide update = UpdateSide::kLeft;  // se3, se3_quat, se3_decoupled only; ignored otherwise
  CameraModel camera_model = CameraModel::kBal;  // kPinhole: se3 and se3_decoupled only
  std::string loss = "none";                     // none|huber|cauchy|soft_l1
  double loss_scale = 1.0;                       // > 0, in pixels
  bool fix_intrinsics = false;
  // kJoint (default): one [pose | intrinsics] block per camera, whose manifold is the pose
  // manifold × Euclidean (or constant) intrinsics. kSplit: separate pose and intrinsics blocks.
  CameraBlock camera_block = CameraBlock::kJoint;
  std::vector<int> fixed_cameras;  // pose AND intrinsics of these cameras are held constant
  std::vector<int> fixed_points;
};

// The ceres::Manifold of a pose block, or nullptr for the Euclidean ones (ypr, quat,
// angle_axis_autodiff). quat_manifold: ProductManifold<EuclideanManifold<3>, QuaternionManifold>
// over [x y z | qr qx qy qz] (Ceres' quaternion order is [w x y z], the same as ours).
std::unique_ptr<ceres::Manifold> make_pose_manifold(Parameterization parameterization,
                                                    UpdateSide update);

// The ceres::Manifold of a joint [pose | intrinsics] camera block: ProductManifold of the pose
// manifold and EuclideanManifold (SubsetManifold holding all of them constant when
// fix_intrinsics); for the Euclidean pose parameterizations nullptr, or a SubsetManifold over the
// whole block holding the intrinsics when fix_intrinsics.
std::unique_ptr<ceres::Manifold> make_camera_manifold(Parameterization parameterization,
                                                      UpdateSide update, CameraModel camera_model,
                                                      bool fix_intrinsics);

// Writes the pose block (pose_ambient_size(parameterization) values) of a camera whose
// world-to-camera transform is T_cam_world: kWorldToCamera stores T_cam_world itself,
// kCameraPose stores its inverse T_world_cam. Quaternions come out unit with qr >= 0.
void store_world_to_camera(const PoseMat& T_cam_world, Parameterization parameterization,
                           Convention convention, double* block);

// se3_chart stores ξ around the identity anchor here, ξ = [t; Log R] of the stored D (BaProblem
// anchors each camera at its starting pose instead, see chart_anchor).

// The world-to-camera transform held by a pose block (inverse of store_world_to_camera;
// quaternions are normalized first).
PoseMat load_world_to_camera(const double* block, Parameterization parameterization,
                             Convention convention);

// F·T with F = diag(1, −1, −1): BAL camera frame ↔ pinhole camera frame (its own inverse).
PoseMat flip_bal_pinhole_frame(const PoseMat& T_cam_world);

// Owns the parameter storage and the ceres::Problem: one residual block per observation, grouped
// by point (the order Ceres' Schur solvers visit them, RESULTS.md §2.5); within a point, and for
// a scene already grouped by point (BAL files, generate_scene), in the scene's observation order.
// residual_observations() maps the one to the other. Not copyable; move-constructible (the
// parameter blocks stay put).
class BaProblem {
 public:
  // Throws InvalidValueError on bad options (unknown loss, loss_scale <= 0, fixed index out of
  // range, pinhole with a non-matrix parameterization) or an observation index out of range.
  BaProblem(const BalScene& scene, const BuildOptions& options);
  BaProblem(const BaProblem&) = delete;
  BaProblem& operator=(const BaProblem&) = delete;
  BaProblem(BaProblem&&) = default;
  BaProblem& operator=(BaProblem&&) = delete;
  ~BaProblem();

  ceres::Problem& problem() { return *problem_; }
  const BuildOptions& options() const { return options_; }
  int num_cameras() const { return num_cameras_; }
  int num_points() const { return num_points_; }
  int num_observations() const { return static_cast<int>(observations_.size()); }
  // Residual block r of problem() (Problem::Evaluate's residuals 2r, 2r + 1) is observation
  // residual_observations()[r] of the scene; the identity when the scene is grouped by point.
  const std::vector<int>& residual_observations() const { return residual_observations_; }

  // A camera's storage is [pose | intrinsics], contiguous. pose_block(i) is the pose part; with
  // kJoint it is also the camera's one ceres parameter block (pose_ambient_size() +
  // intrinsics_size() values), with kSplit the pose parameter block. intrinsics_block(i) points
  // into the same storage (its own parameter block with kSplit only).
  double* pose_block(int camera) { return &cameras_[camera * camera_size()]; }
  const double* pose_block(int camera) const { return &cameras_[camera * camera_size()]; }
  int pose_ambient_size() const { return se3ba::pose_ambient_size(options_.parameterization); }
  int pose_tangent_size() const { return se3ba::pose_tangent_size(options_.parameterization); }
  double* intrinsics_block(int camera) { return pose_block(camera) + pose_ambient_size(); }
  const double* intrinsics_block(int camera) const {
    return pose_block(camera) + pose_ambient_size();
  }
  int intrinsics_size() const { return se3ba::intrinsics_size(options_.camera_model); }
  int camera_size() const { return pose_ambient_size() + intrinsics_size(); }
  double* point_block(int point) { return &points_[3 * point]; }
  const double* point_block(int point) const { return &points_[3 * point]; }

  // Schur ordering: points in group 0 (eliminated first), camera blocks in group 1.
  void set_ordering(ceres::Solver::Options* options) const;

  // Back to BAL storage (world-to-camera angle-axis, f, k1, k2). Pinhole: f = (fx + fy)/2,
  // k1 = k2 = 0, the principal point is dropped (BAL has none); observations as in the input.
  BalScene to_scene() const;

  // Current T_cam_world in the BAL camera frame (the pinhole frame flip undone).
  PoseMat camera_world_to_camera(int camera) const;

  // se3_chart: the anchor A of a camera's chart (the pose block holds ξ, D = D(ξ) around A, in
  // the convention's D and the model's frame); nullptr for the other parameterizations.
  const PoseMat* chart_anchor(int camera) const;
  // se3_chart: the anchors and cached chart points (the problem's EvaluationCallback); nullptr
  // for the other parameterizations.
  const ChartCache* chart_cache() const { return chart_cache_.get(); }

  // sqrt(mean |r|²) over the observations, without the loss, at the current parameters.
  // NaN if a residual cannot be evaluated (a point with P_z == 0).
  double rms_reprojection_error_px() const;

  // ½·Σ ρ(|r|²) as Ceres reports it (with the loss). NaN if it cannot be evaluated.
  double cost() const;

 private:
  double evaluate_cost(bool apply_loss) const;

  BuildOptions options_;
  int num_cameras_ = 0;
  int num_points_ = 0;
  std::vector<double> cameras_;  // num_cameras × [pose | intrinsics]
  std::vector<double> points_;
  std::vector<BalObservation> observations_;          // as given (BAL image coordinates)
  std::vector<int> residual_observations_;            // residual block → observation
  std::unique_ptr<ceres::Manifold> pose_manifold_;    // kSplit: set on the pose blocks
  std::unique_ptr<ceres::Manifold> camera_manifold_;  // kJoint: set on the camera blocks
  std::unique_ptr<ceres::LossFunction> loss_;
  std::unique_ptr<ChartCache>
      chart_cache_;  // se3_chart: anchors, the problem's evaluation callback
  std::unique_ptr<ceres::Problem> problem_;  // last: destroyed before what it points to
};

}  // namespace se3ba
