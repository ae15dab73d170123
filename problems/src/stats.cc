// Summary statistics of a BAL scene.
#include "se3ba/problems/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "se3ba/io/bal_io.h"
#include "se3ba/problems/camera_models.h"

namespace se3ba {
namespace {

// min/mean/max of counts (all 0 when empty).
void summarize(const std::vector<int>& counts, double* min, double* mean, double* max) {
  if (counts.empty()) {
    *min = *mean = *max = 0;
    return;
  }
  long long sum = 0;
  for (const int c : counts) sum += c;
  *min = *std::min_element(counts.begin(), counts.end());
  *max = *std::max_element(counts.begin(), counts.end());
  *mean = static_cast<double>(sum) / static_cast<double>(counts.size());
}

}  // namespace

SceneStats compute_stats(const BalScene& scene) {
  validate_scene(scene, "compute_stats");
  SceneStats stats;
  stats.num_cameras = scene.num_cameras();
  stats.num_points = scene.num_points();
  stats.num_observations = scene.num_observations();
  std::vector<int> per_camera(scene.cameras.size(), 0);
  std::vector<int> per_point(scene.points.size(), 0);
  double sum_sq = 0.0;
  for (const BalObservation& o : scene.observations) {
    ++per_camera[static_cast<std::size_t>(o.camera)];
    ++per_point[static_cast<std::size_t>(o.point)];
    const BalCamera& c = scene.cameras[static_cast<std::size_t>(o.camera)];
    const double extrinsics[6] = {c.angle_axis[0], c.angle_axis[1], c.angle_axis[2],
                                  c.t[0],          c.t[1],          c.t[2]};
    const double intrinsics[3] = {c.f, c.k1, c.k2};
    const Vec3 p_cam =
        bal_world_to_camera<double>(extrinsics, scene.points[static_cast<std::size_t>(o.point)]);
    if (p_cam.z() >= 0.0) ++stats.num_behind_camera;
    const Vec2 r = bal_project_camera_point<double>(p_cam, intrinsics) - o.uv;
    sum_sq += r.squaredNorm();
  }
  summarize(per_camera, &stats.min_obs_per_camera, &stats.mean_obs_per_camera,
            &stats.max_obs_per_camera);
  summarize(per_point, &stats.min_obs_per_point, &stats.mean_obs_per_point,
            &stats.max_obs_per_point);
  stats.initial_cost = 0.5 * sum_sq;
  stats.initial_rms_px =
      stats.num_observations > 0 ? std::sqrt(sum_sq / stats.num_observations) : 0.0;
  return stats;
}

std::string format_stats(const SceneStats& s) {
  char text[1024];
  std::snprintf(text, sizeof(text),
                "cameras: %d\n"
                "points: %d\n"
                "observations: %d\n"
                "observations per camera: min %g, mean %.2f, max %g\n"
                "observations per point: min %g, mean %.2f, max %g\n"
                "observations behind their camera: %d\n"
                "initial RMS reprojection error: %.6g px\n"
                "initial cost (1/2 sum |r|^2): %.6g\n",
                s.num_cameras, s.num_points, s.num_observations, s.min_obs_per_camera,
                s.mean_obs_per_camera, s.max_obs_per_camera, s.min_obs_per_point,
                s.mean_obs_per_point, s.max_obs_per_point, s.num_behind_camera, s.initial_rms_px,
                s.initial_cost);
  return text;
}

}  // namespace se3ba
