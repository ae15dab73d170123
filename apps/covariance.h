// ba_solve --covariance: the --covariance_* flags → CovarianceOptions, the library's covariance
// errors (se3ba/problems/covariance.h) reworded in terms of those flags, and the estimate as the
// --covariance JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "apps/app_common.h"
#include "se3ba/io/scene.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/covariance.h"

namespace se3ba {

// The values of ba_solve's --covariance_* flags.
struct CovarianceFlags {
  std::string gauge = "fix_first_camera";  // --covariance_gauge
  double pixel_sigma = 1.0;                // --covariance_pixel_sigma
  std::string cameras;    // --covariance_cameras: comma-separated indices (empty for COLMAP input,
                          // whose image ids and names colmap_image_indices resolves)
  int max_cameras = 100;  // --covariance_max_cameras
  int max_dense_parameters = 2000;  // --covariance_max_dense_parameters
};

// The options the flags ask for. Throws UsageError naming the flag (an unknown gauge, a camera
// list item that is not an integer, max_cameras < 1).
CovarianceOptions covariance_options_from_flags(const CovarianceFlags& flags, int num_threads);

// --covariance_gauge's value → CovarianceGauge; UsageError naming the flag.
CovarianceGauge parse_covariance_gauge_flag(const std::string& value);

// The UsageError ba_solve reports for a CovarianceRequestError: the same condition, named by its
// --covariance_* flag (e.g. "--covariance_cameras: camera 7 does not exist (...)").
UsageError covariance_usage_error(const CovarianceRequestError& error);

// check_covariance_feasible, its CovarianceRequestError thrown as covariance_usage_error.
void check_covariance_flags_feasible(BaProblem* problem, const CovarianceOptions& options);

// estimate_camera_covariances with the errors in terms of the flags: CovarianceRequestError as
// covariance_usage_error, a rank-deficient CovarianceError with the flags that may help
// (--fix_intrinsics, --covariance_gauge=null_space); the restriction note names
// --covariance_max_cameras.
CovarianceResult estimate_camera_covariances_for_flags(const BalScene& scene,
                                                       const BuildOptions& build,
                                                       const CovarianceOptions& options);
CovarianceResult estimate_camera_covariances_for_flags(const BaScene& scene,
                                                       const BuildOptions& build,
                                                       const CovarianceOptions& options);

// The camera frame T_world_cam is given in, as covariance_json states it.
inline constexpr const char* kBalCameraFrame = "the camera looks down -z (BAL)";
inline constexpr const char* kColmapCameraFrame =
    "COLMAP's camera frame (x right, y down, the camera looks down +z)";

// The --covariance JSON: gauge, frame and component order stated next to the matrices
// (row-major nested arrays).
nlohmann::json covariance_json(const CovarianceResult& result, const BuildOptions& build,
                               const std::string& camera_frame = kBalCameraFrame);

}  // namespace se3ba
