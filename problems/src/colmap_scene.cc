#include "se3ba/problems/colmap_scene.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <unordered_map>
#include <utility>
#include <vector>

#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/problems/camera_models.h"

namespace se3ba {

namespace {

// The largest coordinate difference of two poses' unit quaternions (sign-aligned) and of their
// translations; true when within 1e-9 (the translations relative to 1 + |t|∞).
bool same_pose(const Quat& q_a, const Vec3& t_a, const Quat& q_b, const Vec3& t_b,
               std::string* differences) {
  const Quat q_b_aligned = q_a.dot(q_b) < 0 ? Quat(-q_b) : q_b;
  const double dq = (q_b_aligned - q_a).cwiseAbs().maxCoeff();
  const double dt = (t_b - t_a).cwiseAbs().maxCoeff();
  char diff[96];
  std::snprintf(diff, sizeof(diff), "quaternions differ by %.3g, translations by %.3g", dq, dt);
  *differences = diff;
  return dq <= 1e-9 && dt <= 1e-9 * (1.0 + t_a.cwiseAbs().maxCoeff());
}

PoseMat pose_matrix(const Vec4& qvec, const Vec3& tvec) {
  PoseMat T;
  T << quat_to_rotation(quat_normalize(Quat(qvec))), tvec;
  return T;
}

// How a model's rigs and frames become BaRigs: frame f is model.frames[frames[f]] (the frames
// that hold an image, in file order), rig camera s is model.rigs[sensors[s].first]
// .sensors[sensors[s].second] (the non-reference cameras with an image, in order of first use);
// per image its frame and rig camera (−1: its rig's reference camera).
struct RigLayout {
  std::vector<std::size_t> frames;
  std::vector<std::pair<std::size_t, std::size_t>> sensors;
  std::vector<int> image_frame, image_sensor;
};

std::string frame_name(const ColmapFrame& frame) {
  return "frame " + std::to_string(frame.frame_id) + " (rig " + std::to_string(frame.rig_id) + ")";
}

// Throws InvalidValueError for links read_colmap_model would have refused (for models built in
// code) and for a rig camera with an image but no sensor_from_rig.
RigLayout rig_layout(const ColmapModel& model) {
  std::unordered_map<std::uint32_t, std::size_t> rig_index;
  for (std::size_t r = 0; r < model.rigs.size(); ++r) rig_index.emplace(model.rigs[r].rig_id, r);
  RigLayout layout;
  layout.image_frame.assign(model.images.size(), -1);
  layout.image_sensor.assign(model.images.size(), -1);
  std::map<std::pair<std::size_t, std::size_t>, int> sensor_index;
  for (std::size_t fi = 0; fi < model.frames.size(); ++fi) {
    const ColmapFrame& frame = model.frames[fi];
    const auto found_rig = rig_index.find(frame.rig_id);
    if (found_rig == rig_index.end()) {
      throw InvalidValueError(frame_name(frame) + ": rig " + std::to_string(frame.rig_id) +
                              " does not exist");
    }
    const ColmapRig& rig = model.rigs[found_rig->second];
    int frame_number = -1;
    for (const ColmapFrameData& d : frame.data) {
      if (d.sensor.type != kColmapSensorCamera) continue;
      const int i = d.data_id <= std::numeric_limits<std::uint32_t>::max()
                        ? model.image_index(static_cast<std::uint32_t>(d.data_id))
                        : -1;
      const std::string image = "image " + std::to_string(d.data_id);
      if (i < 0) throw InvalidValueError(frame_name(frame) + ": " + image + " does not exist");
      if (layout.image_frame[i] >= 0 || model.images[i].camera_id != d.sensor.id) {
        throw InvalidValueError(frame_name(frame) + ": " + image +
                                " is in another frame or not taken by camera " +
                                std::to_string(d.sensor.id));
      }
      std::size_t position = rig.sensors.size();
      for (std::size_t k = 0; k < rig.sensors.size(); ++k) {
        if (rig.sensors[k].sensor.type == kColmapSensorCamera &&
            rig.sensors[k].sensor.id == d.sensor.id) {
          position = k;
        }
      }
      if (position == rig.sensors.size()) {
        throw InvalidValueError(frame_name(frame) + ": camera " + std::to_string(d.sensor.id) +
                                " is not a sensor of its rig");
      }
      if (frame_number < 0) {
        frame_number = static_cast<int>(layout.frames.size());
        layout.frames.push_back(fi);
      }
      layout.image_frame[i] = frame_number;
      if (position == 0) continue;  // the reference camera: the frame's own pose
      if (!rig.sensors[position].sensor_from_rig) {
        throw InvalidValueError("rig " + std::to_string(rig.rig_id) + ": camera " +
                                std::to_string(d.sensor.id) +
                                " has no sensor_from_rig, so its images have no pose in the rig "
                                "(calibrate the rig with COLMAP first)");
      }
      const auto [it, added] = sensor_index.emplace(std::make_pair(found_rig->second, position),
                                                    static_cast<int>(layout.sensors.size()));
      if (added) layout.sensors.emplace_back(found_rig->second, position);
      layout.image_sensor[i] = it->second;
    }
  }
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    if (layout.image_frame[i] < 0) {
      throw InvalidValueError("image " + std::to_string(model.images[i].image_id) +
                              " is in no frame; with rigs and frames every image is in one");
    }
  }
  return layout;
}

const ColmapRigidPose& sensor_pose(const ColmapModel& model,
                                   const std::pair<std::size_t, std::size_t>& sensor) {
  return *model.rigs[sensor.first].sensors[sensor.second].sensor_from_rig;
}

// "camera <id> (record k+1 of n)", the way the readers name a record; with `origin`, after the
// cameras file's path.
std::string camera_record(const ColmapModel& model, std::size_t k, const ColmapOrigin* origin) {
  std::string what = "camera " + std::to_string(model.cameras[k].camera_id) + " (record " +
                     std::to_string(k + 1) + " of " + std::to_string(model.cameras.size()) + ")";
  if (origin == nullptr) return what;
  return (std::filesystem::path(origin->dir) / colmap_file_names(origin->format)[0]).string() +
         ": " + what;
}

// A fault of the model as a whole: with `origin`, after its folder.
std::string model_fault(const ColmapOrigin* origin, const std::string& what) {
  return origin == nullptr ? what : origin->dir + ": " + what;
}

// Per camera of `model`, its intrinsics block in the scene: the supported cameras in file order,
// −1 for a camera of an unsupported model that no image uses. Throws InvalidValueError for an
// image of a missing camera or of an unsupported model, naming the camera's record.
std::vector<int> scene_cameras(const ColmapModel& model, const ColmapOrigin* origin = nullptr) {
  std::vector<char> used(model.cameras.size(), 0);
  for (const ColmapImage& image : model.images) {
    const int k = model.camera_index(image.camera_id);
    if (k < 0) {
      throw InvalidValueError(
          model_fault(origin, "image " + std::to_string(image.image_id) + ": camera " +
                                  std::to_string(image.camera_id) + " does not exist"));
    }
    used[static_cast<std::size_t>(k)] = 1;
  }
  std::vector<int> block(model.cameras.size(), -1);
  int next = 0;
  for (std::size_t k = 0; k < model.cameras.size(); ++k) {
    const ColmapCamera& camera = model.cameras[k];
    if (camera_model_from_colmap_id(camera.model_id)) {
      block[k] = next++;
    } else if (used[k]) {
      const ColmapCameraModelInfo* info = find_colmap_camera_model(camera.model_id);
      throw InvalidValueError(
          camera_record(model, k, origin) + ": camera model " +
          (info != nullptr ? std::string(info->name) : "id " + std::to_string(camera.model_id)) +
          " is not supported; supported: " + supported_colmap_camera_models());
    }
  }
  return block;
}

// ba_scene_from_colmap once the cameras are checked; `block` is scene_cameras(model).
BaScene scene_from_checked_cameras(const ColmapModel& model, const std::vector<int>& block) {
  RigLayout layout;
  if (model.has_rigs) layout = rig_layout(model);
  BaScene scene;
  for (std::size_t k = 0; k < model.cameras.size(); ++k) {
    if (block[k] < 0) continue;
    const ColmapCamera& camera = model.cameras[k];
    scene.intrinsics.push_back({*camera_model_from_colmap_id(camera.model_id), camera.params});
  }
  scene.images.resize(model.images.size());
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    const ColmapImage& image = model.images[i];
    scene.images[i].T_cam_world = pose_matrix(image.qvec, image.tvec);
    scene.images[i].intrinsics =
        block[static_cast<std::size_t>(model.camera_index(image.camera_id))];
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
  if (!model.has_rigs) return scene;
  // Each image's pose must be its frame's (a reference camera) or its camera's sensor_from_rig
  // composed with it: COLMAP takes an image's pose from its frame.
  BaRigs& rigs = scene.rigs;
  for (const std::size_t f : layout.frames) {
    rigs.T_rig_world.push_back(
        pose_matrix(model.frames[f].rig_from_world.qvec, model.frames[f].rig_from_world.tvec));
  }
  for (const auto& sensor : layout.sensors) {
    rigs.T_cam_rig.push_back(
        pose_matrix(sensor_pose(model, sensor).qvec, sensor_pose(model, sensor).tvec));
  }
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    const int f = layout.image_frame[i], s = layout.image_sensor[i];
    const ColmapRigidPose& frame_pose = model.frames[layout.frames[f]].rig_from_world;
    Quat q = quat_normalize(Quat(frame_pose.qvec));
    Vec3 t = frame_pose.tvec;
    PoseMat T = rigs.T_rig_world[f];
    if (s >= 0) {
      // cam_from_world = sensor_from_rig · rig_from_world
      const ColmapRigidPose& S = sensor_pose(model, layout.sensors[s]);
      const Quat q_S = quat_normalize(Quat(S.qvec));
      t = quat_rotate(q_S, t) + S.tvec;
      q = quat_multiply(q_S, q);
      T = compose(rigs.T_cam_rig[s], T);
    }
    const ColmapImage& image = model.images[i];
    std::string differences;
    if (!same_pose(quat_normalize(Quat(image.qvec)), image.tvec, q, t, &differences)) {
      const std::string frame = frame_name(model.frames[layout.frames[f]]);
      const std::string id = std::to_string(image.image_id);
      throw InvalidValueError(
          frame +
          (s < 0 ? ": its rig_from_world is not image " + id + "'s pose ("
                 : ": image " + id +
                       "'s pose is not its camera's sensor_from_rig · rig_from_world (") +
          differences + "); COLMAP takes an image's pose from its frame: make the two agree");
    }
    scene.images[i].T_cam_world = T;
  }
  // Images on their own when each frame holds one image, of a reference camera (one rig per
  // camera, as COLMAP < 3.12 models read); a frame with two images of its reference camera keeps
  // them on one pose.
  if (layout.sensors.empty() && layout.frames.size() == model.images.size()) {
    scene.rigs = BaRigs();
  } else {
    rigs.image_frame = layout.image_frame;
    rigs.image_sensor = layout.image_sensor;
  }
  return scene;
}

}  // namespace

void check_colmap_camera_params(const ColmapModel& model, const ColmapOrigin* origin) {
  for (std::size_t k = 0; k < model.cameras.size(); ++k) {
    const ColmapCamera& camera = model.cameras[k];
    const std::optional<CameraModel> camera_model = camera_model_from_colmap_id(camera.model_id);
    if (!camera_model) continue;
    check_camera_params(*camera_model, camera.params.data(), static_cast<int>(camera.params.size()),
                        camera_record(model, k, origin) + " (" +
                            camera_model_info(*camera_model).colmap_name + ")");
  }
}

BaScene ba_scene_from_colmap(const ColmapModel& model, const ColmapOrigin* origin) {
  const std::vector<int> block = scene_cameras(model, origin);
  check_colmap_camera_params(model, origin);
  if (origin == nullptr) return scene_from_checked_cameras(model, block);
  try {
    return scene_from_checked_cameras(model, block);
  } catch (const InvalidValueError& e) {
    throw InvalidValueError(model_fault(origin, e.what()));
  }
}

void update_colmap_model(const BaProblem& problem, ColmapModel* model) {
  const BaScene solved = problem.to_ba_scene();
  const std::vector<int> block = scene_cameras(*model);
  for (std::size_t k = 0; k < model->cameras.size(); ++k) {
    if (block[k] >= 0) model->cameras[k].params = solved.intrinsics[block[k]].params;
  }
  for (std::size_t i = 0; i < model->images.size(); ++i) {
    const PoseQuat pose = to_quat(solved.images[i].T_cam_world);  // [t; qr qx qy qz], qr ≥ 0
    model->images[i].tvec = pose.head<3>();
    model->images[i].qvec = pose.tail<4>();
  }
  if (model->has_rigs) {
    const RigLayout layout = rig_layout(*model);
    const auto set = [](ColmapRigidPose* pose, const PoseMat& T) {
      const PoseQuat p = to_quat(T);
      pose->tvec = p.head<3>();
      pose->qvec = p.tail<4>();
    };
    if (problem.has_rigs()) {
      for (int f = 0; f < problem.num_frames(); ++f) {
        set(&model->frames[layout.frames[static_cast<std::size_t>(f)]].rig_from_world,
            problem.T_rig_world(f));
      }
      for (int s = 0; s < problem.num_rig_sensors(); ++s) {
        const auto& sensor = layout.sensors[static_cast<std::size_t>(s)];
        set(&*model->rigs[sensor.first].sensors[sensor.second].sensor_from_rig,
            problem.T_cam_rig(s));
      }
    } else {
      // Every frame holds one image, of its rig's reference camera: the frame's pose is its own.
      for (std::size_t i = 0; i < model->images.size(); ++i) {
        ColmapRigidPose& pose =
            model->frames[layout.frames[static_cast<std::size_t>(layout.image_frame[i])]]
                .rig_from_world;
        pose.qvec = model->images[i].qvec;
        pose.tvec = model->images[i].tvec;
      }
    }
  }
  const std::vector<std::optional<double>> errors =
      mean_point_errors_px(solved, problem.reprojection_errors_px());
  for (std::size_t j = 0; j < model->points3D.size(); ++j) {
    model->points3D[j].xyz = solved.points[j];
    if (errors[j]) model->points3D[j].error = *errors[j];
  }
}

std::vector<std::optional<double>> mean_point_errors_px(const BaScene& scene,
                                                        const std::vector<double>& errors_px) {
  std::vector<double> sum(scene.points.size(), 0.0);
  std::vector<int> count(scene.points.size(), 0);
  for (std::size_t o = 0; o < errors_px.size(); ++o) {
    const auto j = static_cast<std::size_t>(scene.observations[o].point);
    sum[j] += errors_px[o];
    ++count[j];
  }
  std::vector<std::optional<double>> mean(scene.points.size());
  for (std::size_t j = 0; j < mean.size(); ++j) {
    if (count[j] > 0) mean[j] = sum[j] / count[j];
  }
  return mean;
}

void set_colmap_gauge(const BaScene& scene, BuildOptions* options) {
  if (options->fix_rig_from_world) return;  // the held frames fix the gauge
  const int num_images = scene.num_images();
  // An image without observations (or a frame without any) has no pose in the problem: holding
  // it would hold nothing, so the gauge takes the first ones that have.
  std::vector<char> observed(static_cast<std::size_t>(num_images), 0);
  for (const BalObservation& o : scene.observations) {
    if (o.camera >= 0 && o.camera < num_images) observed[static_cast<std::size_t>(o.camera)] = 1;
  }
  if (scene.rigs.empty()) {
    int held = 0;
    for (int i = 0; i < num_images && held < 2; ++i) {
      if (!observed[static_cast<std::size_t>(i)]) continue;
      (held++ == 0 ? options->fixed_poses : options->fixed_translation_x_cameras).push_back(i);
    }
    return;
  }
  std::vector<char> frame_observed(scene.rigs.T_rig_world.size(), 0);
  for (int i = 0; i < num_images; ++i) {
    if (observed[static_cast<std::size_t>(i)]) {
      frame_observed[static_cast<std::size_t>(scene.rigs.image_frame[i])] = 1;
    }
  }
  const auto in_observed_frame = [&](int i) {
    return frame_observed[static_cast<std::size_t>(scene.rigs.image_frame[i])] != 0;
  };
  // Rigs: the frame of the first image of a reference camera (fixed_poses holds an image's
  // camera in the rig too: only where no image is a reference camera's).
  int first = -1;
  for (int i = 0; i < num_images && first < 0; ++i) {
    if (scene.rigs.image_sensor[i] < 0 && in_observed_frame(i)) first = i;
  }
  for (int i = 0; i < num_images && first < 0; ++i) {
    if (in_observed_frame(i)) first = i;
  }
  if (first < 0) return;  // nothing is observed
  options->fixed_poses.push_back(first);
  // The scale: held rig baselines set it; otherwise the translation x of the next frame.
  if (options->fix_sensor_from_rig) {
    for (const PoseMat& T : scene.rigs.T_cam_rig) {
      if (T.col(3).norm() > 0) return;
    }
  }
  for (int i = 0; i < num_images; ++i) {
    if (scene.rigs.image_frame[i] != scene.rigs.image_frame[first] && in_observed_frame(i)) {
      options->fixed_translation_x_cameras.push_back(i);
      return;
    }
  }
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
