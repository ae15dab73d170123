// The scene a BaProblem is built from, whatever file it came from: images (camera poses), the
// intrinsics they use (one block per BAL camera; one per COLMAP camera, shared by its images),
// 3D points and observations.
#pragma once

#include <vector>

#include "se3ba/core/types.h"
#include "se3ba/io/scene.h"
#include "se3ba/problems/camera_models.h"

namespace se3ba {

// One intrinsics block: a camera model and its parameters (camera_models.h, in its order).
struct BaIntrinsics {
  CameraModel model = CameraModel::kBal;
  std::vector<double> params;
};

// One image: its world-to-camera transform, in the camera model's frame (+z forward for the
// pinhole and COLMAP models, −z for BAL), and the index of its intrinsics.
struct BaImage {
  PoseMat T_cam_world = PoseMat::Identity();
  int intrinsics = 0;
};

struct BaScene {
  std::vector<BaIntrinsics> intrinsics;
  std::vector<BaImage> images;
  std::vector<Vec3> points;
  // `camera` is the image index; uv in the camera model's pixel coordinates.
  std::vector<BalObservation> observations;

  int num_images() const { return static_cast<int>(images.size()); }
  int num_points() const { return static_cast<int>(points.size()); }
  int num_observations() const { return static_cast<int>(observations.size()); }
};

// F·T with F = diag(1, −1, −1): BAL camera frame ↔ pinhole camera frame (its own inverse).
PoseMat flip_bal_pinhole_frame(const PoseMat& T_cam_world);

// A BAL scene with the BAL model (kBal: [f, k1, k2], frames and observations as stored) or the
// pinhole model of Appendix A (kPinhole: the frame turned by F, [fx fy cx cy] = [f f 0 0],
// observations (u, −v)); one intrinsics block per camera. Throws InvalidValueError for another
// model.
//   With k1 = k2 = 0 the pinhole model gives u_pin = u_bal, v_pin = −v_bal, so r_pin =
//   diag(1, −1)·r_bal: the same |r| and the same cost. (No rotation makes v keep its sign: BAL's
//   x, y, −z is a reflection.)
BaScene ba_scene_from_bal(const BalScene& scene, CameraModel model);

// Back to BAL (world-to-camera angle-axis, f, k1, k2); kBal or kPinhole intrinsics, one block per
// image. Pinhole: f = (fx + fy)/2, k1 = k2 = 0, the principal point is dropped (BAL has none),
// the frame flip undone and observations (u, −v) back. Throws InvalidValueError otherwise.
BalScene ba_scene_to_bal(const BaScene& scene);

}  // namespace se3ba
