// COLMAP model files: the camera-model table, the binary and text layouts (checked against
// bytes and text built here from COLMAP 3.8's documented layout), round trips, format detection,
// every class of bad input, and the real statue40 model against COLMAP's own tools when present.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "../fuzz/colmap_small_model.h"
#include "common/colmap_command.h"
#include "common/files.h"
#include "le_bytes.h"
#include "se3ba/io/colmap.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kStatue40 = std::string(SE3BA_SOURCE_DIR) + "/../shared/data/colmap/statue40";

// A fresh directory named after the running test; the test process removes it when it exits.
std::string fresh_dir(const std::string& suffix = "") {
  return testing::fresh_test_dir("se3ba_colmap_io_", suffix);
}

using testing::read_bytes;
using testing::write_bytes;

bool have_colmap() { return std::system("command -v colmap > /dev/null 2>&1") == 0; }
bool have_statue40() { return fs::exists(kStatue40 + "/images.bin"); }

// Runs a shell command, returning its exit status and (stdout + stderr).
int run(const std::string& command, std::string* output) {
  const std::string log = ::testing::TempDir() + "/se3ba_colmap_run_" + std::to_string(getpid());
  const int status = std::system((command + " > '" + log + "' 2>&1").c_str());
  *output = read_bytes(log);
  std::remove(log.c_str());
  return status;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// Bit-for-bit equality of two models, naming the first difference.
::testing::AssertionResult same_model(const ColmapModel& a, const ColmapModel& b) {
  auto fail = [](const std::string& what) { return ::testing::AssertionFailure() << what; };
  if (a.cameras.size() != b.cameras.size()) return fail("number of cameras differs");
  if (a.images.size() != b.images.size()) return fail("number of images differs");
  if (a.points3D.size() != b.points3D.size()) return fail("number of points3D differs");
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    const ColmapCamera &x = a.cameras[i], &y = b.cameras[i];
    bool same = x.camera_id == y.camera_id && x.model_id == y.model_id && x.width == y.width &&
                x.height == y.height && x.params.size() == y.params.size();
    for (std::size_t k = 0; same && k < x.params.size(); ++k) {
      same = same_bits(x.params[k], y.params[k]);
    }
    if (!same) return fail("camera record " + std::to_string(i) + " differs");
  }
  for (std::size_t i = 0; i < a.images.size(); ++i) {
    const ColmapImage &x = a.images[i], &y = b.images[i];
    bool same = x.image_id == y.image_id && x.camera_id == y.camera_id && x.name == y.name &&
                x.points2D.size() == y.points2D.size();
    for (int k = 0; same && k < 4; ++k) same = same_bits(x.qvec[k], y.qvec[k]);
    for (int k = 0; same && k < 3; ++k) same = same_bits(x.tvec[k], y.tvec[k]);
    for (std::size_t k = 0; same && k < x.points2D.size(); ++k) {
      same = same_bits(x.points2D[k].xy.x(), y.points2D[k].xy.x()) &&
             same_bits(x.points2D[k].xy.y(), y.points2D[k].xy.y()) &&
             x.points2D[k].point3D_id == y.points2D[k].point3D_id;
    }
    if (!same) return fail("image record " + std::to_string(i) + " differs");
  }
  for (std::size_t i = 0; i < a.points3D.size(); ++i) {
    const ColmapPoint3D &x = a.points3D[i], &y = b.points3D[i];
    bool same = x.point3D_id == y.point3D_id && x.rgb == y.rgb && same_bits(x.error, y.error) &&
                x.track.size() == y.track.size();
    for (int k = 0; same && k < 3; ++k) same = same_bits(x.xyz[k], y.xyz[k]);
    for (std::size_t k = 0; same && k < x.track.size(); ++k) {
      same = x.track[k].image_id == y.track[k].image_id &&
             x.track[k].point2D_idx == y.track[k].point2D_idx;
    }
    if (!same) return fail("point3D record " + std::to_string(i) + " differs");
  }
  return ::testing::AssertionSuccess();
}

// The shared small model (tests/fuzz/colmap_small_model.h), indexed.
ColmapModel small_model() {
  ColmapModel m = testing::colmap_small_model();
  m.build_index();
  return m;
}

// Little-endian bytes, built field by field from COLMAP's documented layout.
using testing::Bytes;

// The three .bin files of `m` without any validation (so broken models can be written).
std::array<std::string, 3> layout_bytes(const ColmapModel& m) {
  Bytes cams, ims, pts;
  cams.u64(m.cameras.size());
  for (const ColmapCamera& c : m.cameras) {
    cams.u32(c.camera_id).i32(c.model_id).u64(c.width).u64(c.height);
    for (double v : c.params) cams.f64(v);
  }
  ims.u64(m.images.size());
  for (const ColmapImage& im : m.images) {
    ims.u32(im.image_id);
    for (int k = 0; k < 4; ++k) ims.f64(im.qvec[k]);
    for (int k = 0; k < 3; ++k) ims.f64(im.tvec[k]);
    ims.u32(im.camera_id).str0(im.name).u64(im.points2D.size());
    for (const ColmapPoint2D& p : im.points2D) ims.f64(p.xy.x()).f64(p.xy.y()).u64(p.point3D_id);
  }
  pts.u64(m.points3D.size());
  for (const ColmapPoint3D& p : m.points3D) {
    pts.u64(p.point3D_id).f64(p.xyz.x()).f64(p.xyz.y()).f64(p.xyz.z());
    pts.u8(p.rgb[0]).u8(p.rgb[1]).u8(p.rgb[2]).f64(p.error).u64(p.track.size());
    for (const ColmapTrackElement& e : p.track) pts.u32(e.image_id).u32(e.point2D_idx);
  }
  return {cams.str(), ims.str(), pts.str()};
}

std::string g17(double v) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

// The three .txt files of `m` in COLMAP 3.8's layout, without validation; the model name is
// written as-is and unknown model ids as "UNKNOWN".
std::array<std::string, 3> layout_text(const ColmapModel& m) {
  std::string cams =
      "# Camera list with one line of data per camera:\n"
      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      "# Number of cameras: " +
      std::to_string(m.cameras.size()) + "\n";
  for (const ColmapCamera& c : m.cameras) {
    const ColmapCameraModelInfo* info = find_colmap_camera_model(c.model_id);
    cams += std::to_string(c.camera_id) + " " + (info ? info->name : "UNKNOWN") + " " +
            std::to_string(c.width) + " " + std::to_string(c.height);
    for (double v : c.params) cams += " " + g17(v);
    cams += "\n";
  }
  std::size_t obs = 0;
  for (const ColmapImage& im : m.images) {
    for (const ColmapPoint2D& p : im.points2D) obs += p.has_point3D() ? 1 : 0;
  }
  std::string ims =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      "# Number of images: " +
      std::to_string(m.images.size()) + ", mean observations per image: " +
      g17(m.images.empty() ? 0.0 : obs / static_cast<double>(m.images.size())) + "\n";
  for (const ColmapImage& im : m.images) {
    ims += std::to_string(im.image_id);
    for (int k = 0; k < 4; ++k) ims += " " + g17(im.qvec[k]);
    for (int k = 0; k < 3; ++k) ims += " " + g17(im.tvec[k]);
    ims += " " + std::to_string(im.camera_id) + " " + im.name + "\n";
    std::string line;
    for (const ColmapPoint2D& p : im.points2D) {
      line += (line.empty() ? "" : " ") + g17(p.xy.x()) + " " + g17(p.xy.y()) + " " +
              (p.has_point3D() ? std::to_string(p.point3D_id) : "-1");
    }
    ims += line + "\n";
  }
  std::string pts =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      "# Number of points: " +
      std::to_string(m.points3D.size()) + ", mean track length: " +
      g17(m.points3D.empty() ? 0.0 : obs / static_cast<double>(m.points3D.size())) + "\n";
  for (const ColmapPoint3D& p : m.points3D) {
    pts += std::to_string(p.point3D_id) + " " + g17(p.xyz.x()) + " " + g17(p.xyz.y()) + " " +
           g17(p.xyz.z()) + " " + std::to_string(p.rgb[0]) + " " + std::to_string(p.rgb[1]) + " " +
           std::to_string(p.rgb[2]) + " " + g17(p.error) + " ";
    std::string track;
    for (const ColmapTrackElement& e : p.track) {
      track += (track.empty() ? "" : " ") + std::to_string(e.image_id) + " " +
               std::to_string(e.point2D_idx);
    }
    pts += track + "\n";
  }
  return {cams, ims, pts};
}

void put_files(const std::string& dir, ColmapFormat f, const std::array<std::string, 3>& files) {
  const std::array<std::string, 3> names = colmap_file_names(f);
  for (int i = 0; i < 3; ++i) write_bytes(dir + "/" + names[i], files[i]);
}

std::array<std::string, 3> get_files(const std::string& dir, ColmapFormat f) {
  const std::array<std::string, 3> names = colmap_file_names(f);
  return {read_bytes(dir + "/" + names[0]), read_bytes(dir + "/" + names[1]),
          read_bytes(dir + "/" + names[2])};
}

// The FileFormatError message of reading `dir` as `f`, or "" if it read fine.
std::string read_error(const std::string& dir, ColmapFormat f) {
  try {
    read_colmap_model(dir, f);
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "";
}

// --- camera models, formats, the index ---------------------------------------------------------

TEST(ColmapCameraModels, TableMatchesColmap) {
  const std::vector<std::tuple<int, std::string, int>> expected = {
      {0, "SIMPLE_PINHOLE", 3},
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
  ASSERT_EQ(colmap_camera_models().size(), expected.size());
  for (const auto& [id, name, n] : expected) {
    const ColmapCameraModelInfo* by_id = find_colmap_camera_model(id);
    ASSERT_NE(by_id, nullptr) << id;
    EXPECT_EQ(by_id->id, id);
    EXPECT_EQ(by_id->name, name);
    EXPECT_EQ(by_id->num_params, n) << name;
    EXPECT_EQ(find_colmap_camera_model(name), by_id) << name;
  }
}

TEST(ColmapCameraModels, UnknownIdOrNameIsNull) {
  EXPECT_EQ(find_colmap_camera_model(-1), nullptr);
  EXPECT_EQ(find_colmap_camera_model(18), nullptr);
  EXPECT_EQ(find_colmap_camera_model("simple_radial"), nullptr);
  EXPECT_EQ(find_colmap_camera_model(""), nullptr);
}

TEST(ColmapFormat, NamesRoundTrip) {
  EXPECT_EQ(to_string(ColmapFormat::kBinary), "bin");
  EXPECT_EQ(to_string(ColmapFormat::kText), "txt");
  EXPECT_EQ(parse_colmap_format("bin"), ColmapFormat::kBinary);
  EXPECT_EQ(parse_colmap_format("txt"), ColmapFormat::kText);
  const std::array<std::string, 3> bin = {"cameras.bin", "images.bin", "points3D.bin"};
  const std::array<std::string, 3> txt = {"cameras.txt", "images.txt", "points3D.txt"};
  EXPECT_EQ(colmap_file_names(ColmapFormat::kBinary), bin);
  EXPECT_EQ(colmap_file_names(ColmapFormat::kText), txt);
}

TEST(ColmapFormat, ParseRejectsUnknownNamingValidValues) {
  try {
    parse_colmap_format("ply");
    FAIL() << "no exception";
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'ply'"));
    EXPECT_THAT(e.what(), HasSubstr("'bin'"));
    EXPECT_THAT(e.what(), HasSubstr("'txt'"));
  }
}

TEST(ColmapModelIndex, FindsRecordsById) {
  ColmapModel m = small_model();
  EXPECT_EQ(m.camera_index(1), 0);
  EXPECT_EQ(m.camera_index(7), 1);
  EXPECT_EQ(m.camera_index(2), -1);
  EXPECT_EQ(m.image_index(5), 0);
  EXPECT_EQ(m.image_index(2), 1);
  EXPECT_EQ(m.image_index(9), 2);
  EXPECT_EQ(m.image_index(1), -1);
  EXPECT_EQ(m.point3D_index(10), 0);
  EXPECT_EQ(m.point3D_index(3), 1);
  EXPECT_EQ(m.point3D_index(7), 2);
  EXPECT_EQ(m.point3D_index(kColmapInvalidPoint3DId), -1);
  // The index follows the vectors only when rebuilt.
  m.images[0].image_id = 42;
  EXPECT_EQ(m.image_index(42), -1);
  m.build_index();
  EXPECT_EQ(m.image_index(42), 0);
  EXPECT_EQ(m.image_index(5), -1);
}

TEST(ColmapModelIndex, CountsObservationsAndKeypoints) {
  const ColmapModel m = small_model();
  EXPECT_EQ(m.num_observations(), 4u);
  EXPECT_EQ(m.num_points2D(), 5u);
  EXPECT_FALSE(m.images[0].points2D[1].has_point3D());
  EXPECT_TRUE(m.images[0].points2D[0].has_point3D());
  EXPECT_EQ(ColmapModel().num_observations(), 0u);
}

// --- binary ------------------------------------------------------------------------------------

TEST(ColmapBinary, WriterMatchesColmapLayout) {
  const std::string dir = fresh_dir();
  const ColmapModel m = small_model();
  write_colmap_model(dir, m, ColmapFormat::kBinary);
  const std::array<std::string, 3> files = get_files(dir, ColmapFormat::kBinary);
  const std::array<std::string, 3> expected = layout_bytes(m);
  EXPECT_EQ(files[0], expected[0]);
  EXPECT_EQ(files[1], expected[1]);
  EXPECT_EQ(files[2], expected[2]);
  // Spot checks of the layout itself: camera 7's record starts after the count and camera 1
  // (8 + 4 + 4 + 8 + 8 + 4·8 bytes); the file ends with camera 7's cy.
  EXPECT_EQ(files[0].size(), 8u + 2 * (4 + 4 + 8 + 8 + 4 * 8));
  EXPECT_EQ(files[0].substr(64, 4), std::string("\x07\x00\x00\x00", 4));
  EXPECT_EQ(files[2].size(), 8u + 3 * (8 + 24 + 3 + 8 + 8) + 4 * 8);
}

TEST(ColmapBinary, ReadsWhatTheLayoutSays) {
  const std::string dir = fresh_dir();
  const ColmapModel m = small_model();
  put_files(dir, ColmapFormat::kBinary, layout_bytes(m));
  ColmapFormat format = ColmapFormat::kText;
  const ColmapModel back = read_colmap_model(dir, std::nullopt, &format);
  EXPECT_EQ(format, ColmapFormat::kBinary);
  EXPECT_TRUE(same_model(back, m));
  EXPECT_EQ(back.image_index(9), 2);  // read builds the index
  EXPECT_EQ(back.point3D_index(3), 1);
}

TEST(ColmapBinary, RoundTripIsByteIdentical) {
  const std::string dir = fresh_dir();
  const std::string out = fresh_dir("_out");
  ColmapModel m = small_model();
  m.images[0].qvec = Vec4(3, -4, 0.5, 1e-3);  // not unit: kept exactly as stored
  put_files(dir, ColmapFormat::kBinary, layout_bytes(m));
  write_colmap_model(out, read_colmap_model(dir, ColmapFormat::kBinary), ColmapFormat::kBinary);
  EXPECT_EQ(get_files(out, ColmapFormat::kBinary), get_files(dir, ColmapFormat::kBinary));
}

TEST(ColmapBinary, EmptyModelRoundTrips) {
  const std::string dir = fresh_dir();
  write_colmap_model(dir, ColmapModel(), ColmapFormat::kBinary);
  EXPECT_EQ(read_bytes(dir + "/cameras.bin"), std::string(8, '\0'));
  const ColmapModel back = read_colmap_model(dir);
  EXPECT_TRUE(same_model(back, ColmapModel()));
}

// --- text --------------------------------------------------------------------------------------

TEST(ColmapText, WriterMatchesColmapFormat) {
  const std::string dir = fresh_dir();
  write_colmap_model(dir, small_model(), ColmapFormat::kText);
  EXPECT_EQ(read_bytes(dir + "/cameras.txt"),
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "# Number of cameras: 2\n"
            "1 SIMPLE_RADIAL 640 480 500.25 320 240 -0.015625\n"
            "7 PINHOLE 1024 768 800.5 801.25 512.125 383.875\n");
  EXPECT_EQ(read_bytes(dir + "/images.txt"),
            "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: 3, mean observations per image: 1.3333333333333333\n"
            "5 0.90000000000000002 0.10000000000000001 -0.29999999999999999 "
            "0.20000000000000001 0.33333333333333331 -2 0.5 1 a.jpg\n"
            "10.5 20.25 10 11 12 -1 1e-300 -0 3\n"
            "2 1 0 0 0 0 0 0 7 dir/b.png\n"
            "100.125 200.5 10 300 400 3\n"
            "9 0.5 0.5 0.5 0.5 10000000000 -1e-10 3 1 c.jpg\n"
            "\n");
  // An empty track keeps COLMAP's trailing space after ERROR.
  EXPECT_EQ(read_bytes(dir + "/points3D.txt"),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 3, mean track length: 1.3333333333333333\n"
            "10 1 2 3 255 0 17 0.75 2 0 5 0\n"
            "3 -0.33333333333333331 0.10000000000000001 1e+20 1 2 3 -1 5 2 2 1\n"
            "7 0 0 0 0 0 0 0 \n");
}

TEST(ColmapText, EmptyModelHasColmapHeaders) {
  const std::string dir = fresh_dir();
  write_colmap_model(dir, ColmapModel(), ColmapFormat::kText);
  EXPECT_THAT(read_bytes(dir + "/images.txt"),
              HasSubstr("# Number of images: 0, mean observations per image: 0\n"));
  EXPECT_THAT(read_bytes(dir + "/points3D.txt"),
              HasSubstr("# Number of points: 0, mean track length: 0\n"));
  EXPECT_TRUE(same_model(read_colmap_model(dir, ColmapFormat::kText), ColmapModel()));
}

TEST(ColmapText, RoundTripIsIdentical) {
  const std::string dir = fresh_dir();
  const std::string out = fresh_dir("_out");
  const ColmapModel m = small_model();
  write_colmap_model(dir, m, ColmapFormat::kText);
  const ColmapModel back = read_colmap_model(dir, ColmapFormat::kText);
  EXPECT_TRUE(same_model(back, m));
  write_colmap_model(out, back, ColmapFormat::kText);
  EXPECT_EQ(get_files(out, ColmapFormat::kText), get_files(dir, ColmapFormat::kText));
}

TEST(ColmapText, ExtremeValuesRoundTripBitForBit) {
  const std::string dir = fresh_dir();
  ColmapModel m = small_model();
  const double tiny = std::numeric_limits<double>::denorm_min();
  const double big = std::numeric_limits<double>::max();
  m.cameras[1].params = {big, -big, tiny, -tiny};
  m.cameras[0].width = std::numeric_limits<std::uint64_t>::max();
  m.images[2].tvec = Vec3(-0.0, std::numeric_limits<double>::min(), 1e-310);
  m.points3D[2].xyz = Vec3(0.1 + 0.2, 1.0 / 3.0, -2.2250738585072009e-308);
  m.points3D[2].point3D_id = kColmapInvalidPoint3DId - 1;
  write_colmap_model(dir, m, ColmapFormat::kText);
  EXPECT_TRUE(same_model(read_colmap_model(dir, ColmapFormat::kText), m));
  EXPECT_THAT(read_bytes(dir + "/cameras.txt"),
              HasSubstr("1.7976931348623157e+308 -1.7976931348623157e+308 "
                        "4.9406564584124654e-324 -4.9406564584124654e-324\n"));
}

TEST(ColmapText, ReaderAcceptsCommentsBlankLinesTabsAndCrlf) {
  const std::string dir = fresh_dir();
  const ColmapModel m = small_model();
  std::array<std::string, 3> files = layout_text(m);
  for (std::string& f : files) {
    std::string crlf;
    for (char c : f) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    f = "\n  # another comment\n\n" + crlf;
  }
  files[0] += "\n\t\n";  // blank lines at the end
  // Tabs and runs of spaces separate fields too.
  const std::size_t at = files[2].find("10 1 2 3");
  files[2].replace(at, 8, "10\t1  2 \t3");
  put_files(dir, ColmapFormat::kText, files);
  EXPECT_TRUE(same_model(read_colmap_model(dir, ColmapFormat::kText), m));
}

TEST(ColmapText, WriterRejectsNamesWithWhitespace) {
  const std::string dir = fresh_dir();
  ColmapModel m = small_model();
  m.images[1].name = "my image.jpg";
  try {
    write_colmap_model(dir, m, ColmapFormat::kText);
    FAIL() << "no exception";
  } catch (const FileFormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("images.txt"));
    EXPECT_THAT(e.what(), HasSubstr("image 2"));
    EXPECT_THAT(e.what(), HasSubstr("whitespace"));
  }
  EXPECT_FALSE(fs::exists(dir + "/cameras.txt"));  // nothing is written
  // Binary holds such names.
  write_colmap_model(dir, m, ColmapFormat::kBinary);
  EXPECT_EQ(read_colmap_model(dir).images[1].name, "my image.jpg");
}

// --- directories, detection, writing -----------------------------------------------------------

TEST(ColmapDir, DetectsFormatsAndPrefersBinary) {
  const std::string dir = fresh_dir();
  EXPECT_TRUE(colmap_formats_in(dir).empty());
  EXPECT_FALSE(is_colmap_model_dir(dir));
  ColmapModel text_model = small_model();
  text_model.images[0].name = "from_text.jpg";
  write_colmap_model(dir, text_model, ColmapFormat::kText);
  EXPECT_EQ(colmap_formats_in(dir), std::vector<ColmapFormat>{ColmapFormat::kText});
  EXPECT_TRUE(is_colmap_model_dir(dir));
  ColmapFormat format = ColmapFormat::kBinary;
  EXPECT_EQ(read_colmap_model(dir, std::nullopt, &format).images[0].name, "from_text.jpg");
  EXPECT_EQ(format, ColmapFormat::kText);

  write_colmap_model(dir, small_model(), ColmapFormat::kBinary);
  EXPECT_EQ(colmap_formats_in(dir),
            (std::vector<ColmapFormat>{ColmapFormat::kBinary, ColmapFormat::kText}));
  EXPECT_EQ(read_colmap_model(dir, std::nullopt, &format).images[0].name, "a.jpg");
  EXPECT_EQ(format, ColmapFormat::kBinary);
  EXPECT_EQ(read_colmap_model(dir, ColmapFormat::kText, &format).images[0].name, "from_text.jpg");
  EXPECT_EQ(format, ColmapFormat::kText);

  // An incomplete binary model: the text one is read.
  fs::remove(dir + "/points3D.bin");
  EXPECT_EQ(colmap_formats_in(dir), std::vector<ColmapFormat>{ColmapFormat::kText});
  EXPECT_EQ(read_colmap_model(dir, std::nullopt, &format).images[0].name, "from_text.jpg");
  EXPECT_EQ(format, ColmapFormat::kText);
}

TEST(ColmapDir, MissingFilesThrowFileIoError) {
  const std::string dir = fresh_dir();
  EXPECT_THROW(read_colmap_model(dir + "/nonexistent"), FileIoError);
  try {
    read_colmap_model(dir);
    FAIL() << "no exception";
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir));
    EXPECT_THAT(e.what(), HasSubstr("cameras.bin"));
  }
  write_colmap_model(dir, small_model(), ColmapFormat::kBinary);
  fs::remove(dir + "/images.bin");
  try {
    read_colmap_model(dir, ColmapFormat::kBinary);
    FAIL() << "no exception";
  } catch (const FileIoError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir + "/images.bin"));
  }
  EXPECT_THROW(read_colmap_model(dir + "/cameras.bin"), FileIoError);  // not a directory
  fs::create_directory(dir + "/images.bin");
  EXPECT_THROW(read_colmap_model(dir, ColmapFormat::kBinary), FileIoError);
}

TEST(ColmapDir, WriteCreatesTheDirectory) {
  const std::string dir = fresh_dir() + "/a/b";
  write_colmap_model(dir, small_model(), ColmapFormat::kText);
  EXPECT_TRUE(same_model(read_colmap_model(dir), small_model()));
  const std::string file = fresh_dir("_file") + "/plain";
  write_bytes(file, "x");
  EXPECT_THROW(write_colmap_model(file, small_model(), ColmapFormat::kBinary), FileIoError);
}

TEST(ColmapDir, WriteRejectsAnInvalidModelAndWritesNothing) {
  const std::string dir = fresh_dir();
  write_colmap_model(dir, small_model(), ColmapFormat::kBinary);
  const std::array<std::string, 3> before = get_files(dir, ColmapFormat::kBinary);
  ColmapModel bad = small_model();
  bad.points3D[2].xyz.y() = std::nan("");
  for (ColmapFormat f : {ColmapFormat::kBinary, ColmapFormat::kText}) {
    try {
      write_colmap_model(dir, bad, f);
      FAIL() << "no exception";
    } catch (const FileFormatError& e) {
      EXPECT_THAT(e.what(), HasSubstr("points3D." + to_string(f)));
      EXPECT_THAT(e.what(), HasSubstr("point3D 7"));
      EXPECT_THAT(e.what(), HasSubstr("Y: expected a finite number"));
    }
  }
  EXPECT_EQ(get_files(dir, ColmapFormat::kBinary), before);
  EXPECT_FALSE(fs::exists(dir + "/cameras.txt"));
}

// --- bad binary files --------------------------------------------------------------------------

TEST(ColmapBinaryBadInput, TruncatedAtEveryByte) {
  const std::string dir = fresh_dir();
  const std::array<std::string, 3> good = layout_bytes(small_model());
  const std::array<std::string, 3> names = colmap_file_names(ColmapFormat::kBinary);
  for (int f = 0; f < 3; ++f) {
    put_files(dir, ColmapFormat::kBinary, good);
    for (std::size_t n = 0; n < good[f].size(); ++n) {
      write_bytes(dir + "/" + names[f], good[f].substr(0, n));
      const std::string error = read_error(dir, ColmapFormat::kBinary);
      ASSERT_THAT(error, HasSubstr(dir + "/" + names[f] + ": ")) << names[f] << " cut to " << n;
      // Either a field ends early or a count no longer fits in what is left.
      const bool named = error.find("unexpected end of file") != std::string::npos ||
                         error.find("a count the file can hold") != std::string::npos;
      ASSERT_TRUE(named) << error;
    }
  }
  // The message names record and field, e.g. the third image's name.
  std::array<std::string, 3> files = good;
  const std::size_t name_at = files[1].find("c.jpg");
  files[1] = files[1].substr(0, name_at + 3);
  put_files(dir, ColmapFormat::kBinary, files);
  const std::string error = read_error(dir, ColmapFormat::kBinary);
  EXPECT_THAT(error, HasSubstr("image 9 (record 3 of 3"));
  EXPECT_THAT(error, HasSubstr("name: unexpected end of file"));
}

TEST(ColmapBinaryBadInput, CountsLargerThanTheFileCanHold) {
  const std::string dir = fresh_dir();
  const ColmapModel m = small_model();
  const std::uint64_t huge = std::uint64_t{1} << 62;
  struct Case {
    int file;
    std::size_t offset;  // of the uint64 count to overwrite
    const char* field;
  };
  const std::array<std::string, 3> good = layout_bytes(m);
  // num_points2D of image 5: after id, qvec, tvec, camera_id and "a.jpg\0".
  const std::size_t points2D_at = 8 + 4 + 32 + 24 + 4 + 6;
  // track_length of point 10: after id, xyz, rgb, error.
  const std::size_t track_at = 8 + 8 + 24 + 3 + 8;
  const std::vector<Case> cases = {{0, 0, "number of cameras"},
                                   {1, 0, "number of images"},
                                   {2, 0, "number of points3D"},
                                   {1, points2D_at, "num_points2D"},
                                   {2, track_at, "track_length"}};
  for (const Case& c : cases) {
    for (const std::uint64_t count : {huge, ~std::uint64_t{0}, std::uint64_t{1000}}) {
      std::array<std::string, 3> files = good;
      const std::string bytes = Bytes().u64(count).str();
      files[c.file].replace(c.offset, 8, bytes);
      put_files(dir, ColmapFormat::kBinary, files);
      const std::string error = read_error(dir, ColmapFormat::kBinary);
      EXPECT_THAT(error, HasSubstr(c.field)) << error;
      EXPECT_THAT(error, HasSubstr("expected a count the file can hold: " + std::to_string(count)))
          << error;
    }
  }
}

TEST(ColmapBinaryBadInput, TrailingData) {
  const std::string dir = fresh_dir();
  const std::array<std::string, 3> names = colmap_file_names(ColmapFormat::kBinary);
  for (int f = 0; f < 3; ++f) {
    std::array<std::string, 3> files = layout_bytes(small_model());
    files[f] += "x";
    put_files(dir, ColmapFormat::kBinary, files);
    const std::string error = read_error(dir, ColmapFormat::kBinary);
    EXPECT_THAT(error, HasSubstr(names[f] + ": byte " + std::to_string(files[f].size() - 1)));
    EXPECT_THAT(error, HasSubstr("trailing data"));
  }
}

TEST(ColmapBinaryBadInput, EmptyFile) {
  const std::string dir = fresh_dir();
  for (int f = 0; f < 3; ++f) {
    std::array<std::string, 3> files = layout_bytes(small_model());
    files[f].clear();
    put_files(dir, ColmapFormat::kBinary, files);
    const std::string error = read_error(dir, ColmapFormat::kBinary);
    EXPECT_THAT(error, HasSubstr("header: number of"));
    EXPECT_THAT(error, HasSubstr("expected 8 bytes, got 0"));
  }
}

TEST(ColmapBinaryBadInput, UnknownCameraModelId) {
  const std::string dir = fresh_dir();
  std::array<std::string, 3> files = layout_bytes(small_model());
  files[0].replace(8 + 4, 4, Bytes().i32(18).str());
  put_files(dir, ColmapFormat::kBinary, files);
  const std::string error = read_error(dir, ColmapFormat::kBinary);
  EXPECT_THAT(error, HasSubstr("cameras.bin: camera 1 (record 1 of 2, byte 8): model_id"));
  EXPECT_THAT(error, HasSubstr("a COLMAP camera model id 0..17, got 18"));
}

TEST(ColmapBinary, CameraModelsAfterColmap38ReadAndRoundTrip) {
  ColmapModel m = small_model();
  m.cameras[0].model_id = find_colmap_camera_model("SIMPLE_DIVISION")->id;  // 12: f, cx, cy, k
  m.cameras[1].model_id = find_colmap_camera_model("EUCM")->id;             // 16: 6 params
  m.cameras[1].params = {800.5, 801.25, 512.125, 383.875, 0.5, 1.25};
  for (const ColmapFormat f : {ColmapFormat::kBinary, ColmapFormat::kText}) {
    const std::string dir = fresh_dir(to_string(f));
    write_colmap_model(dir, m, f);
    const ColmapModel back = read_colmap_model(dir, f);
    EXPECT_EQ(back.cameras[0].model_id, 12);
    EXPECT_EQ(back.cameras[1].model_id, 16);
    EXPECT_EQ(back.cameras[1].params, m.cameras[1].params);
  }
}

// EQUIRECTANGULAR has the fewest parameters (width, height): a cameras.bin of such cameras alone
// holds records of 40 bytes, which the count check must accept.
TEST(ColmapBinary, EquirectangularCamerasAloneReadAndRoundTripByteForByte) {
  ColmapModel m = small_model();
  for (ColmapCamera& camera : m.cameras) {
    camera.model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
    camera.params = {static_cast<double>(camera.width), static_cast<double>(camera.height)};
  }
  const std::string dir = fresh_dir();
  write_colmap_model(dir, m, ColmapFormat::kBinary);
  EXPECT_EQ(fs::file_size(dir + "/cameras.bin"), 8u + 2u * 40u);
  const ColmapModel back = read_colmap_model(dir, ColmapFormat::kBinary);
  ASSERT_EQ(back.cameras.size(), 2u);
  EXPECT_EQ(back.cameras[1].params, m.cameras[1].params);
  const std::string again = fresh_dir("again");
  write_colmap_model(again, back, ColmapFormat::kBinary);
  EXPECT_EQ(testing::read_bytes(again + "/cameras.bin"), testing::read_bytes(dir + "/cameras.bin"));
}

// --- invalid models, in both formats and in memory ---------------------------------------------

struct Broken {
  const char* what;
  std::function<void(ColmapModel*)> mutate;
  int file;                             // 0 cameras, 1 images, 2 points3D: where it is reported
  std::vector<std::string> substrings;  // in every format's message
};

std::vector<Broken> broken_models() {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  return {
      {"track names a missing image",
       [](ColmapModel* m) { m->points3D[0].track[1].image_id = 4; },
       2,
       {"point3D 10", "TRACK[1]", "image 4 does not exist"}},
      {"track keypoint index out of range",
       [](ColmapModel* m) { m->points3D[1].track[0].point2D_idx = 3; },
       2,
       {"point3D 3", "TRACK[0]", "POINT2D_IDX", "below the image's 3 keypoints"}},
      {"keypoint claims a missing point",
       [](ColmapModel* m) { m->images[1].points2D[0].point3D_id = 99; },
       1,
       {"image 2", "POINTS2D[0]", "point3D 99 does not exist"}},
      {"keypoint not listed by its point's track",
       [](ColmapModel* m) { m->images[0].points2D[1].point3D_id = 7; },
       1,
       {"image 5", "POINTS2D[1]", "point3D 7 does not list this keypoint"}},
      {"track element whose keypoint has no point",
       [](ColmapModel* m) { m->images[0].points2D[0].point3D_id = kColmapInvalidPoint3DId; },
       2,
       {"point3D 10", "TRACK[1]", "no 3D point", "expected point3D 10"}},
      {"track element whose keypoint refers to another point",
       [](ColmapModel* m) {
         m->points3D[1].track[1] = {5, 0};
       },
       2,
       {"point3D 3", "TRACK[1]", "refers to point3D 10"}},
      {"duplicate track element",
       [](ColmapModel* m) {
         m->points3D[0].track.push_back({2, 0});
       },
       2,
       {"point3D 10", "TRACK[2]", "listed twice"}},
      {"non-finite camera parameter",
       [](ColmapModel* m) { m->cameras[1].params[2] = inf; },
       0,
       {"camera 7", "PARAMS[2]", "finite"}},
      {"non-finite qvec",
       [](ColmapModel* m) { m->images[2].qvec[3] = nan; },
       1,
       {"image 9", "QZ", "finite"}},
      {"non-finite tvec",
       [](ColmapModel* m) { m->images[0].tvec[1] = -inf; },
       1,
       {"image 5", "TY", "finite"}},
      {"non-finite keypoint",
       [](ColmapModel* m) { m->images[1].points2D[1].xy.y() = nan; },
       1,
       {"image 2", "Y", "finite"}},
      {"non-finite xyz",
       [](ColmapModel* m) { m->points3D[1].xyz.x() = inf; },
       2,
       {"point3D 3", "X", "finite"}},
      {"non-finite error",
       [](ColmapModel* m) { m->points3D[2].error = nan; },
       2,
       {"point3D 7", "ERROR", "finite"}},
      {"zero quaternion",
       [](ColmapModel* m) { m->images[1].qvec.setZero(); },
       1,
       {"image 2", "zero quaternion"}},
      {"duplicate camera id",
       [](ColmapModel* m) { m->cameras[1].camera_id = 1; },
       0,
       {"camera 1 (record 2 of 2", "duplicate id", "record 1"}},
      {"duplicate image id",
       [](ColmapModel* m) { m->images[2].image_id = 5; },
       1,
       {"image 5 (record 3 of 3", "duplicate id"}},
      {"duplicate point id",
       [](ColmapModel* m) { m->points3D[2].point3D_id = 10; },
       2,
       {"point3D 10 (record 3 of 3", "duplicate id"}},
      {"image refers to a missing camera",
       [](ColmapModel* m) { m->images[1].camera_id = 3; },
       1,
       {"image 2", "CAMERA_ID", "camera 3 does not exist"}},
      {"empty name",
       [](ColmapModel* m) { m->images[2].name.clear(); },
       1,
       {"image 9", "NAME", "non-empty"}},
  };
}

TEST(ColmapBadModel, EveryFormatAndValidateReportTheRecord) {
  const std::string dir = fresh_dir();
  for (const Broken& b : broken_models()) {
    ColmapModel m = small_model();
    b.mutate(&m);
    SCOPED_TRACE(b.what);
    try {
      validate_colmap_model(m, "in-memory");
      ADD_FAILURE() << "validate_colmap_model accepted it";
    } catch (const FileFormatError& e) {
      EXPECT_THAT(e.what(), ::testing::StartsWith("in-memory: "));
      for (const std::string& s : b.substrings) EXPECT_THAT(e.what(), HasSubstr(s));
    }
    for (ColmapFormat f : {ColmapFormat::kBinary, ColmapFormat::kText}) {
      fs::remove_all(dir);
      fs::create_directories(dir);
      put_files(dir, f, f == ColmapFormat::kBinary ? layout_bytes(m) : layout_text(m));
      const std::string error = read_error(dir, f);
      const std::string file = dir + "/" + colmap_file_names(f)[static_cast<std::size_t>(b.file)];
      EXPECT_THAT(error, ::testing::StartsWith(file + ":")) << to_string(f);
      for (const std::string& s : b.substrings) EXPECT_THAT(error, HasSubstr(s)) << to_string(f);
      // Cross-record errors say where the record is.
      EXPECT_THAT(error, ::testing::ContainsRegex(
                             f == ColmapFormat::kBinary ? "byte [0-9]+" : "line [0-9]+|:[0-9]+:"))
          << to_string(f);
    }
  }
}

TEST(ColmapBadModel, WrongParameterCountAndReservedPointId) {
  ColmapModel m = small_model();
  m.cameras[0].params.push_back(0.0);
  try {
    validate_colmap_model(m, "model");
    FAIL() << "no exception";
  } catch (const FileFormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera 1"));
    EXPECT_THAT(e.what(), HasSubstr("SIMPLE_RADIAL has 4 parameters, got 5"));
  }
  const std::string dir = fresh_dir();
  put_files(dir, ColmapFormat::kText, layout_text(m));
  EXPECT_THAT(read_error(dir, ColmapFormat::kText),
              HasSubstr("cameras.txt:4: camera 1: PARAMS: model SIMPLE_RADIAL has 4 parameters, "
                        "got 5"));
  m = small_model();
  m.cameras[0].model_id = 18;
  EXPECT_THROW(validate_colmap_model(m, "model"), FileFormatError);
  m = small_model();
  m.points3D[2].point3D_id = kColmapInvalidPoint3DId;
  EXPECT_THROW(validate_colmap_model(m, "model"), FileFormatError);
  put_files(dir, ColmapFormat::kBinary, layout_bytes(m));
  EXPECT_THAT(read_error(dir, ColmapFormat::kBinary), HasSubstr("POINT3D_ID: 2^64-1"));
  m = small_model();
  m.images[0].name = std::string("a\0b", 3);
  EXPECT_THROW(validate_colmap_model(m, "model"), FileFormatError);
  validate_colmap_model(small_model(), "model");  // the valid one passes
}

// --- bad text files ----------------------------------------------------------------------------

// Reads the small model's text with `edit` applied to file `f`; returns the error.
std::string text_error(const std::string& dir, int f,
                       const std::function<void(std::string*)>& edit) {
  std::array<std::string, 3> files = layout_text(small_model());
  edit(&files[static_cast<std::size_t>(f)]);
  put_files(dir, ColmapFormat::kText, files);
  return read_error(dir, ColmapFormat::kText);
}

void replace_once(std::string* s, const std::string& from, const std::string& to) {
  const std::size_t at = s->find(from);
  ASSERT_NE(at, std::string::npos) << from;
  s->replace(at, from.size(), to);
}

TEST(ColmapTextBadInput, SyntaxErrorsNameFileLineRecordAndField) {
  const std::string dir = fresh_dir();
  struct Case {
    int file;
    std::string from, to;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {0,
       "SIMPLE_RADIAL",
       "SIMPLE_RADIALX",
       {"cameras.txt:4: camera 1: MODEL: expected a COLMAP camera model", "'SIMPLE_RADIALX'"}},
      {0, "-0.015625", "-0.015625 7", {"cameras.txt:4:", "has 4 parameters, got 5"}},
      {0, " -0.015625", "", {"cameras.txt:4:", "has 4 parameters, got 3"}},
      {0, "800.5", "8OO.5", {"cameras.txt:5: camera 7: PARAMS[0]: expected a number, got '8OO.5'"}},
      {0, "640", "-640", {"cameras.txt:4: camera 1: WIDTH: expected a non-negative integer"}},
      {0, "7 PINHOLE", "4294967296 PINHOLE", {"cameras.txt:5: CAMERA_ID: expected an integer in"}},
      {0, "-0.015625", "1e999", {"PARAMS[3]: expected a number within double range"}},
      {0, "-0.015625", "nan", {"PARAMS[3]: expected a finite number"}},
      {0,
       "-0.015625\n",
       "-0.015625\ngarbage\n",
       {"cameras.txt:5: CAMERA_ID: expected", "'garbage'"}},
      {1,
       "0.5 1 a.jpg",
       "0.5 1 a.jpg extra",
       {"images.txt:5: image 5: expected 10 fields", "names cannot contain spaces", "'extra'"}},
      {1, " 1 a.jpg", " 1", {"images.txt:5: image 5: NAME: missing"}},
      {1, "0.90000000000000002", "inf", {"images.txt:5: image 5: QW: expected a finite number"}},
      {1,
       "10.5 20.25 10 ",
       "10.5 20.25 ",
       {"images.txt:6: image 5 POINTS2D: expected triples", "8 fields"}},
      {1, "20.25 10", "20.25 x", {"images.txt:6: image 5 POINTS2D: POINT3D_ID[0]: expected"}},
      {1, "20.25 10", "20.25 -2", {"POINT3D_ID[0]: expected a non-negative integer, got '-2'"}},
      {1, "20.25 10", "20.25 18446744073709551615", {"POINT3D_ID[0]: expected -1 or a point id"}},
      {2, "255 0 17", "256 0 17", {"points3D.txt:4: point3D 10: R: expected a colour value"}},
      {2, "2 0 5 0", "2 0 5", {"points3D.txt:4: point3D 10: TRACK: expected pairs", "odd"}},
      {2, "3 -0.333", "-1 -0.333", {"points3D.txt:5: POINT3D_ID: expected a non-negative"}},
      {2, "0.75 2 0", "0.75 2 x", {"TRACK[0] POINT2D_IDX: expected"}},
      {2, "1 2 3 -1 5 2 2 1", "1 2 3", {"points3D.txt:5: point3D 3: ERROR: expected field 8"}},
  };
  for (const Case& c : cases) {
    const std::string error =
        text_error(dir, c.file, [&](std::string* s) { replace_once(s, c.from, c.to); });
    for (const std::string& e : c.expected) EXPECT_THAT(error, HasSubstr(e)) << c.to;
  }
}

TEST(ColmapTextBadInput, MissingPoints2DLine) {
  const std::string dir = fresh_dir();
  const std::string error = text_error(dir, 1, [](std::string* s) {
    s->erase(s->rfind("\n\n") + 1);  // drop image 9's (empty) POINTS2D line
  });
  EXPECT_THAT(error, HasSubstr("images.txt:9: image 9: unexpected end of file: expected its "
                               "POINTS2D line"));
}

TEST(ColmapTextBadInput, EmptyOrMissingFile) {
  const std::string dir = fresh_dir();
  for (int f = 0; f < 3; ++f) {
    const std::string error = text_error(dir, f, [](std::string* s) { s->clear(); });
    EXPECT_THAT(error, HasSubstr(colmap_file_names(ColmapFormat::kText)[f] + ":1: empty file"));
  }
  // Comments only: a valid empty file (COLMAP writes headers for an empty model).
  std::array<std::string, 3> files = layout_text(ColmapModel());
  put_files(dir, ColmapFormat::kText, files);
  EXPECT_EQ(read_error(dir, ColmapFormat::kText), "");
  fs::remove(dir + "/points3D.txt");
  EXPECT_THROW(read_colmap_model(dir, ColmapFormat::kText), FileIoError);
}

// --- the real statue40 model and COLMAP's own tools -------------------------------------------

TEST(ColmapStatue40, ReadsTheCountsColmapReports) {
  if (!have_statue40()) GTEST_SKIP() << kStatue40 << " is absent";
  ColmapFormat format = ColmapFormat::kText;
  const ColmapModel m = read_colmap_model(kStatue40, std::nullopt, &format);
  EXPECT_EQ(format, ColmapFormat::kBinary);
  ASSERT_EQ(m.cameras.size(), 1u);
  EXPECT_STREQ(find_colmap_camera_model(m.cameras[0].model_id)->name, "SIMPLE_RADIAL");
  EXPECT_EQ(m.cameras[0].width, 800u);
  EXPECT_EQ(m.cameras[0].height, 1200u);
  EXPECT_EQ(m.cameras[0].params[1], 400.0);
  EXPECT_EQ(m.cameras[0].params[2], 600.0);
  EXPECT_EQ(m.images.size(), 40u);
  EXPECT_EQ(m.points3D.size(), 9066u);
  EXPECT_EQ(m.num_observations(), 37739u);
  EXPECT_EQ(m.num_points2D(), 111735u);
  std::size_t track_elements = 0;
  for (const ColmapPoint3D& p : m.points3D) track_elements += p.track.size();
  EXPECT_EQ(track_elements, 37739u);
}

TEST(ColmapStatue40, BinaryRoundTripIsByteIdentical) {
  if (!have_statue40()) GTEST_SKIP() << kStatue40 << " is absent";
  const std::string out = fresh_dir();
  write_colmap_model(out, read_colmap_model(kStatue40), ColmapFormat::kBinary);
  EXPECT_TRUE(get_files(out, ColmapFormat::kBinary) == get_files(kStatue40, ColmapFormat::kBinary));
}

TEST(ColmapStatue40, TextRoundTripKeepsEveryValue) {
  if (!have_statue40()) GTEST_SKIP() << kStatue40 << " is absent";
  const ColmapModel m = read_colmap_model(kStatue40);
  const std::string txt = fresh_dir();
  write_colmap_model(txt, m, ColmapFormat::kText);
  const ColmapModel back = read_colmap_model(txt, ColmapFormat::kText);
  EXPECT_TRUE(same_model(back, m));
  const std::string bin = fresh_dir("_bin");
  write_colmap_model(bin, back, ColmapFormat::kBinary);
  EXPECT_TRUE(get_files(bin, ColmapFormat::kBinary) == get_files(kStatue40, ColmapFormat::kBinary));
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// COLMAP renormalizes qvec when it reads a model and again when it writes one.
Vec4 colmap_normalized(const Vec4& q) {
  const Vec4 once = q / q.norm();
  return once / once.norm();
}

TEST(ColmapStatue40, TextMatchesColmapModelConverter) {
  if (!have_statue40()) GTEST_SKIP() << kStatue40 << " is absent";
  if (!have_colmap()) GTEST_SKIP() << "colmap is not installed";
  const std::string colmap_txt = fresh_dir("_colmap");
  std::string log;
  ASSERT_EQ(run(testing::colmap_shell_command(fresh_dir("_colmap_log")) +
                    " model_converter --input_path '" + kStatue40 + "' --output_path '" +
                    colmap_txt + "' --output_type TXT",
                &log),
            0)
      << log;
  const std::array<std::string, 3> colmap_files = get_files(colmap_txt, ColmapFormat::kText);

  // (1) COLMAP's text, read and written again here: byte-identical.
  const ColmapModel from_colmap = read_colmap_model(colmap_txt, ColmapFormat::kText);
  const std::string again = fresh_dir("_again");
  write_colmap_model(again, from_colmap, ColmapFormat::kText);
  const std::array<std::string, 3> again_files = get_files(again, ColmapFormat::kText);
  for (int f = 0; f < 3; ++f) EXPECT_TRUE(again_files[f] == colmap_files[f]) << "file " << f;

  // (2) Our text of the binary model: COLMAP's record order comes from its hash maps, and it
  // renormalizes qvec (last-bit changes). With COLMAP's qvec taken over (after checking it is
  // the normalized one), the same header and the same lines.
  ColmapModel ours = read_colmap_model(kStatue40);
  for (ColmapImage& im : ours.images) {
    const int k = from_colmap.image_index(im.image_id);
    ASSERT_GE(k, 0) << im.image_id;
    const Vec4& q = from_colmap.images[static_cast<std::size_t>(k)].qvec;
    ASSERT_LT((q - colmap_normalized(im.qvec)).norm(), 1e-15) << im.image_id;
    im.qvec = q;
  }
  const std::string txt = fresh_dir("_ours");
  write_colmap_model(txt, ours, ColmapFormat::kText);
  const std::array<std::string, 3> our_files = get_files(txt, ColmapFormat::kText);
  for (int f = 0; f < 3; ++f) {
    std::vector<std::string> a = lines_of(our_files[f]), b = lines_of(colmap_files[f]);
    ASSERT_EQ(a.size(), b.size()) << "file " << f;
    const std::size_t header = f == 1 ? 4 : 3;
    for (std::size_t i = 0; i < header; ++i) EXPECT_EQ(a[i], b[i]);
    if (f == 1) {  // compare image records as (image line, points line) pairs
      std::vector<std::string> pa, pb;
      for (std::size_t i = header; i + 1 < a.size(); i += 2) {
        pa.push_back(a[i] + "\n" + a[i + 1]);
        pb.push_back(b[i] + "\n" + b[i + 1]);
      }
      std::sort(pa.begin(), pa.end());
      std::sort(pb.begin(), pb.end());
      EXPECT_TRUE(pa == pb);
    } else {
      std::sort(a.begin() + header, a.end());
      std::sort(b.begin() + header, b.end());
      EXPECT_TRUE(a == b) << "file " << f;
    }
  }
}

// Parses "Name: value" lines of colmap model_analyzer's output.
long analyzer_count(const std::string& output, const std::string& name) {
  const std::size_t at = output.find("\n" + name + ": ");
  if (at == std::string::npos) return -1;
  return std::stol(output.substr(at + name.size() + 3));
}

TEST(ColmapAnalyzer, ReadsWhatWeWriteWithTheSameCounts) {
  if (!have_colmap()) GTEST_SKIP() << "colmap is not installed";
  std::vector<ColmapModel> models = {small_model()};
  if (have_statue40()) models.push_back(read_colmap_model(kStatue40));
  const std::string log_dir = fresh_dir("_colmap_log");
  for (const ColmapModel& m : models) {
    for (ColmapFormat f : {ColmapFormat::kBinary, ColmapFormat::kText}) {
      const std::string dir = fresh_dir("_" + std::to_string(m.images.size()) + to_string(f));
      write_colmap_model(dir, m, f);
      std::string out;
      ASSERT_EQ(run(testing::colmap_shell_command(log_dir) + " model_analyzer --path '" + dir + "'",
                    &out),
                0)
          << out;
      out = "\n" + out;
      // glog prefixes lines; look for the bare "Name: N" lines COLMAP prints.
      EXPECT_EQ(analyzer_count(out, "Cameras"), static_cast<long>(m.cameras.size())) << out;
      EXPECT_EQ(analyzer_count(out, "Images"), static_cast<long>(m.images.size())) << out;
      EXPECT_EQ(analyzer_count(out, "Points"), static_cast<long>(m.points3D.size())) << out;
      EXPECT_EQ(analyzer_count(out, "Observations"), static_cast<long>(m.num_observations()))
          << out;
    }
  }
}

}  // namespace
}  // namespace se3ba
