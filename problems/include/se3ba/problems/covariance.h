// Marginal covariance of camera poses at a bundle-adjustment solution: ceres::Covariance in the
// tangent space of the chosen parameterization, with the 7-dof gauge freedom of bundle
// adjustment (rotation, translation, scale) removed, then expressed for the camera pose
// T_world_cam as a se(3) tangent covariance (through the analytic tangent → ε map of
// pose_tangent_to_eps) and, by first-order propagation ([Blanco10, §2] via core/gaussian.h), as
// 6×6 YPR and 7×7 quaternion covariances.
//
// Gauges:
//   kFixFirstCamera  the minimal gauge: camera 0's pose block is held constant (6 dof) and one
//                    coordinate of one point is held constant (the scale about camera 0's centre:
//                    the point with the longest track, the coordinate in which it is farthest
//                    from that centre). Covariances are then relative to camera 0; camera 0's is
//                    zero. Ceres' SPARSE_QR; any problem size up to max_sparse_parameters.
//   kNullSpace       no parameter held: the Moore–Penrose pseudo-inverse of JᵀJ (Ceres'
//                    DENSE_SVD with null_space_rank = 7), the minimum-norm ("free network")
//                    gauge in the tangent coordinates of all parameters. Small problems only
//                    (max_dense_parameters).
// Covariances assume independent pixel noise of std pixel_sigma on each image coordinate
// (Ceres' (JᵀJ)⁻¹ is scaled by pixel_sigma²).
//
// Errors: a request the estimate cannot serve (bad option, camera index, too large a problem, an
// empty scene) throws CovarianceRequestError (an InvalidValueError) before any numerical work; a
// numerical failure throws CovarianceError. Messages name CovarianceOptions fields, never
// command-line flags.
#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "se3ba/core/errors.h"
#include "se3ba/core/gaussian.h"
#include "se3ba/core/types.h"
#include "se3ba/io/scene.h"
#include "se3ba/problems/builder.h"

namespace se3ba {

// Degrees of freedom of the bundle-adjustment gauge: rotation 3, translation 3, scale 1.
inline constexpr int kCovarianceGaugeDof = 7;

enum class CovarianceGauge { kFixFirstCamera, kNullSpace };

// Names: fix_first_camera, null_space. parse_covariance_gauge throws InvalidValueError listing
// them.
CovarianceGauge parse_covariance_gauge(const std::string& value);
std::string to_string(CovarianceGauge gauge);

struct CovarianceOptions {
  CovarianceGauge gauge = CovarianceGauge::kFixFirstCamera;
  double pixel_sigma = 1.0;             // std of the observation noise, pixels (finite, > 0)
  std::vector<int> cameras;             // cameras to report; empty = all
  int max_cameras = 100;                // at most this many are reported (the first ones), >= 1
  int max_dense_parameters = 2000;      // kNullSpace refuses more free tangent parameters
  int max_sparse_parameters = 2000000;  // kFixFirstCamera refuses more
  int num_threads = 1;
};

// A request the estimate cannot serve, found before any numerical work. reason() says which
// check failed and value() / limit() carry its figures, so a caller can word it in its own terms
// (an app names its flags).
class CovarianceRequestError : public InvalidValueError {
 public:
  enum class Reason {
    kPixelSigma,         // pixel_sigma is not a finite value > 0
    kMaxCameras,         // max_cameras < 1; value = max_cameras
    kNoSuchCamera,       // value = the index in `cameras`, limit = the scene's number of cameras
    kTooLargeForDense,   // kNullSpace: value = free tangent parameters > limit = max_dense_...
    kTooLargeForSparse,  // kFixFirstCamera: value = free tangent parameters > limit =
                         // max_sparse_...
    kEmptyScene,         // no camera, no point or no observation
  };
  CovarianceRequestError(Reason reason, const std::string& message, long long value = 0,
                         long long limit = 0)
      : InvalidValueError(message), reason_(reason), value_(value), limit_(limit) {}
  Reason reason() const { return reason_; }
  long long value() const { return value_; }
  long long limit() const { return limit_; }

 private:
  Reason reason_;
  long long value_;
  long long limit_;
};

// The failure of the numerical estimate. kNotEvaluable: a residual of the scene or its Jacobian
// cannot be evaluated or is not finite (a point in a camera's focal plane, a projection or a
// derivative that overflows), so there is no Jacobian (ceres::Covariance does not check its own
// evaluation, and its DENSE_SVD then reads past an empty matrix); kRankDeficient:
// ceres::Covariance::Compute failed (the gauge-fixed Jacobian is rank deficient, or has more than 7
// null directions with kNullSpace); kNoBlock / kNonFinite: camera() has no covariance block, or a
// non-finite one; kIndefinite: one of camera()'s covariances (tangent, se(3), YPR, quaternion) has
// a negative variance (has_negative_variance, gaussian.h), which only rounding gives (at an
// extreme scale or conditioning).
class CovarianceError : public std::runtime_error {
 public:
  enum class Reason { kNotEvaluable, kRankDeficient, kNoBlock, kNonFinite, kIndefinite };
  CovarianceError(Reason reason, const std::string& message, int camera = -1)
      : std::runtime_error(message), reason_(reason), camera_(camera) {}
  Reason reason() const { return reason_; }
  int camera() const { return camera_; }

 private:
  Reason reason_;
  int camera_;
};

// The minimal gauge of kFixFirstCamera: pose block of `camera` constant, coordinate `coordinate`
// (0 = x) of point `point` constant.
struct GaugeFixing {
  int camera = 0;
  int point = -1;
  int coordinate = 0;
};

// Chooses the gauge described above for a scene: the first camera with observations, and a
// point. Throws CovarianceRequestError (kEmptyScene) for a scene without cameras, points or
// observations.
GaugeFixing choose_gauge_fixing(const BalScene& scene);
// The same for any BaScene (a COLMAP model, ba_scene_from_bal): cameras are its images, the
// centre of image i is −Rᵀt of its T_cam_world. Gives what the BalScene overload gives for
// ba_scene_from_bal(scene, model) (the frame flip does not move a centre).
GaugeFixing choose_gauge_fixing(const BaScene& scene);

// Holds the gauge's parameters of `problem` constant (the pose block of gauge.camera, a
// SubsetManifold on the point). BaProblem does not own manifolds: the returned SubsetManifold
// must outlive every use of `problem`.
std::unique_ptr<ceres::Manifold> apply_gauge_fixing(BaProblem* problem, const GaugeFixing& gauge);

// The analytic tangent → ε map of a camera: J_eps_tangent (6 × pose_tangent_size) = dε/dδ at
// δ = 0, where T_world_cam(x ⊞ δ) = e^ε·T_world_cam(x), x is the camera's pose block in
// `problem`, ⊞ its parameterization's update and ε = [t; ω] the left perturbation (world frame).
// If δ moves the stored pose D = [R | t] by t ← t + Jt·δ, R ← Exp(Jw·δ)·R, then D moves by the
// left perturbation ε_D = [Jt + [t]×·Jw; Jw] (ε_D = δ for se3 left, Ad(D)·δ for se3 right), and
//   camera-pose (D = T_world_cam):          ε = ε_D,
//   world-to-camera (D = T_world_cam⁻¹):    ε = −Ad(D⁻¹)·ε_D  ((e^ε_D·D)⁻¹ = e^(−Ad(D⁻¹)·ε_D)·D⁻¹)
// [Barfoot17, §7.1.4]. Jt picks the stored translation; Jw, on the rotation coordinates, is: I
// (se3_decoupled left) or R (right); (2/|q|)·vec(· ⊗ n*), n = q/|q| (quat [Blanco10, (1.7)]);
// 2·I (quat_manifold: Ceres' QuaternionManifold Plus(q, δ) = [cos|δ|; sin|δ|·δ/|δ|]·q);
// vee(∂R/∂angle·Rᵀ) (ypr, (2.18)); J_l(angle axis) (angle_axis_autodiff). se3_chart: ε_D is
// (chart′) of chart.h. The pinhole frame flip (builder.h) is a fixed rotation on the right of
// T_world_cam, which ε does not see.
// With kJoint camera blocks these are the first pose_tangent_size coordinates of the camera
// block's tangent (the intrinsics follow, with a zero map). With rigs, an image of a rig camera
// (T_world_cam = T_world_rig·T_rig_cam) has 2·pose_tangent_size columns, [J_frame |
// Ad(T_world_rig)· J_rig_camera], each block's map as above with its own pose in the place of
// T_world_cam (T_world_rig; T_rig_cam, in the rig frame). Precondition: 0 <= camera <
// problem.num_cameras().
Eigen::Matrix<double, 6, Eigen::Dynamic> pose_tangent_to_eps(const BaProblem& problem, int camera);

// Throws CovarianceRequestError when `problem` is too large for the gauge's algorithm, a
// requested camera does not exist or an option is out of range (call it before solving, so a
// user learns it at once).
void check_covariance_feasible(BaProblem* problem, const CovarianceOptions& options);

struct CameraCovariance {
  int camera = 0;
  bool held_by_gauge = false;   // the gauge camera: every covariance is zero
  Eigen::MatrixXd tangent_cov;  // in the parameterization's own tangent (tangent_size²; with
                                // rigs a rig camera's image: [frame; rig camera], twice that)
  PoseMat T_world_cam;          // mean camera pose
  Mat6 se3_cov;                 // of ε in T = e^ε·T_world_cam, ε = [t; ω], world frame
  GaussianPoseYPR ypr;          // [x y z yaw pitch roll] of T_world_cam
  GaussianPoseQuat quat;        // [x y z qr qx qy qz] of T_world_cam
};

struct CovarianceResult {
  CovarianceOptions options;
  GaugeFixing gauge;                 // meaningful for kFixFirstCamera
  std::string algorithm;             // SPARSE_QR or DENSE_SVD
  std::string native_tangent;        // what tangent_cov's coordinates are
  int num_cameras_total = 0;         // in the scene
  int num_cameras_requested = 0;     // distinct cameras asked for (all when options.cameras = {})
  int num_cameras_unobserved = 0;    // of those within max_cameras, left out: no observations
  bool restricted = false;           // fewer cameras than requested are reported
  std::string restriction_note;      // why
  double a_posteriori_sigma_px = 0;  // sqrt(2·cost / (#residuals − #free dof)), for reference
  std::vector<CameraCovariance> cameras;
};

// Estimates the covariances at `scene` (a solution) for the problem `build` describes (built
// with kSplit camera blocks: the covariance is of the pose block alone; quat gets R³ ×
// QuaternionManifold on its 7 parameters, whose norm is unobservable). What `build` holds
// constant stays held (fixed_cameras, fixed_points, the intrinsics it does not refine), except
// its gauge (fixed_poses, fixed_translation_x_cameras: what set_colmap_gauge sets), which the
// covariance gauge replaces. Throws CovarianceRequestError (as check_covariance_feasible, or
// choose_gauge_fixing) or CovarianceError (numerical failure).
CovarianceResult estimate_camera_covariances(const BalScene& scene, const BuildOptions& build,
                                             const CovarianceOptions& options);
// The same for any BaScene (a COLMAP model through ba_scene_from_colmap: shared intrinsics
// blocks, every COLMAP camera model): "camera" c is image c, T_world_cam is in the scene's own
// camera frame (+z forward for the pinhole and COLMAP models). For ba_scene_from_bal(scene, m)
// with build.camera_model = m it gives the BalScene overload's covariances (ε does not see the
// frame flip; T_world_cam differs by it). With rigs, an image of a rig camera has the joint
// covariance of its frame's and its rig camera's blocks as tangent_cov ([frame; rig camera]) and
// se3_cov composed through pose_tangent_to_eps.
CovarianceResult estimate_camera_covariances(const BaScene& scene, const BuildOptions& build,
                                             const CovarianceOptions& options);

// What the parameterization's tangent coordinates are (the tangent_cov of
// estimate_camera_covariances), in words.
std::string native_tangent_description(const BuildOptions& build);

}  // namespace se3ba
