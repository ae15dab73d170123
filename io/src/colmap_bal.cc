// BAL ↔ COLMAP conversion (conventions in colmap.h): the camera frame is turned by
// F = diag(1, −1, −1) and image y is negated; BAL cameras become RADIAL cameras.
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "se3ba/core/lie.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/colmap.h"

namespace se3ba {
namespace {

constexpr std::uint8_t kGrey = 128;
constexpr double kMaxHalfSize = 4503599627370496.0;  // 2^52: u + cx stays exact to < 1 px

// F = diag(1, −1, −1): BAL's camera frame (looking down −z, y up) to COLMAP's (+z, y down).
Mat3 flip_yz() { return Vec3(1.0, -1.0, -1.0).asDiagonal(); }

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

std::string image_name(int j) {
  char text[32];
  std::snprintf(text, sizeof(text), "image_%06d.jpg", j + 1);
  return text;
}

// Smallest integer size ≥ 1 of an image centred on the principal point holding |coord| ≤ half.
std::uint64_t centred_size(double half, int camera, const char* axis) {
  if (half > kMaxHalfSize) {
    throw InvalidValueError("bal_to_colmap: camera " + std::to_string(camera) + ": |" + axis +
                            "| of an observation exceeds 2^52 pixels, too large for an image size");
  }
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(2.0 * half)));
}

}  // namespace

ColmapModel bal_to_colmap(const BalScene& scene) {
  validate_scene(scene, "bal_to_colmap: BAL scene");
  const Mat3 F = flip_yz();
  std::vector<double> max_u(scene.cameras.size(), 0.0), max_v(scene.cameras.size(), 0.0);
  for (const BalObservation& o : scene.observations) {
    const std::size_t j = static_cast<std::size_t>(o.camera);
    max_u[j] = std::max(max_u[j], std::abs(o.uv.x()));
    max_v[j] = std::max(max_v[j], std::abs(o.uv.y()));
  }

  ColmapModel model;
  model.cameras.resize(scene.cameras.size());
  model.images.resize(scene.cameras.size());
  for (std::size_t j = 0; j < scene.cameras.size(); ++j) {
    const BalCamera& b = scene.cameras[j];
    const int jj = static_cast<int>(j);
    ColmapCamera& c = model.cameras[j];
    c.camera_id = static_cast<std::uint32_t>(j + 1);
    c.model_id = find_colmap_camera_model("RADIAL")->id;
    c.width = centred_size(max_u[j], jj, "u");
    c.height = centred_size(max_v[j], jj, "v");
    c.params = {b.f, 0.5 * static_cast<double>(c.width), 0.5 * static_cast<double>(c.height), b.k1,
                b.k2};
    ColmapImage& im = model.images[j];
    im.image_id = c.camera_id;
    im.camera_id = c.camera_id;
    im.name = image_name(jj);
    im.qvec = rotation_to_quat<double>(F * so3_exp<double>(b.angle_axis));
    im.tvec = F * b.t;
  }
  model.points3D.resize(scene.points.size());
  for (std::size_t i = 0; i < scene.points.size(); ++i) {
    ColmapPoint3D& p = model.points3D[i];
    p.point3D_id = i + 1;
    p.xyz = scene.points[i];
    p.rgb = {kGrey, kGrey, kGrey};
    p.error = 0.0;
  }
  for (const BalObservation& o : scene.observations) {
    ColmapImage& im = model.images[static_cast<std::size_t>(o.camera)];
    const ColmapCamera& c = model.cameras[static_cast<std::size_t>(o.camera)];
    ColmapPoint3D& p = model.points3D[static_cast<std::size_t>(o.point)];
    ColmapPoint2D kp;
    kp.xy = Vec2(o.uv.x() + c.params[1], -o.uv.y() + c.params[2]);
    kp.point3D_id = p.point3D_id;
    p.track.push_back({im.image_id, static_cast<std::uint32_t>(im.points2D.size())});
    im.points2D.push_back(kp);
  }
  model.build_index();
  return model;
}

BalScene colmap_to_bal(const ColmapModel& model) {
  validate_colmap_model(model, "colmap_to_bal: COLMAP model");
  if (model.images.size() > static_cast<std::size_t>(INT_MAX) ||
      model.points3D.size() > static_cast<std::size_t>(INT_MAX) ||
      model.num_observations() > static_cast<std::size_t>(INT_MAX)) {
    throw InvalidValueError(
        "colmap_to_bal: the model has more than 2^31-1 images, points or "
        "observations, more than a BAL scene holds");
  }
  std::unordered_map<std::uint32_t, std::size_t> camera_index;
  for (std::size_t i = 0; i < model.cameras.size(); ++i) {
    camera_index.emplace(model.cameras[i].camera_id, i);
  }
  std::unordered_map<std::uint64_t, int> point_index;
  for (std::size_t i = 0; i < model.points3D.size(); ++i) {
    point_index.emplace(model.points3D[i].point3D_id, static_cast<int>(i));
  }
  const Mat3 F = flip_yz();
  BalScene scene;
  scene.cameras.resize(model.images.size());
  scene.points.resize(model.points3D.size());
  for (std::size_t i = 0; i < model.points3D.size(); ++i) scene.points[i] = model.points3D[i].xyz;
  scene.observations.reserve(model.num_observations());
  for (std::size_t j = 0; j < model.images.size(); ++j) {
    const ColmapImage& im = model.images[j];
    const ColmapCamera& c = model.cameras[camera_index.at(im.camera_id)];
    const ColmapCameraModelInfo* info = find_colmap_camera_model(c.model_id);
    const std::string who = "colmap_to_bal: camera " + std::to_string(c.camera_id) + " (model " +
                            info->name + ", used by image " + std::to_string(im.image_id) + " '" +
                            im.name + "')";
    const std::vector<double>& q = c.params;
    BalCamera& b = scene.cameras[j];
    // Parameter order of COLMAP's camera_models.h: f (or fx, fy), cx, cy, then distortion.
    const std::string model_name = info->name;
    const bool pinhole = model_name == "PINHOLE";
    if (model_name != "SIMPLE_PINHOLE" && !pinhole && model_name != "SIMPLE_RADIAL" &&
        model_name != "RADIAL") {
      throw InvalidValueError(who +
                              ": cannot be expressed in BAL, expected SIMPLE_PINHOLE, PINHOLE with "
                              "fx == fy, SIMPLE_RADIAL or RADIAL");
    }
    if (pinhole && q[0] != q[1]) {
      throw InvalidValueError(who + ": fx = " + number(q[0]) + " differs from fy = " +
                              number(q[1]) + ", but BAL has a single focal length");
    }
    const std::size_t c0 = pinhole ? 2 : 1;  // index of cx
    b.f = q[0];
    const double cx = q[c0];
    const double cy = q[c0 + 1];
    b.k1 = model_name == "SIMPLE_RADIAL" || model_name == "RADIAL" ? q[3] : 0.0;
    b.k2 = model_name == "RADIAL" ? q[4] : 0.0;
    if (b.f == 0.0) throw InvalidValueError(who + ": focal length 0, expected non-zero");
    const Mat3 R_bal = F * quat_to_rotation<double>(quat_normalize<double>(im.qvec));
    b.angle_axis = so3_log<double>(R_bal);
    b.t = F * im.tvec;
    for (const ColmapPoint2D& kp : im.points2D) {
      if (!kp.has_point3D()) continue;
      BalObservation o;
      o.camera = static_cast<int>(j);
      o.point = point_index.at(kp.point3D_id);
      o.uv = Vec2(kp.xy.x() - cx, cy - kp.xy.y());
      scene.observations.push_back(o);
    }
  }
  return scene;
}

}  // namespace se3ba
