// The in-memory BAL scene ("Bundle Adjustment in the Large", Agarwal et al. 2010).
//
// Cameras are stored as BAL stores them: world-to-camera, P = R(angle_axis)·X + t, and the
// BAL camera model of camera_models.h (q = −P/P_z, r = 1 + k1·|q|² + k2·|q|⁴, u = f·r·q).
#pragma once

#include <string>
#include <vector>

#include "se3ba/core/types.h"
#include "se3ba/io/errors.h"

namespace se3ba {

// One BAL camera: [angle-axis(3), t(3), f, k1, k2], world-to-camera.
struct BalCamera {
  Vec3 angle_axis = Vec3::Zero();
  Vec3 t = Vec3::Zero();
  double f = 1.0;
  double k1 = 0.0;
  double k2 = 0.0;
};

// One image measurement of point `point` in camera `camera`, in pixels (BAL's centred coords).
struct BalObservation {
  int camera = 0;
  int point = 0;
  Vec2 uv = Vec2::Zero();
};

struct BalScene {
  std::vector<BalCamera> cameras;
  std::vector<Vec3> points;
  std::vector<BalObservation> observations;

  int num_cameras() const { return static_cast<int>(cameras.size()); }
  int num_points() const { return static_cast<int>(points.size()); }
  int num_observations() const { return static_cast<int>(observations.size()); }
};

}  // namespace se3ba
