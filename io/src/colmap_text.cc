// COLMAP text model files (cameras.txt, images.txt, points3D.txt) as COLMAP 3.8's
// Reconstruction::{Read,Write}*Text read and write them: space-separated fields, '#' comments,
// two lines per image, doubles printed with precision 17 ("%.17g"), POINT3D_ID −1 for none; and
// COLMAP ≥ 3.12's rigs.txt and frames.txt, sensor types by name.
#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string_view>

#include "colmap_internal.h"

namespace se3ba {
namespace colmap_detail {
namespace {

inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// A token as printed in an error message: control bytes escaped, long tokens cut.
std::string printable(std::string_view t) {
  std::string out;
  for (std::size_t i = 0; i < std::min<std::size_t>(t.size(), 40); ++i) {
    const unsigned char c = static_cast<unsigned char>(t[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
  }
  if (t.size() > 40) out += "...";
  return out;
}

// The lines of one text file with their numbers; comments and blank lines are skipped by
// next_record, not by next_line (an image's POINTS2D line may be empty).
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw FileIoError(path + ": cannot open: " + errno_text());
    if (S_ISDIR(st.st_mode)) throw FileIoError(path + ": is a directory, expected a file");
    in_.open(path, std::ios::binary);
    if (!in_) throw FileIoError(path + ": cannot open: " + errno_text());
    if (in_.peek() == std::char_traits<char>::eof()) {
      if (in_.bad()) throw FileIoError(path + ": read error: " + errno_text());
      throw FileFormatError(path + ":1: empty file, expected COLMAP's header comments and records");
    }
  }

  // The next line (without its '\n'); false at the end of the file.
  bool next_line(std::string* line) {
    if (!std::getline(in_, *line)) {
      if (in_.bad()) throw FileIoError(path_ + ": read error: " + errno_text());
      return false;
    }
    ++line_number_;
    return true;
  }

  // The next line that is neither blank nor a comment; false at the end of the file.
  bool next_record(std::string* line) {
    while (next_line(line)) {
      std::size_t i = 0;
      while (i < line->size() && is_blank((*line)[i])) ++i;
      if (i < line->size() && (*line)[i] != '#') return true;
    }
    return false;
  }

  long line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  long line_number_ = 0;
};

// A field's name in messages, built only for a message (a model has millions of keypoints):
// `prefix`, then "[index]" for an indexed field, then `suffix`. From a string, it refers to it;
// a temporary lives through the call it is passed to.
class FieldName {
 public:
  FieldName(const char* name) : prefix_(name) {}
  FieldName(const std::string& name) : prefix_(name.c_str()) {}
  FieldName(const char* prefix, std::size_t index, const char* suffix = "")
      : prefix_(prefix), suffix_(suffix), index_(index), indexed_(true) {}

  std::string str() const {
    std::string s = prefix_;
    if (indexed_) s += "[" + std::to_string(index_) + "]";
    return s + suffix_;
  }

 private:
  const char* prefix_;
  const char* suffix_ = "";
  std::size_t index_ = 0;
  bool indexed_ = false;
};

// Whitespace-separated fields of one line, parsed with std::from_chars; every failure names
// file, line, record and field.
class Fields {
 public:
  Fields(const LineReader& reader, const std::string& line) : reader_(reader) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank(line[i])) ++i;
      const std::size_t b = i;
      while (i < line.size() && !is_blank(line[i])) ++i;
      if (i > b) tokens_.emplace_back(line.data() + b, i - b);
    }
  }

  std::size_t size() const { return tokens_.size(); }
  std::string_view token(std::size_t i) const { return tokens_[i]; }
  void set_record(std::string record) { record_ = std::move(record); }

  template <typename T>
  T integer(std::size_t i, const FieldName& field) const {
    const std::string_view t = get(i, field);
    T v = 0;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc::result_out_of_range) {
      fail(field, "an integer in [0, " + std::to_string(std::numeric_limits<T>::max()) + "]", t);
    }
    if (ec != std::errc() || ptr != t.data() + t.size()) {
      fail(field, "a non-negative integer", t);
    }
    return v;
  }

  double real(std::size_t i, const FieldName& field) const {
    std::string_view t = get(i, field);
    std::string_view digits = t;
    if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') {
      digits.remove_prefix(1);
    }
    double v = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (ec == std::errc::result_out_of_range) fail(field, "a number within double range", t);
    if (ec != std::errc() || ptr != digits.data() + digits.size()) fail(field, "a number", t);
    if (!std::isfinite(v)) fail(field, "a finite number (NaN/Inf is not allowed)", t);
    return v;
  }

  [[noreturn]] void fail(const FieldName& field, const std::string& expected,
                         std::string_view got) const {
    throw FileFormatError(prefix() + field.str() + ": expected " + expected + ", got '" +
                          printable(got) + "'");
  }
  [[noreturn]] void fail(const std::string& what) const { throw FileFormatError(prefix() + what); }

 private:
  std::string prefix() const {
    return reader_.path() + ":" + std::to_string(reader_.line_number()) + ": " +
           (record_.empty() ? std::string() : record_ + ": ");
  }
  std::string_view get(std::size_t i, const FieldName& field) const {
    if (i >= tokens_.size()) {
      fail(field.str() + ": expected field " + std::to_string(i + 1) +
           ", but the line ends after " + std::to_string(tokens_.size()) + " fields");
    }
    return tokens_[i];
  }

  const LineReader& reader_;
  std::vector<std::string_view> tokens_;
  std::string record_;
};

// QW QX QY QZ TX TY TZ from field `first` on, each field named `what` + its name.
void read_pose(const Fields& f, std::size_t first, const std::string& what, Vec4* qvec,
               Vec3* tvec) {
  static const char* const kPose[7] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
  for (std::size_t k = 0; k < 7; ++k) {
    const double v = f.real(first + k, what + kPose[k]);
    if (k < 4) {
      (*qvec)[static_cast<int>(k)] = v;
    } else {
      (*tvec)[static_cast<int>(k - 4)] = v;
    }
  }
}

void read_cameras(const std::string& path, ColmapModel* model, std::vector<std::uint64_t>* lines) {
  LineReader reader(path);
  std::string line;
  while (reader.next_record(&line)) {
    Fields f(reader, line);
    lines->push_back(static_cast<std::uint64_t>(reader.line_number()));
    ColmapCamera c;
    c.camera_id = f.integer<std::uint32_t>(0, "CAMERA_ID");
    f.set_record("camera " + std::to_string(c.camera_id));
    const std::string_view name = f.size() > 1 ? f.token(1) : std::string_view();
    const ColmapCameraModelInfo* info = find_colmap_camera_model(std::string(name));
    if (f.size() > 1 && info == nullptr) {
      std::string valid;
      for (const ColmapCameraModelInfo& m : colmap_camera_models()) {
        valid += std::string(valid.empty() ? "" : ", ") + m.name;
      }
      f.fail("MODEL", "a COLMAP camera model (" + valid + ")", name);
    }
    if (info == nullptr) f.fail("MODEL: missing, expected a camera model name");
    c.model_id = info->id;
    c.width = f.integer<std::uint64_t>(2, "WIDTH");
    c.height = f.integer<std::uint64_t>(3, "HEIGHT");
    const std::size_t n = f.size() > 4 ? f.size() - 4 : 0;
    if (n != static_cast<std::size_t>(info->num_params)) {
      f.fail("PARAMS: model " + std::string(info->name) + " has " +
             std::to_string(info->num_params) + " parameters, got " + std::to_string(n));
    }
    c.params.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      c.params[k] = f.real(4 + k, FieldName("PARAMS", k));
    }
    model->cameras.push_back(std::move(c));
  }
}

void read_images(const std::string& path, ColmapModel* model, std::vector<std::uint64_t>* lines) {
  LineReader reader(path);
  std::string line;
  while (reader.next_record(&line)) {
    Fields f(reader, line);
    lines->push_back(static_cast<std::uint64_t>(reader.line_number()));
    ColmapImage im;
    im.image_id = f.integer<std::uint32_t>(0, "IMAGE_ID");
    f.set_record("image " + std::to_string(im.image_id));
    read_pose(f, 1, "", &im.qvec, &im.tvec);
    im.camera_id = f.integer<std::uint32_t>(8, "CAMERA_ID");
    if (f.size() < 10) f.fail("NAME: missing, expected a non-empty image name as field 10");
    if (f.size() > 10) {
      f.fail(
          "expected 10 fields (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME; names cannot "
          "contain spaces), got " +
          std::to_string(f.size()) + ": unexpected '" + printable(f.token(10)) + "'");
    }
    im.name = std::string(f.token(9));
    const std::string record = "image " + std::to_string(im.image_id);
    if (!reader.next_line(&line)) {
      throw FileFormatError(path + ":" + std::to_string(reader.line_number()) + ": " + record +
                            ": unexpected end of file: expected its POINTS2D line (X Y "
                            "POINT3D_ID ...) after the image line");
    }
    Fields p(reader, line);
    p.set_record(record + " POINTS2D");
    if (p.size() % 3 != 0) {
      p.fail("expected triples (X Y POINT3D_ID), got " + std::to_string(p.size()) +
             " fields, which is not a multiple of 3");
    }
    im.points2D.resize(p.size() / 3);
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      ColmapPoint2D& kp = im.points2D[k];
      kp.xy.x() = p.real(3 * k, FieldName("X", k));
      kp.xy.y() = p.real(3 * k + 1, FieldName("Y", k));
      if (p.token(3 * k + 2) == "-1") {
        kp.point3D_id = kColmapInvalidPoint3DId;
      } else {
        kp.point3D_id = p.integer<std::uint64_t>(3 * k + 2, FieldName("POINT3D_ID", k));
        if (kp.point3D_id == kColmapInvalidPoint3DId) {
          p.fail(FieldName("POINT3D_ID", k), "-1 or a point id below 2^64-1", p.token(3 * k + 2));
        }
      }
    }
    model->images.push_back(std::move(im));
  }
}

void read_points3D(const std::string& path, ColmapModel* model, std::vector<std::uint64_t>* lines) {
  static const char* const kXyz[3] = {"X", "Y", "Z"};
  static const char* const kRgb[3] = {"R", "G", "B"};
  LineReader reader(path);
  std::string line;
  while (reader.next_record(&line)) {
    Fields f(reader, line);
    lines->push_back(static_cast<std::uint64_t>(reader.line_number()));
    ColmapPoint3D p;
    p.point3D_id = f.integer<std::uint64_t>(0, "POINT3D_ID");
    f.set_record("point3D " + std::to_string(p.point3D_id));
    for (int k = 0; k < 3; ++k) p.xyz[k] = f.real(static_cast<std::size_t>(1 + k), kXyz[k]);
    for (int k = 0; k < 3; ++k) {
      const unsigned v = f.integer<unsigned>(static_cast<std::size_t>(4 + k), kRgb[k]);
      if (v > 255) f.fail(kRgb[k], "a colour value in [0, 255]", f.token(4 + k));
      p.rgb[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v);
    }
    p.error = f.real(7, "ERROR");
    const std::size_t n = f.size() - 8;
    if (n % 2 != 0) {
      f.fail("TRACK: expected pairs (IMAGE_ID POINT2D_IDX), got " + std::to_string(n) +
             " fields, an odd number");
    }
    p.track.resize(n / 2);
    for (std::size_t k = 0; k < p.track.size(); ++k) {
      p.track[k].image_id = f.integer<std::uint32_t>(8 + 2 * k, FieldName("TRACK", k, " IMAGE_ID"));
      p.track[k].point2D_idx =
          f.integer<std::uint32_t>(9 + 2 * k, FieldName("TRACK", k, " POINT2D_IDX"));
    }
    model->points3D.push_back(std::move(p));
  }
}

const char* sensor_type_name(std::int32_t type) {
  return type == kColmapSensorImu ? "IMU" : "CAMERA";
}

std::int32_t sensor_type(const Fields& f, std::size_t i, const std::string& field) {
  const std::string_view t = i < f.size() ? f.token(i) : std::string_view();
  if (t == "CAMERA") return kColmapSensorCamera;
  if (t == "IMU") return kColmapSensorImu;
  if (i >= f.size()) {
    f.fail(field + ": expected field " + std::to_string(i + 1) + ", but the line ends after " +
           std::to_string(f.size()) + " fields");
  }
  f.fail(field, "a sensor type (CAMERA or IMU)", t);
}

void read_rigs(const std::string& path, ColmapModel* model, std::vector<std::uint64_t>* lines) {
  LineReader reader(path);
  std::string line;
  while (reader.next_record(&line)) {
    Fields f(reader, line);
    lines->push_back(static_cast<std::uint64_t>(reader.line_number()));
    ColmapRig rig;
    rig.rig_id = f.integer<std::uint32_t>(0, "RIG_ID");
    f.set_record("rig " + std::to_string(rig.rig_id));
    const std::uint32_t n = f.integer<std::uint32_t>(1, "NUM_SENSORS");
    std::size_t pos = 2;
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::string name =
          k == 0 ? std::string("REF_SENSOR_") : "SENSORS[" + std::to_string(k - 1) + "] ";
      ColmapRigSensor s;
      s.sensor.type = sensor_type(f, pos, name + "TYPE");
      s.sensor.id = f.integer<std::uint32_t>(pos + 1, name + "ID");
      pos += 2;
      if (k > 0) {
        const unsigned has_pose = f.integer<unsigned>(pos, name + "HAS_POSE");
        if (has_pose > 1) f.fail(name + "HAS_POSE", "0 or 1", f.token(pos));
        ++pos;
        if (has_pose == 1) {
          ColmapRigidPose& pose = s.sensor_from_rig.emplace();
          read_pose(f, pos, name, &pose.qvec, &pose.tvec);
          pos += 7;
        }
      }
      rig.sensors.push_back(s);
    }
    if (pos != f.size()) {
      f.fail("expected " + std::to_string(pos) + " fields for " + std::to_string(n) +
             " sensors, got " + std::to_string(f.size()) + ": unexpected '" +
             printable(f.token(pos)) + "'");
    }
    model->rigs.push_back(std::move(rig));
  }
}

void read_frames(const std::string& path, ColmapModel* model, std::vector<std::uint64_t>* lines) {
  LineReader reader(path);
  std::string line;
  while (reader.next_record(&line)) {
    Fields f(reader, line);
    lines->push_back(static_cast<std::uint64_t>(reader.line_number()));
    ColmapFrame frame;
    frame.frame_id = f.integer<std::uint32_t>(0, "FRAME_ID");
    f.set_record("frame " + std::to_string(frame.frame_id));
    frame.rig_id = f.integer<std::uint32_t>(1, "RIG_ID");
    read_pose(f, 2, "RIG_FROM_WORLD ", &frame.rig_from_world.qvec, &frame.rig_from_world.tvec);
    const std::uint32_t n = f.integer<std::uint32_t>(9, "NUM_DATA_IDS");
    const std::size_t expected = 10 + 3 * static_cast<std::size_t>(n);
    if (f.size() != expected) {
      f.fail("DATA_IDS: expected " + std::to_string(n) +
             " triples (SENSOR_TYPE SENSOR_ID DATA_ID), " + std::to_string(expected) +
             " fields in all, got " + std::to_string(f.size()));
    }
    frame.data.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::string idx = "DATA_IDS[" + std::to_string(k) + "] ";
      frame.data[k].sensor.type = sensor_type(f, 10 + 3 * k, idx + "SENSOR_TYPE");
      frame.data[k].sensor.id = f.integer<std::uint32_t>(11 + 3 * k, idx + "SENSOR_ID");
      frame.data[k].data_id = f.integer<std::uint64_t>(12 + 3 * k, idx + "DATA_ID");
    }
    model->frames.push_back(std::move(frame));
  }
}

// Text appends: doubles as std::ostream with precision(17) prints them ("%.17g").
class TextWriter {
 public:
  explicit TextWriter(std::string* out) : out_(out) {}
  TextWriter& operator<<(double v) {
    char text[40];
    const auto r = std::to_chars(text, text + sizeof(text), v, std::chars_format::general, 17);
    out_->append(text, r.ptr);
    return *this;
  }
  TextWriter& operator<<(std::uint64_t v) {
    char text[24];
    const auto r = std::to_chars(text, text + sizeof(text), v);
    out_->append(text, r.ptr);
    return *this;
  }
  TextWriter& operator<<(std::uint32_t v) { return *this << std::uint64_t{v}; }
  TextWriter& operator<<(const char* s) {
    out_->append(s);
    return *this;
  }
  TextWriter& operator<<(const std::string& s) {
    out_->append(s);
    return *this;
  }
  TextWriter& operator<<(char c) {
    out_->push_back(c);
    return *this;
  }
  // QW QX QY QZ TX TY TZ, each followed by a space.
  void pose(const Vec4& qvec, const Vec3& tvec) {
    for (int k = 0; k < 4; ++k) *this << qvec[k] << ' ';
    for (int k = 0; k < 3; ++k) *this << tvec[k] << ' ';
  }
  // COLMAP builds each list with a space after every item and drops the last character.
  void drop_last() {
    if (!out_->empty() && out_->back() == ' ') out_->pop_back();
  }

 private:
  std::string* out_;
};

}  // namespace

ColmapModel read_text(const FileNames& paths, RecordLocations* locations) {
  ColmapModel model;
  locations->unit = "line";
  read_cameras(paths.cameras, &model, &locations->cameras);
  read_images(paths.images, &model, &locations->images);
  read_points3D(paths.points3D, &model, &locations->points3D);
  if (!paths.rigs.empty()) {
    model.has_rigs = true;
    read_rigs(paths.rigs, &model, &locations->rigs);
    read_frames(paths.frames, &model, &locations->frames);
  }
  return model;
}

std::array<std::string, 3> serialize_text(const ColmapModel& model, const FileNames& names) {
  std::array<std::string, 3> files;
  const std::size_t num_observations = model.num_observations();
  {
    TextWriter w(&files[0]);
    w << "# Camera list with one line of data per camera:\n"
      << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << std::uint64_t{model.cameras.size()} << '\n';
    for (const ColmapCamera& c : model.cameras) {
      w << c.camera_id << ' ' << find_colmap_camera_model(c.model_id)->name << ' ' << c.width << ' '
        << c.height << ' ';
      for (const double v : c.params) w << v << ' ';
      w.drop_last();
      w << '\n';
    }
  }
  {
    std::string& out = files[1];
    std::size_t size = 256;
    for (const ColmapImage& im : model.images)
      size += 200 + im.name.size() + 50 * im.points2D.size();
    out.reserve(size);
    TextWriter w(&out);
    const double mean =
        model.images.empty() ? 0.0 : num_observations / static_cast<double>(model.images.size());
    w << "# Image list with two lines of data per image:\n"
      << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << std::uint64_t{model.images.size()}
      << ", mean observations per image: " << mean << '\n';
    for (std::size_t i = 0; i < model.images.size(); ++i) {
      const ColmapImage& im = model.images[i];
      for (const char c : im.name) {
        if (is_blank(c) || c == '\n') {
          throw FileFormatError(
              names.images + ": " +
              record_label("image", im.image_id, i, model.images.size(), nullptr, "") +
              ": NAME: '" + printable(im.name) +
              "' contains whitespace, which COLMAP's text format cannot hold (use the binary "
              "format)");
        }
      }
      w << im.image_id << ' ';
      w.pose(im.qvec, im.tvec);
      w << im.camera_id << ' ' << im.name << '\n';
      for (const ColmapPoint2D& p : im.points2D) {
        w << p.xy.x() << ' ' << p.xy.y() << ' ';
        if (p.has_point3D()) {
          w << p.point3D_id << ' ';
        } else {
          w << "-1 ";
        }
      }
      w.drop_last();
      w << '\n';
    }
  }
  {
    std::string& out = files[2];
    std::size_t size = 256;
    for (const ColmapPoint3D& p : model.points3D) size += 120 + 16 * p.track.size();
    out.reserve(size);
    TextWriter w(&out);
    const double mean = model.points3D.empty()
                            ? 0.0
                            : num_observations / static_cast<double>(model.points3D.size());
    w << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << std::uint64_t{model.points3D.size()}
      << ", mean track length: " << mean << '\n';
    for (const ColmapPoint3D& p : model.points3D) {
      w << p.point3D_id << ' ' << p.xyz.x() << ' ' << p.xyz.y() << ' ' << p.xyz.z() << ' ';
      for (const std::uint8_t c : p.rgb) w << std::uint32_t{c} << ' ';
      // COLMAP keeps this space even when the track is empty.
      w << p.error << ' ';
      const std::size_t before = out.size();
      for (const ColmapTrackElement& el : p.track) w << el.image_id << ' ' << el.point2D_idx << ' ';
      if (out.size() > before) w.drop_last();
      w << '\n';
    }
  }
  return files;
}

std::array<std::string, 2> serialize_rigs_text(const ColmapModel& model) {
  std::array<std::string, 2> files;
  {
    TextWriter w(&files[0]);
    w << "# Rig calib list with one line of data per calib:\n"
      << "#   RIG_ID, NUM_SENSORS, REF_SENSOR_TYPE, REF_SENSOR_ID, SENSORS[] as (SENSOR_TYPE, "
         "SENSOR_ID, HAS_POSE, [QW, QX, QY, QZ, TX, TY, TZ])\n"
      << "# Number of rigs: " << std::uint64_t{model.rigs.size()} << '\n';
    for (const ColmapRig& rig : model.rigs) {
      w << rig.rig_id << ' ' << std::uint64_t{rig.sensors.size()} << ' ';
      for (std::size_t k = 0; k < rig.sensors.size(); ++k) {
        const ColmapRigSensor& s = rig.sensors[k];
        w << sensor_type_name(s.sensor.type) << ' ' << s.sensor.id << ' ';
        if (k == 0) continue;
        if (s.sensor_from_rig) {
          w << "1 ";
          w.pose(s.sensor_from_rig->qvec, s.sensor_from_rig->tvec);
        } else {
          w << "0 ";
        }
      }
      w.drop_last();
      w << '\n';
    }
  }
  {
    std::string& out = files[1];
    out.reserve(256 + 200 * model.frames.size());
    TextWriter w(&out);
    w << "# Frame list with one line of data per frame:\n"
      << "#   FRAME_ID, RIG_ID, RIG_FROM_WORLD[QW, QX, QY, QZ, TX, TY, TZ], NUM_DATA_IDS, "
         "DATA_IDS[] as (SENSOR_TYPE, SENSOR_ID, DATA_ID)\n"
      << "# Number of frames: " << std::uint64_t{model.frames.size()} << '\n';
    for (const ColmapFrame& f : model.frames) {
      w << f.frame_id << ' ' << f.rig_id << ' ';
      w.pose(f.rig_from_world.qvec, f.rig_from_world.tvec);
      w << std::uint64_t{f.data.size()};
      for (const ColmapFrameData& d : f.data) {
        w << ' ' << sensor_type_name(d.sensor.type) << ' ' << d.sensor.id << ' ' << d.data_id;
      }
      w << '\n';
    }
  }
  return files;
}

}  // namespace colmap_detail
}  // namespace se3ba
