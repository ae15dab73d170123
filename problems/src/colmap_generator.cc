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

// The distortion ("extra params", camera_models.h order) of each COLMAP model: mild barrel
// (SIMPLE_FISHEYE and FISHEYE have none but their equidistant warp).
std::vector<double> mild_distortion(CameraModel model) {
  switch (model) {
    case CameraModel::kSimpleRadial:
      return {-0.04};
    case CameraModel::kRadial:
      return {-0.04, 0.005};
    case CameraModel::kOpenCV:
      return {-0.04, 0.005, 0.0005, -0.0003};
    case CameraModel::kOpenCVFisheye:
      return {0.02, -0.005, 0.001, -0.0002};
    case CameraModel::kFullOpenCV:
      return {-0.04, 0.005, 0.0005, -0.0003, 0.0005, 0.01, -0.001, 0.0002};
    case CameraModel::kFov:
      return {0.5};
    case CameraModel::kSimpleRadialFisheye:
      return {0.02};
    case CameraModel::kRadialFisheye:
      return {0.02, -0.005};
    case CameraModel::kThinPrismFisheye:
      return {0.02, -0.005, 0.0005, -0.0003, 0.001, -0.0002, 0.0004, -0.0002};
    case CameraModel::kRadTanThinPrismFisheye:
      return {0.02,   -0.005,  0.001,  -0.0002, 0.00005, -0.00001,
              0.0005, -0.0003, 0.0004, -0.0002, 0.0003,  0.0001};
    case CameraModel::kSimpleDivision:
    case CameraModel::kDivision:
      return {-0.04};
    case CameraModel::kEucm:
      return {0.3, 1.0};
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

ColmapModel generate_colmap_rig_model(const GeneratorOptions& options, CameraModel camera_model,
                                      int num_rig_cameras) {
  if (num_rig_cameras < 1) {
    throw InvalidValueError("generate_colmap_rig_model: num_rig_cameras must be >= 1, got " +
                            std::to_string(num_rig_cameras));
  }
  ColmapModel model = generate_colmap_model(options, camera_model, true);
  std::seed_seq seq{options.seed, 0x72696773u};  // a stream apart from the others
  std::mt19937 rng(seq);
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::size_t num_frames = model.images.size();
  const ColmapCamera reference = model.cameras[0];
  const CameraModelInfo& info = camera_model_info(camera_model);

  ColmapRig rig;
  rig.rig_id = 1;
  rig.sensors.push_back({{kColmapSensorCamera, reference.camera_id}, std::nullopt});
  for (std::size_t f = 0; f < num_frames; ++f) {
    ColmapFrame frame;
    frame.frame_id = static_cast<std::uint32_t>(f + 1);
    frame.rig_id = rig.rig_id;
    frame.rig_from_world = {model.images[f].qvec, model.images[f].tvec};
    frame.data.push_back({{kColmapSensorCamera, reference.camera_id}, model.images[f].image_id});
    model.frames.push_back(frame);
  }
  for (int c = 1; c < num_rig_cameras; ++c) {
    ColmapCamera camera = reference;
    camera.camera_id = static_cast<std::uint32_t>(c + 1);
    for (int k : info.focal) camera.params[static_cast<std::size_t>(k)] *= 1.0 + 0.02 * c;
    model.cameras.push_back(camera);
    // sensor_from_rig: R = Rot_y(10°·c), centre (0.02·scale·c, 0, 0) in the rig: t = −R·centre.
    const double angle = 10.0 * c * M_PI / 180.0;
    const Mat3 R_cam_rig = Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix();
    const Vec3 t_cam_rig = -R_cam_rig * Vec3(0.02 * options.scale * c, 0.0, 0.0);
    ColmapRigidPose sensor_from_rig;
    sensor_from_rig.qvec = rotation_to_quat(R_cam_rig);
    sensor_from_rig.tvec = t_cam_rig;
    rig.sensors.push_back({{kColmapSensorCamera, camera.camera_id}, sensor_from_rig});
    const Mat3 R_S = quat_to_rotation(Quat(sensor_from_rig.qvec));  // as a reader gets it
    for (std::size_t f = 0; f < num_frames; ++f) {
      const ColmapImage& taken_with = model.images[f];
      const Mat3 R_rig_world = quat_to_rotation(Quat(taken_with.qvec));
      ColmapImage image;
      image.image_id = static_cast<std::uint32_t>(static_cast<std::size_t>(c) * num_frames + f + 1);
      image.camera_id = camera.camera_id;
      image.qvec = rotation_to_quat(Mat3(R_S * R_rig_world));
      image.tvec = R_S * taken_with.tvec + t_cam_rig;
      char name[48];
      std::snprintf(name, sizeof(name), "cam%d/image_%06zu.jpg", c, f + 1);
      image.name = name;
      const Mat3 R = quat_to_rotation(Quat(image.qvec));
      for (const ColmapPoint2D& seen : taken_with.points2D) {
        if (!seen.has_point3D()) continue;
        const Vec3 p_cam = R * model.points3D[seen.point3D_id - 1].xyz + image.tvec;
        if (!(p_cam.z() > 0.05 * options.scale)) continue;
        Vec2 uv = Vec2::Zero();
        const bool projected = visit_camera_model(camera_model, [&](auto m) {
          return decltype(m)::project(p_cam, camera.params.data(), &uv, nullptr, nullptr);
        });
        ColmapPoint2D keypoint;
        keypoint.xy = uv + options.pixel_noise * Vec2(noise(rng), noise(rng));
        keypoint.point3D_id = seen.point3D_id;
        if (!projected ||
            !(keypoint.xy.x() >= 0 && keypoint.xy.x() <= static_cast<double>(camera.width) &&
              keypoint.xy.y() >= 0 && keypoint.xy.y() <= static_cast<double>(camera.height))) {
          continue;
        }
        image.points2D.push_back(keypoint);
      }
      model.frames[f].data.push_back({{kColmapSensorCamera, camera.camera_id}, image.image_id});
      model.images.push_back(image);
    }
  }
  model.rigs.push_back(rig);
  model.has_rigs = true;
  // Tracks image by image in keypoint order, and every point's mean reprojection error.
  model.build_index();
  std::vector<double> error_sum(model.points3D.size(), 0.0);
  for (ColmapPoint3D& point : model.points3D) point.track.clear();
  for (const ColmapImage& image : model.images) {
    const ColmapCamera& camera =
        model.cameras[static_cast<std::size_t>(model.camera_index(image.camera_id))];
    const Mat3 R = quat_to_rotation(Quat(image.qvec));
    for (std::size_t k = 0; k < image.points2D.size(); ++k) {
      const ColmapPoint2D& keypoint = image.points2D[k];
      if (!keypoint.has_point3D()) continue;
      ColmapPoint3D& point = model.points3D[keypoint.point3D_id - 1];
      point.track.push_back({image.image_id, static_cast<std::uint32_t>(k)});
      const Vec2 uv = project(camera_model, R * point.xyz + image.tvec, camera.params);
      error_sum[keypoint.point3D_id - 1] += (keypoint.xy - uv).norm();
    }
  }
  for (std::size_t j = 0; j < model.points3D.size(); ++j) {
    const std::size_t n = model.points3D[j].track.size();
    model.points3D[j].error = n > 0 ? error_sum[j] / static_cast<double>(n) : 0.0;
  }
  return model;
}

}  // namespace se3ba
