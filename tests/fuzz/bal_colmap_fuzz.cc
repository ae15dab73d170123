// libFuzzer target: bal_tool convert's BAL → COLMAP → BAL path on arbitrary bytes as a BAL file.
// A file read_bal or validate_scene refuses is the reader targets' business. bal_to_colmap either
// refuses an observation too far out for an image size (InvalidValueError) or gives a model that
// validates, writes and reads back in both formats, and converts back with colmap_to_bal to the
// scene it came from: the same counts, focal lengths, distortion and points bit for bit, the same
// translations, the same rotations to rounding, and the observations image by image in the scene's
// order with u, v to rounding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "colmap_fuzz_common.h"
#include "fuzz_common.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/lie.h"
#include "se3ba/io/colmap.h"

namespace se3ba {
namespace fuzz {
namespace {

void check_back(const BalScene& scene, const ColmapModel& model, const BalScene& back) {
  if (back.cameras.size() != scene.cameras.size() || back.points.size() != scene.points.size() ||
      back.observations.size() != scene.observations.size()) {
    finding("colmap_to_bal(bal_to_colmap(scene)) has other counts");
  }
  for (std::size_t j = 0; j < scene.cameras.size(); ++j) {
    const BalCamera &a = scene.cameras[j], &b = back.cameras[j];
    const std::string name = "camera " + std::to_string(j);
    if (!same_bits(a.f, b.f) || !same_bits(a.k1, b.k1) || !same_bits(a.k2, b.k2)) {
      finding(name + ": intrinsics changed");
    }
    // F·(F·t) = t, but a product with F's zeros turns −0 into +0.
    if (a.t != b.t) finding(name + ": translation changed");
    // R → quaternion → R → log → exp: a few roundings of entries of magnitude ≤ 1.
    if ((so3_exp<double>(a.angle_axis) - so3_exp<double>(b.angle_axis)).cwiseAbs().maxCoeff() >
        1e-12) {
      finding(name + ": rotation changed");
    }
  }
  for (std::size_t i = 0; i < scene.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!same_bits(scene.points[i][k], back.points[i][k])) finding("a point moved");
    }
  }
  // colmap_to_bal lists the observations image by image, each image's in keypoint order, which
  // bal_to_colmap made the scene's order.
  std::vector<std::vector<const BalObservation*>> by_camera(scene.cameras.size());
  for (const BalObservation& o : scene.observations) by_camera[o.camera].push_back(&o);
  std::size_t next = 0;
  for (std::size_t j = 0; j < by_camera.size(); ++j) {
    const std::vector<double>& params = model.cameras[j].params;
    for (const BalObservation* o : by_camera[j]) {
      const BalObservation& b = back.observations[next++];
      if (b.camera != o->camera || b.point != o->point) finding("observations reordered");
      // u → u + cx → (u + cx) − cx: two roundings at the magnitude of |u| + cx.
      const double eps = std::numeric_limits<double>::epsilon();
      if (std::abs(b.uv.x() - o->uv.x()) > 2 * eps * (std::abs(o->uv.x()) + params[1]) ||
          std::abs(b.uv.y() - o->uv.y()) > 2 * eps * (std::abs(o->uv.y()) + params[2])) {
        finding("an observation moved by more than rounding");
      }
    }
  }
}

void convert_and_back(const std::uint8_t* data, std::size_t size) {
  BalScene scene;
  if (!read_valid_bal(data, size, "bal_colmap.txt", &scene)) return;
  ColmapModel model;
  try {
    model = bal_to_colmap(scene);
  } catch (const InvalidValueError& e) {
    if (std::string(e.what()).find("exceeds 2^52") == std::string::npos) {
      finding(std::string("bal_to_colmap refused a valid scene: ") + e.what());
    }
    return;
  }
  try {
    validate_colmap_model(model, "converted");
  } catch (const InputError& e) {
    finding(std::string("bal_to_colmap gave an invalid model: ") + e.what());
  }
  const std::string dir = scratch_dir("bal_colmap");
  for (const ColmapFormat format : {ColmapFormat::kBinary, ColmapFormat::kText}) {
    const std::string out = dir + (format == ColmapFormat::kBinary ? "/bin" : "/txt");
    try {
      write_colmap_model(out, model, format);
      const ColmapModel read = read_colmap_model(out, format);
      if (read.images.size() != model.images.size() ||
          read.points3D.size() != model.points3D.size()) {
        finding("the converted model reads back with other counts");
      }
    } catch (const InputError& e) {
      finding(std::string("the converted model does not write and read back: ") + e.what());
    }
  }
  BalScene back;
  try {
    back = colmap_to_bal(model);
  } catch (const InputError& e) {
    finding(std::string("colmap_to_bal refused bal_to_colmap's model: ") + e.what());
  }
  check_back(scene, model, back);
}

}  // namespace
}  // namespace fuzz
}  // namespace se3ba

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  se3ba::fuzz::convert_and_back(data, size);
  std::error_code ec;
  std::filesystem::remove_all(se3ba::fuzz::scratch_path("bal_colmap"), ec);
  return 0;
}
