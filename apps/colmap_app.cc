#include "apps/colmap_app.h"

#include <ceres/rotation.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include "apps/app_common.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/colmap_scene.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// `dir` without trailing separators ("out/" → "out"), so parent_path() is its parent.
fs::path directory_path(const std::string& dir) {
  fs::path p(dir);
  while (!p.empty() && !p.has_filename() && p.has_relative_path()) p = p.parent_path();
  return p;
}

std::string fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

}  // namespace

bool is_colmap_input(const std::string& path) {
  std::error_code ec;
  return !path.empty() && fs::is_directory(path, ec);
}

std::optional<ColmapFormat> parse_colmap_format_flag(const std::string& value,
                                                     const std::string& flag) {
  if (value.empty()) return std::nullopt;
  try {
    return parse_colmap_format(value);
  } catch (const InputError&) {
    throw UsageError("--" + flag + "=" + value + " is not a valid value; expected bin or txt");
  }
}

ColmapInput read_colmap_input(const std::string& dir, std::optional<ColmapFormat> format) {
  ColmapInput input;
  input.dir = dir;
  input.model = read_colmap_model(dir, format, &input.format);
  return input;
}

std::string describe_colmap_format(ColmapFormat format, bool with_rigs) {
  std::string list;
  for (const std::string& name : colmap_model_file_names(format, with_rigs)) {
    list += (list.empty() ? "" : ", ") + name;
  }
  return std::string(format == ColmapFormat::kBinary ? "binary" : "text") + " (" + list + ")";
}

BaScene colmap_input_scene(const ColmapInput& input) {
  const ColmapOrigin origin{input.dir, input.format};
  return ba_scene_from_colmap(input.model, &origin);
}

void check_colmap_output_dir(const std::string& dir, const std::string& flag) {
  std::error_code ec;
  const std::string name = "--" + flag + "=" + dir;
  if (dir == "-") {
    throw UsageError(name +
                     ": a COLMAP model is a folder of three files; standard output cannot "
                     "hold it (give a folder)");
  }
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) {
      throw UsageError(name +
                       ": exists and is not a directory; a COLMAP model is written into "
                       "an empty or new directory");
    }
    if (!fs::is_empty(dir, ec)) {
      throw UsageError(name +
                       ": the directory is not empty; refusing to write a COLMAP model "
                       "into it (give an empty or new directory)");
    }
    if (::access(dir.c_str(), W_OK | X_OK) != 0) {
      throw FileIoError(name + ": cannot write in the directory: " + std::strerror(errno));
    }
    return;
  }
  const fs::path parent = directory_path(dir).parent_path();
  const fs::path where = parent.empty() ? fs::path(".") : parent;
  if (!fs::is_directory(where, ec)) {
    throw FileIoError(name + ": cannot create it: directory '" + where.string() +
                      "' does not exist");
  }
  if (::access(where.c_str(), W_OK | X_OK) != 0) {
    throw FileIoError(name + ": cannot create it in '" + where.string() +
                      "': " + std::strerror(errno));
  }
}

void write_colmap_output(const std::string& dir, const ColmapModel& model, ColmapFormat format) {
  std::error_code ec;
  const fs::path target = directory_path(dir);
  if (fs::exists(target, ec)) {
    const std::vector<std::string> names = colmap_model_file_names(format, model.has_rigs);
    try {
      write_colmap_model(target.string(), model, format);
    } catch (...) {
      for (const std::string& name : names) fs::remove(target / name, ec);
      throw;
    }
    return;
  }
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const fs::path tmp =
      parent / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp, ec);
  try {
    write_colmap_model(tmp.string(), model, format);
    fs::rename(tmp, target);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    throw FileIoError("cannot move the model into " + target.string() + ": " + e.code().message());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

PoseBlockShape pose_block_shape(const BaScene& scene) {
  PoseBlockShape shape;
  shape.observations = scene.observations;
  if (scene.rigs.empty()) {
    shape.num_pose_blocks = scene.num_images();
    return shape;
  }
  shape.num_pose_blocks =
      static_cast<int>(scene.rigs.T_rig_world.size() + scene.rigs.T_cam_rig.size());
  for (BalObservation& o : shape.observations) {
    o.camera = scene.rigs.image_frame[static_cast<std::size_t>(o.camera)];
  }
  return shape;
}

void perturb_ba_scene(BaScene* scene, const PerturbOptions& options) {
  if (scene == nullptr) throw InvalidValueError("perturb_ba_scene: scene is null");
  // perturb_scene on a BAL scene holding these poses: it treats [angle-axis, t] as a rigid
  // world-to-camera transform only.
  // With rigs the frames move (each rig's cameras with them) and the images follow.
  BaRigs& rigs = scene->rigs;
  std::vector<PoseMat*> poses;
  if (rigs.empty()) {
    for (BaImage& image : scene->images) poses.push_back(&image.T_cam_world);
  } else {
    for (PoseMat& T : rigs.T_rig_world) poses.push_back(&T);
  }
  BalScene proxy;
  proxy.cameras.resize(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Mat3 R = poses[i]->leftCols<3>();
    ceres::RotationMatrixToAngleAxis(R.data(), proxy.cameras[i].angle_axis.data());
    proxy.cameras[i].t = poses[i]->col(3);
  }
  proxy.points = scene->points;
  perturb_scene(&proxy, options);
  scene->points = proxy.points;
  if (options.rotation_sigma == 0 && options.translation_sigma == 0) return;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Mat3 R;
    ceres::AngleAxisToRotationMatrix(proxy.cameras[i].angle_axis.data(), R.data());
    *poses[i] << R, proxy.cameras[i].t;
  }
  for (std::size_t i = 0; !rigs.empty() && i < scene->images.size(); ++i) {
    const PoseMat& T = rigs.T_rig_world[static_cast<std::size_t>(rigs.image_frame[i])];
    const int s = rigs.image_sensor[i];
    scene->images[i].T_cam_world =
        s < 0 ? T : compose(rigs.T_cam_rig[static_cast<std::size_t>(s)], T);
  }
}

std::vector<Vec3> camera_centers(const BaScene& scene) {
  std::vector<Vec3> centers;
  centers.reserve(scene.images.size());
  for (const BaImage& image : scene.images) {
    centers.push_back(-(image.T_cam_world.leftCols<3>().transpose() * image.T_cam_world.col(3)));
  }
  return centers;
}

namespace {

// Observation o's point in its image's camera frame: T_cam_world·X.
Vec3 point_in_camera(const BaScene& scene, const BalObservation& o) {
  const PoseMat& T = scene.images[static_cast<std::size_t>(o.camera)].T_cam_world;
  return T.leftCols<3>() * scene.points[static_cast<std::size_t>(o.point)] + T.col(3);
}

// uv of observation o's point in its image (false where its camera model has no image of it).
bool project_observation(const BaScene& scene, const BalObservation& o, Vec2* uv) {
  const BaImage& image = scene.images[static_cast<std::size_t>(o.camera)];
  const BaIntrinsics& camera = scene.intrinsics[static_cast<std::size_t>(image.intrinsics)];
  const Vec3 p_cam = point_in_camera(scene, o);
  return visit_camera_model(camera.model, [&](auto m) {
    return decltype(m)::project(p_cam, camera.params.data(), uv, nullptr, nullptr);
  });
}

}  // namespace

int count_behind_camera(const BaScene& scene) {
  int behind = 0;
  for (const BalObservation& o : scene.observations) {
    if (!(point_in_camera(scene, o).z() > 0)) ++behind;
  }
  return behind;
}

SceneResiduals scene_residuals(const BaScene& scene) {
  SceneResiduals out;
  out.residuals.assign(scene.observations.size(), Vec2::Zero());
  for (std::size_t k = 0; k < scene.observations.size(); ++k) {
    const BalObservation& o = scene.observations[k];
    Vec2 uv;
    if (project_observation(scene, o, &uv)) {
      out.residuals[k] = uv - o.uv;
    } else if (out.first_unprojectable < 0) {
      out.first_unprojectable = static_cast<int>(k);
    }
  }
  return out;
}

int first_unprojectable_observation(const BaScene& scene) {
  for (std::size_t k = 0; k < scene.observations.size(); ++k) {
    Vec2 uv;
    if (!project_observation(scene, scene.observations[k], &uv)) return static_cast<int>(k);
  }
  return -1;
}

std::string describe_unprojectable_observation(const ColmapModel& model, const BaScene& scene,
                                               int observation) {
  const BalObservation& o = scene.observations[static_cast<std::size_t>(observation)];
  const ColmapImage& image = model.images[static_cast<std::size_t>(o.camera)];
  const ColmapCamera& camera =
      model.cameras[static_cast<std::size_t>(model.camera_index(image.camera_id))];
  const Vec3 p_cam = point_in_camera(scene, o);
  std::ostringstream out;
  out.precision(6);
  out << "image " << image.image_id << " (" << image.name << "), its keypoint of 3D point "
      << model.points3D[static_cast<std::size_t>(o.point)].point3D_id << ": camera "
      << camera.camera_id << " (" << find_colmap_camera_model(camera.model_id)->name
      << ") has no image of the point at P_cam = (" << p_cam.x() << ", " << p_cam.y() << ", "
      << p_cam.z() << ")"
      << (p_cam.z() == 0.0 ? ", on the camera's focal plane"
                           : ", outside the camera model's domain (camera_models.h)");
  return out.str();
}

void warn_if_unprojectable(const char* tool, const std::string& input, const ColmapModel& model,
                           const BaScene& scene, const char* what_fails) {
  const int k = first_unprojectable_observation(scene);
  if (k < 0) return;
  std::cerr << tool << ": warning: " << input << ": "
            << describe_unprojectable_observation(model, scene, k)
            << "; its residual cannot be evaluated, so " << what_fails << "\n";
}

nlohmann::json colmap_input_json(const ColmapInput& input) {
  nlohmann::json json = {{"path", input.dir},
                         {"format", "colmap"},
                         {"colmap_format", to_string(input.format)},
                         {"num_cameras", input.model.cameras.size()},
                         {"num_images", input.model.images.size()},
                         {"num_points", input.model.points3D.size()},
                         {"num_observations", input.model.num_observations()},
                         {"num_points2D", input.model.num_points2D()}};
  if (input.model.has_rigs) {
    json["num_rigs"] = input.model.rigs.size();
    json["num_frames"] = input.model.frames.size();
  }
  return json;
}

namespace {

double mean_or_nan(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

}  // namespace

ReprojectionErrorMeans reprojection_error_means_px(const BaProblem& problem, const BaScene& scene) {
  const std::vector<double> errors = problem.reprojection_errors_px();
  std::vector<double> point_errors;
  for (const std::optional<double>& e : mean_point_errors_px(scene, errors)) {
    if (e) point_errors.push_back(*e);
  }
  return {mean_or_nan(errors), mean_or_nan(point_errors)};
}

double colmap_cost_px(double cost, int num_residuals) {
  if (num_residuals <= 0 || !(cost >= 0)) return kNaN;
  return std::sqrt(cost / num_residuals);
}

nlohmann::json colmap_cameras_json(const ColmapModel& initial, const ColmapModel& final) {
  nlohmann::json cameras = nlohmann::json::array();
  for (std::size_t k = 0; k < initial.cameras.size(); ++k) {
    const ColmapCamera& camera = initial.cameras[k];
    const ColmapCameraModelInfo* info = find_colmap_camera_model(camera.model_id);
    const std::optional<CameraModel> model = camera_model_from_colmap_id(camera.model_id);
    nlohmann::json entry = {
        {"camera_id", camera.camera_id},
        {"model", info != nullptr ? info->name : "unknown"},
        {"width", camera.width},
        {"height", camera.height},
        {"param_names", model ? camera_model_info(*model).param_names : std::vector<std::string>{}},
        {"initial", camera.params}};
    if (k < final.cameras.size()) entry["final"] = final.cameras[k].params;
    cameras.push_back(entry);
  }
  return cameras;
}

ColmapStats compute_colmap_stats(const ColmapInput& input) {
  const ColmapModel& model = input.model;
  ColmapStats s;
  s.format = to_string(input.format);
  s.num_cameras = static_cast<int>(model.cameras.size());
  s.num_images = static_cast<int>(model.images.size());
  s.num_registered_images = s.num_images;  // a sparse model holds the registered images only
  s.num_points = static_cast<int>(model.points3D.size());
  s.num_observations = static_cast<long long>(model.num_observations());
  s.num_points2D = static_cast<long long>(model.num_points2D());
  s.mean_track_length =
      s.num_points > 0 ? static_cast<double>(s.num_observations) / s.num_points : 0.0;
  s.mean_observations_per_image =
      s.num_images > 0 ? static_cast<double>(s.num_observations) / s.num_images : 0.0;
  double error_sum = 0;
  long long with_error = 0;
  for (std::size_t j = 0; j < model.points3D.size(); ++j) {
    const ColmapPoint3D& p = model.points3D[j];
    const auto length = static_cast<long long>(p.track.size());
    s.min_track_length = j == 0 ? length : std::min(s.min_track_length, length);
    s.max_track_length = std::max(s.max_track_length, length);
    if (p.error != -1.0) {
      error_sum += p.error;
      ++with_error;
    }
  }
  s.mean_reprojection_error_px = with_error > 0 ? error_sum / static_cast<double>(with_error) : 0;
  for (const ColmapCamera& camera : model.cameras) {
    const ColmapCameraModelInfo* info = find_colmap_camera_model(camera.model_id);
    s.camera_models.push_back(info != nullptr ? info->name : "unknown");
  }
  try {
    // The residuals from the camera models directly: a BaProblem (a Ceres problem) would hold
    // several times the model's memory for one evaluation.
    const BaScene scene = colmap_input_scene(input);
    s.num_behind_camera = count_behind_camera(scene);
    const SceneResiduals r = scene_residuals(scene);
    double sum_norm = 0.0, sum_squared = 0.0;
    for (const Vec2& e : r.residuals) {
      sum_norm += e.norm();
      sum_squared += e.squaredNorm();
    }
    const auto n = static_cast<double>(r.residuals.size());
    s.recomputed_mean_px = n > 0 ? sum_norm / n : 0.0;
    s.recomputed_rms_px = n > 0 ? std::sqrt(sum_squared / n) : 0.0;
    s.cost = 0.5 * sum_squared;
    s.cost_px = n > 0 ? colmap_cost_px(s.cost, 2 * scene.num_observations()) : 0.0;
    s.recomputed = r.first_unprojectable < 0 && std::isfinite(s.cost);
    if (r.first_unprojectable >= 0) {
      s.not_recomputed_reason =
          "a residual cannot be evaluated: " +
          describe_unprojectable_observation(model, scene, r.first_unprojectable);
    } else if (!s.recomputed) {
      s.not_recomputed_reason = "a residual is not finite";
    }
    if (!s.recomputed) s.cost = s.cost_px = s.recomputed_mean_px = s.recomputed_rms_px = 0.0;
  } catch (const InvalidValueError& e) {
    s.not_recomputed_reason = e.what();
  }
  return s;
}

std::string format_colmap_stats(const ColmapStats& s) {
  std::ostringstream out;
  out << "Cameras: " << s.num_cameras << "\n"
      << "Images: " << s.num_images << "\n"
      << "Registered images: " << s.num_registered_images << "\n"
      << "Points: " << s.num_points << "\n"
      << "Observations: " << s.num_observations << "\n"
      << "Mean track length: " << fmt("%f", s.mean_track_length) << "\n"
      << "Mean observations per image: " << fmt("%f", s.mean_observations_per_image) << "\n"
      << "Mean reprojection error: " << fmt("%f", s.mean_reprojection_error_px) << "px\n";
  out << "format: " << s.format << "\n"
      << "keypoints: " << s.num_points2D << " (" << s.num_observations << " with a 3D point)\n"
      << "track length: min " << s.min_track_length << ", max " << s.max_track_length << "\n"
      << "camera models:";
  for (const std::string& m : s.camera_models) out << " " << m;
  out << "\n";
  if (s.recomputed) {
    out << "recomputed reprojection error: mean " << fmt("%.6f", s.recomputed_mean_px)
        << " px, RMS " << fmt("%.6f", s.recomputed_rms_px) << " px\n"
        << "cost (1/2 sum |r|^2): " << fmt("%.9g", s.cost) << " (" << fmt("%.6f", s.cost_px)
        << " px as COLMAP prints it)\n"
        << "observations behind their camera: " << s.num_behind_camera << "\n";
  } else {
    out << "recomputed reprojection error: n/a (" << s.not_recomputed_reason << ")\n";
  }
  return out.str();
}

nlohmann::json colmap_stats_json(const ColmapStats& s) {
  nlohmann::json json = {{"format", "colmap"},
                         {"colmap_format", s.format},
                         {"num_cameras", s.num_cameras},
                         {"num_images", s.num_images},
                         {"num_registered_images", s.num_registered_images},
                         {"num_points", s.num_points},
                         {"num_observations", s.num_observations},
                         {"num_points2D", s.num_points2D},
                         {"mean_track_length", s.mean_track_length},
                         {"min_track_length", s.min_track_length},
                         {"max_track_length", s.max_track_length},
                         {"mean_observations_per_image", s.mean_observations_per_image},
                         {"mean_reprojection_error_px", s.mean_reprojection_error_px},
                         {"camera_models", s.camera_models},
                         {"recomputed", nullptr}};
  if (s.recomputed) {
    json["recomputed"] = {{"mean_reprojection_error_px", s.recomputed_mean_px},
                          {"rms_reprojection_error_px", s.recomputed_rms_px},
                          {"cost", s.cost},
                          {"cost_px", s.cost_px},
                          {"num_behind_camera", s.num_behind_camera}};
  } else {
    json["not_recomputed_reason"] = s.not_recomputed_reason;
  }
  return json;
}

}  // namespace se3ba
