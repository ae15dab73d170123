// BAL camera helpers shared by the problems tests.
#pragma once

#include <ceres/rotation.h>

#include "se3ba/core/types.h"
#include "se3ba/problems/scene.h"

namespace se3ba::testing {

// T_cam_world = [R(angle_axis) | t] of a BAL camera, R by ceres/rotation.h.
inline PoseMat bal_world_to_camera_matrix(const BalCamera& c) {
  Mat3 R;
  ceres::AngleAxisToRotationMatrix(c.angle_axis.data(), R.data());
  PoseMat T;
  T << R, c.t;
  return T;
}

}  // namespace se3ba::testing
