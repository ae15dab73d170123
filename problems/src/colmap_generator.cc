// Synthetic COLMAP sparse models from generate_scene's geometry.
#include "se3ba/problems/colmap_generator.h"

#include <ceres/rotation.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "se3ba/core/errors.h"
#include "se3ba/core/quaternion.h"

namespace se3ba {
namespace {

// The distortion ("extra params", camera_models.h order) of each COLMAP model: mild barrel.
std::vector<double> mild_distortion(CameraModel model) {
  switch (model) {
    case CameraModel::kSimpleRadial:
      return {-0.04};
    case CameraModel::kRadial:
      return {-0.04, 0.005};
    case CameraModel::kOpenCV:
      return {-0.04, 0.005, 0.0005, -0.0003};
    default:
      return {};
  }
}

// The model's parameters for focal length f and principal point (cx, cy).
std::vector<double> camera_params(CameraModel model, double f, double cx, double cy) {
  const CameraModelInfo& info = camera_model_info(model);
  std::vector<double> params(static_cast<std::size_t>(info.num_params), 0.0);
  params[static_cast<std::size_t>(info.focal[0])] = f;
  if (info.focal.size() > 1) params[static_cast<std::size_t>(info.focal[1])] = 1.01 * f;
  params[static_cast<std::size_t>(info.principal_point[0])] = cx;
  params[static_cast<std::size_t>(info.principal_point[1])] = cy;
  const std::vector<double> extra = mild_distortion(model);
  for (std::size_t k = 0; k < extra.size(); ++k) {
    params[static_cast<std::size_t>(info.extra[k])] = extra[k];
  }
  return params;
}

Vec2 project(CameraModel model, const Vec3& p_cam, const std::vector<double>& params) {
  Vec2 uv = Vec2::Zero();
  const bool ok = visit_camera_model(model, [&](auto m) {
    return decltype(m)::project(p_cam, params.data(), &uv, nullptr, nullptr);
  });
  if (!ok) throw InvalidValueError("generate_colmap_model: a point projects from depth 0");
  return uv;
}

std::string image_name(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "image_%06zu.jpg", index + 1);
  return name;
}

}  // namespace

ColmapModel generate_colmap_model(const GeneratorOptions& options, CameraModel camera_model,
                                  bool shared_camera) {
  const CameraModelInfo& info = camera_model_info(camera_model);
  if (info.colmap_id < 0) {
    throw InvalidValueError(
        std::string("generate_colmap_model: camera model '") + info.name +
        "' is not a COLMAP model; expected one of: " + supported_colmap_camera_models());
  }
  GeneratorOptions geometry = options;
  geometry.k1 = geometry.k2 = 0.0;
  const BalScene bal = generate_scene(geometry);

  std::seed_seq seq{options.seed, 0x636f6c6du};  // a stream apart from generate_scene's
  std::mt19937 rng(seq);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);

  const double half = options.image_half_size > 0 ? options.image_half_size : 0.8 * options.focal;
  const auto size = static_cast<std::uint64_t>(2.0 * std::ceil(1.1 * half));
  const double cx = 0.5 * static_cast<double>(size), cy = cx;

  ColmapModel model;
  const std::size_t num_images = bal.cameras.size();
  const std::size_t num_cameras = shared_camera ? 1 : num_images;
  for (std::size_t k = 0; k < num_cameras; ++k) {
    ColmapCamera camera;
    camera.camera_id = static_cast<std::uint32_t>(k + 1);
    camera.model_id = info.colmap_id;
    camera.width = camera.height = size;
    const double f = shared_camera ? options.focal : options.focal * (1.0 + 0.01 * unit(rng));
    camera.params = camera_params(camera_model, f, cx, cy);
    model.cameras.push_back(camera);
  }
  // F·T_bal: F = diag(1, −1, −1) turns BAL's −z-forward, y-up camera into COLMAP's.
  const Mat3 F = Vec3(1.0, -1.0, -1.0).asDiagonal();
  std::vector<Mat3> R_cam_world(num_images);
  for (std::size_t i = 0; i < num_images; ++i) {
    Mat3 R_bal;
    ceres::AngleAxisToRotationMatrix(bal.cameras[i].angle_axis.data(), R_bal.data());
    ColmapImage image;
    image.image_id = static_cast<std::uint32_t>(i + 1);
    image.qvec = rotation_to_quat(Mat3(F * R_bal));
    R_cam_world[i] = quat_to_rotation(Quat(image.qvec));  // what a reader of the file gets
    image.tvec = F * bal.cameras[i].t;
    image.camera_id = static_cast<std::uint32_t>(shared_camera ? 1 : i + 1);
    image.name = image_name(i);
    model.images.push_back(image);
  }
  model.points3D.resize(bal.points.size());
  std::uniform_int_distribution<int> colour(0, 255);
  for (std::size_t j = 0; j < bal.points.size(); ++j) {
    ColmapPoint3D& point = model.points3D[j];
    point.point3D_id = j + 1;
    point.xyz = bal.points[j];
    for (std::uint8_t& c : point.rgb) c = static_cast<std::uint8_t>(colour(rng));
  }

  // Observations (point by point, as generate_scene lists them): projection + noise.
  std::vector<double> error_sum(bal.points.size(), 0.0);
  std::vector<int> track_length(bal.points.size(), 0);
  for (const BalObservation& o : bal.observations) {
    const auto i = static_cast<std::size_t>(o.camera);
    const auto j = static_cast<std::size_t>(o.point);
    ColmapImage& image = model.images[i];
    const ColmapCamera& camera = model.cameras[shared_camera ? 0 : i];
    const Vec3 p_cam = R_cam_world[i] * bal.points[j] + image.tvec;
    const Vec2 uv = project(camera_model, p_cam, camera.params);
    const Vec2 e(options.pixel_noise * noise(rng), options.pixel_noise * noise(rng));
    ColmapPoint2D keypoint;
    keypoint.xy = uv + e;
    keypoint.point3D_id = j + 1;
    if (!(keypoint.xy.x() >= 0 && keypoint.xy.x() <= static_cast<double>(camera.width) &&
          keypoint.xy.y() >= 0 && keypoint.xy.y() <= static_cast<double>(camera.height))) {
      throw InvalidValueError("generate_colmap_model: point " + std::to_string(j + 1) +
                              " projects outside image " + std::to_string(i + 1) +
                              "; use a smaller image_half_size");
    }
    image.points2D.push_back(keypoint);
    error_sum[j] += e.norm();
    ++track_length[j];
  }
  for (std::size_t j = 0; j < bal.points.size(); ++j) {
    model.points3D[j].error = track_length[j] > 0 ? error_sum[j] / track_length[j] : 0.0;
  }

  // Keypoints without a 3D point, then the tracks (image by image, in keypoint order).
  constexpr int kUnmatchedPerImage = 5;
  std::uniform_real_distribution<double> position(0.0, static_cast<double>(size));
  for (ColmapImage& image : model.images) {
    for (int n = 0; n < kUnmatchedPerImage; ++n) {
      ColmapPoint2D keypoint;
      keypoint.xy = Vec2(position(rng), position(rng));
      std::uniform_int_distribution<std::size_t> where(0, image.points2D.size());
      image.points2D.insert(image.points2D.begin() + static_cast<std::ptrdiff_t>(where(rng)),
                            keypoint);
    }
  }
  for (const ColmapImage& image : model.images) {
    for (std::size_t k = 0; k < image.points2D.size(); ++k) {
      if (!image.points2D[k].has_point3D()) continue;
      model.points3D[image.points2D[k].point3D_id - 1].track.push_back(
          {image.image_id, static_cast<std::uint32_t>(k)});
    }
  }
  model.build_index();
  return model;
}

}  // namespace se3ba
