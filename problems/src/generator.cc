// Synthetic BAL scenes and Ceres-style perturbation.
#include "se3ba/problems/generator.h"

#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "se3ba/core/errors.h"
#include "se3ba/core/types.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/camera_models.h"

namespace se3ba {
namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void bad_option(const std::string& what) {
  throw InvalidValueError("generate_scene: " + what);
}

// R_cam_world of a camera at C looking along `view` (unit), image y-axis towards `up`:
// camera z = −view (BAL cameras look down −z), x = normalize(up × z), y = z × x.
Mat3 look_rotation(const Vec3& view, const Vec3& up) {
  const Vec3 z = -view.normalized();
  const Vec3 x = up.cross(z).normalized();
  const Vec3 y = z.cross(x);
  Mat3 R_world_cam;
  R_world_cam << x, y, z;
  return R_world_cam.transpose();
}

struct CameraPose {
  Mat3 R_cam_world;
  Vec3 center;
};

std::vector<CameraPose> make_cameras(const GeneratorOptions& o, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Vec3 up(0, 0, 1);
  const double s = o.scale;
  std::vector<CameraPose> cameras;
  cameras.reserve(static_cast<std::size_t>(o.num_cameras));
  if (o.layout == "ring") {
    for (int i = 0; i < o.num_cameras; ++i) {
      const double angle = 2.0 * kPi * i / o.num_cameras + 0.02 * unit(*rng);
      const Vec3 center(s * std::cos(angle), s * std::sin(angle), 0.1 * s * unit(*rng));
      const Vec3 target(0.02 * s * unit(*rng), 0.02 * s * unit(*rng), 0.02 * s * unit(*rng));
      cameras.push_back({look_rotation(target - center, up), center});
    }
  } else if (o.layout == "trajectory") {
    for (int i = 0; i < o.num_cameras; ++i) {
      const Vec3 center(0.1 * s * i, 0.05 * s * std::sin(0.7 * i), 0.02 * s * std::sin(0.45 * i));
      const double yaw = 0.05 * std::sin(0.4 * i) + 0.01 * unit(*rng);
      const Vec3 view(std::cos(yaw), std::sin(yaw), 0.01 * unit(*rng));
      cameras.push_back({look_rotation(view, up), center});
    }
  } else {  // nadir: optical axis (camera −z) along world −z, image x along world +y
    Mat3 R_world_cam;
    R_world_cam << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(o.num_cameras))));
    const int rows = (o.num_cameras + cols - 1) / cols;
    const double spacing = 0.3 * s;
    for (int i = 0; i < o.num_cameras; ++i) {
      const double x = spacing * (i % cols - 0.5 * (cols - 1)) + 0.02 * s * unit(*rng);
      const double y = spacing * (i / cols - 0.5 * (rows - 1)) + 0.02 * s * unit(*rng);
      cameras.push_back({R_world_cam.transpose(), Vec3(x, y, s * (1.0 + 0.02 * unit(*rng)))});
    }
  }
  return cameras;
}

// A candidate point for the layout (before the up-axis relabelling).
Vec3 sample_point(const GeneratorOptions& o, const std::vector<CameraPose>& cameras,
                  std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double s = o.scale;
  if (o.layout == "ring") {
    for (;;) {  // uniform in the ball of radius 0.3·s
      const Vec3 p(unit(*rng), unit(*rng), unit(*rng));
      if (p.squaredNorm() <= 1.0) return 0.3 * s * p;
    }
  }
  if (o.layout == "trajectory") {
    const double x_end = cameras.back().center.x() + 2.0 * s;
    std::uniform_real_distribution<double> along(cameras.front().center.x(), x_end);
    return Vec3(along(*rng), 0.6 * s * unit(*rng), 0.3 * s * unit(*rng));
  }
  Vec3 lo = cameras.front().center, hi = lo;
  for (const CameraPose& c : cameras) {
    lo = lo.cwiseMin(c.center);
    hi = hi.cwiseMax(c.center);
  }
  std::uniform_real_distribution<double> x(lo.x() - 0.5 * s, hi.x() + 0.5 * s);
  std::uniform_real_distribution<double> y(lo.y() - 0.5 * s, hi.y() + 0.5 * s);
  return Vec3(x(*rng), y(*rng), 0.05 * s * unit(*rng));
}

void validate(const GeneratorOptions& o) {
  if (o.layout != "ring" && o.layout != "trajectory" && o.layout != "nadir") {
    bad_option("unknown layout '" + o.layout + "', expected one of: ring, trajectory, nadir");
  }
  if (o.up_axis != "z" && o.up_axis != "x") {
    bad_option("unknown up_axis '" + o.up_axis + "', expected z or x");
  }
  if (o.num_cameras < 1) bad_option("num_cameras must be >= 1");
  if (o.num_points < 0) bad_option("num_points must be >= 0");
  if (!(std::isfinite(o.focal) && o.focal > 0)) bad_option("focal must be finite and > 0");
  if (!(std::isfinite(o.pixel_noise) && o.pixel_noise >= 0)) {
    bad_option("pixel_noise must be finite and >= 0");
  }
  if (!std::isfinite(o.k1) || !std::isfinite(o.k2)) bad_option("k1, k2 must be finite");
  if (!(std::isfinite(o.scale) && o.scale > 0)) bad_option("scale must be finite and > 0");
  if (!(std::isfinite(o.image_half_size) && o.image_half_size >= 0)) {
    bad_option("image_half_size must be finite and >= 0");
  }
  if (!(std::isfinite(o.max_depth) && o.max_depth >= 0)) {
    bad_option("max_depth must be finite and >= 0");
  }
  if (!(o.min_track >= 1 && std::ceil(o.min_track) <= o.num_cameras)) {
    bad_option("min_track must be in [1, num_cameras]");
  }
  if (o.max_attempts_per_point < 1) bad_option("max_attempts_per_point must be >= 1");
}

BalCamera to_bal_camera(const CameraPose& pose, const GeneratorOptions& o) {
  BalCamera camera;
  ceres::RotationMatrixToAngleAxis(pose.R_cam_world.data(), camera.angle_axis.data());
  camera.t = -pose.R_cam_world * pose.center;
  camera.f = o.focal;
  camera.k1 = o.k1;
  camera.k2 = o.k2;
  return camera;
}

}  // namespace

double max_visible_image_radius(double focal, double image_half_size, double k1, double k2) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // fold(s) = 1 + 3·k1·s + 5·k2·s², s = r²: (r·d(r))' = fold(r²), d(r) = 1 + k1·r² + k2·r⁴.
  double s_fold = kInf;  // the first positive root of fold, beyond which fold < 0
  if (k2 == 0) {
    if (k1 < 0) s_fold = -1.0 / (3.0 * k1);
  } else {
    const double disc = 9.0 * k1 * k1 - 20.0 * k2;
    if (disc >= 0) {
      const double q = std::sqrt(disc);
      const double a = (-3.0 * k1 - q) / (10.0 * k2), b = (-3.0 * k1 + q) / (10.0 * k2);
      const double first = std::min(a, b) > 0 ? std::min(a, b) : std::max(a, b);
      if (first > 0) {
        if (k2 > 0) return kInf;  // fold > 0 again beyond its roots: no bound
        s_fold = first;           // k2 < 0: one positive root, fold < 0 beyond it
      }
    }
  }
  // On [0, √s_fold) r·d(r) increases from 0; a visible point has r·d(r) <= √2·h/f (the image
  // corner). Bisect for where it reaches that, keeping the upper end of the bracket.
  const double target = std::sqrt(2.0) * image_half_size / focal;
  auto g = [&](double r) { return r * (1.0 + k1 * r * r + k2 * r * r * r * r); };
  double hi = std::isfinite(s_fold) ? std::sqrt(s_fold) : 1.0;
  if (std::isfinite(s_fold)) {
    if (g(hi) <= target) return hi * (1 + 1e-9);
  } else {
    while (g(hi) < target) hi *= 2.0;
  }
  double lo = 0.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < target ? lo : hi) = mid;
  }
  return hi * (1 + 1e-9);
}

BalScene generate_scene(const GeneratorOptions& options) {
  validate(options);
  std::mt19937 rng(options.seed);
  std::vector<CameraPose> poses = make_cameras(options, &rng);
  Mat3 W = Mat3::Identity();  // layout frame → world frame
  if (options.up_axis == "x") W << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  BalScene scene;
  for (CameraPose& pose : poses) {
    pose.R_cam_world = pose.R_cam_world * W.transpose();
    pose.center = W * pose.center;
    scene.cameras.push_back(to_bal_camera(pose, options));
  }

  const double half = options.image_half_size > 0 ? options.image_half_size : 0.8 * options.focal;
  const double min_depth = 0.05 * options.scale;
  const double max_depth = options.max_depth > 0 ? options.max_depth : 3.0 * options.scale;
  const std::size_t min_track = static_cast<std::size_t>(std::ceil(options.min_track));
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<std::pair<int, Vec2>> seen;
  const long long max_attempts =
      static_cast<long long>(options.max_attempts_per_point) * std::max(options.num_points, 1);
  long long attempts = 0;
  // A camera sees p only at a depth in [min_depth, max_depth] and an image radius |(x, y)/z| <=
  // tau. Cameras that a cheap projection (the pose's rotation matrix, not the stored angle-axis)
  // puts clearly outside are skipped; the margin is far above the two projections' rounding
  // difference, so the scene is the same as with every camera projected exactly.
  const double tau = max_visible_image_radius(options.focal, half, options.k1, options.k2);
  while (scene.num_points() < options.num_points) {
    if (++attempts > max_attempts) {
      bad_option("placed only " + std::to_string(scene.num_points()) + " of " +
                 std::to_string(options.num_points) + " points seen by >= " +
                 std::to_string(min_track) + " cameras in " + std::to_string(max_attempts) +
                 " attempts; use more cameras, a larger image or a smaller min_track");
    }
    const Vec3 p_world = W * sample_point(options, poses, &rng);
    seen.clear();
    const double p_world_norm = p_world.norm();
    for (int j = 0; j < scene.num_cameras(); ++j) {
      const CameraPose& pose = poses[static_cast<std::size_t>(j)];
      const Vec3 p_approx = pose.R_cam_world * (p_world - pose.center);
      const double depth = -p_approx.z();  // BAL cameras look down −z
      const double margin = 1e-9 * (p_world_norm + pose.center.norm() + max_depth);
      if (depth < min_depth - margin || depth > max_depth + margin ||
          p_approx.head<2>().norm() - margin > tau * (depth + margin) * (1 + 1e-9)) {
        continue;
      }
      const BalCamera& c = scene.cameras[static_cast<std::size_t>(j)];
      const double extrinsics[6] = {c.angle_axis[0], c.angle_axis[1], c.angle_axis[2],
                                    c.t[0],          c.t[1],          c.t[2]};
      const double intrinsics[3] = {c.f, c.k1, c.k2};
      const Vec3 p_cam = bal_world_to_camera<double>(extrinsics, p_world);
      if (-p_cam.z() < min_depth || -p_cam.z() > max_depth) continue;
      const double r2 = p_cam.head<2>().squaredNorm() / (p_cam.z() * p_cam.z());
      // d/dr [r·(1 + k1 r² + k2 r⁴)] > 0: beyond that the distortion folds the image over.
      if (1.0 + 3.0 * c.k1 * r2 + 5.0 * c.k2 * r2 * r2 <= 0.0) continue;
      const Vec2 uv = bal_project_camera_point<double>(p_cam, intrinsics);
      if (std::abs(uv.x()) > half || std::abs(uv.y()) > half) continue;
      seen.emplace_back(j, uv);
    }
    if (seen.size() < min_track) continue;
    const int point = scene.num_points();
    scene.points.push_back(p_world);
    for (const auto& [camera, uv] : seen) {
      BalObservation o;
      o.camera = camera;
      o.point = point;
      o.uv = uv;
      if (options.pixel_noise > 0) {
        o.uv.x() += options.pixel_noise * noise(rng);
        o.uv.y() += options.pixel_noise * noise(rng);
      }
      scene.observations.push_back(o);
    }
  }
  return scene;
}

void perturb_scene(BalScene* scene, const PerturbOptions& options) {
  for (const double sigma :
       {options.rotation_sigma, options.translation_sigma, options.point_sigma}) {
    if (!(std::isfinite(sigma) && sigma >= 0)) {
      throw InvalidValueError("perturb_scene: sigmas must be finite and >= 0, got " +
                              std::to_string(sigma));
    }
  }
  if (scene == nullptr) throw InvalidValueError("perturb_scene: scene is null");
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto draw = [&](double sigma) {
    const double x = normal(rng), y = normal(rng), z = normal(rng);
    return Vec3(sigma * x, sigma * y, sigma * z);
  };
  if (options.point_sigma > 0) {
    for (Vec3& p : scene->points) p += draw(options.point_sigma);
  }
  if (options.rotation_sigma == 0 && options.translation_sigma == 0) return;
  const double rotation_sigma_rad = options.rotation_sigma * kPi / 180.0;
  for (BalCamera& camera : scene->cameras) {
    Vec3 center = bal_camera_center(camera);
    if (rotation_sigma_rad > 0) {
      const Vec3 delta = draw(rotation_sigma_rad);
      double q_delta[4], q_camera[4], q_new[4];
      ceres::AngleAxisToQuaternion(delta.data(), q_delta);
      ceres::AngleAxisToQuaternion(camera.angle_axis.data(), q_camera);
      ceres::QuaternionProduct(q_delta, q_camera, q_new);  // Exp(δ)·R
      ceres::QuaternionToAngleAxis(q_new, camera.angle_axis.data());
    }
    if (options.translation_sigma > 0) center += draw(options.translation_sigma);
    Vec3 rotated;
    ceres::AngleAxisRotatePoint(camera.angle_axis.data(), center.data(), rotated.data());
    camera.t = -rotated;  // t = −R·C
  }
}

}  // namespace se3ba
