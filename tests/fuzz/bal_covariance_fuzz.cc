// libFuzzer target: ba_solve --covariance's estimate on arbitrary bytes as a BAL file: read_bal,
// validate_scene, then estimate_camera_covariances at the scene as read (any point of the
// problem will do; the input's size picks the parameterization, the convention, the update side,
// the gauge and whether the intrinsics are held). A file read_bal refuses is the reader targets'
// business. The estimate either refuses with CovarianceRequestError or CovarianceError, or gives
// what covariance.h promises: the requested cameras in order, at most max_cameras of them, the
// gauge camera held and zero, every matrix finite and symmetric, and no negative variance.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_common.h"
#include "se3ba/core/errors.h"
#include "se3ba/problems/covariance.h"

namespace se3ba {
namespace fuzz {
namespace {

BuildOptions build_options(std::size_t size) {
  const Parameterization parameterizations[] = {
      Parameterization::kSE3,          Parameterization::kSE3Quat,
      Parameterization::kSE3Decoupled, Parameterization::kSE3Chart,
      Parameterization::kQuat,         Parameterization::kQuatManifold,
      Parameterization::kYPR,          Parameterization::kAngleAxisAutodiff};
  BuildOptions options;
  options.parameterization = parameterizations[size % 8];
  options.convention = (size / 8) % 2 == 0 ? Convention::kWorldToCamera : Convention::kCameraPose;
  options.update = (size / 16) % 2 == 0 ? UpdateSide::kLeft : UpdateSide::kRight;
  options.fix_intrinsics = (size / 64) % 2 == 1;
  return options;
}

CovarianceOptions covariance_options(std::size_t size) {
  CovarianceOptions options;
  options.gauge =
      (size / 32) % 2 == 0 ? CovarianceGauge::kFixFirstCamera : CovarianceGauge::kNullSpace;
  options.max_cameras = 1 + static_cast<int>((size / 128) % 8);
  options.max_dense_parameters = 600;  // the dense SVD stays fast
  options.pixel_sigma = 0.5;
  return options;
}

// A variance below −tolerance, an asymmetric entry or a non-finite one.
void check_covariance(const Eigen::MatrixXd& cov, const std::string& what) {
  if (!cov.allFinite()) finding(what + " is not finite");
  const double scale = cov.cwiseAbs().maxCoeff();
  const double tolerance = 1e-9 * scale;
  if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > tolerance)
    finding(what + " is not symmetric");
  if (cov.diagonal().minCoeff() < -tolerance) finding(what + " has a negative variance");
}

void estimate_and_check(const std::string& path, std::size_t size) {
  BalScene scene;
  try {
    scene = read_bal(path);
    validate_scene(scene, path);
  } catch (const InputError&) {
    return;
  }
  const CovarianceOptions options = covariance_options(size);
  CovarianceResult result;
  try {
    result = estimate_camera_covariances(scene, build_options(size), options);
  } catch (const CovarianceRequestError&) {
    return;
  } catch (const CovarianceError&) {
    return;
  }
  if (result.num_cameras_total != scene.num_cameras()) finding("wrong num_cameras_total");
  if (static_cast<int>(result.cameras.size()) > options.max_cameras) {
    finding("more cameras than max_cameras");
  }
  if (result.num_cameras_requested != scene.num_cameras()) finding("wrong num_cameras_requested");
  for (std::size_t k = 0; k < result.cameras.size(); ++k) {
    const CameraCovariance& camera = result.cameras[k];
    const std::string name = "camera " + std::to_string(camera.camera);
    if (camera.camera < 0 || camera.camera >= scene.num_cameras() ||
        (k > 0 && camera.camera <= result.cameras[k - 1].camera)) {
      finding("cameras out of order or out of range");
    }
    const bool gauge_camera =
        options.gauge == CovarianceGauge::kFixFirstCamera && camera.camera == result.gauge.camera;
    if (camera.held_by_gauge != gauge_camera) finding(name + ": held_by_gauge is wrong");
    if (gauge_camera && !camera.se3_cov.isZero(0.0)) finding(name + ": held, but not zero");
    check_covariance(camera.tangent_cov, name + "'s tangent_cov");
    check_covariance(camera.se3_cov, name + "'s se3_cov");
    check_covariance(camera.ypr.cov, name + "'s YPR covariance");
    check_covariance(camera.quat.cov, name + "'s quaternion covariance");
  }
  if (!std::isfinite(result.a_posteriori_sigma_px) || result.a_posteriori_sigma_px < 0) {
    finding("a_posteriori_sigma_px is not a finite value >= 0");
  }
}

}  // namespace
}  // namespace fuzz
}  // namespace se3ba

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = se3ba::fuzz::scratch_path("bal_covariance.txt");
  se3ba::fuzz::write_bytes(path, data, size);
  se3ba::fuzz::estimate_and_check(path, size);
  std::remove(path.c_str());
  return 0;
}
