// BaProblem: a scene (BaScene, or a BAL scene through ba_scene_from_bal) turned into a
// ceres::Problem for one parameterization, convention, update side, block layout and robust
// loss, with the parameter storage it owns; and the pose storage conversions it uses
// (world-to-camera 3×4 ↔ the stored pose block, through the parameterization's descriptor).
#pragma once

#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <memory>
#include <string>
#include <vector>

#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/types.h"
#include "se3ba/io/scene.h"
#include "se3ba/problems/ba_scene.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/costs.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {

// se3_chart: the point each camera's rotation coordinates turn it about (the pivot c of chart.h).
// Only the LM path depends on it.
enum class ChartPivot {
  kCameraCentre,   // the camera's own centre: the left update e^ε·D of world-to-camera se3
  kWorldOrigin,    // the world origin: the update of se3_decoupled and of Ceres' angle-axis camera
  kPointCentroid,  // the centroid of the starting points the camera observes (its centre if none)
};
inline constexpr ChartPivot kAllChartPivots[] = {
    ChartPivot::kCameraCentre, ChartPivot::kWorldOrigin, ChartPivot::kPointCentroid};
std::string to_string(ChartPivot pivot);
ChartPivot parse_chart_pivot(const std::string& name);  // throws InvalidValueError

struct BuildOptions {
  Parameterization parameterization = Parameterization::kSE3;
  Convention convention = Convention::kWorldToCamera;
  UpdateSide update = UpdateSide::kLeft;  // se3, se3_quat, se3_decoupled only; ignored otherwise
  ChartPivot chart_pivot = ChartPivot::kPointCentroid;  // se3_chart only; ignored otherwise
  // The model a BalScene is built with (kBal or kPinhole, ba_scene_from_bal); a BaScene brings its
  // own models and this is ignored.
  CameraModel camera_model = CameraModel::kBal;
  std::string loss = "none";  // none|huber|cauchy|soft_l1
  double loss_scale = 1.0;    // > 0, in pixels
  // Intrinsics held constant: all of them, or by kind (camera_models.h: focal lengths, principal
  // point, extra = distortion; COLMAP's refine_focal_length, refine_principal_point and
  // refine_extra_params negated).
  bool fix_intrinsics = false;
  bool fix_focal_length = false;
  bool fix_principal_point = false;
  bool fix_extra_params = false;
  // kJoint (default): one [pose | intrinsics] block per camera, whose manifold is the pose
  // manifold × Euclidean (or constant) intrinsics; possible where every image has its own
  // intrinsics, else kSplit is used (camera_block() says which). kSplit: separate pose and
  // intrinsics blocks.
  CameraBlock camera_block = CameraBlock::kJoint;
  std::vector<int> fixed_cameras;  // pose AND own intrinsics of these images are held constant
  // The pose alone of these images is held constant (COLMAP's SetConstantPose): their intrinsics
  // stay as the intrinsics options say, in either layout.
  std::vector<int> fixed_poses;
  // The translation-x tangent coordinate (ParameterizationInfo::translation_x_index) of these
  // images' poses is held constant: with fixed_poses = {first}, {second} here is the gauge of
  // COLMAP's bundle adjuster (first pose fixed, the second's tx: the scale).
  std::vector<int> fixed_translation_x_cameras;
  std::vector<int> fixed_points;
  // A scene with rigs: every rig camera's pose in its rig (BaRigs::T_cam_rig) held constant
  // (COLMAP's refine_sensor_from_rig negated). fixed_poses and fixed_cameras hold an image's
  // frame and its camera's pose in the rig; fixed_translation_x_cameras its frame's
  // translation x.
  bool fix_sensor_from_rig = false;
  // Every frame's pose (T_rig_world; without rigs, every image's) held constant (COLMAP's
  // refine_rig_from_world negated): the rig cameras' poses in the rig, the intrinsics and the
  // points move, and set_colmap_gauge holds nothing more.
  bool fix_rig_from_world = false;
  // The Solver::Options::num_threads the problem will be solved with. It only sets the points'
  // storage order (strided_point_slot): any value gives the same problem, the right one the
  // fastest multithreaded Schur elimination.
  int num_threads = 1;
};

// The storage slot of the point of rank `rank` (0 <= rank < count) in the points' sorted order,
// for a solve on num_threads threads. Ceres 2.1's ParallelFor hands work item i to thread
// i mod num_threads (parallel_for_cxx.cc), and the Schur eliminator's items are the points in
// storage order. So the slots thread t visits (t, t + T, t + 2T, …) hold the t-th contiguous run
// of ranks, and two threads write into the same cells of the reduced camera system only where
// their runs share a camera. The identity for one thread; throws std::invalid_argument outside
// the ranges above.
int strided_point_slot(int rank, int count, int num_threads);

// The ceres::Manifold of a pose block, or nullptr for the Euclidean ones (the descriptor's).
std::unique_ptr<ceres::Manifold> make_pose_manifold(Parameterization parameterization,
                                                    UpdateSide update);

// The ceres::Manifold of a joint [pose | intrinsics] camera block: ProductManifold of the pose
// manifold and EuclideanManifold (SubsetManifold holding the constant ones); for the Euclidean
// pose parameterizations nullptr, or a SubsetManifold over the whole block holding the constant
// intrinsics. `constant_intrinsics`: indices into the intrinsics; fix_intrinsics: all of them.
std::unique_ptr<ceres::Manifold> make_camera_manifold(Parameterization parameterization,
                                                      UpdateSide update, CameraModel camera_model,
                                                      bool fix_intrinsics);
std::unique_ptr<ceres::Manifold> make_camera_manifold(Parameterization parameterization,
                                                      UpdateSide update, int intrinsics_size,
                                                      const std::vector<int>& constant_intrinsics,
                                                      const std::vector<int>& held_pose_tangent);

// Writes the pose block (pose_ambient_size(parameterization) values) of a camera whose
// world-to-camera transform is T_cam_world: kWorldToCamera stores T_cam_world itself,
// kCameraPose stores its inverse T_world_cam. Quaternions come out unit with qr >= 0. se3_chart
// stores ξ around `anchor` (the convention's pose; BaProblem anchors each camera at its starting
// pose, see chart_anchor); without one, the identity, and ξ = [t; Log R] of the stored D.
void store_world_to_camera(const PoseMat& T_cam_world, Parameterization parameterization,
                           Convention convention, double* block,
                           const ChartAnchor& anchor = ChartAnchor());

// The world-to-camera transform held by a pose block (inverse of store_world_to_camera;
// quaternions are normalized first).
PoseMat load_world_to_camera(const double* block, Parameterization parameterization,
                             Convention convention, const ChartAnchor& anchor = ChartAnchor());

// Owns the parameter storage and the ceres::Problem: one residual block per observation, grouped
// by point (the order Ceres' Schur solvers visit them, RESULTS.md §2.5); within a point, and for
// a scene already grouped by point (BAL files, generate_scene), in the scene's observation order.
// residual_observations() maps the one to the other. "Camera" below is an image (a pose block);
// its intrinsics block may be shared with other images (COLMAP cameras). Not copyable;
// move-constructible (the parameter blocks stay put).
class BaProblem {
 public:
  // Throws InvalidValueError on bad options (unknown loss, loss_scale <= 0, fixed index out of
  // range, a camera model the parameterization does not support), bad intrinsics, a value of
  // the scene that is not finite (a pose, e.g. from an angle-axis vector whose squared norm
  // overflows, an intrinsic parameter, a point) or an observation index out of range.
  BaProblem(const BalScene& scene, const BuildOptions& options);
  BaProblem(const BaScene& scene, const BuildOptions& options);
  BaProblem(const BaProblem&) = delete;
  BaProblem& operator=(const BaProblem&) = delete;
  BaProblem(BaProblem&&) = default;
  BaProblem& operator=(BaProblem&&) = delete;
  ~BaProblem();

  ceres::Problem& problem() { return *problem_; }
  const BuildOptions& options() const { return options_; }
  // The layout in use: options().camera_block, or kSplit where intrinsics are shared.
  CameraBlock camera_block() const { return camera_block_; }
  int num_cameras() const { return static_cast<int>(images_.size()); }
  int num_intrinsics() const { return static_cast<int>(intrinsics_.size()); }
  int num_points() const { return num_points_; }
  int num_observations() const { return static_cast<int>(observations_.size()); }
  // Residual block r of problem() (Problem::Evaluate's residuals 2r, 2r + 1) is observation
  // residual_observations()[r] of the scene; the identity when the scene is grouped by point and
  // its points are in slot order (sorted by the first camera that sees them).
  const std::vector<int>& residual_observations() const { return residual_observations_; }

  // Where every image has its own intrinsics of one model, a camera's storage is
  // [pose | intrinsics], contiguous: with kJoint that is the camera's one ceres parameter block
  // (camera_size() values), with kSplit pose and intrinsics are two blocks. Otherwise the poses
  // lie contiguously and each intrinsics block on its own. pose_block(i) is the pose part,
  // intrinsics_block(i) the intrinsics camera i uses.
  double* pose_block(int camera) { return &cameras_[images_[camera].offset]; }
  const double* pose_block(int camera) const { return &cameras_[images_[camera].offset]; }
  int pose_ambient_size() const { return se3ba::pose_ambient_size(options_.parameterization); }
  int pose_tangent_size() const { return se3ba::pose_tangent_size(options_.parameterization); }
  double* intrinsics_block(int camera) { return intrinsics_parameters(images_[camera].intrinsics); }
  const double* intrinsics_block(int camera) const {
    return intrinsics_parameters(images_[camera].intrinsics);
  }
  // Intrinsics block k (shared by the images that use it), its model and size.
  double* intrinsics_parameters(int k) {
    return storage(intrinsics_[k].storage) + intrinsics_[k].offset;
  }
  const double* intrinsics_parameters(int k) const {
    return storage(intrinsics_[k].storage) + intrinsics_[k].offset;
  }
  CameraModel intrinsics_model(int k) const { return intrinsics_[k].model; }
  int intrinsics_index(int camera) const { return images_[camera].intrinsics; }
  // Intrinsics size of the first camera (of every camera when all have one model).
  int intrinsics_size() const { return intrinsics_.empty() ? 0 : intrinsics_size_of(0); }
  int intrinsics_size_of(int k) const { return se3ba::intrinsics_size(intrinsics_[k].model); }
  int camera_size() const { return pose_ambient_size() + intrinsics_size(); }
  double* point_block(int point) { return &points_[3 * point_slots_[point]]; }
  const double* point_block(int point) const { return &points_[3 * point_slots_[point]]; }

  // Rigs (BaScene::rigs): the pose blocks are the frames' (T_rig_world in the convention's
  // form), then the rig cameras' (T_cam_rig), and pose_block(camera) is the image's frame block.
  // An image of a rig's reference camera has the frame's pose; the others' costs compose the two
  // blocks (RigReprojectionCostOf). Without rigs every image is a frame of its own and there are
  // no sensors.
  bool has_rigs() const { return has_rigs_; }
  int num_frames() const { return has_rigs_ ? num_frames_ : num_cameras(); }
  int num_rig_sensors() const { return num_sensors_; }
  int image_frame(int camera) const { return has_rigs_ ? images_[camera].frame : camera; }
  int image_sensor(int camera) const { return images_[camera].sensor; }  // −1: none
  double* frame_block(int frame) { return pose_block_at(frame); }
  const double* frame_block(int frame) const { return pose_block_at(frame); }
  double* sensor_block(int sensor) { return pose_block_at(num_frames_ + sensor); }
  const double* sensor_block(int sensor) const { return pose_block_at(num_frames_ + sensor); }
  // The current T_rig_world of a frame and T_cam_rig of a rig camera.
  PoseMat T_rig_world(int frame) const;
  PoseMat T_cam_rig(int sensor) const;

  // Schur ordering: points in group 0 (eliminated first), camera blocks in group 1.
  void set_ordering(ceres::Solver::Options* options) const;

  // Back to BAL storage (ba_scene_to_bal; BAL and pinhole models only, one intrinsics block per
  // camera; throws InvalidValueError otherwise).
  BalScene to_scene() const;
  // The current values as a BaScene (the input's structure and observations).
  BaScene to_ba_scene() const;

  // Current T_cam_world in the input's camera frame (for a BalScene, the BAL frame: the pinhole
  // frame flip undone).
  PoseMat camera_world_to_camera(int camera) const;
  // The camera's pose T_world_cam = camera_world_to_camera(camera)⁻¹ (maps camera-frame points
  // to the world), whatever the parameterization, convention and chart anchor.
  PoseMat T_world_cam(int camera) const;

  // se3_chart: the anchor A and pivot c of a camera's chart (the pose block holds ξ, D = D(ξ)
  // around A, in the convention's D and the model's frame; c from options().chart_pivot in D's
  // output frame); nullptr for the other parameterizations.
  const ChartAnchor* chart_anchor(int camera) const;
  // se3_chart: the anchors and cached chart points (the problem's EvaluationCallback); nullptr
  // for the other parameterizations.
  const ChartCache* chart_cache() const { return chart_cache_.get(); }

  // sqrt(mean |r|²) over the observations, without the loss, at the current parameters.
  // NaN if a residual cannot be evaluated (a point with P_z == 0).
  double rms_reprojection_error_px() const;
  // Per observation (scene order), |r| in pixels at the current parameters (NaN where it cannot
  // be evaluated).
  std::vector<double> reprojection_errors_px() const;

  // ½·Σ ρ(|r|²) as Ceres reports it (with the loss), over the scene's residual blocks (the three
  // functions here call the costs themselves, not Problem::Evaluate). NaN if it cannot be
  // evaluated.
  double cost() const;

 private:
  struct Image {
    std::size_t offset = 0;  // of the pose block in cameras_ (with rigs, its frame's)
    int intrinsics = 0;
    int frame = 0;    // rigs: its frame
    int sensor = -1;  // rigs: its rig camera, −1 for a rig's reference camera
  };
  // Pose block b: the images' without rigs; with rigs the frames', then the rig cameras', each
  // pose_ambient_size() apart.
  int num_pose_blocks() const { return num_frames() + num_sensors_; }
  const double* pose_block_at(int b) const {
    return &cameras_[has_rigs_ ? static_cast<std::size_t>(b) * pose_ambient_size()
                               : images_[b].offset];
  }
  double* pose_block_at(int b) {
    return const_cast<double*>(static_cast<const BaProblem*>(this)->pose_block_at(b));
  }
  // Pose block b as the convention's T_out_in (load_world_to_camera around its chart anchor).
  PoseMat load_block(int b) const;
  // The image's T_cam_world in its model's camera frame (its frame's pose, composed with its rig
  // camera's).
  PoseMat model_T_cam_world(int camera) const;
  struct Intrinsics {
    CameraModel model = CameraModel::kBal;
    int storage = 0;  // 0: in cameras_ (beside its image's pose), 1: in intrinsics_storage_
    std::size_t offset = 0;
  };
  double* storage(int which) { return which == 0 ? cameras_.data() : intrinsics_storage_.data(); }
  const double* storage(int which) const {
    return which == 0 ? cameras_.data() : intrinsics_storage_.data();
  }
  // ½·Σ ρ(|r|²) (ρ = identity without apply_loss), and the residuals in residual-block order if
  // `residuals` is given, by calling the costs directly; false if one cannot be evaluated.
  bool evaluate_residuals(bool apply_loss, double* cost, std::vector<double>* residuals) const;
  double evaluate_cost(bool apply_loss) const;

  BuildOptions options_;
  bool from_bal_ =
      false;  // built from a BalScene (to_scene, camera_world_to_camera undo its frame)
  CameraBlock camera_block_ = CameraBlock::kJoint;
  bool has_rigs_ = false;
  int num_frames_ = 0;   // rigs only
  int num_sensors_ = 0;  // rigs only
  int num_points_ = 0;
  std::vector<Image> images_;
  std::vector<Intrinsics> intrinsics_;
  std::vector<double> cameras_;             // poses, each followed by its own intrinsics if any
  std::vector<double> intrinsics_storage_;  // shared intrinsics blocks
  std::vector<double> points_;              // in slot order
  // Point j's slot in points_: points sorted by the first camera that sees them (stable), so
  // consecutive points share cameras and the Schur eliminator's writes into the reduced camera
  // system stay in cache; spread over options().num_threads by strided_point_slot.
  std::vector<int> point_slots_;
  std::vector<BalObservation> observations_;  // as given (the model's image coordinates)
  std::vector<int> residual_observations_;    // residual block → observation
  std::vector<std::unique_ptr<ceres::Manifold>> manifolds_;  // set on the blocks
  std::unique_ptr<ceres::LossFunction> loss_;
  std::unique_ptr<ChartCache> chart_cache_;  // se3_chart: anchors, the evaluation callback
  // The residual blocks' costs in residual order, owned here: Ceres would keep a hash map entry
  // (~40 bytes) per cost it owns.
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;
  std::unique_ptr<ceres::Problem> problem_;  // last: destroyed before what it points to
};

}  // namespace se3ba
