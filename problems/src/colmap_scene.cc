#include "se3ba/problems/colmap_scene.h"

#include <charconv>
#include <cmath>

#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/quaternion.h"

namespace se3ba {

BaScene ba_scene_from_colmap(const ColmapModel& model) {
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
