// Shared by the fuzz targets that estimate covariances (bal_covariance, colmap_scene,
// colmap_rig_scene): the estimate on a scene, and what covariance.h promises of its result.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "se3ba/problems/covariance.h"

namespace se3ba {
namespace fuzz {

// The gauge from bit 0 of `bits`, max_cameras from bits 2–4 (bit 1 is the caller's).
inline CovarianceOptions covariance_options(std::size_t bits) {
  CovarianceOptions options;
  options.gauge = bits % 2 == 0 ? CovarianceGauge::kFixFirstCamera : CovarianceGauge::kNullSpace;
  options.max_cameras = 1 + static_cast<int>((bits / 4) % 8);
  options.max_dense_parameters = 600;  // the dense SVD stays fast
  options.pixel_sigma = 0.5;
  return options;
}

// A non-finite entry, an asymmetric one or a variance below −1e-9 of the largest entry.
inline void check_covariance(const Eigen::MatrixXd& cov, const std::string& what) {
  if (!cov.allFinite()) finding(what + " is not finite");
  if (cov.size() == 0) return;
  const double tolerance = 1e-9 * cov.cwiseAbs().maxCoeff();
  if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > tolerance)
    finding(what + " is not symmetric");
  if (cov.diagonal().minCoeff() < -tolerance) finding(what + " has a negative variance");
}

// What a caller knows of each camera's covariance: whether it is held, and tangent_cov's size.
struct ExpectedCovariances {
  std::vector<char> held;
  std::vector<int> tangent_size;
};

// tangent_cov's size for a camera of one pose block: the update's tangent; quat's, which has no
// manifold, is that of R³ × S³ (covariance.h).
inline int expected_tangent_size(Parameterization parameterization) {
  return parameterization == Parameterization::kQuat ? 6 : pose_tangent_size(parameterization);
}

// A BAL scene's: the gauge camera held (kFixFirstCamera) and every camera of one pose block.
inline ExpectedCovariances bal_expected_covariances(const BalScene& scene,
                                                    const BuildOptions& build,
                                                    const CovarianceOptions& options) {
  ExpectedCovariances expected;
  expected.held.assign(scene.num_cameras(), 0);
  expected.tangent_size.assign(scene.num_cameras(), expected_tangent_size(build.parameterization));
  if (options.gauge == CovarianceGauge::kFixFirstCamera) {
    try {
      expected.held[choose_gauge_fixing(scene).camera] = 1;
    } catch (const CovarianceRequestError&) {
    }
  }
  return expected;
}

// The requested (all) cameras in order, at most max_cameras, the expected held cameras held and
// zero, tangent_cov of the expected size, every covariance checked as above.
inline void check_covariance_result(const CovarianceResult& result,
                                    const CovarianceOptions& options, int num_cameras,
                                    const ExpectedCovariances& expected) {
  if (result.num_cameras_total != num_cameras) finding("wrong num_cameras_total");
  if (result.num_cameras_requested != num_cameras) finding("wrong num_cameras_requested");
  if (static_cast<int>(result.cameras.size()) > options.max_cameras) {
    finding("more cameras than max_cameras");
  }
  for (std::size_t k = 0; k < result.cameras.size(); ++k) {
    const CameraCovariance& camera = result.cameras[k];
    const std::string name = "camera " + std::to_string(camera.camera);
    if (camera.camera < 0 || camera.camera >= num_cameras ||
        (k > 0 && camera.camera <= result.cameras[k - 1].camera)) {
      finding("cameras out of order or out of range");
    }
    const bool held_camera = expected.held[camera.camera] != 0;
    const int size = expected.tangent_size[camera.camera];
    if (camera.tangent_cov.rows() != size || camera.tangent_cov.cols() != size) {
      finding(name + ": tangent_cov is " + std::to_string(camera.tangent_cov.rows()) + " x " +
              std::to_string(camera.tangent_cov.cols()) + ", expected " + std::to_string(size) +
              " square");
    }
    if (camera.held_by_gauge != held_camera) finding(name + ": held_by_gauge is wrong");
    if (held_camera && !camera.se3_cov.isZero(0.0)) finding(name + ": held, but not zero");
    check_covariance(camera.tangent_cov, name + "'s tangent_cov");
    check_covariance(camera.se3_cov, name + "'s se3_cov");
    check_covariance(camera.ypr.cov, name + "'s YPR covariance");
    check_covariance(camera.quat.cov, name + "'s quaternion covariance");
  }
  if (!std::isfinite(result.a_posteriori_sigma_px) || result.a_posteriori_sigma_px < 0) {
    finding("a_posteriori_sigma_px is not a finite value >= 0");
  }
}

// estimate_camera_covariances on `scene` (a BalScene or a BaScene with `num_cameras` cameras):
// a refusal (CovarianceRequestError, CovarianceError) is fine, a result must pass the checks.
template <typename Scene>
void estimate_and_check_covariances(const Scene& scene, int num_cameras, const BuildOptions& build,
                                    const CovarianceOptions& options,
                                    const ExpectedCovariances& expected) {
  CovarianceResult result;
  try {
    result = estimate_camera_covariances(scene, build, options);
  } catch (const CovarianceRequestError&) {
    return;
  } catch (const CovarianceError&) {
    return;
  }
  check_covariance_result(result, options, num_cameras, expected);
}

}  // namespace fuzz
}  // namespace se3ba
