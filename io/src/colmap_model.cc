// COLMAP model: camera-model table, id index, format detection, validation, read/write dispatch.
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <system_error>
#include <utility>

#include "colmap_internal.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/colmap.h"

namespace se3ba {

const std::vector<ColmapCameraModelInfo>& colmap_camera_models() {
  // COLMAP 3.8, src/base/camera_models.h: CAMERA_MODEL_DEFINITIONS(id, name, num_params); ids 11
  // and on from later COLMAP, src/colmap/sensor/models.h (CameraModelId).
  static const std::vector<ColmapCameraModelInfo> kModels = {{0, "SIMPLE_PINHOLE", 3},
                                                             {1, "PINHOLE", 4},
                                                             {2, "SIMPLE_RADIAL", 4},
                                                             {3, "RADIAL", 5},
                                                             {4, "OPENCV", 8},
                                                             {5, "OPENCV_FISHEYE", 8},
                                                             {6, "FULL_OPENCV", 12},
                                                             {7, "FOV", 5},
                                                             {8, "SIMPLE_RADIAL_FISHEYE", 4},
                                                             {9, "RADIAL_FISHEYE", 5},
                                                             {10, "THIN_PRISM_FISHEYE", 12},
                                                             {11, "RAD_TAN_THIN_PRISM_FISHEYE", 16},
                                                             {12, "SIMPLE_DIVISION", 4},
                                                             {13, "DIVISION", 5},
                                                             {14, "SIMPLE_FISHEYE", 3},
                                                             {15, "FISHEYE", 4},
                                                             {16, "EUCM", 6},
                                                             {17, "EQUIRECTANGULAR", 2}};
  return kModels;
}

const ColmapCameraModelInfo* find_colmap_camera_model(int id) {
  for (const ColmapCameraModelInfo& m : colmap_camera_models()) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

const ColmapCameraModelInfo* find_colmap_camera_model(const std::string& name) {
  for (const ColmapCameraModelInfo& m : colmap_camera_models()) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

int ColmapModel::camera_index(std::uint32_t camera_id) const {
  const auto it = camera_index_.find(camera_id);
  return it == camera_index_.end() ? -1 : it->second;
}

int ColmapModel::image_index(std::uint32_t image_id) const {
  const auto it = image_index_.find(image_id);
  return it == image_index_.end() ? -1 : it->second;
}

std::int64_t ColmapModel::point3D_index(std::uint64_t point3D_id) const {
  const auto it = point3D_index_.find(point3D_id);
  return it == point3D_index_.end() ? -1 : it->second;
}

void ColmapModel::build_index() {
  camera_index_.clear();
  image_index_.clear();
  point3D_index_.clear();
  camera_index_.reserve(cameras.size());
  image_index_.reserve(images.size());
  point3D_index_.reserve(points3D.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    camera_index_.emplace(cameras[i].camera_id, static_cast<int>(i));
  }
  for (std::size_t i = 0; i < images.size(); ++i) {
    image_index_.emplace(images[i].image_id, static_cast<int>(i));
  }
  for (std::size_t i = 0; i < points3D.size(); ++i) {
    point3D_index_.emplace(points3D[i].point3D_id, static_cast<std::int64_t>(i));
  }
}

std::size_t ColmapModel::num_observations() const {
  std::size_t n = 0;
  for (const ColmapImage& image : images) {
    for (const ColmapPoint2D& p : image.points2D) n += p.has_point3D() ? 1 : 0;
  }
  return n;
}

std::size_t ColmapModel::num_points2D() const {
  std::size_t n = 0;
  for (const ColmapImage& image : images) n += image.points2D.size();
  return n;
}

std::string to_string(ColmapFormat f) { return f == ColmapFormat::kBinary ? "bin" : "txt"; }

ColmapFormat parse_colmap_format(const std::string& s) {
  if (s == "bin") return ColmapFormat::kBinary;
  if (s == "txt") return ColmapFormat::kText;
  throw InvalidValueError("unknown COLMAP model format '" + s +
                          "': expected 'bin' (cameras.bin, images.bin, points3D.bin) or 'txt' "
                          "(cameras.txt, images.txt, points3D.txt)");
}

std::array<std::string, 3> colmap_file_names(ColmapFormat f) {
  const std::string ext = f == ColmapFormat::kBinary ? ".bin" : ".txt";
  return {"cameras" + ext, "images" + ext, "points3D" + ext};
}

std::array<std::string, 2> colmap_rig_file_names(ColmapFormat f) {
  const std::string ext = f == ColmapFormat::kBinary ? ".bin" : ".txt";
  return {"rigs" + ext, "frames" + ext};
}

std::vector<std::string> colmap_model_file_names(ColmapFormat f, bool with_rigs) {
  const std::array<std::string, 3> three = colmap_file_names(f);
  std::vector<std::string> names(three.begin(), three.end());
  if (with_rigs) {
    for (const std::string& name : colmap_rig_file_names(f)) names.push_back(name);
  }
  return names;
}

namespace {

std::string join_path(const std::string& dir, const std::string& file) {
  if (dir.empty()) return file;
  return dir.back() == '/' ? dir + file : dir + "/" + file;
}

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

colmap_detail::FileNames file_paths(const std::string& dir, ColmapFormat f, bool with_rigs) {
  const std::array<std::string, 3> names = colmap_file_names(f);
  colmap_detail::FileNames paths{join_path(dir, names[0]), join_path(dir, names[1]),
                                 join_path(dir, names[2]), "", ""};
  if (with_rigs) {
    const std::array<std::string, 2> rig_names = colmap_rig_file_names(f);
    paths.rigs = join_path(dir, rig_names[0]);
    paths.frames = join_path(dir, rig_names[1]);
  }
  return paths;
}

[[noreturn]] void invalid(const std::string& file, const std::string& what) {
  throw FileFormatError(file + ": " + what);
}

int first_non_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return i;
  }
  return -1;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

// A pose of an image, rig sensor or frame: a finite quaternion, not zero, and a finite
// translation. Messages are `what`, a space, the field ("QW" … "TZ") and what was expected.
void check_pose(const Vec4& qvec, const Vec3& tvec, const std::string& file,
                const std::string& what) {
  static const char* const kQ[4] = {"QW", "QX", "QY", "QZ"};
  static const char* const kT[3] = {"TX", "TY", "TZ"};
  int bad = first_non_finite(qvec.data(), 4);
  if (bad >= 0) {
    invalid(file, what + " " + kQ[bad] + ": expected a finite number, got " + number(qvec[bad]));
  }
  if (qvec.isZero(0.0)) {
    invalid(file, what +
                      " QW QX QY QZ: the zero quaternion is no rotation, expected a non-zero "
                      "quaternion");
  }
  bad = first_non_finite(tvec.data(), 3);
  if (bad >= 0) {
    invalid(file, what + " " + kT[bad] + ": expected a finite number, got " + number(tvec[bad]));
  }
}

}  // namespace

std::vector<ColmapFormat> colmap_formats_in(const std::string& dir) {
  std::vector<ColmapFormat> formats;
  for (const ColmapFormat f : {ColmapFormat::kBinary, ColmapFormat::kText}) {
    const colmap_detail::FileNames p = file_paths(dir, f, false);
    if (is_regular_file(p.cameras) && is_regular_file(p.images) && is_regular_file(p.points3D)) {
      formats.push_back(f);
    }
  }
  return formats;
}

bool is_colmap_model_dir(const std::string& dir) { return !colmap_formats_in(dir).empty(); }

ColmapModel read_colmap_model(const std::string& dir, std::optional<ColmapFormat> format,
                              ColmapFormat* format_read) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) throw FileIoError(dir + ": cannot open: " + errno_text());
  if (!S_ISDIR(st.st_mode)) {
    throw FileIoError(dir + ": not a directory, expected a COLMAP model directory");
  }
  if (!format) {
    const std::vector<ColmapFormat> found = colmap_formats_in(dir);
    if (found.empty()) {
      throw FileIoError(
          dir +
          ": is a directory but no COLMAP model: expected cameras.bin, images.bin, points3D.bin or "
          "cameras.txt, images.txt, points3D.txt");
    }
    format = found.front();
  }
  colmap_detail::FileNames paths = file_paths(dir, *format, true);
  const bool has_rigs = is_regular_file(paths.rigs);
  const bool has_frames = is_regular_file(paths.frames);
  if (has_rigs != has_frames) {
    const std::array<std::string, 2> names = colmap_rig_file_names(*format);
    throw FileFormatError((has_rigs ? paths.rigs : paths.frames) + ": " +
                          (has_rigs ? names[1] : names[0]) +
                          " is missing: a model holds both (COLMAP 3.12 and later) or neither");
  }
  if (!has_rigs) paths.rigs = paths.frames = "";  // read_binary / read_text: no rig files
  colmap_detail::RecordLocations locations;
  ColmapModel model = *format == ColmapFormat::kBinary
                          ? colmap_detail::read_binary(paths, &locations)
                          : colmap_detail::read_text(paths, &locations);
  colmap_detail::validate(model, paths, &locations);
  model.build_index();
  if (format_read != nullptr) *format_read = *format;
  return model;
}

void add_one_rig_per_camera(ColmapModel* model) {
  if (model->has_rigs)
    throw InvalidValueError("add_one_rig_per_camera: the model has rigs already");
  model->rigs.clear();
  model->frames.clear();
  for (const ColmapCamera& camera : model->cameras) {
    ColmapRig rig;
    rig.rig_id = camera.camera_id;
    rig.sensors.push_back({{kColmapSensorCamera, camera.camera_id}, std::nullopt});
    model->rigs.push_back(std::move(rig));
  }
  for (const ColmapImage& image : model->images) {
    ColmapFrame frame;
    frame.frame_id = image.image_id;
    frame.rig_id = image.camera_id;
    frame.rig_from_world = {image.qvec, image.tvec};
    frame.data.push_back({{kColmapSensorCamera, image.camera_id}, image.image_id});
    model->frames.push_back(std::move(frame));
  }
  model->has_rigs = true;
}

void validate_colmap_model(const ColmapModel& model, const std::string& name) {
  colmap_detail::validate(model, {name, name, name, name, name}, nullptr);
}

void write_colmap_model(const std::string& dir, const ColmapModel& model, ColmapFormat format) {
  const colmap_detail::FileNames paths = file_paths(dir, format, model.has_rigs);
  colmap_detail::validate(model, paths, nullptr);
  const bool binary = format == ColmapFormat::kBinary;
  const std::array<std::string, 3> bytes =
      binary ? colmap_detail::serialize_binary(model) : colmap_detail::serialize_text(model, paths);
  std::array<std::string, 2> rig_bytes;
  if (model.has_rigs) {
    rig_bytes = binary ? colmap_detail::serialize_rigs_binary(model)
                       : colmap_detail::serialize_rigs_text(model);
  }
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  if (ec) throw FileIoError(dir + ": cannot create directory: " + ec.message());
  // COLMAP's order: rigs, cameras, frames, images, points3D.
  std::vector<std::pair<const std::string*, const std::string*>> files;
  if (model.has_rigs) files.emplace_back(&paths.rigs, &rig_bytes[0]);
  files.emplace_back(&paths.cameras, &bytes[0]);
  if (model.has_rigs) files.emplace_back(&paths.frames, &rig_bytes[1]);
  files.emplace_back(&paths.images, &bytes[1]);
  files.emplace_back(&paths.points3D, &bytes[2]);
  for (const auto& [target, content] : files) {
    const std::string& data = *content;
    write_file_atomically(*target, [&data](std::ostream& out) {
      out.write(data.data(), static_cast<std::streamsize>(data.size()));
    });
  }
}

namespace colmap_detail {

std::string record_label(const char* kind, std::uint64_t id, std::size_t index, std::size_t count,
                         const std::vector<std::uint64_t>* locations, const char* unit) {
  std::string s = std::string(kind) + " " + std::to_string(id) + " (record " +
                  std::to_string(index + 1) + " of " + std::to_string(count);
  if (locations != nullptr && index < locations->size()) {
    s += std::string(", ") + unit + " " + std::to_string((*locations)[index]);
  }
  return s + ")";
}

namespace {

std::string sensor_label(const ColmapSensorId& s) {
  return std::string(s.type == kColmapSensorImu ? "IMU " : "CAMERA ") + std::to_string(s.id);
}

std::uint64_t sensor_key(const ColmapSensorId& s) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(s.type)) << 32) | s.id;
}

}  // namespace

void validate_rigs(const ColmapModel& model, const FileNames& names,
                   const RecordLocations* locations,
                   const std::unordered_map<std::uint32_t, std::size_t>& camera_index,
                   const std::unordered_map<std::uint32_t, std::size_t>& image_index) {
  const char* unit = locations != nullptr ? locations->unit : "";
  auto rig_label = [&](std::size_t i) {
    return record_label("rig", model.rigs[i].rig_id, i, model.rigs.size(),
                        locations ? &locations->rigs : nullptr, unit);
  };
  auto frame_label = [&](std::size_t i) {
    return record_label("frame", model.frames[i].frame_id, i, model.frames.size(),
                        locations ? &locations->frames : nullptr, unit);
  };

  // Rigs: unique ids; each sensor in one rig; camera sensors exist.
  std::unordered_map<std::uint32_t, std::size_t> rig_index;
  std::unordered_map<std::uint64_t, std::size_t> sensor_rig;  // sensor → rig record
  for (std::size_t i = 0; i < model.rigs.size(); ++i) {
    const ColmapRig& rig = model.rigs[i];
    const auto [it, fresh] = rig_index.emplace(rig.rig_id, i);
    if (!fresh) {
      invalid(names.rigs, rig_label(i) + ": RIG_ID: duplicate id, already used by record " +
                              std::to_string(it->second + 1));
    }
    for (std::size_t k = 0; k < rig.sensors.size(); ++k) {
      const ColmapRigSensor& s = rig.sensors[k];
      const std::string what =
          rig_label(i) + ": " +
          (k == 0 ? std::string("REF_SENSOR") : "SENSORS[" + std::to_string(k - 1) + "]") + " (" +
          sensor_label(s.sensor) + ")";
      if (s.sensor.type != kColmapSensorCamera && s.sensor.type != kColmapSensorImu) {
        invalid(names.rigs, what + ": SENSOR_TYPE: expected CAMERA (0) or IMU (1), got " +
                                std::to_string(s.sensor.type));
      }
      if (s.sensor.type == kColmapSensorCamera && camera_index.count(s.sensor.id) == 0) {
        invalid(names.rigs, what + ": camera " + std::to_string(s.sensor.id) +
                                " does not exist in " + names.cameras);
      }
      const auto [at, first] = sensor_rig.emplace(sensor_key(s.sensor), i);
      if (!first) {
        invalid(names.rigs, what + ": the sensor is already in " + rig_label(at->second) +
                                "; a sensor belongs to one rig");
      }
      if (k == 0 && s.sensor_from_rig) {
        invalid(names.rigs, what +
                                ": the reference sensor defines the rig's frame and has no "
                                "sensor_from_rig pose");
      }
      if (s.sensor_from_rig) {
        check_pose(s.sensor_from_rig->qvec, s.sensor_from_rig->tvec, names.rigs, what + ":");
      }
    }
  }

  // Frames: unique ids, an existing rig, data of the rig's sensors; each image in one frame.
  std::unordered_map<std::uint32_t, std::size_t> frame_index;
  std::vector<std::size_t> image_frame(model.images.size(), model.frames.size());
  for (std::size_t i = 0; i < model.frames.size(); ++i) {
    const ColmapFrame& frame = model.frames[i];
    const auto [it, fresh] = frame_index.emplace(frame.frame_id, i);
    if (!fresh) {
      invalid(names.frames, frame_label(i) + ": FRAME_ID: duplicate id, already used by record " +
                                std::to_string(it->second + 1));
    }
    const auto rig = rig_index.find(frame.rig_id);
    if (rig == rig_index.end()) {
      invalid(names.frames, frame_label(i) + ": RIG_ID: rig " + std::to_string(frame.rig_id) +
                                " does not exist in " + names.rigs);
    }
    check_pose(frame.rig_from_world.qvec, frame.rig_from_world.tvec, names.frames,
               frame_label(i) + ": RIG_FROM_WORLD");
    for (std::size_t k = 0; k < frame.data.size(); ++k) {
      const ColmapFrameData& d = frame.data[k];
      const std::string what = frame_label(i) + ": DATA_IDS[" + std::to_string(k) + "] (" +
                               sensor_label(d.sensor) + ", data " + std::to_string(d.data_id) + ")";
      const auto owner = sensor_rig.find(sensor_key(d.sensor));
      if (owner == sensor_rig.end() || owner->second != rig->second) {
        invalid(names.frames, what + ": the sensor is not in the frame's rig " +
                                  std::to_string(frame.rig_id) + " in " + names.rigs);
      }
      if (d.sensor.type != kColmapSensorCamera) continue;
      const auto image = d.data_id <= std::numeric_limits<std::uint32_t>::max()
                             ? image_index.find(static_cast<std::uint32_t>(d.data_id))
                             : image_index.end();
      if (image == image_index.end()) {
        invalid(names.frames, what + ": DATA_ID: image " + std::to_string(d.data_id) +
                                  " does not exist in " + names.images);
      }
      const ColmapImage& im = model.images[image->second];
      if (im.camera_id != d.sensor.id) {
        invalid(names.frames, what + ": image " + std::to_string(im.image_id) + " is of camera " +
                                  std::to_string(im.camera_id) + " in " + names.images +
                                  ", expected camera " + std::to_string(d.sensor.id));
      }
      std::size_t& holder = image_frame[image->second];
      if (holder != model.frames.size()) {
        invalid(names.frames, what + ": image " + std::to_string(im.image_id) + " is already in " +
                                  frame_label(holder) + "; an image belongs to one frame");
      }
      holder = i;
    }
  }
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    if (image_frame[i] == model.frames.size()) {
      invalid(names.frames, "image " + std::to_string(model.images[i].image_id) + " of " +
                                names.images +
                                " is in no frame; every image is the datum of one frame");
    }
  }
}

void validate(const ColmapModel& model, const FileNames& names, const RecordLocations* locations) {
  const char* unit = locations != nullptr ? locations->unit : "";
  auto camera_label = [&](std::size_t i) {
    return record_label("camera", model.cameras[i].camera_id, i, model.cameras.size(),
                        locations ? &locations->cameras : nullptr, unit);
  };
  auto image_label = [&](std::size_t i) {
    return record_label("image", model.images[i].image_id, i, model.images.size(),
                        locations ? &locations->images : nullptr, unit);
  };
  auto point_label = [&](std::size_t i) {
    return record_label("point3D", model.points3D[i].point3D_id, i, model.points3D.size(),
                        locations ? &locations->points3D : nullptr, unit);
  };

  // Cameras.
  std::unordered_map<std::uint32_t, std::size_t> camera_index;
  camera_index.reserve(model.cameras.size());
  for (std::size_t i = 0; i < model.cameras.size(); ++i) {
    const ColmapCamera& c = model.cameras[i];
    const auto [it, fresh] = camera_index.emplace(c.camera_id, i);
    if (!fresh) {
      invalid(names.cameras, camera_label(i) +
                                 ": CAMERA_ID: duplicate id, already used by record " +
                                 std::to_string(it->second + 1));
    }
    const ColmapCameraModelInfo* info = find_colmap_camera_model(c.model_id);
    if (info == nullptr) {
      invalid(names.cameras, camera_label(i) + ": MODEL: unknown camera model id " +
                                 std::to_string(c.model_id) +
                                 ", expected 0..17 (COLMAP's camera models)");
    }
    if (c.params.size() != static_cast<std::size_t>(info->num_params)) {
      invalid(names.cameras, camera_label(i) + ": PARAMS: model " + info->name + " has " +
                                 std::to_string(info->num_params) + " parameters, got " +
                                 std::to_string(c.params.size()));
    }
    const int bad = first_non_finite(c.params.data(), static_cast<int>(c.params.size()));
    if (bad >= 0) {
      invalid(names.cameras, camera_label(i) + ": PARAMS[" + std::to_string(bad) +
                                 "]: expected a finite number, got " + number(c.params[bad]));
    }
  }

  // Points (ids first: keypoints refer to them).
  std::unordered_map<std::uint64_t, std::size_t> point_index;
  point_index.reserve(model.points3D.size());
  for (std::size_t i = 0; i < model.points3D.size(); ++i) {
    const ColmapPoint3D& p = model.points3D[i];
    if (p.point3D_id == kColmapInvalidPoint3DId) {
      invalid(names.points3D, point_label(i) +
                                  ": POINT3D_ID: 2^64-1 marks keypoints without a 3D point, "
                                  "expected a smaller id");
    }
    const auto [it, fresh] = point_index.emplace(p.point3D_id, i);
    if (!fresh) {
      invalid(names.points3D, point_label(i) +
                                  ": POINT3D_ID: duplicate id, already used by record " +
                                  std::to_string(it->second + 1));
    }
    static const char* const kXyz[3] = {"X", "Y", "Z"};
    const int bad = first_non_finite(p.xyz.data(), 3);
    if (bad >= 0) {
      invalid(names.points3D, point_label(i) + ": " + kXyz[bad] +
                                  ": expected a finite number, got " + number(p.xyz[bad]));
    }
    if (!std::isfinite(p.error)) {
      invalid(names.points3D,
              point_label(i) + ": ERROR: expected a finite number, got " + number(p.error));
    }
  }

  // Images.
  std::unordered_map<std::uint32_t, std::size_t> image_index;
  image_index.reserve(model.images.size());
  std::vector<std::size_t> first_keypoint(model.images.size() + 1, 0);
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    const ColmapImage& im = model.images[i];
    const auto [it, fresh] = image_index.emplace(im.image_id, i);
    if (!fresh) {
      invalid(names.images, image_label(i) + ": IMAGE_ID: duplicate id, already used by record " +
                                std::to_string(it->second + 1));
    }
    check_pose(im.qvec, im.tvec, names.images, image_label(i) + ":");
    if (camera_index.count(im.camera_id) == 0) {
      invalid(names.images, image_label(i) + ": CAMERA_ID: camera " + std::to_string(im.camera_id) +
                                " does not exist in " + names.cameras);
    }
    if (im.name.empty())
      invalid(names.images, image_label(i) + ": NAME: expected a non-empty name");
    if (im.name.find_first_of(std::string("\0\n\r", 3)) != std::string::npos) {
      invalid(names.images,
              image_label(i) + ": NAME: expected a name without NUL or line-break characters");
    }
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      const ColmapPoint2D& kp = im.points2D[k];
      const int bad = first_non_finite(kp.xy.data(), 2);
      if (bad >= 0) {
        invalid(names.images, image_label(i) + ": POINTS2D[" + std::to_string(k) +
                                  "]: " + (bad == 0 ? "X" : "Y") +
                                  ": expected a finite number, got " + number(kp.xy[bad]));
      }
      if (kp.has_point3D() && point_index.count(kp.point3D_id) == 0) {
        invalid(names.images, image_label(i) + ": POINTS2D[" + std::to_string(k) +
                                  "]: POINT3D_ID: point3D " + std::to_string(kp.point3D_id) +
                                  " does not exist in " + names.points3D);
      }
    }
    first_keypoint[i + 1] = first_keypoint[i] + im.points2D.size();
  }

  // Tracks ↔ keypoints: every track element names a keypoint that refers back, at most once.
  std::vector<std::uint8_t> listed(first_keypoint.back(), 0);
  for (std::size_t i = 0; i < model.points3D.size(); ++i) {
    const ColmapPoint3D& p = model.points3D[i];
    for (std::size_t e = 0; e < p.track.size(); ++e) {
      const ColmapTrackElement& el = p.track[e];
      // Built only for a message: a model has millions of track elements.
      const auto where = [&] {
        return point_label(i) + ": TRACK[" + std::to_string(e) + "] (image " +
               std::to_string(el.image_id) + ", point2D_idx " + std::to_string(el.point2D_idx) +
               "): ";
      };
      const auto it = image_index.find(el.image_id);
      if (it == image_index.end()) {
        invalid(names.points3D, where() + "IMAGE_ID: image " + std::to_string(el.image_id) +
                                    " does not exist in " + names.images);
      }
      const ColmapImage& im = model.images[it->second];
      if (el.point2D_idx >= im.points2D.size()) {
        invalid(names.points3D, where() + "POINT2D_IDX: expected an index below the image's " +
                                    std::to_string(im.points2D.size()) + " keypoints");
      }
      const ColmapPoint2D& kp = im.points2D[el.point2D_idx];
      if (kp.point3D_id != p.point3D_id) {
        invalid(names.points3D, where() + "the keypoint refers to " +
                                    (kp.has_point3D() ? "point3D " + std::to_string(kp.point3D_id)
                                                      : std::string("no 3D point (-1)")) +
                                    " in " + names.images + ", expected point3D " +
                                    std::to_string(p.point3D_id));
      }
      std::uint8_t& mark = listed[first_keypoint[it->second] + el.point2D_idx];
      if (mark != 0) {
        invalid(names.points3D, where() + "duplicate track element: the keypoint is listed twice");
      }
      mark = 1;
    }
  }
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    const ColmapImage& im = model.images[i];
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      if (im.points2D[k].has_point3D() && listed[first_keypoint[i] + k] == 0) {
        invalid(names.images, image_label(i) + ": POINTS2D[" + std::to_string(k) +
                                  "]: POINT3D_ID: point3D " +
                                  std::to_string(im.points2D[k].point3D_id) +
                                  " does not list this keypoint in its track in " + names.points3D);
      }
    }
  }
  if (model.has_rigs) validate_rigs(model, names, locations, camera_index, image_index);
}

}  // namespace colmap_detail
}  // namespace se3ba
