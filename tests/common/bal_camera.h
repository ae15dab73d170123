// Camera helpers shared by the problems tests.
#pragma once

#include <ceres/rotation.h>

#include "se3ba/core/types.h"
#include "se3ba/io/scene.h"
#include "se3ba/problems/camera_models.h"

namespace se3ba::testing {

// T_cam_world = [R(angle_axis) | t] of a BAL camera, R by ceres/rotation.h.
inline PoseMat bal_world_to_camera_matrix(const BalCamera& c) {
  Mat3 R;
  ceres::AngleAxisToRotationMatrix(c.angle_axis.data(), R.data());
  PoseMat T;
  T << R, c.t;
  return T;
}

// The autodiff oracles' residual of a camera-frame point: the BAL projection (camera_models.h,
// k = [f, k1, k2]) or the pinhole of [Blanco10, Appendix A] written out (k = [fx, fy, cx, cy]),
// minus the observation.
template <typename T>
void camera_model_residual(CameraModel model, const Vec3T<T>& p_cam, const T* k,
                           const Vec2& observed, T* residuals) {
  Eigen::Matrix<T, 2, 1> uv;
  if (model == CameraModel::kBal) {
    uv = bal_project_camera_point(p_cam, k);
  } else {
    uv << k[2] + k[0] * p_cam.x() / p_cam.z(), k[3] + k[1] * p_cam.y() / p_cam.z();
  }
  residuals[0] = uv[0] - T(observed[0]);
  residuals[1] = uv[1] - T(observed[1]);
}

}  // namespace se3ba::testing
