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

// Multi-camera rigs (COLMAP ≥ 3.12 rigs and frames): the images a rig's cameras take together
// (a frame) share the rig's pose. Image i is frame image_frame[i] seen by sensor
// image_sensor[i]: T_cam_world = T_cam_rig[image_sensor[i]]·T_rig_world[image_frame[i]], or the
// frame's pose itself for −1 (the rig's reference camera, whose pose in the rig is the identity).
// Empty (no frames) for images posed on their own.
struct BaRigs {
  std::vector<PoseMat> T_rig_world;  // one per frame
  std::vector<PoseMat> T_cam_rig;    // one per rig camera but the references
  std::vector<int> image_frame;      // one per image
  std::vector<int> image_sensor;     // one per image; −1: its rig's reference camera
  bool empty() const { return T_rig_world.empty(); }
};

struct BaScene {
  std::vector<BaIntrinsics> intrinsics;
  // With rigs, every image's T_cam_world is the composition BaRigs describes (the problem is
  // built from `rigs`; these are what the image poses are).
  std::vector<BaImage> images;
  std::vector<Vec3> points;
  // `camera` is the image index; uv in the camera model's pixel coordinates.
  std::vector<BalObservation> observations;
  BaRigs rigs;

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
