// BAL reader (plain text or bzip2, streaming, std::from_chars), scene validator and writer
// (std::to_chars, optional bzip2, atomic). Bytes come from bzip2_stream.h, tokens from
// text_tokenizer.h.
#include "se3ba/io/bal_io.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "se3ba/io/atomic_file.h"
#include "se3ba/io/bzip2_stream.h"
#include "se3ba/io/errors.h"
#include "text_tokenizer.h"

namespace se3ba {
namespace {

using text_detail::printable;
using text_detail::Tokenizer;

constexpr std::size_t kWriteChunk = std::size_t{1} << 20;  // bytes buffered before a write
// Reservations from header counts are bounded by what the file can hold. Plain text: every value
// takes at least 2 bytes (a character and a separator). bzip2: assume at most this ratio.
constexpr std::int64_t kMaxBz2Ratio = 16;
constexpr std::int64_t kMinBytesPerObservation = 8;  // "0 0 0 0\n"
constexpr std::int64_t kMinBytesPerCamera = 18;      // 9 values
constexpr std::int64_t kMinBytesPerPoint = 6;        // 3 values

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// What a token is, e.g. {"camera index", "observation", 12} → "camera index of observation 12";
// the text is only built for an error message.
struct Field {
  const char* name;
  const char* item = nullptr;  // "observation", "camera", "point", or null for the header
  long long index = 0;

  std::string str() const {
    std::string s = name;
    if (item != nullptr) s += std::string(" of ") + item + " " + std::to_string(index);
    return s;
  }
};

// An angle-axis vector whose squared norm overflows gives no rotation (the angle is |ω|).
constexpr const char* kRotationVectorExpected =
    "a rotation vector whose squared norm is a finite double (each component below 1e154 in "
    "magnitude)";
bool is_rotation_vector(double x, double y, double z) {
  return std::isfinite(x * x + y * y + z * z);
}

// Typed values from the token stream; every failure names file, line and what was expected.
class BalParser {
 public:
  BalParser(Tokenizer* tokens, std::string header_summary)
      : tokens_(tokens), header_summary_(std::move(header_summary)) {}

  void set_header_summary(std::string summary) { header_summary_ = std::move(summary); }

  long long read_integer(const Field& what) {
    next_token(what);
    const char* b = skip_plus();
    long long value = 0;
    const auto [ptr, ec] = std::from_chars(b, end_, value);
    if (ec == std::errc::result_out_of_range) fail(what, "an integer that fits in 64 bits");
    if (ec != std::errc() || ptr != end_) fail(what, "an integer");
    return value;
  }

  long long read_count(const Field& what) {
    const long long value = read_integer(what);
    if (value < 0) fail(what, "a non-negative count");
    if (value > INT_MAX) fail(what, "a count of at most " + std::to_string(INT_MAX));
    return value;
  }

  int read_index(const Field& what, long long count) {
    const long long value = read_integer(what);
    if (value < 0) fail(what, "a non-negative index");
    if (value >= count) {
      fail(what, "an index in [0, " + std::to_string(count) + ") (out of range for " +
                     header_summary_ + ")");
    }
    return static_cast<int>(value);
  }

  double read_value(const Field& what) {
    next_token(what);
    const char* b = skip_plus();
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(b, end_, value, std::chars_format::general);
    if (ec == std::errc::result_out_of_range) fail(what, "a number within double range");
    if (ec != std::errc() || ptr != end_) fail(what, "a number");
    if (!std::isfinite(value)) fail(what, "a finite number (NaN/Inf is not allowed)");
    return value;
  }

  // Throws unless the data ends here.
  void expect_end() {
    const char* b = nullptr;
    const char* e = nullptr;
    if (tokens_->next(&b, &e)) {
      throw FileFormatError(tokens_->path() + ":" + std::to_string(tokens_->line()) +
                            ": expected end of file after the last point (" + header_summary_ +
                            "), got '" + printable(b, e) +
                            "': the header counts disagree with the content");
    }
  }

  [[noreturn]] void fail(const Field& what, const std::string& expected) const {
    throw FileFormatError(tokens_->path() + ":" + std::to_string(tokens_->line()) + ": " +
                          what.str() + ": expected " + expected + ", got '" +
                          printable(begin_, end_) + "'");
  }

 private:
  void next_token(const Field& what) {
    if (!tokens_->next(&begin_, &end_)) {
      const long line = std::max(1L, tokens_->last_token_line());
      throw FileFormatError(tokens_->path() + ":" + std::to_string(line) +
                            ": unexpected end of file: expected " + what.str() +
                            (header_summary_.empty()
                                 ? std::string()
                                 : " (the header promises " + header_summary_ + ")"));
    }
  }

  // A leading '+' (which std::from_chars rejects) is allowed, but not "+-1" or "++1".
  const char* skip_plus() const {
    if (begin_ < end_ && *begin_ == '+') {
      const char* b = begin_ + 1;
      return (b < end_ && (*b == '+' || *b == '-')) ? begin_ : b;
    }
    return begin_;
  }

  Tokenizer* tokens_;
  std::string header_summary_;
  const char* begin_ = nullptr;
  const char* end_ = nullptr;
};

std::string header_summary(long long cameras, long long points, long long observations) {
  return std::to_string(cameras) + " cameras, " + std::to_string(points) + " points, " +
         std::to_string(observations) + " observations";
}

// Formats values into a buffer and hands it to the stream in large chunks.
class ChunkWriter {
 public:
  explicit ChunkWriter(std::ostream& out) : out_(out) { buffer_.reserve(kWriteChunk + 64); }
  ~ChunkWriter() = default;

  void put_int(long long v) {
    char text[24];
    const auto result = std::to_chars(text, text + sizeof(text), v);
    buffer_.append(text, result.ptr);
  }
  // Shortest representation that parses back to the same double.
  void put_double(double v) {
    char text[40];
    const auto result = std::to_chars(text, text + sizeof(text), v);
    buffer_.append(text, result.ptr);
  }
  void put_char(char c) {
    buffer_ += c;
    if (buffer_.size() >= kWriteChunk) flush();
  }
  void flush() {
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  std::ostream& out_;
  std::string buffer_;
};

void write_bal_text(std::ostream& out, const BalScene& scene) {
  ChunkWriter w(out);
  w.put_int(scene.num_cameras());
  w.put_char(' ');
  w.put_int(scene.num_points());
  w.put_char(' ');
  w.put_int(scene.num_observations());
  w.put_char('\n');
  for (const BalObservation& o : scene.observations) {
    w.put_int(o.camera);
    w.put_char(' ');
    w.put_int(o.point);
    w.put_char(' ');
    w.put_double(o.uv.x());
    w.put_char(' ');
    w.put_double(o.uv.y());
    w.put_char('\n');
  }
  for (const BalCamera& c : scene.cameras) {
    for (int i = 0; i < 3; ++i) {
      w.put_double(c.angle_axis[i]);
      w.put_char('\n');
    }
    for (int i = 0; i < 3; ++i) {
      w.put_double(c.t[i]);
      w.put_char('\n');
    }
    for (const double v : {c.f, c.k1, c.k2}) {
      w.put_double(v);
      w.put_char('\n');
    }
  }
  for (const Vec3& p : scene.points) {
    for (int i = 0; i < 3; ++i) {
      w.put_double(p[i]);
      w.put_char('\n');
    }
  }
  w.flush();
}

[[noreturn]] void invalid(const std::string& name, const std::string& what) {
  throw FileFormatError(name + ": " + what);
}

bool all_finite(const double* v, int n, int* bad) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      *bad = i;
      return false;
    }
  }
  return true;
}

}  // namespace

namespace {

// read_bal's parser on an open file; `name` is what messages call it, `file_size` is 0 when
// unknown (a pipe, standard input).
BalScene read_bal_from(std::FILE* file, const std::string& name, std::uint64_t file_size,
                       const std::function<void(double fraction)>& progress) {
  char magic[3] = {0, 0, 0};
  const std::size_t magic_size = std::fread(magic, 1, sizeof(magic), file);
  if (magic_size < sizeof(magic) && std::ferror(file)) {
    throw FileIoError(name + ": read error: " + errno_text());
  }
  if (magic_size == 0) {
    throw FileFormatError(name +
                          ":1: empty file, expected a BAL header 'num_cameras num_points "
                          "num_observations'");
  }
  const std::string prefix(magic, magic_size);
  const bool bz2 = prefix == "BZh";
  std::unique_ptr<ByteSource> source;
  if (bz2) {
    source = std::make_unique<Bz2Source>(file, name, prefix);
  } else {
    source = std::make_unique<PlainSource>(file, name, prefix);
  }

  Tokenizer tokens(source.get(), name, file_size, progress);
  BalParser parser(&tokens, "");
  if (tokens.at_end()) {  // only whitespace, or an empty bz2 stream
    throw FileFormatError(name + ":" + std::to_string(tokens.line()) +
                          ": empty file, expected a BAL header 'num_cameras num_points "
                          "num_observations'");
  }
  const long long num_cameras = parser.read_count({"number of cameras (header field 1 of 3)"});
  const long long num_points = parser.read_count({"number of points (header field 2 of 3)"});
  const long long num_observations =
      parser.read_count({"number of observations (header field 3 of 3)"});
  const std::string summary = header_summary(num_cameras, num_points, num_observations);
  parser.set_header_summary(summary);

  // Fail fast on header counts the file cannot hold, and never reserve more than it can hold.
  const std::int64_t min_bytes = kMinBytesPerObservation * num_observations +
                                 kMinBytesPerCamera * num_cameras + kMinBytesPerPoint * num_points;
  if (!bz2 && file_size > 0 && static_cast<std::uint64_t>(min_bytes) > file_size + 1) {
    throw FileFormatError(name + ":1: the header promises " + summary + ", which need at least " +
                          std::to_string(min_bytes) + " bytes, but the file has only " +
                          std::to_string(file_size) + " bytes (truncated file or bad header)");
  }
  const std::int64_t budget =
      (file_size > 0 ? static_cast<std::int64_t>(file_size) : 1 << 20) * (bz2 ? kMaxBz2Ratio : 1);
  BalScene scene;
  scene.observations.reserve(static_cast<std::size_t>(
      std::min<std::int64_t>(num_observations, budget / kMinBytesPerObservation)));
  scene.cameras.reserve(
      static_cast<std::size_t>(std::min<std::int64_t>(num_cameras, budget / kMinBytesPerCamera)));
  scene.points.reserve(
      static_cast<std::size_t>(std::min<std::int64_t>(num_points, budget / kMinBytesPerPoint)));

  for (long long i = 0; i < num_observations; ++i) {
    BalObservation o;
    o.camera = parser.read_index({"camera index", "observation", i}, num_cameras);
    o.point = parser.read_index({"point index", "observation", i}, num_points);
    o.uv.x() = parser.read_value({"u (pixel x)", "observation", i});
    o.uv.y() = parser.read_value({"v (pixel y)", "observation", i});
    scene.observations.push_back(o);
  }
  static const char* const kCameraFields[9] = {
      "angle-axis x",   "angle-axis y",         "angle-axis z",
      "translation x",  "translation y",        "translation z",
      "focal length f", "radial distortion k1", "radial distortion k2"};
  // A negative f is reported only once the counts are known to agree with the content, so a
  // miscounted header (which shifts observation values into the camera fields) is named as such.
  std::optional<FileFormatError> negative_focal;
  for (long long j = 0; j < num_cameras; ++j) {
    double v[9];
    for (int k = 0; k < 9; ++k) {
      v[k] = parser.read_value({kCameraFields[k], "camera", j});
      if (k == 6 && v[k] == 0.0) {
        parser.fail({kCameraFields[k], "camera", j}, "a positive focal length");
      }
      if (k == 2 && !is_rotation_vector(v[0], v[1], v[2])) {
        parser.fail({"angle-axis x, y, z", "camera", j}, kRotationVectorExpected);
      }
      if (k == 6 && v[k] < 0.0 && !negative_focal) {
        try {
          parser.fail({kCameraFields[k], "camera", j}, "a positive focal length");
        } catch (const FileFormatError& e) {
          negative_focal = e;
        }
      }
    }
    BalCamera c;
    c.angle_axis = Vec3(v[0], v[1], v[2]);
    c.t = Vec3(v[3], v[4], v[5]);
    c.f = v[6];
    c.k1 = v[7];
    c.k2 = v[8];
    scene.cameras.push_back(c);
  }
  static const char* const kPointFields[3] = {"X", "Y", "Z"};
  for (long long j = 0; j < num_points; ++j) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = parser.read_value({kPointFields[k], "point", j});
    scene.points.push_back(p);
  }
  parser.expect_end();
  if (negative_focal) throw *negative_focal;
  tokens.report_done();
  return scene;
}

}  // namespace

BalScene read_bal(const std::string& path, const std::function<void(double fraction)>& progress) {
  if (path == "-") {
    // Standard input: a duplicate of fd 0, so closing it leaves stdin open.
    const int fd = ::dup(STDIN_FILENO);
    FilePtr file(fd >= 0 ? ::fdopen(fd, "rb") : nullptr);
    if (!file) {
      if (fd >= 0) ::close(fd);
      throw FileIoError("standard input: cannot open: " + errno_text());
    }
    return read_bal_from(file.get(), "standard input", 0, progress);
  }
  struct stat file_stat {};
  if (::stat(path.c_str(), &file_stat) != 0) {
    throw FileIoError(path + ": cannot open: " + errno_text());
  }
  if (S_ISDIR(file_stat.st_mode)) {
    throw FileIoError(path + ": is a directory, expected a BAL file");
  }
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) throw FileIoError(path + ": cannot open: " + errno_text());
  const std::uint64_t file_size =
      S_ISREG(file_stat.st_mode) ? static_cast<std::uint64_t>(file_stat.st_size) : 0;
  return read_bal_from(file.get(), path, file_size, progress);
}

void validate_scene(const BalScene& scene, const std::string& name) {
  const int num_cameras = scene.num_cameras();
  const int num_points = scene.num_points();
  for (int i = 0; i < scene.num_observations(); ++i) {
    const BalObservation& o = scene.observations[static_cast<std::size_t>(i)];
    const std::string id = "observation " + std::to_string(i) + ": ";
    if (o.camera < 0 || o.camera >= num_cameras) {
      invalid(name, id + "camera index " + std::to_string(o.camera) + " is out of range [0, " +
                        std::to_string(num_cameras) + ")");
    }
    if (o.point < 0 || o.point >= num_points) {
      invalid(name, id + "point index " + std::to_string(o.point) + " is out of range [0, " +
                        std::to_string(num_points) + ")");
    }
    int bad = 0;
    if (!all_finite(o.uv.data(), 2, &bad)) {
      invalid(name, id + (bad == 0 ? "u" : "v") + " is not finite (NaN/Inf)");
    }
  }
  for (int j = 0; j < num_cameras; ++j) {
    const BalCamera& c = scene.cameras[static_cast<std::size_t>(j)];
    const std::string id = "camera " + std::to_string(j) + ": ";
    const double v[9] = {
        c.angle_axis[0], c.angle_axis[1], c.angle_axis[2], c.t[0], c.t[1], c.t[2], c.f, c.k1, c.k2};
    static const char* const kFields[9] = {
        "angle_axis[0]", "angle_axis[1]", "angle_axis[2]", "t[0]", "t[1]", "t[2]", "f", "k1", "k2"};
    int bad = 0;
    if (!all_finite(v, 9, &bad)) invalid(name, id + kFields[bad] + " is not finite (NaN/Inf)");
    if (!is_rotation_vector(c.angle_axis[0], c.angle_axis[1], c.angle_axis[2])) {
      invalid(name, id + "angle_axis: expected " + kRotationVectorExpected);
    }
    if (c.f == 0.0) invalid(name, id + "focal length f is 0, expected non-zero");
  }
  for (int j = 0; j < num_points; ++j) {
    int bad = 0;
    if (!all_finite(scene.points[static_cast<std::size_t>(j)].data(), 3, &bad)) {
      invalid(name, "point " + std::to_string(j) + ": coordinate " + std::to_string(bad) +
                        " is not finite (NaN/Inf)");
    }
  }
}

void write_bal(std::ostream& out, const BalScene& scene) {
  validate_scene(scene, "scene");
  write_bal_text(out, scene);
  if (!out) throw FileIoError("write_bal: writing to the stream failed");
}

void write_bal(const std::string& path, const BalScene& scene) {
  validate_scene(scene, path);
  const bool compress = ends_with(path, ".bz2");
  write_file_atomically(
      path, [&](std::ostream& out) { write_bal_text(out, scene); },
      compress ? Compression::kBzip2 : Compression::kNone);
}

}  // namespace se3ba
