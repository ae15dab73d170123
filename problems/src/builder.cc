#include "se3ba/problems/builder.h"

#include <ceres/loss_function.h>
#include <ceres/ordered_groups.h>
#include <ceres/product_manifold.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "se3ba/ceres/held_coordinates.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/matrix_ops.h"

namespace se3ba {
namespace {

PoseMat bal_camera_to_matrix(const BalCamera& camera) {
  Mat3 R;
  ceres::AngleAxisToRotationMatrix(camera.angle_axis.data(), R.data());  // column-major
  PoseMat T;
  T << R, camera.t;
  return T;
}

std::unique_ptr<ceres::LossFunction> make_loss(const std::string& name, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InvalidValueError("loss_scale must be finite and > 0, got " + std::to_string(scale));
  }
  if (name == "none") return nullptr;
  if (name == "huber") return std::make_unique<ceres::HuberLoss>(scale);
  if (name == "cauchy") return std::make_unique<ceres::CauchyLoss>(scale);
  if (name == "soft_l1") return std::make_unique<ceres::SoftLOneLoss>(scale);
  throw InvalidValueError("unknown loss '" + name +
                          "'; expected one of: none, huber, cauchy, soft_l1");
}

// The pose a camera block stores for a convention, from T_cam_world, and back (inverse(·) is its
// own inverse): world-to-camera D = T_cam_world (10.17), camera-pose D = T_cam_world⁻¹ (10.20).
PoseMat convention_pose(const PoseMat& T, Convention convention) {
  return convention == Convention::kWorldToCamera ? T : PoseMat(inverse(T));
}

void check_indices(const std::vector<int>& indices, int size, const char* what) {
  for (int i : indices) {
    if (i < 0 || i >= size) {
      throw InvalidValueError(std::string("fixed ") + what + " index " + std::to_string(i) +
                              " out of range [0, " + std::to_string(size) + ")");
    }
  }
}

// The indices of a model's parameters that `options` holds constant.
std::vector<int> constant_intrinsics(const BuildOptions& options, CameraModel model) {
  const CameraModelInfo& info = camera_model_info(model);
  std::vector<int> constant;
  for (int k = 0; k < info.num_params; ++k) {
    auto in = [k](const std::vector<int>& v) {
      return std::find(v.begin(), v.end(), k) != v.end();
    };
    if (options.fix_intrinsics || (options.fix_focal_length && in(info.focal)) ||
        (options.fix_principal_point && in(info.principal_point)) ||
        (options.fix_extra_params && in(info.extra))) {
      constant.push_back(k);
    }
  }
  return constant;
}

// centres[g] ← the centroid of the points the images of group g see (group_of_image[i]; the
// image's own index when empty), where group g sees any.
void set_point_centroids(const BaScene& scene, const std::vector<int>& group_of_image,
                         std::vector<Vec3>* centres) {
  std::vector<Vec3> sums(centres->size(), Vec3::Zero());
  std::vector<int> counts(centres->size(), 0);
  for (const BalObservation& o : scene.observations) {
    const int g = group_of_image.empty() ? o.camera : group_of_image[o.camera];
    sums[g] += scene.points[o.point];
    ++counts[g];
  }
  for (std::size_t g = 0; g < centres->size(); ++g) {
    if (counts[g] > 0) (*centres)[g] = sums[g] / counts[g];
  }
}

// Every image's chart pivot, in the world frame.
std::vector<Vec3> chart_pivots_world(const BaScene& scene, ChartPivot pivot) {
  const int num_images = static_cast<int>(scene.images.size());
  std::vector<Vec3> centres(num_images);
  for (int i = 0; i < num_images; ++i) centres[i] = inverse(scene.images[i].T_cam_world).col(3);
  switch (pivot) {
    case ChartPivot::kCameraCentre:
      return centres;
    case ChartPivot::kWorldOrigin:
      return std::vector<Vec3>(num_images, Vec3::Zero());
    case ChartPivot::kPointCentroid:
      set_point_centroids(scene, {}, &centres);
      return centres;
  }
  throw InvalidValueError("unknown chart pivot");
}

// With rigs: every pose block's chart pivot in its input frame (frames: the world; rig cameras:
// the rig). A frame's is an image's: its rig's centre (kCameraCentre), the world origin, or the
// centroid of the points its images see; a rig camera's is its own centre in the rig, or the
// rig's origin for kWorldOrigin.
std::vector<Vec3> rig_chart_pivots(const BaScene& scene, ChartPivot pivot) {
  const BaRigs& rigs = scene.rigs;
  const int num_frames = static_cast<int>(rigs.T_rig_world.size());
  const int num_sensors = static_cast<int>(rigs.T_cam_rig.size());
  std::vector<Vec3> pivots(static_cast<std::size_t>(num_frames + num_sensors), Vec3::Zero());
  if (pivot == ChartPivot::kWorldOrigin) return pivots;
  for (int f = 0; f < num_frames; ++f) pivots[f] = inverse(rigs.T_rig_world[f]).col(3);
  for (int s = 0; s < num_sensors; ++s) {
    pivots[num_frames + s] = inverse(rigs.T_cam_rig[s]).col(3);
  }
  if (pivot == ChartPivot::kPointCentroid) {
    std::vector<Vec3> frame_pivots(pivots.begin(), pivots.begin() + num_frames);
    set_point_centroids(scene, rigs.image_frame, &frame_pivots);
    std::copy(frame_pivots.begin(), frame_pivots.end(), pivots.begin());
  }
  return pivots;
}

// Throws InvalidValueError unless `rigs` describes `num_images` images.
void check_rigs(const BaRigs& rigs, int num_images) {
  const int num_frames = static_cast<int>(rigs.T_rig_world.size());
  const int num_sensors = static_cast<int>(rigs.T_cam_rig.size());
  if (static_cast<int>(rigs.image_frame.size()) != num_images ||
      static_cast<int>(rigs.image_sensor.size()) != num_images) {
    throw InvalidValueError("rigs: " + std::to_string(rigs.image_frame.size()) + " frame and " +
                            std::to_string(rigs.image_sensor.size()) + " sensor indices for " +
                            std::to_string(num_images) + " images");
  }
  for (int i = 0; i < num_images; ++i) {
    if (rigs.image_frame[i] < 0 || rigs.image_frame[i] >= num_frames || rigs.image_sensor[i] < -1 ||
        rigs.image_sensor[i] >= num_sensors) {
      throw InvalidValueError("rigs: image " + std::to_string(i) + " refers to frame " +
                              std::to_string(rigs.image_frame[i]) + " and sensor " +
                              std::to_string(rigs.image_sensor[i]) + " (rigs have " +
                              std::to_string(num_frames) + " frames, " +
                              std::to_string(num_sensors) + " sensors)");
    }
  }
}

}  // namespace

std::string to_string(ChartPivot pivot) {
  switch (pivot) {
    case ChartPivot::kCameraCentre:
      return "camera_centre";
    case ChartPivot::kWorldOrigin:
      return "world_origin";
    case ChartPivot::kPointCentroid:
      return "point_centroid";
  }
  return "unknown";
}

ChartPivot parse_chart_pivot(const std::string& name) {
  std::string valid;
  for (ChartPivot pivot : kAllChartPivots) {
    if (name == to_string(pivot)) return pivot;
    valid += (valid.empty() ? "" : ", ") + to_string(pivot);
  }
  throw InvalidValueError("unknown chart pivot '" + name + "'; expected one of: " + valid);
}

std::unique_ptr<ceres::Manifold> make_pose_manifold(Parameterization parameterization,
                                                    UpdateSide update) {
  return parameterization_info(parameterization).make_manifold(update);
}

std::unique_ptr<ceres::Manifold> make_camera_manifold(Parameterization parameterization,
                                                      UpdateSide update, int k_size,
                                                      const std::vector<int>& constant,
                                                      const std::vector<int>& held_pose_tangent) {
  const int pose_size = pose_ambient_size(parameterization);
  std::unique_ptr<ceres::Manifold> pose = make_held_coordinates_manifold(
      make_pose_manifold(parameterization, update), pose_size, held_pose_tangent);
  if (pose == nullptr) {
    if (constant.empty()) return nullptr;  // x + δ on all of [pose | intrinsics]
    std::vector<int> indices = constant;
    for (int& i : indices) i += pose_size;
    return std::make_unique<ceres::SubsetManifold>(pose_size + k_size, indices);
  }
  std::unique_ptr<ceres::Manifold> intrinsics =
      !constant.empty() ? std::unique_ptr<ceres::Manifold>(
                              std::make_unique<ceres::SubsetManifold>(k_size, constant))
                        : std::unique_ptr<ceres::Manifold>(
                              std::make_unique<ceres::EuclideanManifold<ceres::DYNAMIC>>(k_size));
  return std::make_unique<
      ceres::ProductManifold<std::unique_ptr<ceres::Manifold>, std::unique_ptr<ceres::Manifold>>>(
      std::move(pose), std::move(intrinsics));
}

std::unique_ptr<ceres::Manifold> make_camera_manifold(Parameterization parameterization,
                                                      UpdateSide update, CameraModel camera_model,
                                                      bool fix_intrinsics) {
  const int k_size = intrinsics_size(camera_model);
  std::vector<int> constant;
  if (fix_intrinsics) {
    for (int i = 0; i < k_size; ++i) constant.push_back(i);
  }
  return make_camera_manifold(parameterization, update, k_size, constant, {});
}

void store_world_to_camera(const PoseMat& T_cam_world, Parameterization parameterization,
                           Convention convention, double* block, const ChartAnchor& anchor) {
  parameterization_info(parameterization)
      .store(convention_pose(T_cam_world, convention), anchor, block);
}

PoseMat load_world_to_camera(const double* block, Parameterization parameterization,
                             Convention convention, const ChartAnchor& anchor) {
  return convention_pose(parameterization_info(parameterization).load(block, anchor), convention);
}

PoseMat flip_bal_pinhole_frame(const PoseMat& T_cam_world) {
  PoseMat flipped = T_cam_world;
  flipped.bottomRows<2>() *= -1.0;  // F = diag(1, −1, −1) on the left
  return flipped;
}

BaScene ba_scene_from_bal(const BalScene& scene, CameraModel model) {
  if (model != CameraModel::kBal && model != CameraModel::kPinhole) {
    throw InvalidValueError("a BAL scene is solved with the bal or pinhole camera model, not " +
                            to_string(model));
  }
  const bool pinhole = model == CameraModel::kPinhole;
  BaScene out;
  out.intrinsics.resize(scene.cameras.size());
  out.images.resize(scene.cameras.size());
  for (std::size_t i = 0; i < scene.cameras.size(); ++i) {
    const BalCamera& camera = scene.cameras[i];
    PoseMat T_cam_world = bal_camera_to_matrix(camera);
    BaIntrinsics& k = out.intrinsics[i];
    k.model = model;
    if (pinhole) {
      T_cam_world = flip_bal_pinhole_frame(T_cam_world);
      k.params = {camera.f, camera.f, 0.0, 0.0};
    } else {
      k.params = {camera.f, camera.k1, camera.k2};
    }
    out.images[i].T_cam_world = T_cam_world;
    out.images[i].intrinsics = static_cast<int>(i);
  }
  out.points = scene.points;
  out.observations = scene.observations;
  if (pinhole) {
    for (BalObservation& o : out.observations) o.uv.y() = -o.uv.y();
  }
  return out;
}

BalScene ba_scene_to_bal(const BaScene& scene) {
  BalScene out;
  out.cameras.resize(scene.images.size());
  bool pinhole = false;
  for (std::size_t i = 0; i < scene.images.size(); ++i) {
    const BaImage& image = scene.images[i];
    const BaIntrinsics& k = scene.intrinsics.at(static_cast<std::size_t>(image.intrinsics));
    if (k.model != CameraModel::kBal && k.model != CameraModel::kPinhole) {
      throw InvalidValueError("image " + std::to_string(i) + ": the " + to_string(k.model) +
                              " camera model has no BAL form");
    }
    pinhole = k.model == CameraModel::kPinhole;
    const PoseMat T = pinhole ? flip_bal_pinhole_frame(image.T_cam_world) : image.T_cam_world;
    BalCamera& camera = out.cameras[i];
    const Mat3 R = T.leftCols<3>();
    ceres::RotationMatrixToAngleAxis(R.data(), camera.angle_axis.data());
    camera.t = T.col(3);
    if (pinhole) {
      camera.f = 0.5 * (k.params[0] + k.params[1]);
      camera.k1 = camera.k2 = 0.0;
    } else {
      camera.f = k.params[0], camera.k1 = k.params[1], camera.k2 = k.params[2];
    }
  }
  out.points = scene.points;
  out.observations = scene.observations;
  if (pinhole) {
    for (BalObservation& o : out.observations) o.uv.y() = -o.uv.y();
  }
  return out;
}

int strided_point_slot(int rank, int count, int num_threads) {
  if (num_threads < 1 || count < 0 || rank < 0 || rank >= count) {
    throw std::invalid_argument("strided_point_slot: rank " + std::to_string(rank) + " of " +
                                std::to_string(count) + " on " + std::to_string(num_threads) +
                                " threads");
  }
  // Thread t visits slots t, t + T, …: the first count % T threads one slot more than the rest.
  const int per_thread = count / num_threads;
  const int longer = count % num_threads;
  const int in_longer_runs = longer * (per_thread + 1);
  const int thread = rank < in_longer_runs ? rank / (per_thread + 1)
                                           : longer + (rank - in_longer_runs) / per_thread;
  const int run_start = thread * per_thread + std::min(thread, longer);
  return thread + (rank - run_start) * num_threads;
}

namespace {

// Ceres aborts on a manifold block whose PlusJacobian is not finite, and a non-finite value
// anywhere makes every cost NaN: refused up front.
void check_finite(const BaScene& scene) {
  const auto check = [](bool finite, const std::string& what) {
    if (!finite) throw InvalidValueError(what + " is not finite (NaN/Inf)");
  };
  for (std::size_t k = 0; k < scene.intrinsics.size(); ++k) {
    const std::vector<double>& p = scene.intrinsics[k].params;
    check(std::all_of(p.begin(), p.end(), [](double v) { return std::isfinite(v); }),
          "intrinsics " + std::to_string(k) + ": a parameter");
  }
  for (std::size_t i = 0; i < scene.images.size(); ++i) {
    check(scene.images[i].T_cam_world.allFinite(), "image " + std::to_string(i) + ": T_cam_world");
  }
  for (std::size_t f = 0; f < scene.rigs.T_rig_world.size(); ++f) {
    check(scene.rigs.T_rig_world[f].allFinite(),
          "rigs: frame " + std::to_string(f) + ": T_rig_world");
  }
  for (std::size_t s = 0; s < scene.rigs.T_cam_rig.size(); ++s) {
    check(scene.rigs.T_cam_rig[s].allFinite(), "rigs: camera " + std::to_string(s) + ": T_cam_rig");
  }
  for (std::size_t j = 0; j < scene.points.size(); ++j) {
    check(scene.points[j].allFinite(), "point " + std::to_string(j));
  }
}

}  // namespace

BaProblem::BaProblem(const BalScene& scene, const BuildOptions& options)
    : BaProblem(ba_scene_from_bal(scene, options.camera_model), options) {
  from_bal_ = true;
}

BaProblem::BaProblem(const BaScene& scene, const BuildOptions& options)
    : options_(options), num_points_(scene.num_points()), observations_(scene.observations) {
  const Parameterization param = options_.parameterization;
  const ParameterizationInfo& info = parameterization_info(param);
  const int num_images = scene.num_images();
  const int num_intrinsics = static_cast<int>(scene.intrinsics.size());
  loss_ = make_loss(options_.loss, options_.loss_scale);
  check_indices(options_.fixed_cameras, num_images, "camera");
  check_indices(options_.fixed_translation_x_cameras, num_images, "camera");
  check_indices(options_.fixed_poses, num_images, "camera");
  check_indices(options_.fixed_points, num_points_, "point");
  if (options_.num_threads < 1) {
    throw InvalidValueError("num_threads must be >= 1, got " +
                            std::to_string(options_.num_threads));
  }
  for (int k = 0; k < num_intrinsics; ++k) {
    const BaIntrinsics& in = scene.intrinsics[k];
    if (static_cast<int>(in.params.size()) != se3ba::intrinsics_size(in.model)) {
      throw InvalidValueError("intrinsics " + std::to_string(k) + ": the " + to_string(in.model) +
                              " camera model has " +
                              std::to_string(se3ba::intrinsics_size(in.model)) +
                              " parameters, got " + std::to_string(in.params.size()));
    }
  }
  check_finite(scene);
  std::vector<int> users(num_intrinsics, 0);
  for (int i = 0; i < num_images; ++i) {
    const int k = scene.images[i].intrinsics;
    if (k < 0 || k >= num_intrinsics) {
      throw InvalidValueError("image " + std::to_string(i) + " refers to intrinsics " +
                              std::to_string(k) + " (scene has " + std::to_string(num_intrinsics) +
                              ")");
    }
    ++users[k];
  }
  for (size_t i = 0; i < observations_.size(); ++i) {
    const BalObservation& o = observations_[i];
    if (o.camera < 0 || o.camera >= num_images || o.point < 0 || o.point >= num_points_) {
      throw InvalidValueError("observation " + std::to_string(i) + " refers to camera " +
                              std::to_string(o.camera) + ", point " + std::to_string(o.point) +
                              " (scene has " + std::to_string(num_images) + " cameras, " +
                              std::to_string(num_points_) + " points)");
    }
  }

  has_rigs_ = !scene.rigs.empty();
  if (has_rigs_) {
    check_rigs(scene.rigs, num_images);
    num_frames_ = static_cast<int>(scene.rigs.T_rig_world.size());
    num_sensors_ = static_cast<int>(scene.rigs.T_cam_rig.size());
  }
  images_.resize(num_images);
  // Pose blocks: the images' or, with rigs, the frames' and then the rig cameras'.
  const int pose_blocks = num_pose_blocks();
  auto image_blocks = [&](int i) {  // (frame block, sensor block or −1)
    if (!has_rigs_) return std::make_pair(i, -1);
    const int s = scene.rigs.image_sensor[i];
    return std::make_pair(scene.rigs.image_frame[i], s < 0 ? -1 : num_frames_ + s);
  };

  // Storage. Where every image has its own intrinsics of one model (BAL), a camera is
  // [pose | intrinsics], contiguous, and may be one joint block; otherwise poses lie contiguously
  // and the intrinsics apart, in split blocks.
  const int pose_size = info.ambient_size;
  bool own = !has_rigs_ && num_intrinsics == num_images;
  for (int i = 0; own && i < num_images; ++i) {
    own = users[scene.images[i].intrinsics] == 1 &&
          scene.intrinsics[scene.images[i].intrinsics].model == scene.intrinsics[0].model;
  }
  camera_block_ = own ? options_.camera_block : CameraBlock::kSplit;
  const bool joint = camera_block_ == CameraBlock::kJoint;
  intrinsics_.resize(num_intrinsics);
  std::size_t size = 0;
  for (int i = 0; i < num_images; ++i) {
    const int k = scene.images[i].intrinsics;
    images_[i].intrinsics = k;
    intrinsics_[k].model = scene.intrinsics[k].model;
    if (has_rigs_) {
      images_[i].frame = scene.rigs.image_frame[i];
      images_[i].sensor = scene.rigs.image_sensor[i];
      images_[i].offset = static_cast<std::size_t>(images_[i].frame) * pose_size;
      continue;
    }
    images_[i].frame = i;
    images_[i].offset = size;
    size += pose_size;
    if (own) {
      intrinsics_[k].storage = 0;
      intrinsics_[k].offset = size;
      size += scene.intrinsics[k].params.size();
    }
  }
  if (has_rigs_) size = static_cast<std::size_t>(pose_blocks) * pose_size;
  cameras_.resize(size);
  if (!own) {
    std::size_t k_size = 0;
    for (int k = 0; k < num_intrinsics; ++k) {
      intrinsics_[k].model = scene.intrinsics[k].model;
      intrinsics_[k].storage = 1;
      intrinsics_[k].offset = k_size;
      k_size += scene.intrinsics[k].params.size();
    }
    intrinsics_storage_.resize(k_size);
  }
  for (int k = 0; k < num_intrinsics; ++k) {
    std::copy(scene.intrinsics[k].params.begin(), scene.intrinsics[k].params.end(),
              intrinsics_parameters(k));
  }
  // Poses; se3_chart: ξ = 0 around the starting pose as anchor, and the pivot.
  // With rigs the blocks hold T_rig_world and T_cam_rig: the same roles (T_out_in) one level
  // down, stored alike.
  std::vector<ChartAnchor> anchors;
  std::vector<Vec3> pivots_in;  // each block's pivot in its input frame (world, or rig)
  if (info.chart) {
    pivots_in = has_rigs_ ? rig_chart_pivots(scene, options_.chart_pivot)
                          : chart_pivots_world(scene, options_.chart_pivot);
  }
  for (int b = 0; b < pose_blocks; ++b) {
    const PoseMat& T_out_in = !has_rigs_        ? scene.images[b].T_cam_world
                              : b < num_frames_ ? scene.rigs.T_rig_world[b]
                                                : scene.rigs.T_cam_rig[b - num_frames_];
    double* block = pose_block_at(b);
    if (info.chart) {
      // c in D's output frame: the camera frame for world-to-camera, the world for camera pose.
      const Vec3 pivot = options_.convention == Convention::kWorldToCamera
                             ? Vec3(T_out_in.leftCols<3>() * pivots_in[b] + T_out_in.col(3))
                             : pivots_in[b];
      anchors.emplace_back(convention_pose(T_out_in, options_.convention), pivot);
      Eigen::Map<Vec6>{block}.setZero();
    } else {
      store_world_to_camera(T_out_in, param, options_.convention, block);
    }
  }
  if (info.chart) {
    // The ChartCache reads every block's ξ at a fixed stride: the poses' spacing.
    const int stride = !has_rigs_ && num_images > 1
                           ? static_cast<int>(images_[1].offset - images_[0].offset)
                           : pose_size;
    chart_cache_ = std::make_unique<ChartCache>(std::move(anchors), cameras_.data(), stride);
  }
  // Slots: a counting sort of the points by the first camera that sees them; then the held
  // points (Ceres drops constant blocks from the eliminated group), then the unseen ones. The
  // free points' ranks are spread over the solve's threads (strided_point_slot).
  std::vector<int> first_camera(num_points_, num_images);
  for (const BalObservation& o : observations_) {
    first_camera[o.point] = std::min(first_camera[o.point], o.camera);
  }
  std::vector<int> bucket(num_points_);  // num_images: held; num_images + 1: unseen
  for (int j = 0; j < num_points_; ++j) {
    bucket[j] = first_camera[j] < num_images ? first_camera[j] : num_images + 1;
  }
  for (int j : options_.fixed_points) {
    if (first_camera[j] < num_images) bucket[j] = num_images;
  }
  std::vector<int> slot_start(static_cast<size_t>(num_images) + 3, 0);
  for (int j = 0; j < num_points_; ++j) ++slot_start[bucket[j] + 1];
  for (int i = 0; i <= num_images + 1; ++i) slot_start[i + 1] += slot_start[i];
  const int num_free = slot_start[num_images];
  point_slots_.resize(num_points_);
  std::vector<int> slot_points(num_points_);  // the inverse: the point in each slot
  for (int j = 0; j < num_points_; ++j) {
    const int rank = slot_start[bucket[j]]++;
    point_slots_[j] =
        rank < num_free ? strided_point_slot(rank, num_free, options_.num_threads) : rank;
    slot_points[point_slots_[j]] = j;
  }
  points_.resize(static_cast<size_t>(num_points_) * 3);
  for (int j = 0; j < num_points_; ++j) Eigen::Map<Vec3>{point_block(j)} = scene.points[j];

  // The problem: one residual block per observation; costs, manifolds and loss owned here.
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.evaluation_callback = chart_cache_.get();  // se3_chart only
  problem_ = std::make_unique<ceres::Problem>(problem_options);

  // Manifolds, one per kind of block: (model, held pose coordinate) for joint camera blocks, the
  // pose (held or not) and each model's partly constant intrinsics for split ones.
  // held_x: 0 free, 1 translation x held, 2 the whole pose held (fixed_poses).
  // Both per pose block (the image's, or its frame's and rig camera's).
  std::vector<char> held_x(pose_blocks, 0), fixed(pose_blocks, 0);
  for (int i : options_.fixed_translation_x_cameras) held_x[image_blocks(i).first] = 1;
  for (int i : options_.fixed_poses) {
    const auto [frame, sensor] = image_blocks(i);
    held_x[frame] = 2;
    if (sensor >= 0) held_x[sensor] = 2;
  }
  if (options_.fix_sensor_from_rig) {
    for (int b = num_frames_; b < pose_blocks && has_rigs_; ++b) held_x[b] = 2;
  }
  if (options_.fix_rig_from_world) {
    for (int b = 0; b < num_frames(); ++b) held_x[b] = 2;
  }
  for (int i : options_.fixed_cameras) {
    const auto [frame, sensor] = image_blocks(i);
    fixed[frame] = 1;
    if (sensor >= 0) fixed[sensor] = 1;
  }
  const std::vector<int> held = {info.translation_x_index};
  std::map<std::pair<int, int>, ceres::Manifold*> joint_manifolds;  // (model, held)
  std::map<int, ceres::Manifold*> pose_manifolds;                   // held
  std::map<int, ceres::Manifold*> intrinsics_manifolds;             // model (partly constant)
  auto keep = [this](std::unique_ptr<ceres::Manifold> m) {
    manifolds_.push_back(std::move(m));
    return manifolds_.back().get();
  };
  auto joint_manifold = [&](int i) -> ceres::Manifold* {
    const CameraModel model = intrinsics_[images_[i].intrinsics].model;
    const auto key = std::make_pair(static_cast<int>(model), static_cast<int>(held_x[i]));
    auto it = joint_manifolds.find(key);
    if (it != joint_manifolds.end()) return it->second;
    const int k_size = se3ba::intrinsics_size(model);
    if (held_x[i] == 2) {
      // The pose part constant (a SubsetManifold of tangent size 0), the intrinsics as usual.
      std::vector<int> all_pose(pose_size);
      std::iota(all_pose.begin(), all_pose.end(), 0);
      const std::vector<int> constant = constant_intrinsics(options_, model);
      std::unique_ptr<ceres::Manifold> intrinsics =
          !constant.empty()
              ? std::unique_ptr<ceres::Manifold>(
                    std::make_unique<ceres::SubsetManifold>(k_size, constant))
              : std::unique_ptr<ceres::Manifold>(
                    std::make_unique<ceres::EuclideanManifold<ceres::DYNAMIC>>(k_size));
      return joint_manifolds[key] =
                 keep(std::make_unique<ceres::ProductManifold<std::unique_ptr<ceres::Manifold>,
                                                              std::unique_ptr<ceres::Manifold>>>(
                     std::make_unique<ceres::SubsetManifold>(pose_size, all_pose),
                     std::move(intrinsics)));
    }
    return joint_manifolds[key] = keep(make_camera_manifold(param, options_.update, k_size,
                                                            constant_intrinsics(options_, model),
                                                            held_x[i] ? held : std::vector<int>{}));
  };
  auto pose_manifold = [&](int i) -> ceres::Manifold* {  // i: a pose block
    auto it = pose_manifolds.find(held_x[i]);
    if (it != pose_manifolds.end()) return it->second;
    return pose_manifolds[held_x[i]] = keep(
               make_held_coordinates_manifold(make_pose_manifold(param, options_.update), pose_size,
                                              held_x[i] ? held : std::vector<int>{}));
  };

  // Memory layout (RESULTS.md §2.5): Ceres visits its ParameterBlocks and ResidualBlocks in the
  // Schur order (points, then cameras; residuals grouped by point) and each visit is a chain of
  // dependent loads. So the parameter blocks are added first, in that order (points in slot
  // order), the residual blocks grouped by point (stable), and every cost is built
  // before the first residual block: then Ceres' blocks, and our costs, each lie contiguously in
  // the order they are visited.
  std::vector<char> camera_observed(num_images, 0), block_observed(pose_blocks, 0);
  for (const BalObservation& o : observations_) camera_observed[o.camera] = 1;
  for (int i = 0; i < num_images; ++i) {
    if (!camera_observed[i]) continue;
    const auto [frame, sensor] = image_blocks(i);
    block_observed[frame] = 1;
    if (sensor >= 0) block_observed[sensor] = 1;
  }
  for (const int j : slot_points) {
    if (first_camera[j] < num_images) problem_->AddParameterBlock(point_block(j), 3);  // observed
  }
  std::vector<char> intrinsics_added(num_intrinsics, 0);
  auto add_intrinsics = [&](int k) {
    if (intrinsics_added[k]) return;
    intrinsics_added[k] = 1;
    const int k_size = intrinsics_size_of(k);
    problem_->AddParameterBlock(intrinsics_parameters(k), k_size);
    const std::vector<int> constant = constant_intrinsics(options_, intrinsics_[k].model);
    if (static_cast<int>(constant.size()) == k_size) {
      problem_->SetParameterBlockConstant(intrinsics_parameters(k));
    } else if (!constant.empty()) {
      const int model = static_cast<int>(intrinsics_[k].model);
      auto it = intrinsics_manifolds.find(model);
      ceres::Manifold* m = it != intrinsics_manifolds.end()
                               ? it->second
                               : (intrinsics_manifolds[model] = keep(
                                      std::make_unique<ceres::SubsetManifold>(k_size, constant)));
      problem_->SetManifold(intrinsics_parameters(k), m);
    }
  };
  for (int b = 0; has_rigs_ && b < pose_blocks; ++b) {
    if (!block_observed[b]) continue;
    problem_->AddParameterBlock(pose_block_at(b), pose_size);
    if (held_x[b] == 2) {
      problem_->SetParameterBlockConstant(pose_block_at(b));
    } else if (ceres::Manifold* m = pose_manifold(b)) {
      problem_->SetManifold(pose_block_at(b), m);
    }
  }
  for (int i = 0; !has_rigs_ && i < num_images; ++i) {
    if (!camera_observed[i]) continue;  // a camera without observations stays out of the problem
    if (joint) {
      problem_->AddParameterBlock(pose_block(i), camera_size());
      if (ceres::Manifold* m = joint_manifold(i)) problem_->SetManifold(pose_block(i), m);
    } else {
      problem_->AddParameterBlock(pose_block(i), pose_size);
      if (held_x[i] == 2) {
        problem_->SetParameterBlockConstant(pose_block(i));
      } else if (ceres::Manifold* m = pose_manifold(i)) {
        problem_->SetManifold(pose_block(i), m);
      }
      if (own) add_intrinsics(images_[i].intrinsics);
    }
  }
  if (!joint) {
    for (int i = 0; i < num_images; ++i) {
      if (camera_observed[i]) add_intrinsics(images_[i].intrinsics);
    }
  }
  // The residuals grouped by their point's slot, in observation order within a point (a stable
  // counting sort: the slots are a permutation of the points).
  std::vector<int> slot_residuals(static_cast<size_t>(num_points_) + 1, 0);
  for (const BalObservation& o : observations_) ++slot_residuals[point_slots_[o.point] + 1];
  std::partial_sum(slot_residuals.begin(), slot_residuals.end(), slot_residuals.begin());
  residual_observations_.resize(observations_.size());
  for (int r = 0; r < static_cast<int>(observations_.size()); ++r) {
    residual_observations_[slot_residuals[point_slots_[observations_[r].point]]++] = r;
  }
  // Every cost first, then every residual block, so the costs lie together in memory.
  costs_.reserve(observations_.size());
  for (const int r : residual_observations_) {
    const BalObservation& o = observations_[r];
    CostArgs args;
    args.convention = options_.convention;
    args.camera_model = intrinsics_[images_[o.camera].intrinsics].model;
    args.camera_block = camera_block_;
    args.observed = o.uv;
    const auto [frame, sensor] = image_blocks(o.camera);
    args.rig = sensor >= 0;
    if (chart_cache_) {
      args.anchor = &chart_cache_->anchor(frame);
      args.cached = &chart_cache_->point(frame);
      if (args.rig) {
        args.sensor_anchor = &chart_cache_->anchor(sensor);
        args.sensor_cached = &chart_cache_->point(sensor);
      }
    }
    costs_.push_back(info.make_cost(args));
  }
  for (size_t r = 0; r < costs_.size(); ++r) {
    const BalObservation& o = observations_[residual_observations_[r]];
    const int sensor = image_blocks(o.camera).second;
    if (sensor >= 0) {
      problem_->AddResidualBlock(costs_[r].get(), loss_.get(), pose_block_at(sensor),
                                 pose_block(o.camera), intrinsics_block(o.camera),
                                 point_block(o.point));
    } else if (joint) {
      problem_->AddResidualBlock(costs_[r].get(), loss_.get(), pose_block(o.camera),
                                 point_block(o.point));
    } else {
      problem_->AddResidualBlock(costs_[r].get(), loss_.get(), pose_block(o.camera),
                                 intrinsics_block(o.camera), point_block(o.point));
    }
  }
  for (int b = 0; b < pose_blocks; ++b) {
    if (fixed[b] && block_observed[b]) {
      problem_->SetParameterBlockConstant(pose_block_at(b));
    }
  }
  for (int i : options_.fixed_cameras) {
    if (!joint && camera_observed[i] && users[images_[i].intrinsics] == 1) {
      problem_->SetParameterBlockConstant(intrinsics_block(i));
    }
  }
  for (int j : options_.fixed_points) {
    if (problem_->HasParameterBlock(point_block(j))) {
      problem_->SetParameterBlockConstant(point_block(j));
    }
  }
}

BaProblem::~BaProblem() = default;

void BaProblem::set_ordering(ceres::Solver::Options* options) const {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int j = 0; j < num_points_; ++j) {
    double* point = const_cast<double*>(point_block(j));
    if (problem_->HasParameterBlock(point)) ordering->AddElementToGroup(point, 0);
  }
  for (int b = 0; b < num_pose_blocks(); ++b) {
    double* pose = const_cast<double*>(pose_block_at(b));
    if (problem_->HasParameterBlock(pose)) ordering->AddElementToGroup(pose, 1);
  }
  for (int i = 0; camera_block_ == CameraBlock::kSplit && i < num_cameras(); ++i) {
    if (problem_->HasParameterBlock(const_cast<double*>(pose_block(i)))) {
      ordering->AddElementToGroup(const_cast<double*>(intrinsics_block(i)), 1);
    }
  }
  options->linear_solver_ordering = ordering;
}

PoseMat BaProblem::load_block(int b) const {
  return load_world_to_camera(pose_block_at(b), options_.parameterization, options_.convention,
                              chart_cache_ ? chart_cache_->anchor(b) : ChartAnchor());
}

PoseMat BaProblem::T_rig_world(int frame) const { return load_block(frame); }

PoseMat BaProblem::T_cam_rig(int sensor) const { return load_block(num_frames_ + sensor); }

PoseMat BaProblem::model_T_cam_world(int camera) const {
  const PoseMat T = load_block(image_frame(camera));
  return has_rigs_ && images_[camera].sensor >= 0 ? compose(T_cam_rig(images_[camera].sensor), T)
                                                  : T;
}

PoseMat BaProblem::camera_world_to_camera(int camera) const {
  const PoseMat T = model_T_cam_world(camera);
  return from_bal_ && intrinsics_model(intrinsics_index(camera)) == CameraModel::kPinhole
             ? flip_bal_pinhole_frame(T)
             : T;
}

PoseMat BaProblem::T_world_cam(int camera) const { return inverse(camera_world_to_camera(camera)); }

const ChartAnchor* BaProblem::chart_anchor(int camera) const {
  return chart_cache_ ? &chart_cache_->anchor(image_frame(camera)) : nullptr;
}

BaScene BaProblem::to_ba_scene() const {
  BaScene scene;
  scene.intrinsics.resize(intrinsics_.size());
  for (int k = 0; k < num_intrinsics(); ++k) {
    scene.intrinsics[k].model = intrinsics_[k].model;
    scene.intrinsics[k].params.assign(intrinsics_parameters(k),
                                      intrinsics_parameters(k) + intrinsics_size_of(k));
  }
  scene.images.resize(images_.size());
  for (int i = 0; i < num_cameras(); ++i) {
    scene.images[i].T_cam_world = model_T_cam_world(i);
    scene.images[i].intrinsics = images_[i].intrinsics;
  }
  if (has_rigs_) {
    for (int f = 0; f < num_frames_; ++f) scene.rigs.T_rig_world.push_back(T_rig_world(f));
    for (int s = 0; s < num_sensors_; ++s) scene.rigs.T_cam_rig.push_back(T_cam_rig(s));
    for (const Image& image : images_) {
      scene.rigs.image_frame.push_back(image.frame);
      scene.rigs.image_sensor.push_back(image.sensor);
    }
  }
  scene.points.resize(num_points_);
  for (int j = 0; j < num_points_; ++j) scene.points[j] = Eigen::Map<const Vec3>(point_block(j));
  scene.observations = observations_;
  return scene;
}

BalScene BaProblem::to_scene() const { return ba_scene_to_bal(to_ba_scene()); }

// The costs are called directly: Problem::Evaluate would build a Program and an evaluator for
// each call (≈ 5 % of a 4-iteration solve of 88k residuals, two calls: RMS before and after).
bool BaProblem::evaluate_residuals(bool apply_loss, double* cost,
                                   std::vector<double>* residuals) const {
  const bool joint = camera_block_ == CameraBlock::kJoint;
  // What Problem::Evaluate would do first: the chart points brought to the current ξ.
  if (chart_cache_) chart_cache_->PrepareForEvaluation(false, true);
  if (residuals != nullptr) residuals->assign(2 * costs_.size(), 0.0);
  double sum = 0.0;
  for (std::size_t r = 0; r < costs_.size(); ++r) {
    const BalObservation& o = observations_[static_cast<std::size_t>(residual_observations_[r])];
    const double* split[3] = {pose_block(o.camera), intrinsics_block(o.camera),
                              point_block(o.point)};
    const double* joined[2] = {pose_block(o.camera), point_block(o.point)};
    const int sensor = has_rigs_ ? images_[static_cast<std::size_t>(o.camera)].sensor : -1;
    const double* rig[4] = {sensor >= 0 ? sensor_block(sensor) : nullptr, pose_block(o.camera),
                            intrinsics_block(o.camera), point_block(o.point)};
    const double* const* parameters = sensor >= 0 ? rig : joint ? joined : split;
    double e[2];
    if (!costs_[r]->Evaluate(parameters, e, nullptr) || !std::isfinite(e[0]) ||
        !std::isfinite(e[1])) {
      return false;
    }
    const double squared = e[0] * e[0] + e[1] * e[1];
    if (apply_loss && loss_ != nullptr) {
      double rho[3];
      loss_->Evaluate(squared, rho);
      sum += 0.5 * rho[0];
    } else {
      sum += 0.5 * squared;
    }
    if (residuals != nullptr) {
      (*residuals)[2 * r] = e[0];
      (*residuals)[2 * r + 1] = e[1];
    }
  }
  *cost = sum;
  return true;
}

double BaProblem::evaluate_cost(bool apply_loss) const {
  double cost = 0.0;
  if (!evaluate_residuals(apply_loss, &cost, nullptr))
    return std::numeric_limits<double>::quiet_NaN();
  return cost;
}

double BaProblem::rms_reprojection_error_px() const {
  if (observations_.empty()) return 0.0;
  return std::sqrt(2.0 * evaluate_cost(false) / static_cast<double>(observations_.size()));
}

std::vector<double> BaProblem::reprojection_errors_px() const {
  std::vector<double> errors(observations_.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> residuals;
  double cost = 0.0;
  if (!evaluate_residuals(false, &cost, &residuals)) return errors;
  for (std::size_t r = 0; r < residual_observations_.size(); ++r) {
    errors[static_cast<std::size_t>(residual_observations_[r])] =
        std::hypot(residuals[2 * r], residuals[2 * r + 1]);
  }
  return errors;
}

double BaProblem::cost() const { return evaluate_cost(true); }

}  // namespace se3ba
