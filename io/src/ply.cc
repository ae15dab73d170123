// ASCII PLY export of camera centres and points.
#include "se3ba/io/ply.h"

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "se3ba/core/lie.h"
#include "se3ba/io/atomic_file.h"

namespace se3ba {
namespace {

void append_coordinate(std::string* line, double v) {
  char text[32];
  const auto result =
      std::to_chars(text, text + sizeof(text), v, std::chars_format::general, /*precision=*/9);
  line->append(text, result.ptr);
}

void append_vertex(std::string* out, const Vec3& p, const char* colour) {
  for (int i = 0; i < 3; ++i) {
    append_coordinate(out, p[i]);
    *out += ' ';
  }
  *out += colour;
  *out += '\n';
}

}  // namespace

Vec3 bal_camera_center(const BalCamera& camera) {
  // C = −Rᵀ·t with R = Exp(angle_axis) (9.4).
  return -(so3_exp(camera.angle_axis).transpose() * camera.t);
}

void write_ply(const std::string& path, const BalScene& scene) {
  std::vector<Vec3> centers;
  centers.reserve(scene.cameras.size());
  for (std::size_t i = 0; i < scene.cameras.size(); ++i) {
    centers.push_back(bal_camera_center(scene.cameras[i]));
    if (!centers.back().allFinite()) {
      throw FileFormatError(path + ": camera " + std::to_string(i) +
                            ": centre is not finite (NaN/Inf in angle-axis or t)");
    }
  }
  write_ply(path, centers, scene.points);
}

void write_ply(const std::string& path, const std::vector<Vec3>& camera_centers,
               const std::vector<Vec3>& points) {
  std::string text;
  text.reserve(64 * (camera_centers.size() + points.size()) + 256);
  text += "ply\nformat ascii 1.0\ncomment se3ba: camera centres (green) then points (white)\n";
  text += "element vertex " + std::to_string(camera_centers.size() + points.size()) + "\n";
  text +=
      "property float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (std::size_t i = 0; i < camera_centers.size(); ++i) {
    if (!camera_centers[i].allFinite()) {
      throw FileFormatError(path + ": camera " + std::to_string(i) + ": centre is not finite");
    }
    append_vertex(&text, camera_centers[i], "0 255 0");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw FileFormatError(path + ": point " + std::to_string(i) + ": not finite (NaN/Inf)");
    }
    append_vertex(&text, points[i], "255 255 255");
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  });
}

}  // namespace se3ba
