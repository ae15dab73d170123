// Tests of read_bal / write_bal / validate_scene: the format, every rejection, round trips.
#include "se3ba/io/bal_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/files.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/problems/generator.h"

// Largest single allocation while g_track_allocations is set (checks that absurd header counts
// are not reserved). GCC flags malloc/free inside replaced operator new/delete as mismatched.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<bool> g_track_allocations{false};
std::atomic<std::size_t> g_largest_allocation{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_track_allocations.load(std::memory_order_relaxed)) {
    std::size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
    while (size > seen && !g_largest_allocation.compare_exchange_weak(seen, size)) {
    }
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace se3ba {
namespace {

using ::testing::HasSubstr;
using testing::read_bytes;

constexpr std::uint32_t kSeed = 20240611;

std::string temp_path(const std::string& name) {
  return testing::process_scratch_dir("se3ba_bal_io_test_") + "/" + name;
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  return path;
}

// A small valid file: 2 cameras, 3 points, 4 observations; BAL's one-value-per-line layout.
const char* const kTinyBal =
    "2 3 4\n"
    "0 0 1.5 -2.5\n"
    "1 0 3 4\n"
    "0 1 -1e2 2e-3\n"
    "1 2 0.25 0.5\n"
    "0.01\n0.02\n0.03\n1\n2\n3\n500\n-0.1\n0.01\n"
    "-0.01\n-0.02\n-0.03\n-1\n-2\n-3\n400\n0.2\n-0.02\n"
    "1\n2\n-10\n"
    "-1\n0.5\n-12\n"
    "0\n0\n-8\n";

// Expects `f` to throw E with a message containing every one of `parts`.
template <typename E, typename F>
void expect_error(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected an exception";
  } catch (const E& e) {
    for (const std::string& part : parts) {
      EXPECT_THAT(e.what(), HasSubstr(part));
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception type: " << e.what();
  }
}

void expect_format_error(const std::string& name, const std::string& text,
                         const std::vector<std::string>& parts) {
  const std::string path = write_text(name, text);
  std::vector<std::string> all = parts;
  all.push_back(path);
  expect_error<FileFormatError>([&] { read_bal(path); }, all);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

::testing::AssertionResult scenes_bit_identical(const BalScene& a, const BalScene& b) {
  if (a.num_cameras() != b.num_cameras() || a.num_points() != b.num_points() ||
      a.num_observations() != b.num_observations()) {
    return ::testing::AssertionFailure() << "sizes differ";
  }
  for (int i = 0; i < a.num_observations(); ++i) {
    const BalObservation& x = a.observations[i];
    const BalObservation& y = b.observations[i];
    if (x.camera != y.camera || x.point != y.point || !same_bits(x.uv.x(), y.uv.x()) ||
        !same_bits(x.uv.y(), y.uv.y())) {
      return ::testing::AssertionFailure() << "observation " << i << " differs";
    }
  }
  for (int i = 0; i < a.num_cameras(); ++i) {
    const BalCamera& x = a.cameras[i];
    const BalCamera& y = b.cameras[i];
    for (int k = 0; k < 3; ++k) {
      if (!same_bits(x.angle_axis[k], y.angle_axis[k]) || !same_bits(x.t[k], y.t[k])) {
        return ::testing::AssertionFailure() << "camera " << i << " pose differs";
      }
    }
    if (!same_bits(x.f, y.f) || !same_bits(x.k1, y.k1) || !same_bits(x.k2, y.k2)) {
      return ::testing::AssertionFailure() << "camera " << i << " intrinsics differ";
    }
  }
  for (int i = 0; i < a.num_points(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!same_bits(a.points[i][k], b.points[i][k])) {
        return ::testing::AssertionFailure()
               << "point " << i << " differs: " << a.points[i][k] << " vs " << b.points[i][k];
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// A scene whose doubles use all their bits, with extreme magnitudes and a negative zero.
BalScene random_scene(std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  const auto value = [&] { return std::ldexp(unit(*rng), exponent(*rng) / 10); };
  BalScene scene;
  for (int i = 0; i < 5; ++i) {
    BalCamera c;
    c.angle_axis = Vec3(value(), value(), value());
    c.t = Vec3(value(), value(), value());
    c.f = 400 + std::abs(value());  // BAL focal lengths are positive
    c.k1 = value();
    c.k2 = value();
    scene.cameras.push_back(c);
  }
  for (int i = 0; i < 20; ++i) scene.points.push_back(Vec3(value(), value(), value()));
  scene.points[0] = Vec3(-0.0, 1e-300, -1.7976931348623157e308);
  scene.points[1] = Vec3(4.9e-324, 0.1, 1.0 / 3.0);
  for (int p = 0; p < 20; ++p) {
    for (int c = 0; c < 5; c += 2) {
      BalObservation o;
      o.camera = c;
      o.point = p;
      o.uv = Vec2(value(), value());
      scene.observations.push_back(o);
    }
  }
  return scene;
}

std::string shared_bal(const std::string& name) {
  const std::string path = std::string(SE3BA_SHARED_BAL_DIR) + "/" + name;
  return std::filesystem::exists(path) ? path : std::string();
}

TEST(ReadBal, ReadsEveryFieldOfAHandMadeFile) {
  const BalScene s = read_bal(write_text("tiny.txt", kTinyBal));
  ASSERT_EQ(s.num_cameras(), 2);
  ASSERT_EQ(s.num_points(), 3);
  ASSERT_EQ(s.num_observations(), 4);
  EXPECT_EQ(s.observations[2].camera, 0);
  EXPECT_EQ(s.observations[2].point, 1);
  EXPECT_EQ(s.observations[2].uv, Vec2(-100.0, 0.002));
  EXPECT_EQ(s.observations[3].camera, 1);
  EXPECT_EQ(s.observations[3].point, 2);
  EXPECT_EQ(s.cameras[0].angle_axis, Vec3(0.01, 0.02, 0.03));
  EXPECT_EQ(s.cameras[0].t, Vec3(1, 2, 3));
  EXPECT_EQ(s.cameras[0].f, 500);
  EXPECT_EQ(s.cameras[0].k1, -0.1);
  EXPECT_EQ(s.cameras[0].k2, 0.01);
  EXPECT_EQ(s.cameras[1].t, Vec3(-1, -2, -3));
  EXPECT_EQ(s.cameras[1].k1, 0.2);
  EXPECT_EQ(s.points[1], Vec3(-1, 0.5, -12));
  EXPECT_EQ(s.points[2], Vec3(0, 0, -8));
}

TEST(ReadBal, AcceptsAnyWhitespacePlusSignsAndExponents) {
  std::string text = kTinyBal;
  // Same scene with CRLF line ends, tabs, a leading '+' and an upper-case exponent.
  std::string crlf;
  for (const char c : text) {
    if (c == '\n')
      crlf += "\r\n";
    else
      crlf += c;
  }
  crlf.replace(crlf.find("1.5"), 3, "+1.5E0");
  crlf.replace(crlf.find(' '), 1, "\t\t");
  const BalScene a = read_bal(write_text("tiny.txt", kTinyBal));
  const BalScene b = read_bal(write_text("tiny_crlf.txt", crlf));
  EXPECT_TRUE(scenes_bit_identical(a, b));
}

TEST(ReadBal, ReadsFileWithoutTrailingNewline) {
  std::string text = kTinyBal;
  text.pop_back();
  EXPECT_EQ(read_bal(write_text("no_newline.txt", text)).num_points(), 3);
}

TEST(ReadBal, RejectsTruncatedFile) {
  std::string text = kTinyBal;
  text.resize(text.size() - 3);  // drop the last value "-8"
  expect_format_error("truncated.txt", text,
                      {":31:", "unexpected end of file", "Z of point 2", "3 points"});
}

TEST(ReadBal, RejectsFileTruncatedInsideObservations) {
  // Padded so that the file is long enough for its header (see the next test).
  expect_format_error("truncated_obs.txt", "2 3 4\n0 0 1.5 -2.5\n1 0 3" + std::string(100, ' '),
                      {":3:", "unexpected end of file", "v (pixel y) of observation 1"});
}

TEST(ReadBal, RejectsFileShorterThanItsHeaderRequiresBeforeParsing) {
  expect_format_error(
      "short.txt", "2 3 4\n0 0 1.5 -2.5\n1 0 3",
      {":1:", "2 cameras, 3 points, 4 observations", "need at least 86 bytes", "only 24 bytes"});
}

TEST(ReadBal, RejectsNonNumericToken) {
  std::string text = kTinyBal;
  text.replace(text.find("-1e2"), 4, "abc");
  expect_format_error("non_numeric.txt", text,
                      {":4:", "u (pixel x) of observation 2", "expected a number", "got 'abc'"});
}

TEST(ReadBal, RejectsNumberWithTrailingCharacters) {
  std::string text = kTinyBal;
  text.replace(text.find("500"), 3, "500px");
  expect_format_error("suffix.txt", text, {":12:", "focal length f of camera 0", "got '500px'"});
}

TEST(ReadBal, RejectsNegativeIndex) {
  std::string text = kTinyBal;
  text.replace(text.find("1 0 3 4"), 7, "-1 0 3 4");
  expect_format_error("negative_index.txt", text,
                      {":3:", "camera index of observation 1", "non-negative", "got '-1'"});
}

TEST(ReadBal, RejectsCameraIndexOutOfRange) {
  std::string text = kTinyBal;
  text.replace(text.find("1 2 0.25"), 3, "2 2");
  expect_format_error("camera_range.txt", text,
                      {":5:", "camera index of observation 3", "[0, 2)", "got '2'"});
}

TEST(ReadBal, RejectsPointIndexOutOfRange) {
  std::string text = kTinyBal;
  text.replace(text.find("1 2 0.25"), 3, "1 7");
  expect_format_error("point_range.txt", text,
                      {":5:", "point index of observation 3", "[0, 3)", "got '7'"});
}

TEST(ReadBal, RejectsNonIntegerIndex) {
  std::string text = kTinyBal;
  text.replace(text.find("0 1 -1e2"), 3, "0 1.0");
  expect_format_error("fractional_index.txt", text,
                      {":4:", "point index of observation 2", "an integer", "got '1.0'"});
}

TEST(ReadBal, RejectsTrailingData) {
  expect_format_error("trailing.txt", std::string(kTinyBal) + "7\n",
                      {":33:", "expected end of file", "got '7'", "disagree"});
}

TEST(ReadBal, RejectsHeaderPromisingMoreObservationsThanPresent) {
  std::string text = kTinyBal;
  text.replace(0, 5, "2 3 5");
  // The first camera value is then read as a camera index.
  expect_format_error("more_obs.txt", text, {"observation 4", "got '0.01'"});
}

TEST(ReadBal, RejectsHeaderPromisingFewerObservationsThanPresent) {
  std::string text = kTinyBal;
  text.replace(0, 5, "2 3 3");
  expect_format_error("fewer_obs.txt", text, {"expected end of file", "disagree"});
}

TEST(ReadBal, RejectsHeaderPromisingMorePointsThanPresent) {
  std::string text = kTinyBal;
  text.replace(0, 5, "2 4 4");
  expect_format_error("more_points.txt", text, {"unexpected end of file", "X of point 3"});
}

TEST(ReadBal, RejectsAbsurdHeaderCountsFastWithoutAllocatingForThem) {
  std::string text = kTinyBal;
  text.replace(0, 5, "2 3 1000000000");
  const std::string path = write_text("absurd.txt", text);
  g_largest_allocation = 0;
  g_track_allocations = true;
  const auto start = std::chrono::steady_clock::now();
  expect_error<FileFormatError>([&] { read_bal(path); },
                                {path, ":1:", "1000000000 observations", "need at least"});
  g_track_allocations = false;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // 10⁹ observations would be 32 GB; the reader's own buffers are well under 4 MB.
  EXPECT_LT(g_largest_allocation.load(), std::size_t{4} << 20);
  std::printf("absurd header rejected in %.3f ms\n", 1e3 * seconds);
}

TEST(ReadBal, RejectsAbsurdHeaderCountsInBz2WithoutAllocatingForThem) {
  // A compressed file cannot be bounded by its size up front: it fails at the truncation, and
  // the reservations stay bounded by a multiple of the compressed size.
  std::string text = kTinyBal;
  text.replace(0, 5, "1000000000 1000000000 1000000000");
  const std::string path = temp_path("absurd.txt.bz2");
  write_file_atomically(
      path, [&](std::ostream& out) { out << text; }, Compression::kBzip2);
  g_largest_allocation = 0;
  g_track_allocations = true;
  expect_error<FileFormatError>([&] { read_bal(path); }, {path, "observation 4", "got '0.01'"});
  g_track_allocations = false;
  EXPECT_LT(g_largest_allocation.load(), std::size_t{4} << 20);
}

TEST(ReadBal, RejectsCountsBeyondIntRange) {
  expect_format_error("huge_count.txt", "2 3 99999999999\n",
                      {":1:", "number of observations", "at most 2147483647"});
  expect_format_error("negative_count.txt", "2 -3 4\n",
                      {":1:", "number of points", "non-negative", "got '-3'"});
  expect_format_error("overflow_count.txt", "99999999999999999999999 3 4\n",
                      {":1:", "number of cameras", "64 bits"});
}

TEST(ReadBal, RejectsNaN) {
  std::string text = kTinyBal;
  text.replace(text.find("0.5\n-12"), 3, "nan");
  expect_format_error("nan.txt", text, {":28:", "Y of point 1", "NaN/Inf", "got 'nan'"});
}

TEST(ReadBal, RejectsInf) {
  std::string text = kTinyBal;
  text.replace(text.find("1 0 3 4"), 5, "1 0 -inf");
  expect_format_error("inf.txt", text, {":3:", "u (pixel x) of observation 1", "NaN/Inf"});
}

TEST(ReadBal, RejectsNumbersBeyondDoubleRange) {
  std::string text = kTinyBal;
  text.replace(text.find("400"), 3, "1e999");
  expect_format_error("overflow.txt", text, {"focal length f of camera 1", "double range"});
}

TEST(ReadBal, RejectsZeroFocalLength) {
  std::string text = kTinyBal;
  text.replace(text.find("400"), 3, "0.0");
  expect_format_error(
      "zero_focal.txt", text,
      {":21:", "focal length f of camera 1", "a positive focal length", "got '0.0'"});
}

TEST(ReadBal, RejectsOverlongToken) {
  std::string text = kTinyBal;
  text.replace(text.find("400"), 3, std::string(1000, '4'));
  expect_format_error("long_token.txt", text, {":21:", "longer than"});
}

TEST(ReadBal, RejectsEmptyFile) { expect_format_error("empty.txt", "", {"empty file"}); }

TEST(ReadBal, RejectsWhitespaceOnlyFile) {
  expect_format_error("blank.txt", " \n\n\t\n", {"empty file"});
}

TEST(ReadBal, RejectsDirectory) {
  const std::string dir = temp_path("a_directory");
  std::filesystem::create_directories(dir);
  expect_error<FileIoError>([&] { read_bal(dir); }, {dir, "is a directory"});
}

TEST(ReadBal, RejectsMissingFile) {
  const std::string path = temp_path("does_not_exist.txt");
  expect_error<FileIoError>([&] { read_bal(path); }, {path, "cannot open"});
}

TEST(ReadBal, RejectsUnreadableFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions do not stop reading";
  const std::string path = write_text("unreadable.txt", kTinyBal);
  ASSERT_EQ(::chmod(path.c_str(), 0), 0);
  expect_error<FileIoError>([&] { read_bal(path); }, {path, "cannot open"});
  ::chmod(path.c_str(), 0644);
}

TEST(ReadBal, ReportsReadErrorsAsIoErrors) {
  // /proc/self/mem opens fine but reading offset 0 (unmapped) fails with EIO.
  const std::string path = "/proc/self/mem";
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    GTEST_SKIP() << path << " is not available";
  }
  expect_error<FileIoError>([&] { read_bal(path); }, {path, "read error"});
}

TEST(ReadBal, RejectsCorruptBz2Stream) {
  const BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  const std::string good = temp_path("corrupt_source.txt.bz2");
  write_bal(good, scene);
  std::string bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 40u);
  for (std::size_t i = 20; i < bytes.size() - 12; i += 3) bytes[i] = static_cast<char>(~bytes[i]);
  const std::string path = write_text("corrupt.txt.bz2", bytes);
  expect_error<FileFormatError>([&] { read_bal(path); }, {path, "corrupt bz2 stream"});
}

TEST(ReadBal, RejectsTruncatedBz2Stream) {
  const BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  const std::string good = temp_path("truncated_source.txt.bz2");
  write_bal(good, scene);
  std::string bytes = read_bytes(good);
  bytes.resize(bytes.size() / 2);
  const std::string path = write_text("truncated.txt.bz2", bytes);
  expect_error<FileFormatError>([&] { read_bal(path); }, {path, "corrupt bz2 stream"});
}

TEST(ReadBal, RejectsEmptyBz2Stream) {
  const std::string path = temp_path("empty.txt.bz2");
  write_file_atomically(
      path, [](std::ostream&) {}, Compression::kBzip2);
  expect_error<FileFormatError>([&] { read_bal(path); }, {path, "empty file"});
}

TEST(ReadBal, DetectsBz2ByMagicNotByName) {
  const BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  const std::string path = temp_path("compressed_but_named.txt");
  write_file_atomically(
      path, [&](std::ostream& out) { write_bal(out, scene); }, Compression::kBzip2);
  ASSERT_EQ(read_bytes(path).substr(0, 3), "BZh");
  EXPECT_TRUE(scenes_bit_identical(read_bal(path), scene));
}

TEST(ReadBal, ReadsConcatenatedBz2Streams) {
  // pbzip2 and `cat a.bz2 b.bz2` produce several streams; their contents are concatenated.
  const std::string text = kTinyBal;
  const std::size_t split = text.find("-0.01");
  const std::string a = temp_path("part_a.bz2");
  const std::string b = temp_path("part_b.bz2");
  write_file_atomically(
      a, [&](std::ostream& out) { out << text.substr(0, split); }, Compression::kBzip2);
  write_file_atomically(
      b, [&](std::ostream& out) { out << text.substr(split); }, Compression::kBzip2);
  const std::string both = write_text("two_streams.txt.bz2", read_bytes(a) + read_bytes(b));
  EXPECT_TRUE(scenes_bit_identical(read_bal(both), read_bal(write_text("tiny.txt", kTinyBal))));
}

TEST(ReadBal, RejectsGarbageAfterBz2Stream) {
  const BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  const std::string good = temp_path("garbage_source.txt.bz2");
  write_bal(good, scene);
  const std::string path = write_text("garbage.txt.bz2", read_bytes(good) + "garbage");
  expect_error<FileFormatError>([&] { read_bal(path); }, {path, "corrupt bz2 stream"});
}

TEST(ReadBal, ProgressIsNonDecreasingAndEndsAtOne) {
  GeneratorOptions options;
  options.num_cameras = 10;
  options.num_points = 1500;  // 15000 observations, about 0.6 MB of text: several chunks
  const BalScene scene = generate_scene(options);
  for (const std::string name : {"progress.txt", "progress.txt.bz2"}) {
    const std::string path = temp_path(name);
    write_bal(path, scene);
    std::vector<double> fractions;
    const BalScene read = read_bal(path, [&](double f) { fractions.push_back(f); });
    EXPECT_TRUE(scenes_bit_identical(read, scene));
    ASSERT_GE(fractions.size(), 2u) << name;
    for (std::size_t i = 0; i < fractions.size(); ++i) {
      ASSERT_GE(fractions[i], 0.0) << name;
      ASSERT_LE(fractions[i], 1.0) << name;
      if (i > 0) {
        ASSERT_GE(fractions[i], fractions[i - 1]) << name;
      }
    }
    EXPECT_EQ(fractions.back(), 1.0) << name;
  }
}

TEST(WriteBal, TextRoundTripIsBitExact) {
  std::mt19937 rng(kSeed);
  for (int trial = 0; trial < 5; ++trial) {
    const BalScene scene = random_scene(&rng);
    const std::string path = temp_path("round_trip.txt");
    write_bal(path, scene);
    const BalScene read = read_bal(path);
    ASSERT_TRUE(scenes_bit_identical(read, scene)) << "trial " << trial;
    // Writing what was read reproduces the file byte for byte.
    const std::string again = temp_path("round_trip_again.txt");
    write_bal(again, read);
    ASSERT_EQ(read_bytes(again), read_bytes(path)) << "trial " << trial;
  }
}

TEST(WriteBal, Bz2RoundTripIsBitExact) {
  std::mt19937 rng(kSeed + 1);
  const BalScene scene = random_scene(&rng);
  const std::string bz2 = temp_path("round_trip.txt.bz2");
  write_bal(bz2, scene);
  EXPECT_EQ(read_bytes(bz2).substr(0, 3), "BZh");
  const BalScene from_bz2 = read_bal(bz2);
  EXPECT_TRUE(scenes_bit_identical(from_bz2, scene));
  const std::string txt = temp_path("from_bz2.txt");
  write_bal(txt, from_bz2);
  EXPECT_TRUE(scenes_bit_identical(read_bal(txt), scene));
}

TEST(WriteBal, WritesBalLayout) {
  const BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  std::ostringstream out;
  write_bal(out, scene);
  const std::string text = out.str();
  EXPECT_EQ(text.substr(0, text.find('\n')), "2 3 4");
  EXPECT_THAT(text, HasSubstr("\n0 1 -100 0.002\n"));
  int lines = 0;
  for (const char c : text) lines += c == '\n';
  EXPECT_EQ(lines, 1 + 4 + 2 * 9 + 3 * 3);
}

TEST(WriteBal, RefusesDirectory) {
  const std::string dir = temp_path("write_dir");
  std::filesystem::create_directories(dir);
  const BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  expect_error<FileIoError>([&] { write_bal(dir, scene); }, {dir, "is a directory"});
}

TEST(WriteBal, RejectsInvalidSceneAndLeavesNoFile) {
  BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  scene.points[1].y() = std::numeric_limits<double>::quiet_NaN();
  const std::string path = temp_path("invalid_scene.txt");
  std::filesystem::remove(path);
  expect_error<FileFormatError>([&] { write_bal(path, scene); }, {path, "point 1"});
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(WriteBal, RejectsMissingDirectory) {
  const BalScene scene = read_bal(write_text("tiny.txt", kTinyBal));
  const std::string path = temp_path("no/such/dir/scene.txt");
  expect_error<FileIoError>([&] { write_bal(path, scene); }, {path, "does not exist"});
}

TEST(ValidateScene, AcceptsValidScene) {
  EXPECT_NO_THROW(validate_scene(read_bal(write_text("tiny.txt", kTinyBal)), "tiny"));
}

TEST(ValidateScene, NamesEveryKindOfProblem) {
  const BalScene good = read_bal(write_text("tiny.txt", kTinyBal));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::function<void(BalScene*)> edit;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {[](BalScene* s) { s->observations[2].camera = 2; }, {"observation 2", "camera index 2"}},
      {[](BalScene* s) { s->observations[1].camera = -1; }, {"observation 1", "camera index -1"}},
      {[](BalScene* s) { s->observations[3].point = 3; }, {"observation 3", "point index 3"}},
      {[&](BalScene* s) { s->observations[0].uv.y() = nan; }, {"observation 0", "v is not"}},
      {[&](BalScene* s) { s->cameras[1].angle_axis.z() = inf; }, {"camera 1", "angle_axis[2]"}},
      {[&](BalScene* s) { s->cameras[0].k2 = nan; }, {"camera 0", "k2"}},
      {[](BalScene* s) { s->cameras[1].f = 0.0; }, {"camera 1", "focal length f is 0"}},
      {[](BalScene* s) { s->cameras[0].angle_axis.y() = 2e154; },  // finite, |ω|² = inf
       {"camera 0", "angle_axis", "squared norm is a finite double"}},
      {[&](BalScene* s) { s->points[2].x() = -inf; }, {"point 2", "coordinate 0"}},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    BalScene scene = good;
    cases[i].edit(&scene);
    std::vector<std::string> parts = cases[i].parts;
    parts.push_back("my-scene: ");
    expect_error<FileFormatError>([&] { validate_scene(scene, "my-scene"); }, parts);
  }
}

TEST(RealBalData, LadybugReadsWithTheReadmeCountsAndRoundTrips) {
  const std::string path = shared_bal("problem-49-7776-pre.txt");
  if (path.empty()) GTEST_SKIP() << "shared BAL data not present";
  const auto start = std::chrono::steady_clock::now();
  const BalScene scene = read_bal(path);
  const double ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("read %s in %.1f ms\n", path.c_str(), ms);
  ASSERT_EQ(scene.num_cameras(), 49);
  ASSERT_EQ(scene.num_points(), 7776);
  ASSERT_EQ(scene.num_observations(), 31843);
  validate_scene(scene, path);
  const std::string txt = temp_path("ladybug.txt");
  const std::string bz2 = temp_path("ladybug.txt.bz2");
  write_bal(txt, scene);
  EXPECT_TRUE(scenes_bit_identical(read_bal(txt), scene));
  write_bal(bz2, scene);
  EXPECT_TRUE(scenes_bit_identical(read_bal(bz2), scene));
}

TEST(RealBalData, ShrunkLadybugReads) {
  const std::string path = shared_bal("ladybug-49-shrink-1800.txt");
  if (path.empty()) GTEST_SKIP() << "shared BAL data not present";
  const BalScene scene = read_bal(path);
  EXPECT_EQ(scene.num_cameras(), 49);
  EXPECT_EQ(scene.num_points(), 1800);
  EXPECT_EQ(scene.num_observations(), 10863);
}

}  // namespace
}  // namespace se3ba
