// COLMAP sparse models (cameras, images, points3D) in COLMAP 3.x's binary and text formats, and
// their conversion to and from BAL scenes; COLMAP 3.12's rigs and frames too.   [COLMAP docs,
// "Output Format"; 3.8 src/base/reconstruction.cc; 3.12 src/colmap/scene/reconstruction_io_*.cc]
//
// Binary (little-endian; every file starts with a uint64 record count):
//   cameras.bin:  camera_id u32, model_id i32, width u64, height u64, params f64 ×
//   num_params(model) images.bin:   image_id u32, qvec f64×4 (qw qx qy qz), tvec f64×3, camera_id
//   u32,
//                 name (bytes, NUL-terminated), num_points2D u64, num_points2D × (x f64, y f64,
//                 point3D_id u64; 2^64−1 = none)
//   points3D.bin: point3D_id u64, xyz f64×3, rgb u8×3, error f64, track_length u64,
//                 track_length × (image_id u32, point2D_idx u32)
//   rigs.bin (COLMAP ≥ 3.12, optional, with frames.bin): rig_id u32, num_sensors u32, then when
//                 num_sensors > 0 the reference sensor (type i32, id u32) and num_sensors − 1 ×
//                 (type i32, id u32, has_pose u8, has_pose × (qvec f64×4, tvec f64×3))
//   frames.bin:   frame_id u32, rig_id u32, rig_from_world qvec f64×4 tvec f64×3, num_data_ids
//                 u32, num_data_ids × (sensor type i32, sensor id u32, data_id u64)
// Text: one line per camera "CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]"; two lines per image
// "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME" and "POINTS2D[] as (X Y POINT3D_ID)" (POINT3D_ID
// −1 = none); one line per point "POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID
// POINT2D_IDX)"; one line per rig "RIG_ID NUM_SENSORS [REF_SENSOR_TYPE REF_SENSOR_ID] SENSORS[] as
// (SENSOR_TYPE SENSOR_ID HAS_POSE [QW QX QY QZ TX TY TZ])" and per frame "FRAME_ID RIG_ID QW QX QY
// QZ TX TY TZ NUM_DATA_IDS DATA_IDS[] as (SENSOR_TYPE SENSOR_ID DATA_ID)", sensor types by name
// (CAMERA, IMU); '#' lines are comments. Values are written as COLMAP writes them (precision 17,
// "%.17g"), so every double reads back bit for bit.
//
// Poses are cam_from_world: p_cam = R(q)·p_world + t, q = qvec/|qvec| (Hamilton, w first); the
// camera looks down +z with image x right and y down; pixel (0, 0) is the upper-left image corner.
// qvec is kept exactly as stored (COLMAP itself renormalizes it when it reads and writes), so a
// binary read → write is byte-identical.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "se3ba/core/types.h"
#include "se3ba/io/errors.h"
#include "se3ba/io/scene.h"

namespace se3ba {

// One of COLMAP's camera models (3.8: src/base/camera_models.h; later: src/colmap/sensor/models.h):
// id, name, parameter count.
struct ColmapCameraModelInfo {
  int id;
  const char* name;
  int num_params;
};

// Every model COLMAP defines, by id: 0..10 as in COLMAP 3.8, then RAD_TAN_THIN_PRISM_FISHEYE,
// SIMPLE_DIVISION, DIVISION, SIMPLE_FISHEYE, FISHEYE, EUCM and EQUIRECTANGULAR (11..17).
const std::vector<ColmapCameraModelInfo>& colmap_camera_models();
const ColmapCameraModelInfo* find_colmap_camera_model(int id);  // nullptr if unknown
const ColmapCameraModelInfo* find_colmap_camera_model(
    const std::string& name);  // nullptr if unknown

// The point3D_id of a keypoint without a 3D point (binary 2^64−1, text "-1").
inline constexpr std::uint64_t kColmapInvalidPoint3DId = std::numeric_limits<std::uint64_t>::max();

struct ColmapCamera {
  std::uint32_t camera_id = 0;
  int model_id = 0;  // ColmapCameraModelInfo::id
  std::uint64_t width = 0, height = 0;
  std::vector<double> params;  // in the model's order, e.g. RADIAL: f, cx, cy, k1, k2
};

struct ColmapPoint2D {
  Vec2 xy = Vec2::Zero();  // pixels
  std::uint64_t point3D_id = kColmapInvalidPoint3DId;
  bool has_point3D() const { return point3D_id != kColmapInvalidPoint3DId; }
};

struct ColmapImage {
  std::uint32_t image_id = 0;
  Vec4 qvec = Vec4(1, 0, 0, 0);  // qw qx qy qz, cam_from_world (not necessarily unit)
  Vec3 tvec = Vec3::Zero();      // cam_from_world translation
  std::uint32_t camera_id = 0;
  std::string name;
  std::vector<ColmapPoint2D> points2D;  // keypoints; point2D_idx indexes this vector
};

struct ColmapTrackElement {
  std::uint32_t image_id = 0;
  std::uint32_t point2D_idx = 0;
};

struct ColmapPoint3D {
  std::uint64_t point3D_id = 0;
  Vec3 xyz = Vec3::Zero();
  std::array<std::uint8_t, 3> rgb{};
  double error = 0.0;  // mean reprojection error in pixels as COLMAP stored it (−1: unknown)
  std::vector<ColmapTrackElement> track;
};

// COLMAP ≥ 3.12's sensor types (src/colmap/sensor/rig.h, SensorType).
inline constexpr std::int32_t kColmapSensorCamera = 0;
inline constexpr std::int32_t kColmapSensorImu = 1;

struct ColmapSensorId {
  std::int32_t type = kColmapSensorCamera;  // kColmapSensorCamera or kColmapSensorImu
  std::uint32_t id = 0;                     // the camera_id of a camera
};

// A rigid transform b_from_a: p_b = R(q)·p_a + t, q = qvec/|qvec| (Hamilton, w first).
struct ColmapRigidPose {
  Vec4 qvec = Vec4(1, 0, 0, 0);
  Vec3 tvec = Vec3::Zero();
};

struct ColmapRigSensor {
  ColmapSensorId sensor;
  std::optional<ColmapRigidPose> sensor_from_rig;  // unset: the reference sensor, or unknown
};

// Sensors with fixed poses relative to each other (COLMAP ≥ 3.12). A model of COLMAP's standard
// pipeline has one rig per camera, holding that camera alone.
struct ColmapRig {
  std::uint32_t rig_id = 0;
  std::vector<ColmapRigSensor> sensors;  // sensors[0] is the reference sensor (no pose)
};

struct ColmapFrameData {
  ColmapSensorId sensor;
  std::uint64_t data_id = 0;  // the image_id of a camera's image
};

// One capture of a rig: its pose and the images taken (COLMAP ≥ 3.12). An image's cam_from_world
// is sensor_from_rig · rig_from_world (the identity sensor_from_rig for the reference sensor).
struct ColmapFrame {
  std::uint32_t frame_id = 0;
  std::uint32_t rig_id = 0;
  ColmapRigidPose rig_from_world;
  std::vector<ColmapFrameData> data;
};

struct ColmapModel {
  std::vector<ColmapCamera> cameras;    // file order (kept: a binary round trip is byte-identical)
  std::vector<ColmapImage> images;      // file order
  std::vector<ColmapPoint3D> points3D;  // file order
  // rigs and frames files (COLMAP ≥ 3.12): read when the model has them, written when set.
  bool has_rigs = false;
  std::vector<ColmapRig> rigs;      // file order
  std::vector<ColmapFrame> frames;  // file order

  // Index into the vectors above of the record with that id, −1 if absent. Valid after
  // build_index() (read_colmap_model and bal_to_colmap call it); with duplicate ids, the first.
  int camera_index(std::uint32_t camera_id) const;
  int image_index(std::uint32_t image_id) const;
  std::int64_t point3D_index(std::uint64_t point3D_id) const;
  void build_index();  // (re)builds the id → index maps
  // Keypoints with a 3D point, over all images (COLMAP's "Observations").
  std::size_t num_observations() const;
  // Keypoints over all images, with or without a 3D point.
  std::size_t num_points2D() const;

 private:
  std::unordered_map<std::uint32_t, int> camera_index_;
  std::unordered_map<std::uint32_t, int> image_index_;
  std::unordered_map<std::uint64_t, std::int64_t> point3D_index_;
};

enum class ColmapFormat { kBinary, kText };
std::string to_string(ColmapFormat f);                 // "bin" | "txt"
ColmapFormat parse_colmap_format(const std::string&);  // "bin" | "txt"; else InvalidValueError
// The three file names of `f`: {"cameras.bin", "images.bin", "points3D.bin"} or the .txt ones.
std::array<std::string, 3> colmap_file_names(ColmapFormat f);
// The rigs and frames files of `f` (COLMAP ≥ 3.12): {"rigs.bin", "frames.bin"} or the .txt ones.
std::array<std::string, 2> colmap_rig_file_names(ColmapFormat f);
// Every file of a model in `f`: the three above, then the two rig files when with_rigs (what
// write_colmap_model writes for a model with has_rigs == with_rigs).
std::vector<std::string> colmap_model_file_names(ColmapFormat f, bool with_rigs);
// The formats whose three files are all present in `dir` (binary first).
std::vector<ColmapFormat> colmap_formats_in(const std::string& dir);
bool is_colmap_model_dir(const std::string& dir);  // some format complete in `dir`

// Reads `format` from `dir`, or when unset the binary model if complete, else the text one (as
// COLMAP's Reconstruction::Read does); *format_read says which. The rigs and frames files of that
// format are read when both are there (has_rigs); one without the other is a FileFormatError.
// Then validates the model
// (validate_colmap_model) and builds its index. A malformed file throws FileFormatError naming
// the file, the record (id and index) or line, the field and what was expected; a missing or
// unreadable file (or no complete model in `dir`) throws FileIoError.
ColmapModel read_colmap_model(const std::string& dir,
                              std::optional<ColmapFormat> format = std::nullopt,
                              ColmapFormat* format_read = nullptr);

// Gives a model without rigs (has_rigs false) the rigs and frames COLMAP 3.12 and later create
// when they read one (CreateOneRigPerCamera, CreateFrameForImage): a rig per camera, id the
// camera_id, holding that camera alone; a frame per image, id the image_id, of its camera's rig,
// rig_from_world its pose, its one datum the image. In camera and image order. Throws
// InvalidValueError if the model has rigs already.
void add_one_rig_per_camera(ColmapModel* model);

// Checks a model: unique camera/image/point ids, known camera models with their parameter count,
// finite params, qvec, tvec, xy, xyz and error, qvec ≠ 0, non-empty names without NUL, line
// breaks, every image's camera present, point ids ≠ 2^64−1, and the keypoint ↔ track links:
// each track element names an existing image and keypoint that refers back to the point, and
// each keypoint with a 3D point is listed exactly once by that point's track; with rigs: unique
// rig and frame ids, sensor types CAMERA or IMU, every camera sensor an existing camera in one
// rig at most, the reference sensor without a pose, finite non-zero poses, every frame's rig
// present and its data the rig's sensors, every camera datum an existing image of that camera,
// and every image in exactly one frame (COLMAP reads an image's pose from its frame). Throws
// FileFormatError whose message starts with `name` and names the record and field.
void validate_colmap_model(const ColmapModel& model, const std::string& name);

// Writes the three files of `format` into `dir` (created if missing), and the rigs and frames
// files when model.has_rigs. The model is validated and every file serialized in memory first;
// then each file is written with write_file_atomically (rigs, cameras, frames, images, points3D:
// COLMAP's order). Records keep the model's order. Text output is
// COLMAP 3.8's (headers included); it cannot hold image names with whitespace (FileFormatError).
// Throws FileFormatError for an invalid model, FileIoError on I/O failure.
void write_colmap_model(const std::string& dir, const ColmapModel& model, ColmapFormat format);

// BAL → COLMAP. BAL's camera looks down −z with image y up, COLMAP's down +z with y down: the
// camera frame is turned by F = diag(1, −1, −1), T_colmap = F·T_bal (R = F·R(aa), t = F·t), and
// image y is negated. Each BAL camera j becomes camera j+1 (RADIAL [f, cx, cy, k1, k2]) and image
// j+1 named "image_%06d.jpg" (j+1) using it. Image size: width = max(1, ⌈2·max|u|⌉) and height =
// max(1, ⌈2·max|v|⌉) over the camera's observations (1 × 1 without any), the smallest image
// centred on the principal point that holds them; cx = width/2, cy = height/2; keypoint =
// (u + cx, −v + cy). Observation k becomes a keypoint of its image, in observation order; point i
// becomes point3D i+1, grey (128, 128, 128), error 0 (not computed here), whose track lists its
// observations in observation order. Throws FileFormatError for a scene validate_scene rejects,
// InvalidValueError for an observation too far out for an image size (|u| or |v| > 2^52).
ColmapModel bal_to_colmap(const BalScene& scene);

// COLMAP → BAL (the inverse of bal_to_colmap up to the observation order). Each image becomes a
// BAL camera (file order; shared COLMAP cameras are duplicated): R_bal = F·R(q/|q|),
// aa = log(R_bal), t_bal = F·t, u = x − cx, v = cy − y, f and k1, k2 from SIMPLE_PINHOLE [f cx cy],
// PINHOLE [fx fy cx cy] with fx == fy, SIMPLE_RADIAL [f cx cy k] or RADIAL [f cx cy k1 k2]; any
// other model used by an image, fx ≠ fy or f = 0 throws InvalidValueError naming camera, image
// and model (unused cameras are ignored). Points keep their order; observations are listed image
// by image in keypoint order (as BAL files sort them); keypoints without a 3D point are dropped.
// Validates the model first (FileFormatError).
BalScene colmap_to_bal(const ColmapModel& model);

}  // namespace se3ba
