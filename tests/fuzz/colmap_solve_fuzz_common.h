// Shared by colmap_scene and colmap_rig_scene: the COLMAP model → BaScene → BaProblem → model path
// that ba_solve runs, on a text model already in a folder. A model the reader accepts either gets
// InvalidValueError from ba_scene_from_colmap, its message naming the model's folder, or a scene
// that holds together: every image's intrinsics block exists, one observation per linked
// keypoint, the rigs' frame and camera indices in range, set_colmap_gauge holds observed images
// only. The problem then builds, a two-iteration solve runs, and, unless the solve failed or left
// a focal length <= 0 (ba_solve writes nothing then), update_colmap_model gives a model that
// validates, loads again as a scene (with rigs: every image at its frame's pose through its rig
// camera), and survives a text write and read with the same counts.
#pragma once

#include <cstddef>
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

// What the input's size picks besides the parameterization, the convention and the principal
// point: whether the rig cameras' or the frames' poses are held, and how often the covariance
// estimate runs (1 in covariance_every inputs).
struct ColmapSolveChoices {
  bool fix_sensor_from_rig = false;
  bool fix_rig_from_world = false;
  int covariance_every = 4;
};

inline void check_colmap_scene(const ColmapModel& model, const BaScene& scene) {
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
  if (!model.has_rigs && !scene.rigs.empty()) finding("a model without rigs gave a scene with");
  if (scene.rigs.empty()) return;
  const BaRigs& rigs = scene.rigs;
  if (rigs.image_frame.size() != scene.images.size() ||
      rigs.image_sensor.size() != scene.images.size()) {
    finding("the rigs' image indices are not one per image");
  }
  const int num_frames = static_cast<int>(rigs.T_rig_world.size());
  const int num_sensors = static_cast<int>(rigs.T_cam_rig.size());
  for (std::size_t i = 0; i < scene.images.size(); ++i) {
    if (rigs.image_frame[i] < 0 || rigs.image_frame[i] >= num_frames || rigs.image_sensor[i] < -1 ||
        rigs.image_sensor[i] >= num_sensors) {
      finding("an image's frame or rig camera is out of range");
    }
  }
  if (num_sensors == 0 && num_frames == scene.num_images()) {
    finding("rigs kept where every frame holds one image of its reference camera");
  }
}

inline BuildOptions colmap_build_options(std::size_t size, const BaScene& scene,
                                         const ColmapSolveChoices& choices) {
  const Parameterization parameterizations[] = {Parameterization::kSE3Chart, Parameterization::kSE3,
                                                Parameterization::kQuat, Parameterization::kYPR};
  BuildOptions options;
  options.parameterization = parameterizations[size % 4];
  options.convention = (size / 4) % 2 == 0 ? Convention::kWorldToCamera : Convention::kCameraPose;
  options.fix_principal_point = (size / 8) % 2 == 0;  // COLMAP's default: held
  options.fix_sensor_from_rig = choices.fix_sensor_from_rig;
  options.fix_rig_from_world = choices.fix_rig_from_world;
  set_colmap_gauge(scene, &options);
  std::vector<char> observed(scene.images.size(), 0);
  for (const BalObservation& o : scene.observations) observed[o.camera] = 1;
  std::vector<char> frame_observed(scene.rigs.T_rig_world.size(), 0);
  for (std::size_t i = 0; i < scene.rigs.image_frame.size(); ++i) {
    if (observed[i]) frame_observed[scene.rigs.image_frame[i]] = 1;
  }
  // With rigs the gauge may hold an image without observations whose frame has some.
  const auto observed_pose = [&](int i) {
    return observed[i] || (!scene.rigs.empty() && frame_observed[scene.rigs.image_frame[i]]);
  };
  for (const int i : options.fixed_poses) {
    if (!observed_pose(i)) finding("the gauge holds an image without observations");
  }
  for (const int i : options.fixed_translation_x_cameras) {
    if (!observed_pose(i)) finding("the gauge holds the x of an image without observations");
  }
  if (options.fix_rig_from_world &&
      !(options.fixed_poses.empty() && options.fixed_translation_x_cameras.empty())) {
    finding("the gauge holds more than the held frames");
  }
  return options;
}

// Which images the covariance estimate reports as held (every pose block of the image constant;
// the gauge, fix_first_camera, holds the gauge image's own block, with rigs its frame's), and
// their tangent_cov's size: expected_tangent_size, twice for a rig camera's image ([frame; rig
// camera]).
inline ExpectedCovariances expected_covariances(const BaScene& scene, const BuildOptions& build,
                                                const CovarianceOptions& options) {
  ExpectedCovariances expected;
  std::vector<char>& held = expected.held;
  held.assign(scene.images.size(), 0);
  const int tangent = expected_tangent_size(build.parameterization);
  const bool rigs = !scene.rigs.empty();
  for (int i = 0; i < scene.num_images(); ++i) {
    expected.tangent_size.push_back(rigs && scene.rigs.image_sensor[i] >= 0 ? 2 * tangent
                                                                            : tangent);
  }
  int gauge = -1;
  if (options.gauge == CovarianceGauge::kFixFirstCamera) {
    try {
      gauge = choose_gauge_fixing(scene).camera;
    } catch (const CovarianceRequestError&) {
      return expected;
    }
  }
  for (int i = 0; i < scene.num_images(); ++i) {
    const bool frame_held =
        build.fix_rig_from_world ||
        (gauge >= 0 &&
         (rigs ? scene.rigs.image_frame[i] == scene.rigs.image_frame[gauge] : i == gauge));
    const bool sensor_held = !rigs || scene.rigs.image_sensor[i] < 0 || build.fix_sensor_from_rig;
    held[i] = frame_held && sensor_held;
  }
  return expected;
}

// What ba_solve checks before writing: every supported camera's focal length > 0.
inline bool usable_colmap_model(const ColmapModel& solved) {
  try {
    check_colmap_camera_params(solved);
  } catch (const InvalidValueError&) {
    return false;
  }
  return true;
}

// The whole path on the text model in `in` (a folder of `work`).
inline void solve_colmap_model(const std::string& work, const std::string& in, std::size_t size,
                               const ColmapSolveChoices& choices) {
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
  check_colmap_scene(model, scene);
  const BuildOptions options = colmap_build_options(size, scene, choices);
  // The covariance estimate at the scene as read (the BaScene path: shared intrinsics blocks,
  // every camera model, rigs).
  if ((size / 16) % choices.covariance_every == 0) {
    const CovarianceOptions covariance = covariance_options(size / 64);
    const ExpectedCovariances expected = expected_covariances(scene, options, covariance);
    estimate_and_check_covariances(scene, scene.num_images(), options, covariance, expected);
  }
  BaProblem problem(scene, options);

  const ceres::Solver::Summary summary = short_solve(&problem);

  ColmapModel solved = model;
  update_colmap_model(problem, &solved);
  if (summary.termination_type == ceres::FAILURE || !usable_colmap_model(solved)) return;
  try {
    validate_colmap_model(solved, "solved");
  } catch (const InputError& e) {
    finding(std::string("update_colmap_model after a solve gave an invalid model: ") + e.what());
  }
  try {
    ba_scene_from_colmap(solved);
  } catch (const InvalidValueError& e) {
    finding(std::string("the solved model does not load as a scene again: ") + e.what());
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
      back.cameras.size() != solved.cameras.size() || back.has_rigs != solved.has_rigs ||
      back.rigs.size() != solved.rigs.size() || back.frames.size() != solved.frames.size()) {
    finding("the solved model read back has other counts");
  }
}

}  // namespace fuzz
}  // namespace se3ba
