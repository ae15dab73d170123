// libFuzzer target: the COLMAP model → BaScene → BaProblem → model path that ba_solve runs, on an
// arbitrary text model (split from the input as colmap_fuzz_common.h describes). A model the
// reader accepts either gets InvalidValueError from ba_scene_from_colmap, its message naming the
// model's folder, or a scene that holds together: every image's intrinsics block exists, one
// observation per linked keypoint, set_colmap_gauge holds observed images only. The problem then
// builds, a two-iteration solve runs, and, unless the solve failed or left a focal length <= 0
// (ba_solve writes nothing then), update_colmap_model gives a model that validates and survives
// a text write and read. The input's size picks the parameterization, the convention and whether
// the principal point is held, so every cost family is reached; for one input in four it also
// runs the covariance estimate at the scene as read, checked as bal_covariance checks it.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "colmap_fuzz_common.h"
#include "covariance_fuzz_common.h"
#include "se3ba/core/errors.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/colmap_scene.h"
#include "solve_fuzz_common.h"

namespace se3ba {
namespace fuzz {
namespace {

void check_scene(const ColmapModel& model, const BaScene& scene) {
  if (scene.num_images() != static_cast<int>(model.images.size())) finding("image count");
  if (scene.num_points() != static_cast<int>(model.points3D.size())) finding("point count");
  if (scene.num_observations() != static_cast<int>(model.num_observations())) {
    finding("observation count");
  }
  for (const BaImage& image : scene.images) {
    if (image.intrinsics < 0 || image.intrinsics >= static_cast<int>(scene.intrinsics.size())) {
      finding("an image's intrinsics block is out of range");
    }
  }
}

BuildOptions build_options(std::size_t size, const BaScene& scene) {
  const Parameterization parameterizations[] = {Parameterization::kSE3Chart, Parameterization::kSE3,
                                                Parameterization::kQuat, Parameterization::kYPR};
  BuildOptions options;
  options.parameterization = parameterizations[size % 4];
  options.convention = (size / 4) % 2 == 0 ? Convention::kWorldToCamera : Convention::kCameraPose;
  options.fix_principal_point = (size / 8) % 2 == 0;  // COLMAP's default: held
  set_colmap_gauge(scene, &options);
  std::vector<char> observed(scene.images.size(), 0);
  for (const BalObservation& o : scene.observations) observed[o.camera] = 1;
  for (const int i : options.fixed_poses) {
    if (!observed[i]) finding("the gauge holds an image without observations");
  }
  for (const int i : options.fixed_translation_x_cameras) {
    if (!observed[i]) finding("the gauge holds the x of an image without observations");
  }
  return options;
}

// What ba_solve checks before writing: every supported camera's focal length > 0.
bool usable(const ColmapModel& solved) {
  try {
    check_colmap_camera_params(solved);
  } catch (const InvalidValueError&) {
    return false;
  }
  return true;
}

void solve_and_write_back(const std::uint8_t* data, std::size_t size) {
  const std::string work = scratch_dir("colmap_scene");
  const std::string in = work + "/in";
  std::filesystem::create_directory(in);
  put_model_files(in, ColmapFormat::kText, split_model_input(data, size));
  ColmapModel model;
  if (!read_model(in, ColmapFormat::kText, &model)) return;
  const ColmapOrigin origin{in, ColmapFormat::kText};
  BaScene scene;
  try {
    scene = ba_scene_from_colmap(model, &origin);
  } catch (const InvalidValueError& e) {
    if (std::strncmp(e.what(), in.c_str(), in.size()) != 0) {
      finding(std::string("ba_scene_from_colmap's message does not name the model: ") + e.what());
    }
    return;
  }
  check_scene(model, scene);
  const BuildOptions options = build_options(size, scene);
  // One input in four: the covariance estimate at the scene as read (the BaScene path: shared
  // intrinsics blocks, every camera model).
  if ((size / 16) % 4 == 0) {
    estimate_and_check_covariances(scene, scene.num_images(), options,
                                   covariance_options(size / 64));
  }
  BaProblem problem(scene, options);

  const ceres::Solver::Summary summary = short_solve(&problem);

  ColmapModel solved = model;
  update_colmap_model(problem, &solved);
  if (summary.termination_type == ceres::FAILURE || !usable(solved)) return;
  try {
    validate_colmap_model(solved, "solved");
  } catch (const InputError& e) {
    finding(std::string("update_colmap_model after a solve gave an invalid model: ") + e.what());
  }
  const std::string out = work + "/out";
  ColmapModel back;
  try {
    write_colmap_model(out, solved, ColmapFormat::kText);
    back = read_colmap_model(out, ColmapFormat::kText);
  } catch (const InputError& e) {
    finding(std::string("the solved model does not write and read back: ") + e.what());
  }
  if (back.images.size() != solved.images.size() ||
      back.points3D.size() != solved.points3D.size() ||
      back.cameras.size() != solved.cameras.size()) {
    finding("the solved model read back has other counts");
  }
}

}  // namespace
}  // namespace fuzz
}  // namespace se3ba

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  se3ba::fuzz::solve_and_write_back(data, size);
  std::error_code ec;
  std::filesystem::remove_all(se3ba::fuzz::scratch_path("colmap_scene"), ec);
  return 0;
}
