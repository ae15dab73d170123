// Marginal covariance of camera poses after a solve (ba_solve --covariance): ceres::Covariance in
// the tangent space of the chosen parameterization, with the 7-dof gauge freedom of bundle
// adjustment (rotation, translation, scale) removed, then expressed for the camera pose
// T_world_cam as a se(3) tangent covariance and, by first-order propagation
// ([Blanco10, §2] via core/gaussian.h), as 6×6 YPR and 7×7 quaternion covariances.
//
// Gauges:
//   fix_first_camera  the minimal gauge: camera 0's pose block is held constant (6 dof) and one
//                     coordinate of one point is held constant (the scale about camera 0's centre:
//                     the point with the longest track, the coordinate in which it is farthest
//                     from that centre). Covariances are then relative to camera 0; camera 0's is
//                     zero. Ceres' SPARSE_QR; any problem size up to the limits below.
//   null_space        no parameter held: the Moore–Penrose pseudo-inverse of JᵀJ (Ceres'
//                     DENSE_SVD with null_space_rank = 7), the minimum-norm ("free network")
//                     gauge in the tangent coordinates of all parameters. Small problems only.
// Covariances assume independent pixel noise of std pixel_sigma on each image coordinate
// (Ceres' (JᵀJ)⁻¹ is scaled by pixel_sigma²).
#pragma once

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "se3ba/core/gaussian.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/scene.h"

namespace se3ba {

enum class CovarianceGauge { kFixFirstCamera, kNullSpace };
CovarianceGauge parse_covariance_gauge(const std::string& value);  // throws UsageError
std::string to_string(CovarianceGauge gauge);

struct CovarianceOptions {
  CovarianceGauge gauge = CovarianceGauge::kFixFirstCamera;
  double pixel_sigma = 1.0;             // std of the observation noise, pixels
  std::vector<int> cameras;             // cameras to report; empty = all
  int max_cameras = 100;                // at most this many are reported (the first ones)
  int max_dense_parameters = 2000;      // null_space refuses more tangent parameters than this
  int max_sparse_parameters = 2000000;  // fix_first_camera refuses more than this
  int num_threads = 1;
};

// The failure of the numerical estimate (rank-deficient Jacobian, non-finite result).
class CovarianceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The minimal gauge of fix_first_camera: pose block of `camera` constant, coordinate
// `coordinate` (0 = x) of point `point` constant.
struct GaugeFixing {
  int camera = 0;
  int point = -1;
  int coordinate = 0;
};

// Chooses the gauge described above for a scene: the first camera with observations, and a point
// (needs at least one observation).
GaugeFixing choose_gauge_fixing(const BalScene& scene);
// Holds the gauge's parameters of `problem` constant. BaProblem does not own manifolds: the
// returned SubsetManifold must outlive every use of `problem`.
std::unique_ptr<ceres::Manifold> apply_gauge_fixing(BaProblem* problem, const GaugeFixing& gauge);

struct CameraCovariance {
  int camera = 0;
  bool held_by_gauge = false;   // the gauge camera: every covariance is zero
  Eigen::MatrixXd tangent_cov;  // in the parameterization's own tangent (tangent_size²)
  PoseMat T_world_cam;          // mean camera pose
  Mat6 se3_cov;                 // of ε in T = e^ε·T_world_cam, ε = [t; ω], world frame
  GaussianPoseYPR ypr;          // [x y z yaw pitch roll] of T_world_cam
  GaussianPoseQuat quat;        // [x y z qr qx qy qz] of T_world_cam
};

struct CovarianceResult {
  CovarianceOptions options;
  GaugeFixing gauge;           // meaningful for kFixFirstCamera
  std::string algorithm;       // SPARSE_QR or DENSE_SVD
  std::string native_tangent;  // what tangent_cov's coordinates are
  int num_cameras_total = 0;
  bool restricted = false;           // fewer cameras than requested are reported
  std::string restriction_note;      // why
  double a_posteriori_sigma_px = 0;  // sqrt(2·cost / (#residuals − #free dof)), for reference
  std::vector<CameraCovariance> cameras;
};

// Throws UsageError when `problem` is too large for the gauge's algorithm or a requested camera
// does not exist (called before solving, so a user learns it at once).
void check_covariance_feasible(BaProblem* problem, const CovarianceOptions& options);

// Estimates the covariances at `scene` (a solution) for the problem `build` describes. Throws
// UsageError (too large, bad camera index) or CovarianceError (numerical failure).
CovarianceResult estimate_camera_covariances(const BalScene& scene, const BuildOptions& build,
                                             const CovarianceOptions& options);

// What the parameterization's tangent coordinates are (for the JSON and the docs).
std::string native_tangent_description(const BuildOptions& build);

// The --covariance JSON: gauge, frame and component order stated next to the matrices
// (row-major nested arrays).
nlohmann::json covariance_json(const CovarianceResult& result, const BuildOptions& build);

}  // namespace se3ba
