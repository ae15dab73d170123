// Summary statistics of a BAL scene: sizes, track lengths, initial reprojection error.
#pragma once

#include <string>

#include "se3ba/io/scene.h"

namespace se3ba {

struct SceneStats {
  int num_cameras = 0;
  int num_points = 0;
  int num_observations = 0;
  // Observations per camera (images: how many points each sees) and per point (track length).
  double min_obs_per_camera = 0, mean_obs_per_camera = 0, max_obs_per_camera = 0;
  double min_obs_per_point = 0, mean_obs_per_point = 0, max_obs_per_point = 0;
  // With the BAL model, r = project(camera, point) − uv per observation (2 pixels):
  double initial_rms_px = 0;  // sqrt(Σ|r|² / num_observations)  (0 without observations)
  double initial_cost = 0;    // ½·Σ|r|², Ceres' cost without a loss function
  int num_behind_camera = 0;  // observations whose point has P_z >= 0 (BAL cameras look down −z)
};

// Computes the statistics above. Throws FileFormatError (validate_scene) for a scene with
// indices out of range or non-finite values.
SceneStats compute_stats(const BalScene& scene);

// Human-readable multi-line summary of `stats`, one "name: value" per line.
std::string format_stats(const SceneStats& stats);

}  // namespace se3ba
