#include "se3ba/problems/colmap_scene.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/quaternion.h"

namespace se3ba {

namespace {

// The image of a frame se3ba can solve (one camera datum, of the rig's reference sensor), as an
// index into model.images; −1 for a frame without images. Throws InvalidValueError for a frame
// that ties images through a rig, or (check_pose) whose image's pose is not the frame's.
int frame_image(const ColmapModel& model, const ColmapFrame& frame,
                const std::unordered_map<std::uint32_t, const ColmapRig*>& rigs, bool check_pose) {
  const std::string what =
      "frame " + std::to_string(frame.frame_id) + " (rig " + std::to_string(frame.rig_id) + ")";
  const auto found_rig = rigs.find(frame.rig_id);
  const ColmapRig* rig = found_rig == rigs.end() ? nullptr : found_rig->second;
  int cameras = 0;
  for (const ColmapFrameData& d : frame.data) cameras += d.sensor.type == kColmapSensorCamera;
  if (cameras > 1) {
    throw InvalidValueError(
        what + ": the frame holds " + std::to_string(cameras) +
        " images of a multi-camera rig: se3ba solves every image's pose on its own and cannot "
        "keep the rig's relative poses (solve the rig with COLMAP, or remove the rigs and frames "
        "files to solve its images independently)");
  }
  int found = -1;
  for (const ColmapFrameData& d : frame.data) {
    if (d.sensor.type != kColmapSensorCamera) continue;
    if (d.data_id <= std::numeric_limits<std::uint32_t>::max()) {
      found = model.image_index(static_cast<std::uint32_t>(d.data_id));
    }
    if (found < 0) {
      throw InvalidValueError(what + ": image " + std::to_string(d.data_id) + " does not exist");
    }
    const bool reference = rig != nullptr && !rig->sensors.empty() &&
                           rig->sensors[0].sensor.type == kColmapSensorCamera &&
                           rig->sensors[0].sensor.id == d.sensor.id;
    if (!reference) {
      throw InvalidValueError(
          what + ": image " + std::to_string(d.data_id) + " is taken by camera " +
          std::to_string(d.sensor.id) +
          ", not the rig's reference sensor: se3ba solves every image's pose on its own and does "
          "not refine a rig's sensor_from_rig poses (solve the rig with COLMAP, or remove the rigs "
          "and frames files to solve its images independently)");
    }
  }
  if (found >= 0 && check_pose) {
    const ColmapImage& image = model.images[static_cast<std::size_t>(found)];
    const Quat q_image = quat_normalize(Quat(image.qvec));
    Quat q_frame = quat_normalize(Quat(frame.rig_from_world.qvec));
    if (q_frame.dot(q_image) < 0) q_frame = -q_frame;
    const double dq = (q_frame - q_image).cwiseAbs().maxCoeff();
    const double dt = (frame.rig_from_world.tvec - image.tvec).cwiseAbs().maxCoeff();
    const double scale = 1.0 + image.tvec.cwiseAbs().maxCoeff();
    if (!(dq <= 1e-9) || !(dt <= 1e-9 * scale)) {
      char diff[96];
      std::snprintf(diff, sizeof(diff), "quaternions differ by %.3g, translations by %.3g", dq, dt);
      throw InvalidValueError(what + ": its rig_from_world is not image " +
                              std::to_string(image.image_id) + "'s pose (" + diff +
                              "); COLMAP takes an image's pose from its frame: make the two agree");
    }
  }
  return found;
}

std::unordered_map<std::uint32_t, const ColmapRig*> rigs_by_id(const ColmapModel& model) {
  std::unordered_map<std::uint32_t, const ColmapRig*> rigs;
  for (const ColmapRig& rig : model.rigs) rigs.emplace(rig.rig_id, &rig);
  return rigs;
}

}  // namespace

BaScene ba_scene_from_colmap(const ColmapModel& model) {
  if (model.has_rigs) {
    const auto rigs = rigs_by_id(model);
    for (const ColmapFrame& frame : model.frames) frame_image(model, frame, rigs, true);
  }
  BaScene scene;
  scene.intrinsics.resize(model.cameras.size());
  for (std::size_t k = 0; k < model.cameras.size(); ++k) {
    const ColmapCamera& camera = model.cameras[k];
    const std::optional<CameraModel> m = camera_model_from_colmap_id(camera.model_id);
    if (!m) {
      const ColmapCameraModelInfo* info = find_colmap_camera_model(camera.model_id);
      throw InvalidValueError(
          "camera " + std::to_string(camera.camera_id) + ": camera model " +
          (info != nullptr ? std::string(info->name) : "id " + std::to_string(camera.model_id)) +
          " is not supported; supported: " + supported_colmap_camera_models());
    }
    scene.intrinsics[k].model = *m;
    scene.intrinsics[k].params = camera.params;
  }
  scene.images.resize(model.images.size());
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    const ColmapImage& image = model.images[i];
    const int k = model.camera_index(image.camera_id);
    if (k < 0) {
      throw InvalidValueError("image " + std::to_string(image.image_id) + ": camera " +
                              std::to_string(image.camera_id) + " does not exist");
    }
    const Quat q = quat_normalize(Quat(image.qvec));
    scene.images[i].T_cam_world << quat_to_rotation(q), image.tvec;
    scene.images[i].intrinsics = k;
    for (const ColmapPoint2D& p : image.points2D) {
      if (!p.has_point3D()) continue;
      const std::int64_t j = model.point3D_index(p.point3D_id);
      if (j < 0) {
        throw InvalidValueError("image " + std::to_string(image.image_id) +
                                ": a keypoint claims 3D point " + std::to_string(p.point3D_id) +
                                ", which does not exist");
      }
      scene.observations.push_back({static_cast<int>(i), static_cast<int>(j), p.xy});
    }
  }
  scene.points.resize(model.points3D.size());
  for (std::size_t j = 0; j < model.points3D.size(); ++j) scene.points[j] = model.points3D[j].xyz;
  return scene;
}

void update_colmap_model(const BaProblem& problem, ColmapModel* model) {
  const BaScene solved = problem.to_ba_scene();
  for (std::size_t k = 0; k < model->cameras.size(); ++k) {
    model->cameras[k].params = solved.intrinsics[k].params;
  }
  for (std::size_t i = 0; i < model->images.size(); ++i) {
    const PoseQuat pose = to_quat(solved.images[i].T_cam_world);  // [t; qr qx qy qz], qr ≥ 0
    model->images[i].tvec = pose.head<3>();
    model->images[i].qvec = pose.tail<4>();
  }
  // A frame's pose is its image's (ba_scene_from_colmap allows no other frames).
  if (model->has_rigs) {
    const auto rigs = rigs_by_id(*model);
    for (ColmapFrame& frame : model->frames) {
      const int i = frame_image(*model, frame, rigs, false);
      if (i < 0) continue;
      frame.rig_from_world.qvec = model->images[static_cast<std::size_t>(i)].qvec;
      frame.rig_from_world.tvec = model->images[static_cast<std::size_t>(i)].tvec;
    }
  }
  // Mean |r| over each point's track (observations are per keypoint, in scene order).
  const std::vector<double> errors = problem.reprojection_errors_px();
  std::vector<double> sum(model->points3D.size(), 0.0);
  std::vector<int> count(model->points3D.size(), 0);
  for (std::size_t o = 0; o < solved.observations.size(); ++o) {
    const std::size_t j = static_cast<std::size_t>(solved.observations[o].point);
    sum[j] += errors[o];
    ++count[j];
  }
  for (std::size_t j = 0; j < model->points3D.size(); ++j) {
    model->points3D[j].xyz = solved.points[j];
    if (count[j] > 0) model->points3D[j].error = sum[j] / count[j];
  }
}

void set_colmap_gauge(const BaScene& scene, BuildOptions* options) {
  if (scene.num_images() >= 1) options->fixed_poses.push_back(0);
  if (scene.num_images() >= 2) options->fixed_translation_x_cameras.push_back(1);
}

std::vector<int> colmap_image_indices(const ColmapModel& model,
                                      const std::vector<std::string>& list) {
  std::vector<int> indices;
  for (const std::string& item : list) {
    int found = -1;
    std::uint32_t id = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), id);
    if (ec == std::errc() && end == item.data() + item.size()) found = model.image_index(id);
    if (found < 0) {
      for (std::size_t i = 0; i < model.images.size(); ++i) {
        if (model.images[i].name == item) {
          found = static_cast<int>(i);
          break;
        }
      }
    }
    if (found < 0) {
      throw InvalidValueError("'" + item + "' is neither the id nor the name of an image");
    }
    indices.push_back(found);
  }
  return indices;
}

}  // namespace se3ba
