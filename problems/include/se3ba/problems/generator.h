// Synthetic BAL scenes (ring, forward trajectory, nadir survey) and Ceres-style perturbation.
//
// Cameras are stored as BAL stores them: world-to-camera angle-axis + t, P = R·X + t, looking
// down their −z axis (q = −P/P_z). Everything is drawn from std::mt19937(seed): the same options
// give the same scene, bit for bit, with the same standard library.
#pragma once

#include <cstdint>
#include <string>

#include "se3ba/io/scene.h"

namespace se3ba {

struct GeneratorOptions {
  // "ring":       cameras on a circle of radius `scale` around the origin, looking at it;
  //               points in a ball of radius 0.3·scale.
  // "trajectory": cameras moving forward along world +x (step 0.1·scale) with a slight
  //               sideways/vertical wobble, looking ahead; points in a corridor in front.
  // "nadir":      cameras on a grid at height `scale` looking straight down (optical axis along
  //               world −z, camera +z axis = world +z), ground points at z ≈ 0.
  std::string layout = "ring";
  int num_cameras = 10;
  int num_points = 500;
  double pixel_noise = 0.5;  // σ of the Gaussian noise added to u and v, pixels
  double focal = 500;        // BAL f, pixels
  double k1 = 0, k2 = 0;     // BAL radial distortion
  double min_track = 2;      // each point is observed by at least ceil(min_track) cameras
  uint32_t seed = 1;
  // A projection is observed only if it lies in front of the camera at a depth in
  // [0.05·scale, max_depth] (0 means 3·scale), inside |u|, |v| <= image_half_size pixels (0 means
  // 0.8·focal), and where the distortion is monotonic.
  double image_half_size = 0;
  double max_depth = 0;
  double scale = 10;  // scene size (ring radius, nadir height), world units
  // The world axis that is "up" in the layouts above: "z", or "x" (the scene is relabelled by the
  // cyclic permutation (x, y, z) → (y, z, x)). With "x", nadir cameras have pitch −90° in the
  // YPR convention (2.18) of both R_cam_world and R_world_cam: the YPR gimbal-lock case.
  std::string up_axis = "z";
  int max_attempts_per_point = 1000;  // rejection sampling budget (throws when exhausted)
};

// Generates a scene as described by `options`: every point is seen by >= min_track cameras,
// observations are the BAL projections plus N(0, pixel_noise²) noise, ordered point by point.
// Throws InvalidValueError for bad options or when the points cannot be placed.
BalScene generate_scene(const GeneratorOptions& options);

// The largest normalized image radius r = |(x, y)/z| at which generate_scene can observe a point
// of a camera with focal length f, BAL distortion k1, k2 and image half size h: inside the image
// r·d(r) <= √2·h/f, d(r) = 1 + k1·r² + k2·r⁴, and where the distortion does not fold
// (1 + 3·k1·r² + 5·k2·r⁴ > 0) r·d(r) increases with r. Rounded up; infinity when k2 > 0 and the
// distortion unfolds again beyond a fold.
double max_visible_image_radius(double focal, double image_half_size, double k1, double k2);

struct PerturbOptions {
  double rotation_sigma = 0;     // degrees: R ← Exp(δ)·R, δ ~ N(0, σ²·I₃) (camera frame)
  double translation_sigma = 0;  // world units: camera centre C ← C + N(0, σ²·I₃)
  double point_sigma = 0;        // world units: X ← X + N(0, σ²·I₃)
  uint32_t seed = 1;
};

// Perturbs cameras and points as Ceres' examples/bal_problem.cc Perturb does: points first, then
// per camera the rotation (keeping the centre fixed) and the centre; t = −R·C is recomputed and
// intrinsics and observations are untouched. A zero sigma leaves its part bit-identical.
// Ceres adds its (radian) rotation noise to the angle-axis vector; here it is a small random
// rotation with σ in degrees. Noise on C equals Ceres' noise on t in distribution (t = −R·C).
// Throws InvalidValueError for a negative or non-finite sigma.
void perturb_scene(BalScene* scene, const PerturbOptions& options);

}  // namespace se3ba
