// COLMAP binary model files (cameras.bin, images.bin, points3D.bin), little-endian, as COLMAP
// 3.8's Reconstruction::{Read,Write}*Binary lay them out, and COLMAP ≥ 3.12's rigs.bin and
// frames.bin (layout in colmap.h).
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>

#include "colmap_internal.h"

namespace se3ba {
namespace colmap_detail {
namespace {

// Smallest record sizes, for checking counts against the bytes left before reserving.
constexpr std::uint64_t kMinCameraBytes = 4 + 4 + 8 + 8 + 2 * 8;  // 2 params (EQUIRECTANGULAR)
constexpr std::uint64_t kMinImageBytes = 4 + 4 * 8 + 3 * 8 + 4 + 1 + 8;  // empty name: its NUL
constexpr std::uint64_t kMinPointBytes = 8 + 3 * 8 + 3 + 8 + 8;
constexpr std::uint64_t kPoint2DBytes = 8 + 8 + 8;
constexpr std::uint64_t kTrackElementBytes = 4 + 4;
constexpr std::uint64_t kMinRigBytes = 4 + 4;                // no sensors
constexpr std::uint64_t kMinRigSensorBytes = 4 + 4;          // the reference sensor (no has_pose)
constexpr std::uint64_t kMinFrameBytes = 4 + 4 + 7 * 8 + 4;  // no data
constexpr std::uint64_t kFrameDataBytes = 4 + 4 + 8;
constexpr std::size_t kChunk = std::size_t{1} << 20;

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

// What is being read, for messages: "image 7 (record 3 of 40, byte 1234): num_points2D".
struct Where {
  const char* kind = nullptr;  // "camera", "image", "point3D", "rig", "frame"; null: the header
  std::size_t index = 0;
  std::uint64_t count = 0;
  std::uint64_t start = 0;  // byte offset of the record
  bool has_id = false;
  std::uint64_t id = 0;

  std::string str() const {
    if (kind == nullptr) return "header";
    std::string s = kind;
    if (has_id) s += " " + std::to_string(id);
    s += " (record " + std::to_string(index + 1) + " of " + std::to_string(count) + ", byte " +
         std::to_string(start) + ")";
    return s;
  }
};

// Buffered little-endian reads of one file, every failure naming file, record and field.
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw FileIoError(path + ": cannot open: " + errno_text());
    if (S_ISDIR(st.st_mode)) throw FileIoError(path + ": is a directory, expected a file");
    file_.reset(std::fopen(path.c_str(), "rb"));
    if (!file_) throw FileIoError(path + ": cannot open: " + errno_text());
    size_ = S_ISREG(st.st_mode) ? static_cast<std::uint64_t>(st.st_size) : 0;
    // One chunk at most; a small file needs only its size (+1 to see the end in one read).
    buffer_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, size_ + 1)));
  }

  std::uint64_t offset() const { return offset_; }
  std::uint64_t remaining() const { return size_ > offset_ ? size_ - offset_ : 0; }
  const std::string& path() const { return path_; }

  std::uint64_t u64(const Where& w, const char* field) { return le<std::uint64_t>(w, field); }
  std::uint32_t u32(const Where& w, const char* field) { return le<std::uint32_t>(w, field); }
  std::int32_t i32(const Where& w, const char* field) {
    const std::uint32_t u = le<std::uint32_t>(w, field);
    std::int32_t v;
    std::memcpy(&v, &u, sizeof(v));
    return v;
  }
  std::uint8_t u8(const Where& w, const char* field) { return le<std::uint8_t>(w, field); }
  double f64(const Where& w, const char* field) {
    const std::uint64_t u = le<std::uint64_t>(w, field);
    double v;
    std::memcpy(&v, &u, sizeof(v));
    return v;
  }

  // Bytes up to a NUL (consumed, not returned).
  std::string name(const Where& w, const char* field) {
    std::string s;
    for (;;) {
      if (pos_ == end_ && !fill()) {
        fail(w, field,
             "unexpected end of file: expected a NUL-terminated name, got " +
                 std::to_string(s.size()) + " bytes without a NUL");
      }
      const char* begin = buffer_.data() + pos_;
      const void* nul = std::memchr(begin, '\0', end_ - pos_);
      const std::size_t n = nul ? static_cast<const char*>(nul) - begin : end_ - pos_;
      s.append(begin, n);
      pos_ += n;
      offset_ += n;
      if (nul != nullptr) {
        ++pos_;
        ++offset_;
        return s;
      }
    }
  }

  // Throws unless `count` records of at least `min_bytes` each fit in the bytes left.
  void check_count(const Where& w, const char* field, std::uint64_t count,
                   std::uint64_t min_bytes) const {
    if (count > remaining() / min_bytes) {
      fail(w, field,
           "a count the file can hold: " + std::to_string(count) + " records of at least " +
               std::to_string(min_bytes) + " bytes, but only " + std::to_string(remaining()) +
               " bytes follow (truncated file or corrupt count)",
           /*expected=*/true);
    }
  }

  void expect_end(std::uint64_t count, const char* kind) {
    if (pos_ == end_ && !fill()) return;
    throw FileFormatError(path_ + ": byte " + std::to_string(offset_) +
                          ": trailing data after the last of " + std::to_string(count) + " " +
                          kind + " records: expected the end of the file (" +
                          std::to_string(remaining()) + " more bytes)");
  }

  [[noreturn]] void fail(const Where& w, const char* field, const std::string& what,
                         bool expected = false) const {
    throw FileFormatError(path_ + ": " + w.str() + ": " + field + ": " +
                          (expected ? "expected " : "") + what);
  }

 private:
  template <typename T>
  T le(const Where& w, const char* field) {
    unsigned char bytes[sizeof(T)];
    take(bytes, sizeof(T), w, field);
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(T{bytes[i]} << (8 * i));
    return v;
  }

  void take(unsigned char* dst, std::size_t n, const Where& w, const char* field) {
    std::size_t got = 0;
    while (got < n) {
      if (pos_ == end_ && !fill()) {
        fail(w, field,
             "unexpected end of file at byte " + std::to_string(offset_) + ": expected " +
                 std::to_string(n) + " bytes, got " + std::to_string(got));
      }
      const std::size_t k = std::min(n - got, end_ - pos_);
      std::memcpy(dst + got, buffer_.data() + pos_, k);
      pos_ += k;
      got += k;
      offset_ += k;
    }
  }

  bool fill() {
    pos_ = 0;
    end_ = std::fread(buffer_.data(), 1, buffer_.size(), file_.get());
    if (end_ == 0 && std::ferror(file_.get())) {
      throw FileIoError(path_ + ": read error: " + errno_text());
    }
    return end_ > 0;
  }

  std::string path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  std::uint64_t offset_ = 0;
  std::uint64_t size_ = 0;
};

// A pose as COLMAP lays it out: qvec f64×4 (qw qx qy qz), tvec f64×3; fields named "qw" … "tz",
// after `what` and a space when `what` is not empty.
void read_pose(Reader& r, const Where& w, const std::string& what, Vec4* qvec, Vec3* tvec) {
  static const char* const kPose[7] = {"qw", "qx", "qy", "qz", "tx", "ty", "tz"};
  for (int k = 0; k < 7; ++k) {
    const std::string field = what.empty() ? kPose[k] : what + " " + kPose[k];
    const double v = r.f64(w, field.c_str());
    if (k < 4) {
      (*qvec)[k] = v;
    } else {
      (*tvec)[k - 4] = v;
    }
  }
}

void read_cameras(Reader& r, ColmapModel* model, std::vector<std::uint64_t>* locations) {
  Where w;
  const std::uint64_t count = r.u64(w, "number of cameras");
  r.check_count(w, "number of cameras", count, kMinCameraBytes);
  model->cameras.reserve(count);
  locations->reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    w = Where{"camera", static_cast<std::size_t>(i), count, r.offset()};
    locations->push_back(r.offset());
    ColmapCamera c;
    c.camera_id = r.u32(w, "camera_id");
    w.has_id = true;
    w.id = c.camera_id;
    c.model_id = r.i32(w, "model_id");
    const ColmapCameraModelInfo* info = find_colmap_camera_model(c.model_id);
    if (info == nullptr) {
      r.fail(w, "model_id", "a COLMAP camera model id 0..17, got " + std::to_string(c.model_id),
             true);
    }
    c.width = r.u64(w, "width");
    c.height = r.u64(w, "height");
    c.params.resize(static_cast<std::size_t>(info->num_params));
    for (int k = 0; k < info->num_params; ++k) {
      const std::string field = std::string("params[") + std::to_string(k) + "] (" + info->name +
                                " has " + std::to_string(info->num_params) + ")";
      c.params[static_cast<std::size_t>(k)] = r.f64(w, field.c_str());
    }
    model->cameras.push_back(std::move(c));
  }
  r.expect_end(count, "camera");
}

void read_images(Reader& r, ColmapModel* model, std::vector<std::uint64_t>* locations) {
  Where w;
  const std::uint64_t count = r.u64(w, "number of images");
  r.check_count(w, "number of images", count, kMinImageBytes);
  model->images.reserve(count);
  locations->reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    w = Where{"image", static_cast<std::size_t>(i), count, r.offset()};
    locations->push_back(r.offset());
    ColmapImage im;
    im.image_id = r.u32(w, "image_id");
    w.has_id = true;
    w.id = im.image_id;
    read_pose(r, w, "", &im.qvec, &im.tvec);
    im.camera_id = r.u32(w, "camera_id");
    im.name = r.name(w, "name");
    const std::uint64_t n = r.u64(w, "num_points2D");
    r.check_count(w, "num_points2D", n, kPoint2DBytes);
    im.points2D.resize(static_cast<std::size_t>(n));
    for (std::uint64_t k = 0; k < n; ++k) {
      ColmapPoint2D& p = im.points2D[static_cast<std::size_t>(k)];
      p.xy.x() = r.f64(w, "points2D x");
      p.xy.y() = r.f64(w, "points2D y");
      p.point3D_id = r.u64(w, "points2D point3D_id");
    }
    model->images.push_back(std::move(im));
  }
  r.expect_end(count, "image");
}

void read_points3D(Reader& r, ColmapModel* model, std::vector<std::uint64_t>* locations) {
  Where w;
  const std::uint64_t count = r.u64(w, "number of points3D");
  r.check_count(w, "number of points3D", count, kMinPointBytes);
  model->points3D.reserve(count);
  locations->reserve(count);
  static const char* const kXyz[3] = {"x", "y", "z"};
  static const char* const kRgb[3] = {"r", "g", "b"};
  for (std::uint64_t i = 0; i < count; ++i) {
    w = Where{"point3D", static_cast<std::size_t>(i), count, r.offset()};
    locations->push_back(r.offset());
    ColmapPoint3D p;
    p.point3D_id = r.u64(w, "point3D_id");
    w.has_id = true;
    w.id = p.point3D_id;
    for (int k = 0; k < 3; ++k) p.xyz[k] = r.f64(w, kXyz[k]);
    for (int k = 0; k < 3; ++k) p.rgb[static_cast<std::size_t>(k)] = r.u8(w, kRgb[k]);
    p.error = r.f64(w, "error");
    const std::uint64_t n = r.u64(w, "track_length");
    r.check_count(w, "track_length", n, kTrackElementBytes);
    p.track.resize(static_cast<std::size_t>(n));
    for (std::uint64_t k = 0; k < n; ++k) {
      ColmapTrackElement& el = p.track[static_cast<std::size_t>(k)];
      el.image_id = r.u32(w, "track image_id");
      el.point2D_idx = r.u32(w, "track point2D_idx");
    }
    model->points3D.push_back(std::move(p));
  }
  r.expect_end(count, "point3D");
}

// A sensor type as COLMAP's SensorType: CAMERA 0, IMU 1.
std::int32_t read_sensor_type(Reader& r, const Where& w, const char* field) {
  const std::int32_t type = r.i32(w, field);
  if (type != kColmapSensorCamera && type != kColmapSensorImu) {
    r.fail(w, field, "a sensor type 0 (CAMERA) or 1 (IMU), got " + std::to_string(type), true);
  }
  return type;
}

void read_rigs(Reader& r, ColmapModel* model, std::vector<std::uint64_t>* locations) {
  Where w;
  const std::uint64_t count = r.u64(w, "number of rigs");
  r.check_count(w, "number of rigs", count, kMinRigBytes);
  model->rigs.reserve(count);
  locations->reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    w = Where{"rig", static_cast<std::size_t>(i), count, r.offset()};
    locations->push_back(r.offset());
    ColmapRig rig;
    rig.rig_id = r.u32(w, "rig_id");
    w.has_id = true;
    w.id = rig.rig_id;
    const std::uint32_t n = r.u32(w, "num_sensors");
    r.check_count(w, "num_sensors", n, kMinRigSensorBytes);
    rig.sensors.resize(n);
    for (std::uint32_t k = 0; k < n; ++k) {
      ColmapRigSensor& s = rig.sensors[k];
      s.sensor.type = read_sensor_type(r, w, k == 0 ? "ref_sensor type" : "sensor type");
      s.sensor.id = r.u32(w, k == 0 ? "ref_sensor id" : "sensor id");
      if (k == 0) continue;
      const std::uint8_t has_pose = r.u8(w, "has_pose");
      if (has_pose > 1) {
        r.fail(w, "has_pose", "0 or 1, got " + std::to_string(has_pose), true);
      }
      if (has_pose == 1) {
        ColmapRigidPose& pose = s.sensor_from_rig.emplace();
        read_pose(r, w, "sensor_from_rig", &pose.qvec, &pose.tvec);
      }
    }
    model->rigs.push_back(std::move(rig));
  }
  r.expect_end(count, "rig");
}

void read_frames(Reader& r, ColmapModel* model, std::vector<std::uint64_t>* locations) {
  Where w;
  const std::uint64_t count = r.u64(w, "number of frames");
  r.check_count(w, "number of frames", count, kMinFrameBytes);
  model->frames.reserve(count);
  locations->reserve(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    w = Where{"frame", static_cast<std::size_t>(i), count, r.offset()};
    locations->push_back(r.offset());
    ColmapFrame frame;
    frame.frame_id = r.u32(w, "frame_id");
    w.has_id = true;
    w.id = frame.frame_id;
    frame.rig_id = r.u32(w, "rig_id");
    read_pose(r, w, "rig_from_world", &frame.rig_from_world.qvec, &frame.rig_from_world.tvec);
    const std::uint32_t n = r.u32(w, "num_data_ids");
    r.check_count(w, "num_data_ids", n, kFrameDataBytes);
    frame.data.resize(n);
    for (ColmapFrameData& d : frame.data) {
      d.sensor.type = read_sensor_type(r, w, "data sensor type");
      d.sensor.id = r.u32(w, "data sensor id");
      d.data_id = r.u64(w, "data_id");
    }
    model->frames.push_back(std::move(frame));
  }
  r.expect_end(count, "frame");
}

// Little-endian appends.
class Writer {
 public:
  explicit Writer(std::string* out) : out_(out) {}
  template <typename T>
  void le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      out_->push_back(static_cast<char>(static_cast<unsigned char>(v >> (8 * i))));
    }
  }
  void u64(std::uint64_t v) { le(v); }
  void u32(std::uint32_t v) { le(v); }
  void i32(std::int32_t v) {
    std::uint32_t u;
    std::memcpy(&u, &v, sizeof(u));
    le(u);
  }
  void u8(std::uint8_t v) { out_->push_back(static_cast<char>(v)); }
  void f64(double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof(u));
    le(u);
  }
  void name(const std::string& s) {
    out_->append(s);
    out_->push_back('\0');
  }
  void pose(const Vec4& qvec, const Vec3& tvec) {
    for (int k = 0; k < 4; ++k) f64(qvec[k]);
    for (int k = 0; k < 3; ++k) f64(tvec[k]);
  }

 private:
  std::string* out_;
};

}  // namespace

ColmapModel read_binary(const FileNames& paths, RecordLocations* locations) {
  ColmapModel model;
  locations->unit = "byte";
  {
    Reader r(paths.cameras);
    read_cameras(r, &model, &locations->cameras);
  }
  {
    Reader r(paths.images);
    read_images(r, &model, &locations->images);
  }
  {
    Reader r(paths.points3D);
    read_points3D(r, &model, &locations->points3D);
  }
  if (!paths.rigs.empty()) {
    model.has_rigs = true;
    {
      Reader r(paths.rigs);
      read_rigs(r, &model, &locations->rigs);
    }
    Reader r(paths.frames);
    read_frames(r, &model, &locations->frames);
  }
  return model;
}

std::array<std::string, 3> serialize_binary(const ColmapModel& model) {
  std::array<std::string, 3> files;
  {
    std::size_t size = 8;
    for (const ColmapCamera& c : model.cameras) size += 24 + 8 * c.params.size();
    files[0].reserve(size);
    Writer w(&files[0]);
    w.u64(model.cameras.size());
    for (const ColmapCamera& c : model.cameras) {
      w.u32(c.camera_id);
      w.i32(c.model_id);
      w.u64(c.width);
      w.u64(c.height);
      for (const double v : c.params) w.f64(v);
    }
  }
  {
    std::size_t size = 8;
    for (const ColmapImage& im : model.images) {
      size += kMinImageBytes + im.name.size() + kPoint2DBytes * im.points2D.size();
    }
    files[1].reserve(size);
    Writer w(&files[1]);
    w.u64(model.images.size());
    for (const ColmapImage& im : model.images) {
      w.u32(im.image_id);
      w.pose(im.qvec, im.tvec);
      w.u32(im.camera_id);
      w.name(im.name);
      w.u64(im.points2D.size());
      for (const ColmapPoint2D& p : im.points2D) {
        w.f64(p.xy.x());
        w.f64(p.xy.y());
        w.u64(p.point3D_id);
      }
    }
  }
  {
    std::size_t size = 8;
    for (const ColmapPoint3D& p : model.points3D) {
      size += kMinPointBytes + kTrackElementBytes * p.track.size();
    }
    files[2].reserve(size);
    Writer w(&files[2]);
    w.u64(model.points3D.size());
    for (const ColmapPoint3D& p : model.points3D) {
      w.u64(p.point3D_id);
      for (int k = 0; k < 3; ++k) w.f64(p.xyz[k]);
      for (const std::uint8_t c : p.rgb) w.u8(c);
      w.f64(p.error);
      w.u64(p.track.size());
      for (const ColmapTrackElement& el : p.track) {
        w.u32(el.image_id);
        w.u32(el.point2D_idx);
      }
    }
  }
  return files;
}

std::array<std::string, 2> serialize_rigs_binary(const ColmapModel& model) {
  std::array<std::string, 2> files;
  {
    Writer w(&files[0]);
    w.u64(model.rigs.size());
    for (const ColmapRig& rig : model.rigs) {
      w.u32(rig.rig_id);
      w.u32(static_cast<std::uint32_t>(rig.sensors.size()));
      for (std::size_t k = 0; k < rig.sensors.size(); ++k) {
        const ColmapRigSensor& s = rig.sensors[k];
        w.i32(s.sensor.type);
        w.u32(s.sensor.id);
        if (k == 0) continue;
        w.u8(s.sensor_from_rig ? 1 : 0);
        if (s.sensor_from_rig) w.pose(s.sensor_from_rig->qvec, s.sensor_from_rig->tvec);
      }
    }
  }
  {
    std::size_t size = 8;
    for (const ColmapFrame& f : model.frames)
      size += kMinFrameBytes + kFrameDataBytes * f.data.size();
    files[1].reserve(size);
    Writer w(&files[1]);
    w.u64(model.frames.size());
    for (const ColmapFrame& f : model.frames) {
      w.u32(f.frame_id);
      w.u32(f.rig_id);
      w.pose(f.rig_from_world.qvec, f.rig_from_world.tvec);
      w.u32(static_cast<std::uint32_t>(f.data.size()));
      for (const ColmapFrameData& d : f.data) {
        w.i32(d.sensor.type);
        w.u32(d.sensor.id);
        w.u64(d.data_id);
      }
    }
  }
  return files;
}

}  // namespace colmap_detail
}  // namespace se3ba
