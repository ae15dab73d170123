// The bad-input table: every broken input goes through read_bal AND the ba_solve
// executable. read_bal must throw exactly the listed error class with a message naming the file
// and the problem; ba_solve must exit with the matching code (2 bad input, 4 I/O error), name the
// file, and leave the output directory empty (no solution, report, trace, PLY or temporary).
// Inputs that are valid BAL but degenerate (a camera without observations, a point seen once,
// points behind cameras, an empty scene) must be accepted with a defined outcome and only
// complete, finite outputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <string>
#include <typeinfo>
#include <vector>

#include "common/scenes.h"
#include "robustness_util.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/generator.h"

#ifdef SE3BA_BA_SOLVE
#include "apps/app_common.h"
#endif

// ba_solve's exit codes (apps/app_common.h), as the table lists them.
constexpr int kSolveOk = 0, kSolveBadInput = 2, kSolveFailure = 3, kSolveIoError = 4;
#ifdef SE3BA_BA_SOLVE
static_assert(kSolveOk == se3ba::kExitOk && kSolveBadInput == se3ba::kExitBadInput &&
                  kSolveFailure == se3ba::kExitSolverFailure &&
                  kSolveIoError == se3ba::kExitIoError,
              "exit codes of apps/app_common.h changed");
#endif

namespace se3ba {
namespace {

using robustness::ChildOptions;
using robustness::ChildResult;
namespace fs = robustness::fs;

// The valid scene every broken input starts from: a ring of 4 cameras around 12 points, all
// points seen by all cameras (48 observations).
const BalScene& base_scene() {
  static const BalScene scene = testing::ring_scene(4, 12, 3);
  return scene;
}

// A BAL file as tokens, so any token can be replaced, dropped or added; rendered as BAL lays it
// out (header line, one observation per line, then one value per line). No validation: this
// writes what write_bal refuses to.
struct BalTokens {
  int num_cameras = 0, num_points = 0, num_observations = 0;
  std::vector<std::string> tokens;

  static std::string number(double v) {
    char text[40];
    std::snprintf(text, sizeof(text), "%.17g", v);
    return text;
  }
  static BalTokens from(const BalScene& s) {
    BalTokens b;
    b.num_cameras = s.num_cameras();
    b.num_points = s.num_points();
    b.num_observations = s.num_observations();
    auto& t = b.tokens;
    t = {std::to_string(b.num_cameras), std::to_string(b.num_points),
         std::to_string(b.num_observations)};
    for (const BalObservation& o : s.observations) {
      t.insert(t.end(), {std::to_string(o.camera), std::to_string(o.point), number(o.uv.x()),
                         number(o.uv.y())});
    }
    for (const BalCamera& c : s.cameras) {
      for (int k = 0; k < 3; ++k) t.push_back(number(c.angle_axis[k]));
      for (int k = 0; k < 3; ++k) t.push_back(number(c.t[k]));
      t.insert(t.end(), {number(c.f), number(c.k1), number(c.k2)});
    }
    for (const Vec3& p : s.points) {
      for (int k = 0; k < 3; ++k) t.push_back(number(p[k]));
    }
    return b;
  }
  std::size_t obs(int i, int k) const { return 3 + 4 * i + k; }
  std::size_t cam(int j, int k) const { return 3 + 4 * num_observations + 9 * j + k; }
  std::size_t pt(int j, int k) const {
    return 3 + 4 * num_observations + 9 * num_cameras + 3 * j + k;
  }
  BalTokens& set(std::size_t i, const std::string& value) {
    tokens.at(i) = value;
    return *this;
  }
  BalTokens& truncate(std::size_t n) {
    tokens.resize(n);
    return *this;
  }
  std::string text() const {
    std::string out;
    const std::size_t first_value = obs(num_observations, 0);
    for (std::size_t i = 0; i < tokens.size(); ++i) {
      out += tokens[i];
      const bool header_or_obs_line_end =
          i < first_value ? (i + 1 == 3 || (i >= 3 && (i - 3) % 4 == 3)) : true;
      out += header_or_obs_line_end ? '\n' : ' ';
    }
    return out;
  }
};

BalTokens base() { return BalTokens::from(base_scene()); }

enum class Outcome { kFormatError, kIoError, kAccepted };

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kFormatError:
      return "FileFormatError";
    case Outcome::kIoError:
      return "FileIoError";
    case Outcome::kAccepted:
      return "accepted";
  }
  return "?";
}

struct BadInput {
  std::string name;
  Outcome outcome;
  std::vector<std::string> message;  // parts of the error message, besides the path
  // Writes the input into `dir` (or names something there); returns the path to read.
  std::function<std::string(const fs::path& dir)> make;
  bool as_nobody = false;  // read as an unprivileged user (the unreadable file under root)
  std::vector<int> solve_exits = {};  // accepted inputs: ba_solve exit codes allowed (default 0)
};

std::function<std::string(const fs::path&)> text_file(const std::string& name,
                                                      std::function<std::string()> content) {
  return [name, content](const fs::path& dir) {
    const std::string p = (dir / name).string();
    robustness::write_bytes(p, content());
    return p;
  };
}

std::function<std::string(const fs::path&)> tokens_file(const std::string& name,
                                                        std::function<BalTokens()> content) {
  return text_file(name, [content] { return content().text(); });
}

std::function<std::string(const fs::path&)> scene_file(const std::string& name,
                                                       std::function<BalScene()> content) {
  return text_file(name, [content] { return BalTokens::from(content()).text(); });
}

// bzip2-compressed `text`, then `damage` applied to the compressed bytes.
std::function<std::string(const fs::path&)> bz2_file(
    const std::string& name, std::function<std::string()> text,
    std::function<void(std::string*)> damage = {}) {
  return [name, text, damage](const fs::path& dir) {
    const std::string p = (dir / name).string();
    write_file_atomically(
        p, [&](std::ostream& out) { out << text(); }, Compression::kBzip2);
    if (damage) {
      std::string bytes = robustness::read_bytes(p);
      damage(&bytes);
      robustness::write_bytes(p, bytes);
    }
    return p;
  };
}

// Points 0 and 5 mirrored through the centre of camera 0, which sees them: now behind it (its
// observations of them unchanged).
BalScene points_behind_cameras() {
  BalScene s = base_scene();
  for (int j : {0, 5}) {
    const Vec3 c = bal_camera_center(s.cameras[0]);
    s.points[j] = c + (c - s.points[j]);
  }
  return s;
}

std::vector<BadInput> table() {
  const BalTokens b = base();
  const int no = b.num_observations, nc = b.num_cameras, np = b.num_points;
  auto with_header = [](BalTokens t, long long c, long long p, long long o) {
    t.set(0, std::to_string(c)).set(1, std::to_string(p)).set(2, std::to_string(o));
    return t;
  };
  std::vector<BadInput> rows = {
      // --- empty and non-BAL files
      {"EmptyFile",
       Outcome::kFormatError,
       {":1:", "empty file"},
       text_file("empty.txt", [] { return std::string(); })},
      {"WhitespaceOnly",
       Outcome::kFormatError,
       {"empty file"},
       text_file("blank.txt", [] { return std::string(" \n\t\r\n \n"); })},
      {"BinaryNulBytes",
       Outcome::kFormatError,
       {":1:", "number of cameras"},
       text_file("nul.txt", [] { return std::string("\0\0\0\0\n", 5); })},
      {"OverlongToken",
       Outcome::kFormatError,
       {"token longer than"},
       tokens_file("long.txt",
                   [b] { return BalTokens(b).set(b.obs(0, 2), std::string(300, '7')); })},
      // --- header
      {"HeaderMissingField",
       Outcome::kFormatError,
       {":1:", "unexpected end of file", "number of observations"},
       text_file("header2.txt", [] { return std::string("4 12\n"); })},
      {"HeaderOnly",
       Outcome::kFormatError,
       {":1:", "the header promises", "48 observations"},
       text_file("header_only.txt", [b] { return BalTokens(b).truncate(3).text(); })},
      {"NonNumericHeader",
       Outcome::kFormatError,
       {":1:", "number of cameras", "'four'"},
       tokens_file("word.txt", [b] { return BalTokens(b).set(0, "four"); })},
      {"HexCount",
       Outcome::kFormatError,
       {":1:", "number of points", "expected an integer"},
       tokens_file("hex.txt", [b] { return BalTokens(b).set(1, "0xC"); })},
      {"NegativeCount",
       Outcome::kFormatError,
       {":1:", "non-negative count"},
       tokens_file("negative_count.txt", [b] { return BalTokens(b).set(0, "-4"); })},
      {"CountBeyondInt",
       Outcome::kFormatError,
       {":1:", "at most 2147483647"},
       tokens_file("count_int.txt", [b] { return BalTokens(b).set(2, "2147483648"); })},
      {"CountBeyondInt64",
       Outcome::kFormatError,
       {":1:", "fits in 64 bits"},
       tokens_file("count_int64.txt", [b] { return BalTokens(b).set(2, "99999999999999999999"); })},
      {"HugeCountsFailFast",
       Outcome::kFormatError,
       {":1:", "need at least", "bytes"},
       tokens_file("huge.txt", [=] { return with_header(b, nc, np, 1000000000); })},
      {"HugeCameraCount",
       Outcome::kFormatError,
       {":1:", "2147483647 cameras", "need at least"},
       tokens_file("huge_cams.txt", [=] { return with_header(b, 2147483647, np, no); })},
      // --- wrong counts
      {"HeaderPromisesMoreObservations",
       Outcome::kFormatError,
       {"camera index of observation 48", "expected an integer"},
       tokens_file("more_obs.txt", [=] { return with_header(b, nc, np, no + 1); })},
      {"HeaderPromisesFewerObservations",
       Outcome::kFormatError,
       {"expected end of file", "disagree"},  // the last observation is left over at the end
       tokens_file("fewer_obs.txt", [=] { return with_header(b, nc, np, no - 1); })},
      {"HeaderPromisesFewerCameras",
       Outcome::kFormatError,
       {"camera index of observation", "out of range for 3 cameras"},
       tokens_file("fewer_cams.txt", [=] { return with_header(b, nc - 1, np, no); })},
      {"HeaderPromisesMorePoints",
       Outcome::kFormatError,
       {"unexpected end of file", "X of point 12"},
       tokens_file("more_points.txt", [=] { return with_header(b, nc, np + 1, no); })},
      {"TrailingData",
       Outcome::kFormatError,
       {"expected end of file", "'42'"},
       text_file("trailing.txt", [b] { return b.text() + "42\n"; })},
      // --- truncated in every section
      // (so short that the size check of the header fires before parsing)
      {"TruncatedInFirstObservation",
       Outcome::kFormatError,
       {":1:", "the header promises", "need at least"},
       tokens_file("cut_obs0.txt", [b] { return BalTokens(b).truncate(b.obs(0, 1)); })},
      {"TruncatedInObservations",
       Outcome::kFormatError,
       {"unexpected end of file", "v (pixel y) of observation 20"},
       tokens_file("cut_obs.txt", [b] { return BalTokens(b).truncate(b.obs(20, 3)); })},
      {"TruncatedAfterObservations",
       Outcome::kFormatError,
       {"unexpected end of file", "angle-axis x of camera 0"},
       tokens_file("cut_after_obs.txt", [b] { return BalTokens(b).truncate(b.cam(0, 0)); })},
      {"TruncatedInCameras",
       Outcome::kFormatError,
       {"unexpected end of file", "radial distortion k1 of camera 2"},
       tokens_file("cut_cams.txt", [b] { return BalTokens(b).truncate(b.cam(2, 7)); })},
      {"TruncatedAfterCameras",
       Outcome::kFormatError,
       {"unexpected end of file", "X of point 0"},
       tokens_file("cut_after_cams.txt", [b] { return BalTokens(b).truncate(b.pt(0, 0)); })},
      {"TruncatedInLastPoint",
       Outcome::kFormatError,
       {"unexpected end of file", "Z of point 11"},
       tokens_file("cut_points.txt", [=] { return BalTokens(b).truncate(b.pt(np - 1, 2)); })},
      // --- indices
      {"NegativeCameraIndex",
       Outcome::kFormatError,
       {"camera index of observation 3", "non-negative index", "'-1'"},
       tokens_file("neg_cam.txt", [b] { return BalTokens(b).set(b.obs(3, 0), "-1"); })},
      {"NegativePointIndex",
       Outcome::kFormatError,
       {"point index of observation 5", "'-7'"},
       tokens_file("neg_point.txt", [b] { return BalTokens(b).set(b.obs(5, 1), "-7"); })},
      {"CameraIndexOutOfRange",
       Outcome::kFormatError,
       {"camera index of observation 7", "index in [0, 4)", "'4'"},
       tokens_file("cam_range.txt", [b] { return BalTokens(b).set(b.obs(7, 0), "4"); })},
      {"PointIndexOutOfRange",
       Outcome::kFormatError,
       {"point index of observation 9", "index in [0, 12)"},
       tokens_file("point_range.txt", [b] { return BalTokens(b).set(b.obs(9, 1), "2000000000"); })},
      {"FractionalIndex",
       Outcome::kFormatError,
       {"camera index of observation 1", "an integer"},
       tokens_file("frac_index.txt", [b] { return BalTokens(b).set(b.obs(1, 0), "1.0"); })},
      // --- values
      {"NonNumericValue",
       Outcome::kFormatError,
       {"u (pixel x) of observation 2", "'12,5'"},
       tokens_file("comma.txt", [b] { return BalTokens(b).set(b.obs(2, 2), "12,5"); })},
      {"DoubleSign",
       Outcome::kFormatError,
       {"v (pixel y) of observation 2", "'+-3'"},
       tokens_file("double_sign.txt", [b] { return BalTokens(b).set(b.obs(2, 3), "+-3"); })},
      {"NaNObservation",
       Outcome::kFormatError,
       {"u (pixel x) of observation 4", "NaN/Inf"},
       tokens_file("nan_obs.txt", [b] { return BalTokens(b).set(b.obs(4, 2), "nan"); })},
      {"InfTranslation",
       Outcome::kFormatError,
       {"translation z of camera 1", "NaN/Inf"},
       tokens_file("inf_cam.txt", [b] { return BalTokens(b).set(b.cam(1, 5), "-inf"); })},
      {"NaNPoint",
       Outcome::kFormatError,
       {"Y of point 3", "NaN/Inf"},
       tokens_file("nan_point.txt", [b] { return BalTokens(b).set(b.pt(3, 1), "NaN"); })},
      {"BeyondDoubleRange",
       Outcome::kFormatError,
       {"radial distortion k2 of camera 0", "double range"},
       tokens_file("overflow.txt", [b] { return BalTokens(b).set(b.cam(0, 8), "1e400"); })},
      // Finite, but its squared norm overflows: no rotation (ba_solve aborted in Ceres before).
      {"AngleAxisWithoutRotation",
       Outcome::kFormatError,
       {"angle-axis x, y, z of camera 2", "rotation vector whose squared norm is a finite double",
        "got '0.5'"},
       tokens_file(
           "huge_angle_axis.txt",
           [b] { return BalTokens(b).set(b.cam(2, 0), "-1.1e308").set(b.cam(2, 2), "0.5"); })},
      {"ZeroFocalLength",
       Outcome::kFormatError,
       {"focal length f of camera 2", "got '0'"},
       tokens_file("zero_f.txt", [b] { return BalTokens(b).set(b.cam(2, 6), "0"); })},
      // A negative focal length is broken input in a file (every real BAL camera has f > 0;
      // f < 0 is the camera turned by π about its axis, a second solution of the same data).
      {"NegativeFocalLength",
       Outcome::kFormatError,
       {"focal length f of camera 1"},
       tokens_file("negative_f.txt", [b] { return BalTokens(b).set(b.cam(1, 6), "-500"); })},
      // --- bzip2
      {"CorruptBz2",
       Outcome::kFormatError,
       {"corrupt bz2 stream"},
       bz2_file(
           "corrupt.txt.bz2", [b] { return b.text(); },
           [](std::string* z) { (*z)[z->size() / 2] ^= 0x55; })},
      {"TruncatedBz2",
       Outcome::kFormatError,
       {"corrupt bz2 stream", "ends early"},
       bz2_file(
           "cut.txt.bz2", [b] { return b.text(); },
           [](std::string* z) { z->resize(z->size() * 2 / 3); })},
      {"Bz2MagicOnly",
       Outcome::kFormatError,
       {"corrupt bz2 stream"},
       text_file("magic.txt.bz2", [] { return std::string("BZh"); })},
      {"Bz2GarbageAfterStream",
       Outcome::kFormatError,
       {"corrupt bz2 stream"},
       bz2_file(
           "garbage.txt.bz2", [b] { return b.text(); },
           [](std::string* z) { *z += "not bzip2 at all"; })},
      {"Bz2OfTruncatedText",
       Outcome::kFormatError,
       {"unexpected end of file", "X of point 0"},
       bz2_file("cut_text.txt.bz2", [b] { return BalTokens(b).truncate(b.pt(0, 0)).text(); })},
      {"Bz2OfEmptyText",
       Outcome::kFormatError,
       {"empty file"},
       bz2_file("empty.txt.bz2", [] { return std::string(); })},
      {"Bz2OfNaN",
       Outcome::kFormatError,
       {"Z of point 0", "NaN/Inf"},
       bz2_file("nan.txt.bz2", [b] { return BalTokens(b).set(b.pt(0, 2), "nan").text(); })},
      // --- not a readable file
      {"Directory",
       Outcome::kIoError,
       {"is a directory"},
       [](const fs::path& dir) {
         fs::create_directories(dir / "a_directory.txt");
         return (dir / "a_directory.txt").string();
       }},
      {"MissingFile",
       Outcome::kIoError,
       {"cannot open", "No such file"},
       [](const fs::path& dir) { return (dir / "missing.txt").string(); }},
      {"PathThroughAFile",
       Outcome::kIoError,
       {"cannot open", "Not a directory"},
       [b](const fs::path& dir) {
         robustness::write_bytes((dir / "plain.txt").string(), b.text());
         return (dir / "plain.txt" / "scene.txt").string();
       }},
      {"DanglingSymlink",
       Outcome::kIoError,
       {"cannot open"},
       [](const fs::path& dir) {
         fs::create_symlink(dir / "nowhere.txt", dir / "link.txt");
         return (dir / "link.txt").string();
       }},
      {"UnreadableFile",
       Outcome::kIoError,
       {"cannot open", "Permission denied"},
       [b](const fs::path& dir) {
         const std::string p = (dir / "unreadable.txt").string();
         robustness::write_bytes(p, b.text());
         fs::permissions(p, fs::perms::none);
         return p;
       },
       /*as_nobody=*/true},
      {"ReadErrorEIO",
       Outcome::kIoError,
       {"read error", "Input/output error"},
       [](const fs::path&) { return std::string("/proc/self/mem"); }},
      {"DevNull",
       Outcome::kFormatError,
       {"empty file"},
       [](const fs::path&) { return std::string("/dev/null"); }},
      {"DevZero",
       Outcome::kFormatError,
       {"token longer than"},
       [](const fs::path&) { return std::string("/dev/zero"); }},
      // --- valid BAL, degenerate: accepted, defined outcome
      {"WindowsLineEndings",
       Outcome::kAccepted,
       {},
       text_file("crlf.txt",
                 [b] {
                   std::string t;
                   for (char c : b.text()) t += c == '\n' ? std::string("\r\n") : std::string(1, c);
                   return t;
                 })},
      {"CameraWithoutObservations",
       Outcome::kAccepted,
       {},
       scene_file("lonely_camera.txt",
                  [] {
                    BalScene s = base_scene();
                    s.cameras.push_back(s.cameras[1]);
                    s.cameras.back().t.x() += 1.0;
                    return s;
                  })},
      {"PointSeenByOneCamera",
       Outcome::kAccepted,
       {},
       scene_file("single_view.txt",
                  [] {
                    BalScene s = base_scene();
                    std::vector<BalObservation> kept;
                    bool seen = false;
                    for (const BalObservation& o : s.observations) {
                      if (o.point != 0 || !seen) kept.push_back(o);
                      if (o.point == 0) seen = true;
                    }
                    s.observations = kept;
                    return s;
                  })},
      {"PointWithoutObservations",
       Outcome::kAccepted,
       {},
       scene_file("unseen_point.txt",
                  [] {
                    BalScene s = base_scene();
                    s.points.push_back(Vec3(1, 2, 3));
                    return s;
                  })},
      {"PointsBehindCameras",
       Outcome::kAccepted,
       {},
       scene_file("behind.txt", points_behind_cameras),
       false,
       {kSolveOk, kSolveFailure}},
      {"EmptyScene",
       Outcome::kAccepted,
       {},
       text_file("nothing.txt", [] { return std::string("0 0 0\n"); })},
  };
  return rows;
}

void PrintTo(const BadInput& row, std::ostream* os) { *os << row.name; }

// What read_bal did with a path: the exact class of what it threw ("accepted" if nothing) and
// the message.
struct ReadOutcome {
  std::string kind;
  std::string message;
};

ReadOutcome read_outcome(const std::string& input) {
  try {
    const BalScene scene = read_bal(input);
    validate_scene(scene, input);
    return {"accepted", ""};
  } catch (const std::exception& e) {
    if (typeid(e) == typeid(FileFormatError)) return {"FileFormatError", e.what()};
    if (typeid(e) == typeid(FileIoError)) return {"FileIoError", e.what()};
    return {std::string("unexpected ") + typeid(e).name(), e.what()};
  }
}

// read_outcome in a child running as "nobody" (root reads every file whatever its mode).
ReadOutcome read_outcome_as_nobody(const std::string& input) {
  ChildOptions options;
  options.uid = robustness::kNobody;
  const ChildResult r = robustness::run_child(
      [&] {
        const ReadOutcome o = read_outcome(input);
        std::printf("%s\n%s", o.kind.c_str(), o.message.c_str());
        return 0;
      },
      options);
  if (r.exit_code != 0) return {"child failed", robustness::describe(r)};
  const std::size_t eol = r.output.find('\n');
  return {r.output.substr(0, eol), eol == std::string::npos ? "" : r.output.substr(eol + 1)};
}

// Under root, permissions do not stop reading: the unreadable-file row reads as "nobody".
bool drop_privileges() { return ::geteuid() == 0; }

void skip_unless_permissions_can_bite(const BadInput& row) {
  if (row.as_nobody && drop_privileges() && !robustness::can_become_nobody()) {
    GTEST_SKIP() << "running as root and cannot switch to uid " << robustness::kNobody
                 << ": file permissions do not stop root from reading";
  }
}

class BadInputTest : public robustness::ScratchDirTest,
                     public ::testing::WithParamInterface<BadInput> {
 protected:
  // The input, written into <scratch>/in (so <scratch>/out only ever holds outputs).
  std::string make_input() {
    fs::create_directories(dir_ / "in");
    fs::create_directories(dir_ / "out");
    fs::permissions(dir_ / "in", fs::perms::all);
    fs::permissions(dir_ / "out", fs::perms::all);
    return GetParam().make(dir_ / "in");
  }
};

TEST_P(BadInputTest, ReadBalThrowsExactlyTheListedErrorClassNamingTheFile) {
  const BadInput& row = GetParam();
  skip_unless_permissions_can_bite(row);
  const std::string input = make_input();
  const ReadOutcome got =
      row.as_nobody && drop_privileges() ? read_outcome_as_nobody(input) : read_outcome(input);
  ASSERT_EQ(got.kind, outcome_name(row.outcome)) << row.name << ": " << got.message;
  if (row.outcome == Outcome::kAccepted) return;
  EXPECT_EQ(got.message.rfind(input, 0), 0u)
      << "the message must start with the path: " << got.message;
  for (const std::string& part : row.message) {
    EXPECT_THAT(got.message, ::testing::HasSubstr(part)) << row.name;
  }
}

TEST_P(BadInputTest, BaSolveExitsWithTheMatchingCodeNamesTheFileAndLeavesNoPartialOutput) {
#ifndef SE3BA_BA_SOLVE
  GTEST_SKIP() << "ba_solve is not built (SE3BA_BUILD_APPS=OFF)";
#else
  const BadInput& row = GetParam();
  skip_unless_permissions_can_bite(row);
  const std::string input = make_input();
  const fs::path out = dir_ / "out";
  ChildOptions options;
  if (row.as_nobody && drop_privileges()) options.uid = robustness::kNobody;
  options.timeout_s = 60;
  const ChildResult r = robustness::run_program(
      {SE3BA_BA_SOLVE, "--input=" + input, "--output=" + (out / "solved.txt").string(),
       "--report=" + (out / "report.json").string(), "--trace=" + (out / "trace.csv").string(),
       "--final_ply=" + (out / "final.ply").string(), "--progress=false", "--num_iterations=20"},
      options);
  ASSERT_FALSE(r.timed_out) << robustness::describe(r);
  ASSERT_EQ(r.signal, 0) << robustness::describe(r);
  if (row.outcome != Outcome::kAccepted) {
    EXPECT_EQ(r.exit_code, row.outcome == Outcome::kIoError ? kSolveIoError : kSolveBadInput)
        << robustness::describe(r);
    EXPECT_THAT(r.output, ::testing::HasSubstr(input));
    for (const std::string& part : row.message) {
      EXPECT_THAT(r.output, ::testing::HasSubstr(part)) << row.name;
    }
    EXPECT_TRUE(robustness::list_dir(out).empty())
        << "outputs after a rejected input: " << robustness::join(robustness::list_dir(out));
    return;
  }
  const std::vector<int> allowed =
      row.solve_exits.empty() ? std::vector<int>{kSolveOk} : row.solve_exits;
  EXPECT_THAT(allowed, ::testing::Contains(r.exit_code)) << robustness::describe(r);
  EXPECT_TRUE(robustness::no_temporaries(out));
  if (r.exit_code == kSolveOk) {
    EXPECT_TRUE(robustness::complete_bal_file((out / "solved.txt").string()));
  } else {
    EXPECT_FALSE(fs::exists(out / "solved.txt")) << "a solution after a failed solve";
    EXPECT_THAT(r.output, ::testing::HasSubstr("solver failed"));
  }
  for (const char* name : {"report.json", "trace.csv"}) {
    if (fs::exists(out / name)) {
      EXPECT_FALSE(robustness::has_non_finite_token(robustness::read_bytes((out / name).string())))
          << name << " holds NaN/Inf";
    }
  }
#endif
}

INSTANTIATE_TEST_SUITE_P(Table, BadInputTest, ::testing::ValuesIn(table()),
                         [](const ::testing::TestParamInfo<BadInput>& info) {
                           return info.param.name;
                         });

TEST(BadInputTable, HasAtLeastThirtyBrokenInputs) {
  int broken = 0;
  for (const BadInput& row : table()) broken += row.outcome != Outcome::kAccepted;
  EXPECT_GE(broken, 30);
}

class TruncationTest : public robustness::ScratchDirTest {};

// A file cut at any token boundary, in any section, is a FileFormatError.
TEST_F(TruncationTest, EveryProperTokenPrefixIsAFormatError) {
  const BalTokens b = base();
  const std::string p = path("prefix.txt");
  for (std::size_t n = 0; n < b.tokens.size(); ++n) {
    robustness::write_bytes(p, BalTokens(b).truncate(n).text());
    const ReadOutcome got = read_outcome(p);
    ASSERT_EQ(got.kind, "FileFormatError") << "first " << n << " tokens: " << got.message;
  }
}

// The byte offsets a truncation test cuts at: every byte near the start, the end and the section
// boundaries (`marks`), every `stride`-th byte elsewhere (so the test stays fast).
std::vector<std::size_t> cut_points(std::size_t size, const std::vector<std::size_t>& marks,
                                    std::size_t stride) {
  std::vector<std::size_t> cuts;
  for (std::size_t n = 0; n < size; ++n) {
    bool near = n < 64 || n + 64 >= size || n % stride == 0;
    for (const std::size_t m : marks) near = near || (n + 16 >= m && n <= m + 16);
    if (near) cuts.push_back(n);
  }
  return cuts;
}

// A file cut at any byte is a FileFormatError, except when the cut falls inside the very last
// value (the text cannot tell "-9.75" from "-9.7"): then it is the same scene up to that value.
TEST_F(TruncationTest, EveryBytePrefixIsAFormatErrorUnlessOnlyTheLastValueIsShortened) {
  const BalTokens b = base();
  const std::string text = b.text();
  const std::size_t last_char = text.find_last_not_of(" \n");
  const std::size_t last_token_begin = text.find_last_of(" \n", last_char) + 1;
  // Byte offsets of the first camera and the first point value.
  const std::size_t cameras_at = BalTokens(b).truncate(b.cam(0, 0)).text().size();
  const std::size_t points_at = BalTokens(b).truncate(b.pt(0, 0)).text().size();
  const std::string p = path("prefix.txt");
  for (const std::size_t n : cut_points(text.size(), {cameras_at, points_at}, 23)) {
    robustness::write_bytes(p, text.substr(0, n));
    const ReadOutcome got = read_outcome(p);
    if (n > last_token_begin) {
      ASSERT_TRUE(got.kind == "FileFormatError" || got.kind == "accepted")
          << "first " << n << " bytes: " << got.kind << " " << got.message;
    } else {
      ASSERT_EQ(got.kind, "FileFormatError") << "first " << n << " bytes: " << got.message;
    }
  }
}

// A bzip2 file cut at any byte is a FileFormatError (the stream ends with its CRC).
TEST_F(TruncationTest, EveryBz2PrefixIsAFormatError) {
  const std::string full = path("full.txt.bz2");
  write_file_atomically(
      full, [](std::ostream& out) { out << base().text(); }, Compression::kBzip2);
  const std::string z = robustness::read_bytes(full);
  ASSERT_GT(z.size(), 100u);
  const std::string p = path("prefix.txt.bz2");
  for (const std::size_t n : cut_points(z.size(), {}, 17)) {
    robustness::write_bytes(p, z.substr(0, n));
    const ReadOutcome got = read_outcome(p);
    ASSERT_EQ(got.kind, "FileFormatError")
        << "first " << n << " of " << z.size() << " compressed bytes: " << got.message;
  }
}

// Specific expectations about the accepted degenerate inputs of the table.
class DegenerateSceneTest : public robustness::ScratchDirTest {};

TEST_F(DegenerateSceneTest, CameraWithoutObservationsIsLeftWhereItWas) {
#ifndef SE3BA_BA_SOLVE
  GTEST_SKIP() << "ba_solve is not built";
#else
  BalScene s = base_scene();
  s.cameras.push_back(s.cameras[1]);
  s.cameras.back().t.x() += 1.0;
  write_bal(path("in.txt"), s);
  const ChildResult r =
      robustness::run_program({SE3BA_BA_SOLVE, "--input=" + path("in.txt"),
                               "--output=" + path("out.txt"), "--progress=false"});
  ASSERT_EQ(r.exit_code, kSolveOk) << robustness::describe(r);
  const BalScene solved = read_bal(path("out.txt"));
  ASSERT_EQ(solved.num_cameras(), 5);
  const BalCamera& a = s.cameras[4];
  const BalCamera& b = solved.cameras[4];
  EXPECT_LT((a.angle_axis - b.angle_axis).norm(), 1e-12);
  EXPECT_LT((a.t - b.t).norm(), 1e-12);
  EXPECT_EQ(a.f, b.f);
#endif
}

// docs/design.md, "Bad input": a point behind a camera gets a clear message. Real BAL files have
// some (the Ladybug problem has 31), so it cannot be an error; ba_solve should say how many.
TEST_F(DegenerateSceneTest, BaSolveSaysHowManyObservationsAreBehindTheirCamera) {
#ifndef SE3BA_BA_SOLVE
  GTEST_SKIP() << "ba_solve is not built";
#else
  write_bal(path("in.txt"), points_behind_cameras());
  const ChildResult r = robustness::run_program(
      {SE3BA_BA_SOLVE, "--input=" + path("in.txt"), "--progress=false", "--num_iterations=5"});
  EXPECT_THAT(r.output, ::testing::HasSubstr("behind")) << robustness::describe(r);
#endif
}

}  // namespace
}  // namespace se3ba
