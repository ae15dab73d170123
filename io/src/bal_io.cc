// BAL reader (plain text or bzip2, streaming, std::from_chars) and writer (std::to_chars,
// optional bzip2, atomic).
#include "se3ba/io/bal_io.h"

#include <bzlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>

#include "se3ba/io/atomic_file.h"

namespace se3ba {
namespace {

constexpr std::size_t kReadChunk = std::size_t{1} << 18;   // bytes decoded per refill
constexpr std::size_t kMaxTokenLength = 256;               // longer tokens are malformed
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

// A token as printed in an error message: control bytes escaped, long tokens cut.
std::string printable(const char* begin, const char* end) {
  std::string out;
  const std::size_t n = static_cast<std::size_t>(end - begin);
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 40); ++i) {
    const unsigned char c = static_cast<unsigned char>(begin[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", c);
      out += hex;
    }
  }
  if (n > 40) out += "...";
  return out;
}

// Raw bytes of the (decompressed) file.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Reads up to n bytes into dst; returns 0 only at the end of the data.
  virtual std::size_t read(char* dst, std::size_t n) = 0;
  // Bytes of the file on disk consumed so far (compressed bytes for bzip2).
  virtual std::uint64_t consumed() const = 0;
};

class PlainSource : public ByteSource {
 public:
  PlainSource(std::FILE* file, std::string path, std::string prefix)
      : file_(file), path_(std::move(path)), prefix_(std::move(prefix)) {}

  std::size_t read(char* dst, std::size_t n) override {
    if (prefix_pos_ < prefix_.size()) {
      const std::size_t k = std::min(n, prefix_.size() - prefix_pos_);
      std::memcpy(dst, prefix_.data() + prefix_pos_, k);
      prefix_pos_ += k;
      consumed_ += k;
      return k;
    }
    const std::size_t k = std::fread(dst, 1, n, file_);
    if (k == 0 && std::ferror(file_)) throw FileIoError(path_ + ": read error: " + errno_text());
    consumed_ += k;
    return k;
  }
  std::uint64_t consumed() const override { return consumed_; }

 private:
  std::FILE* file_;
  std::string path_;
  std::string prefix_;
  std::size_t prefix_pos_ = 0;
  std::uint64_t consumed_ = 0;
};

// libbz2's streaming reader (BZ2_bzRead); concatenated streams (pbzip2) are read in sequence.
class Bz2Source : public ByteSource {
 public:
  Bz2Source(std::FILE* file, std::string path, std::string prefix)
      : file_(file), path_(std::move(path)) {
    open(prefix.data(), static_cast<int>(prefix.size()));
  }
  ~Bz2Source() override { close(); }
  Bz2Source(const Bz2Source&) = delete;
  Bz2Source& operator=(const Bz2Source&) = delete;

  std::size_t read(char* dst, std::size_t n) override {
    const int want = static_cast<int>(std::min<std::size_t>(n, INT_MAX));
    while (!done_) {
      int error = BZ_OK;
      const int got = BZ2_bzRead(&error, handle_, dst, want);
      if (error == BZ_OK) {
        if (got > 0) return static_cast<std::size_t>(got);
        continue;
      }
      if (error == BZ_STREAM_END) {
        next_stream();
        if (got > 0) return static_cast<std::size_t>(got);
        continue;
      }
      fail(error);
    }
    return 0;
  }

  std::uint64_t consumed() const override {
    const long pos = std::ftell(file_);
    return pos < 0 ? 0 : static_cast<std::uint64_t>(pos);
  }

 private:
  void open(char* unused, int num_unused) {
    int error = BZ_OK;
    handle_ = BZ2_bzReadOpen(&error, file_, /*verbosity=*/0, /*small=*/0, unused, num_unused);
    if (error != BZ_OK) {
      handle_ = nullptr;
      fail(error);
    }
  }
  void close() {
    if (handle_ == nullptr) return;
    int error = BZ_OK;
    BZ2_bzReadClose(&error, handle_);
    handle_ = nullptr;
  }
  // After the end of one stream: continue with the next one, if any bytes follow.
  void next_stream() {
    int error = BZ_OK;
    void* unused = nullptr;
    int num_unused = 0;
    BZ2_bzReadGetUnused(&error, handle_, &unused, &num_unused);
    if (error != BZ_OK) fail(error);
    std::vector<char> rest(static_cast<char*>(unused), static_cast<char*>(unused) + num_unused);
    close();
    if (rest.empty()) {
      const int c = std::fgetc(file_);
      if (c == EOF) {
        if (std::ferror(file_)) throw FileIoError(path_ + ": read error: " + errno_text());
        done_ = true;
        return;
      }
      rest.push_back(static_cast<char>(c));
    }
    open(rest.data(), static_cast<int>(rest.size()));
  }
  [[noreturn]] void fail(int error) const {
    switch (error) {
      case BZ_IO_ERROR:
        throw FileIoError(path_ + ": read error: " + errno_text());
      case BZ_MEM_ERROR:
        throw FileIoError(path_ + ": out of memory while decompressing bzip2 data");
      case BZ_UNEXPECTED_EOF:
        throw FileFormatError(path_ +
                              ": corrupt bz2 stream: the compressed data ends early "
                              "(truncated file?)");
      case BZ_DATA_ERROR_MAGIC:
        throw FileFormatError(path_ + ": corrupt bz2 stream: bad stream header (expected 'BZh')");
      case BZ_DATA_ERROR:
        throw FileFormatError(path_ + ": corrupt bz2 stream: data integrity (CRC) error");
      default:
        throw FileFormatError(path_ + ": corrupt bz2 stream: libbz2 error " +
                              std::to_string(error));
    }
  }

  std::FILE* file_;
  std::string path_;
  BZFILE* handle_ = nullptr;
  bool done_ = false;
};

inline bool is_space(char c) {
  return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Whitespace-separated tokens from a ByteSource, with line numbers, refilled in chunks.
class Tokenizer {
 public:
  Tokenizer(ByteSource* source, const std::string& path, std::uint64_t file_size,
            const std::function<void(double)>& progress)
      : source_(source),
        path_(path),
        file_size_(file_size),
        progress_(progress),
        buffer_(kReadChunk + kMaxTokenLength + 1) {}

  // The next token as [*begin, *end), valid until the next call; false at the end of the data.
  bool next(const char** begin, const char** end) { return skip_space() && scan_token(begin, end); }

  // Skips whitespace; true if no token follows.
  bool at_end() { return !skip_space(); }

  long line() const { return line_; }  // line of the last token (or of the end of the data)
  long last_token_line() const { return last_token_line_; }  // 0 before the first token
  const std::string& path() const { return path_; }

  void report_done() const {
    if (progress_) progress_(1.0);
  }

 private:
  // Skips whitespace, counting lines; false if no token follows.
  bool skip_space() {
    for (;;) {
      while (pos_ < end_) {
        const char c = buffer_[pos_];
        if (c == '\n') {
          ++line_;
        } else if (!is_space(c)) {
          return true;
        }
        ++pos_;
      }
      if (!fill()) return false;
    }
  }

  bool scan_token(const char** begin, const char** end) {
    std::size_t i = pos_;
    for (;;) {
      while (i < end_ && !is_space(buffer_[i])) ++i;
      if (i < end_ || eof_) break;
      if (i - pos_ > kMaxTokenLength) break;
      const std::size_t scanned = i - pos_;
      if (!fill()) {
        i = end_;
        break;
      }
      i = pos_ + scanned;
    }
    if (i - pos_ > kMaxTokenLength) {
      throw FileFormatError(path_ + ":" + std::to_string(line_) + ": token longer than " +
                            std::to_string(kMaxTokenLength) + " characters: '" +
                            printable(buffer_.data() + pos_, buffer_.data() + i) + "'");
    }
    *begin = buffer_.data() + pos_;
    *end = buffer_.data() + i;
    pos_ = i;
    last_token_line_ = line_;
    return true;
  }

  // Moves the unread bytes [pos_, end_) to the front and reads more; false if none came.
  bool fill() {
    if (eof_) return false;
    const std::size_t keep = end_ - pos_;
    if (keep > 0 && pos_ > 0) std::memmove(buffer_.data(), buffer_.data() + pos_, keep);
    pos_ = 0;
    end_ = keep;
    const std::size_t got = source_->read(buffer_.data() + end_, buffer_.size() - end_);
    end_ += got;
    if (got == 0) eof_ = true;
    if (progress_ && file_size_ > 0) {
      const double fraction =
          std::min(1.0, static_cast<double>(source_->consumed()) / static_cast<double>(file_size_));
      if (fraction > last_fraction_) {
        last_fraction_ = fraction;
        progress_(fraction);
      }
    }
    return got > 0;
  }

  ByteSource* source_;
  const std::string& path_;
  std::uint64_t file_size_;
  const std::function<void(double)>& progress_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  long line_ = 1;
  long last_token_line_ = 0;
  double last_fraction_ = 0.0;
};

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

BalScene read_bal(const std::string& path, const std::function<void(double fraction)>& progress) {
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

  char magic[3] = {0, 0, 0};
  const std::size_t magic_size = std::fread(magic, 1, sizeof(magic), file.get());
  if (magic_size < sizeof(magic) && std::ferror(file.get())) {
    throw FileIoError(path + ": read error: " + errno_text());
  }
  if (magic_size == 0) {
    throw FileFormatError(path +
                          ":1: empty file, expected a BAL header 'num_cameras num_points "
                          "num_observations'");
  }
  const std::string prefix(magic, magic_size);
  const bool bz2 = prefix == "BZh";
  std::unique_ptr<ByteSource> source;
  if (bz2) {
    source = std::make_unique<Bz2Source>(file.get(), path, prefix);
  } else {
    source = std::make_unique<PlainSource>(file.get(), path, prefix);
  }

  Tokenizer tokens(source.get(), path, file_size, progress);
  BalParser parser(&tokens, "");
  if (tokens.at_end()) {  // only whitespace, or an empty bz2 stream
    throw FileFormatError(path + ":" + std::to_string(tokens.line()) +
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
    throw FileFormatError(path + ":1: the header promises " + summary + ", which need at least " +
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
