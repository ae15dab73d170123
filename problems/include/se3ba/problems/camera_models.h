// Camera models: the BAL model (f, k1, k2; camera looks down −z) and the pinhole model of
// [Blanco10, Appendix A] (fx, fy, cx, cy; camera looks down +z). Forward functions are templated
// so Ceres Jets flow through them (the autodiff baseline and the autodiff oracles use them).
#pragma once

#include <ceres/rotation.h>

#include "se3ba/core/types.h"

namespace se3ba {

enum class CameraModel { kBal, kPinhole };

// BAL projection of a point already in the camera frame:
//   q = −P/P_z,  r = 1 + k1·|q|² + k2·|q|⁴,  uv = f·r·q.   [Agarwal10, BAL format]
// intrinsics = [f, k1, k2]. Precondition: P_z != 0 (points behind the camera have P_z > 0).
template <typename T>
Eigen::Matrix<T, 2, 1> bal_project_camera_point(const Vec3T<T>& p_cam, const T* intrinsics) {
  const T qx = -p_cam.x() / p_cam.z();
  const T qy = -p_cam.y() / p_cam.z();
  const T r2 = qx * qx + qy * qy;
  const T distortion = T(1.0) + r2 * (intrinsics[1] + intrinsics[2] * r2);
  const T scale = intrinsics[0] * distortion;
  return Eigen::Matrix<T, 2, 1>(scale * qx, scale * qy);
}

// BAL world-to-camera transform P = R(angle_axis)·X + t, with camera = [aa(3), t(3)].
template <typename T>
Vec3T<T> bal_world_to_camera(const T* camera, const Vec3T<T>& p_world) {
  Vec3T<T> p_cam;
  ceres::AngleAxisRotatePoint(camera, p_world.data(), p_cam.data());
  return p_cam + Eigen::Map<const Vec3T<T>>(camera + 3);
}

}  // namespace se3ba
