// COLMAP 3.12's rigs and frames files: the binary and text layouts (checked against bytes and
// text built here from COLMAP's reader and writer), round trips, add_one_rig_per_camera, and
// every class of bad input naming file, record and field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "../fuzz/colmap_small_model.h"
#include "common/files.h"
#include "le_bytes.h"
#include "se3ba/io/colmap.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A fresh directory named after the running test; the test process removes it when it exits.
std::string fresh_dir(const std::string& name) {
  return testing::fresh_test_dir("se3ba_colmap_rigs_", "_" + name);
}

using testing::read_bytes;
using testing::write_bytes;

using testing::Bytes;

// A pose as COLMAP lays it out: qvec f64×4, tvec f64×3.
Bytes& pose(Bytes& b, const ColmapRigidPose& p) {
  for (int k = 0; k < 4; ++k) b.f64(p.qvec[k]);
  for (int k = 0; k < 3; ++k) b.f64(p.tvec[k]);
  return b;
}

using testing::kp;

// Two cameras (ids 3, 8), three images (ids 4, 6, 9; 9 of camera 8), one point seen by all.
ColmapModel legacy_model() {
  ColmapModel m;
  m.cameras.push_back({3, 2, 640, 480, {500.25, 320, 240, -0.015625}});
  m.cameras.push_back({8, 0, 800, 600, {700.5, 400, 300}});
  const Vec4 q[3] = {Vec4(0.9, 0.1, -0.3, 0.2), Vec4(1, 0, 0, 0), Vec4(0.5, 0.5, 0.5, 0.5)};
  const std::uint32_t ids[3] = {4, 6, 9};
  for (int i = 0; i < 3; ++i) {
    ColmapImage im;
    im.image_id = ids[i];
    im.qvec = q[i];
    im.tvec = Vec3(1.0 / 3.0 + i, -2, 0.5);
    im.camera_id = i == 2 ? 8 : 3;
    im.name = "im" + std::to_string(i) + ".jpg";
    im.points2D = {kp(10.5 + i, 20.25, 1)};
    m.images.push_back(im);
  }
  ColmapPoint3D p;
  p.point3D_id = 1;
  p.xyz = Vec3(1, 2, 3);
  p.error = 0.5;
  p.track = {{4, 0}, {6, 0}, {9, 0}};
  m.points3D = {p};
  m.build_index();
  return m;
}

ColmapModel model_with_rigs() {
  ColmapModel m = legacy_model();
  add_one_rig_per_camera(&m);
  return m;
}

// A stereo rig: camera 3 the reference, camera 8 at a known pose; images 4 and 9 in frame 1, image
// 6 alone in frame 2. (Not COLMAP-consistent poses: the io layer does not compose them.)
ColmapModel stereo_model() {
  ColmapModel m = legacy_model();
  m.has_rigs = true;
  ColmapRig rig;
  rig.rig_id = 1;
  rig.sensors.push_back({{kColmapSensorCamera, 3}, std::nullopt});
  rig.sensors.push_back(
      {{kColmapSensorCamera, 8}, ColmapRigidPose{Vec4(0.5, -0.5, 0.5, 0.5), Vec3(0.1, 1e-17, -3)}});
  rig.sensors.push_back({{kColmapSensorImu, 2}, std::nullopt});
  m.rigs = {rig};
  ColmapFrame f1;
  f1.frame_id = 1;
  f1.rig_id = 1;
  f1.rig_from_world = {m.images[0].qvec, m.images[0].tvec};
  f1.data = {
      {{kColmapSensorCamera, 3}, 4}, {{kColmapSensorCamera, 8}, 9}, {{kColmapSensorImu, 2}, 77}};
  ColmapFrame f2;
  f2.frame_id = 2;
  f2.rig_id = 1;
  f2.rig_from_world = {m.images[1].qvec, m.images[1].tvec};
  f2.data = {{{kColmapSensorCamera, 3}, 6}};
  m.frames = {f1, f2};
  return m;
}

void expect_same_rigs(const ColmapModel& a, const ColmapModel& b) {
  ASSERT_EQ(a.has_rigs, b.has_rigs);
  ASSERT_EQ(a.rigs.size(), b.rigs.size());
  for (std::size_t i = 0; i < a.rigs.size(); ++i) {
    EXPECT_EQ(a.rigs[i].rig_id, b.rigs[i].rig_id);
    ASSERT_EQ(a.rigs[i].sensors.size(), b.rigs[i].sensors.size());
    for (std::size_t k = 0; k < a.rigs[i].sensors.size(); ++k) {
      const ColmapRigSensor &x = a.rigs[i].sensors[k], &y = b.rigs[i].sensors[k];
      EXPECT_EQ(x.sensor.type, y.sensor.type);
      EXPECT_EQ(x.sensor.id, y.sensor.id);
      ASSERT_EQ(x.sensor_from_rig.has_value(), y.sensor_from_rig.has_value());
      if (x.sensor_from_rig) {
        EXPECT_EQ(x.sensor_from_rig->qvec, y.sensor_from_rig->qvec);
        EXPECT_EQ(x.sensor_from_rig->tvec, y.sensor_from_rig->tvec);
      }
    }
  }
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    const ColmapFrame &x = a.frames[i], &y = b.frames[i];
    EXPECT_EQ(x.frame_id, y.frame_id);
    EXPECT_EQ(x.rig_id, y.rig_id);
    EXPECT_EQ(x.rig_from_world.qvec, y.rig_from_world.qvec);  // bit for bit
    EXPECT_EQ(x.rig_from_world.tvec, y.rig_from_world.tvec);
    ASSERT_EQ(x.data.size(), y.data.size());
    for (std::size_t k = 0; k < x.data.size(); ++k) {
      EXPECT_EQ(x.data[k].sensor.type, y.data[k].sensor.type);
      EXPECT_EQ(x.data[k].sensor.id, y.data[k].sensor.id);
      EXPECT_EQ(x.data[k].data_id, y.data[k].data_id);
    }
  }
}

TEST(ColmapRigs, AddOneRigPerCameraIsColmapsLegacyLayout) {
  const ColmapModel m = model_with_rigs();
  ASSERT_TRUE(m.has_rigs);
  ASSERT_EQ(m.rigs.size(), 2u);
  EXPECT_EQ(m.rigs[1].rig_id, 8u);
  ASSERT_EQ(m.rigs[1].sensors.size(), 1u);
  EXPECT_EQ(m.rigs[1].sensors[0].sensor.type, kColmapSensorCamera);
  EXPECT_EQ(m.rigs[1].sensors[0].sensor.id, 8u);
  EXPECT_FALSE(m.rigs[1].sensors[0].sensor_from_rig.has_value());
  ASSERT_EQ(m.frames.size(), 3u);
  EXPECT_EQ(m.frames[2].frame_id, 9u);
  EXPECT_EQ(m.frames[2].rig_id, 8u);
  EXPECT_EQ(m.frames[2].rig_from_world.qvec, m.images[2].qvec);
  EXPECT_EQ(m.frames[2].rig_from_world.tvec, m.images[2].tvec);
  ASSERT_EQ(m.frames[2].data.size(), 1u);
  EXPECT_EQ(m.frames[2].data[0].data_id, 9u);
  EXPECT_EQ(m.frames[2].data[0].sensor.id, 8u);
  EXPECT_NO_THROW(validate_colmap_model(m, "m"));
  ColmapModel again = m;
  EXPECT_THROW(add_one_rig_per_camera(&again), InvalidValueError);
}

TEST(ColmapRigs, FileNames) {
  EXPECT_EQ(colmap_rig_file_names(ColmapFormat::kBinary)[0], "rigs.bin");
  EXPECT_EQ(colmap_rig_file_names(ColmapFormat::kText)[1], "frames.txt");
  EXPECT_EQ(colmap_model_file_names(ColmapFormat::kBinary, false).size(), 3u);
  const std::vector<std::string> five = colmap_model_file_names(ColmapFormat::kText, true);
  ASSERT_EQ(five.size(), 5u);
  EXPECT_EQ(five[3], "rigs.txt");
  EXPECT_EQ(five[4], "frames.txt");
}

TEST(ColmapRigs, BinaryWriterMatchesColmapLayout) {
  const ColmapModel m = stereo_model();
  const std::string dir = fresh_dir("out");
  write_colmap_model(dir, m, ColmapFormat::kBinary);
  Bytes rigs;
  rigs.u64(1).u32(1).u32(3);
  rigs.i32(0).u32(3);  // reference sensor: no has_pose
  pose(rigs.i32(0).u32(8).u8(1), *m.rigs[0].sensors[1].sensor_from_rig);
  rigs.i32(1).u32(2).u8(0);
  EXPECT_EQ(read_bytes(dir + "/rigs.bin"), rigs.str());
  Bytes frames;
  frames.u64(2);
  pose(frames.u32(1).u32(1), m.frames[0].rig_from_world).u32(3);
  frames.i32(0).u32(3).u64(4).i32(0).u32(8).u64(9).i32(1).u32(2).u64(77);
  pose(frames.u32(2).u32(1), m.frames[1].rig_from_world).u32(1).i32(0).u32(3).u64(6);
  EXPECT_EQ(read_bytes(dir + "/frames.bin"), frames.str());
}

TEST(ColmapRigs, TextWriterMatchesColmapFormat) {
  const std::string dir = fresh_dir("out");
  write_colmap_model(dir, stereo_model(), ColmapFormat::kText);
  EXPECT_EQ(
      read_bytes(dir + "/rigs.txt"),
      "# Rig calib list with one line of data per calib:\n"
      "#   RIG_ID, NUM_SENSORS, REF_SENSOR_TYPE, REF_SENSOR_ID, SENSORS[] as (SENSOR_TYPE, "
      "SENSOR_ID, HAS_POSE, [QW, QX, QY, QZ, TX, TY, TZ])\n"
      "# Number of rigs: 1\n"
      "1 3 CAMERA 3 CAMERA 8 1 0.5 -0.5 0.5 0.5 0.10000000000000001 1.0000000000000001e-17 -3 "
      "IMU 2 0\n");
  EXPECT_EQ(read_bytes(dir + "/frames.txt"),
            "# Frame list with one line of data per frame:\n"
            "#   FRAME_ID, RIG_ID, RIG_FROM_WORLD[QW, QX, QY, QZ, TX, TY, TZ], NUM_DATA_IDS, "
            "DATA_IDS[] as (SENSOR_TYPE, SENSOR_ID, DATA_ID)\n"
            "# Number of frames: 2\n"
            "1 1 0.90000000000000002 0.10000000000000001 -0.29999999999999999 0.20000000000000001 "
            "0.33333333333333331 -2 0.5 3 CAMERA 3 4 CAMERA 8 9 IMU 2 77\n"
            "2 1 1 0 0 0 1.3333333333333333 -2 0.5 1 CAMERA 3 6\n");
}

TEST(ColmapRigs, RoundTripsInBothFormatsAndBinaryIsByteIdentical) {
  for (const ColmapModel& m : {model_with_rigs(), stereo_model()}) {
    for (const ColmapFormat f : {ColmapFormat::kBinary, ColmapFormat::kText}) {
      const std::string a = fresh_dir("a" + to_string(f));
      write_colmap_model(a, m, f);
      ColmapFormat read_as = ColmapFormat::kBinary;
      const ColmapModel back = read_colmap_model(a, std::nullopt, &read_as);
      EXPECT_EQ(read_as, f);
      expect_same_rigs(m, back);
      const std::string b = fresh_dir("b" + to_string(f));
      write_colmap_model(b, back, f);
      for (const std::string& name : colmap_model_file_names(f, m.has_rigs)) {
        EXPECT_EQ(read_bytes(a + "/" + name), read_bytes(b + "/" + name)) << name;
      }
    }
  }
}

TEST(ColmapRigs, LegacyModelsHaveNoRigsAndWriteNone) {
  const std::string dir = fresh_dir("legacy");
  write_colmap_model(dir, legacy_model(), ColmapFormat::kBinary);
  EXPECT_FALSE(fs::exists(dir + "/rigs.bin"));
  EXPECT_FALSE(fs::exists(dir + "/frames.bin"));
  const ColmapModel back = read_colmap_model(dir);
  EXPECT_FALSE(back.has_rigs);
  EXPECT_TRUE(back.rigs.empty());
}

// The message of reading `dir`, empty if it reads.
std::string read_error(const std::string& dir) {
  try {
    read_colmap_model(dir);
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(ColmapRigsBadInput, OneFileWithoutTheOther) {
  const std::string dir = fresh_dir("half");
  write_colmap_model(dir, model_with_rigs(), ColmapFormat::kBinary);
  fs::remove(dir + "/frames.bin");
  EXPECT_THAT(read_error(dir), HasSubstr("rigs.bin: frames.bin is missing"));
  const std::string txt = fresh_dir("half_txt");
  write_colmap_model(txt, model_with_rigs(), ColmapFormat::kText);
  fs::remove(txt + "/rigs.txt");
  EXPECT_THAT(read_error(txt), HasSubstr("frames.txt: rigs.txt is missing"));
}

TEST(ColmapRigsBadInput, TruncatedAtEveryByte) {
  const std::string dir = fresh_dir("whole");
  write_colmap_model(dir, stereo_model(), ColmapFormat::kBinary);
  for (const char* file : {"rigs.bin", "frames.bin"}) {
    const std::string bytes = read_bytes(dir + "/" + file);
    const std::string cut = fresh_dir(std::string("cut_") + file);
    write_colmap_model(cut, stereo_model(), ColmapFormat::kBinary);
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      write_bytes(cut + "/" + file, bytes.substr(0, n));
      const std::string e = read_error(cut);
      EXPECT_THAT(e, HasSubstr(file)) << n;
      EXPECT_FALSE(e.empty()) << file << " cut at " << n;
    }
    write_bytes(cut + "/" + file, bytes + "x");
    EXPECT_THAT(read_error(cut), HasSubstr("trailing data"));
  }
}

TEST(ColmapRigsBadInput, BinaryFieldsNameRecordAndField) {
  const std::string dir = fresh_dir("fields");
  write_colmap_model(dir, legacy_model(), ColmapFormat::kBinary);
  Bytes frames;
  frames.u64(0);
  write_bytes(dir + "/frames.bin", frames.str());
  Bytes bad_type;
  bad_type.u64(1).u32(5).u32(1).i32(7).u32(3);
  write_bytes(dir + "/rigs.bin", bad_type.str());
  EXPECT_THAT(read_error(dir),
              HasSubstr("rigs.bin: rig 5 (record 1 of 1, byte 8): ref_sensor type: "
                        "expected a sensor type 0 (CAMERA) or 1 (IMU), got 7"));
  Bytes bad_pose_flag;
  bad_pose_flag.u64(1).u32(5).u32(2).i32(0).u32(3).i32(0).u32(8).u8(2);
  write_bytes(dir + "/rigs.bin", bad_pose_flag.str());
  EXPECT_THAT(read_error(dir), HasSubstr("has_pose: expected 0 or 1, got 2"));
  Bytes huge;
  huge.u64(1).u32(5).u32(0xffffffffu);
  write_bytes(dir + "/rigs.bin", huge.str());
  EXPECT_THAT(read_error(dir), HasSubstr("num_sensors: expected a count the file can hold"));
}

TEST(ColmapRigsBadInput, TextSyntaxNamesLineRecordAndField) {
  const std::string dir = fresh_dir("text");
  write_colmap_model(dir, stereo_model(), ColmapFormat::kText);
  const std::string rigs = read_bytes(dir + "/rigs.txt");
  const std::string frames = read_bytes(dir + "/frames.txt");
  struct Case {
    const char* file;
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"rigs.txt", "IMU 2 0", "LIDAR 2 0",
       "rigs.txt:4: rig 1: SENSORS[1] TYPE: expected a sensor type (CAMERA or IMU), got 'LIDAR'"},
      {"rigs.txt", "IMU 2 0", "IMU 2 0 5",
       "rigs.txt:4: rig 1: expected 17 fields for 3 sensors, got 18: unexpected '5'"},
      {"rigs.txt", "IMU 2 0", "IMU 2 3", "SENSORS[1] HAS_POSE: expected 0 or 1, got '3'"},
      {"rigs.txt", "0.5 -0.5 0.5", "0.5 nan 0.5",
       "SENSORS[0] QX: expected a finite number (NaN/Inf is not allowed), got 'nan'"},
      {"frames.txt", "CAMERA 3 6", "CAMERA 3",
       "frames.txt:5: frame 2: DATA_IDS: expected 1 triples"},
      {"frames.txt", "IMU 2 77", "GPS 2 77",
       "frames.txt:4: frame 1: DATA_IDS[2] SENSOR_TYPE: expected a sensor type"},
      {"frames.txt", "2 1 1 0 0 0", "2 x 1 0 0 0",
       "frames.txt:5: frame 2: RIG_ID: expected a non-negative integer, got 'x'"},
  };
  for (const Case& c : cases) {
    write_bytes(dir + "/rigs.txt", rigs);
    write_bytes(dir + "/frames.txt", frames);
    std::string text = c.file == std::string("rigs.txt") ? rigs : frames;
    const std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    write_bytes(dir + "/" + c.file, text);
    EXPECT_THAT(read_error(dir), HasSubstr(c.message)) << c.to;
  }
}

// validate's message for `m`, empty if valid.
std::string validate_error(const ColmapModel& m) {
  try {
    validate_colmap_model(m, "model");
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "";
}

TEST(ColmapRigsBadModel, LinksBetweenRigsFramesCamerasAndImages) {
  EXPECT_EQ(validate_error(stereo_model()), "");
  struct Case {
    std::function<void(ColmapModel*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](ColmapModel* m) { m->rigs.push_back(m->rigs[0]); },
       "rig 1 (record 2 of 2): RIG_ID: duplicate id"},
      {[](ColmapModel* m) { m->rigs[0].sensors[1].sensor.id = 99; },
       "SENSORS[0] (CAMERA 99): camera 99 does not exist"},
      {[](ColmapModel* m) { m->rigs[0].sensors[2].sensor.type = 4; },
       "SENSOR_TYPE: expected CAMERA (0) or IMU (1), got 4"},
      {[](ColmapModel* m) { m->rigs[0].sensors[2] = m->rigs[0].sensors[0]; },
       "the sensor is already in rig 1"},
      {[](ColmapModel* m) { m->rigs[0].sensors[0].sensor_from_rig = ColmapRigidPose{}; },
       "REF_SENSOR (CAMERA 3): the reference sensor defines the rig's frame"},
      {[](ColmapModel* m) { m->rigs[0].sensors[1].sensor_from_rig->qvec.setZero(); },
       "the zero quaternion is no rotation"},
      {[](ColmapModel* m) { m->rigs[0].sensors[1].sensor_from_rig->tvec[2] = std::nan(""); },
       "TZ: expected a finite number, got nan"},
      {[](ColmapModel* m) { m->frames[1].frame_id = 1; },
       "frame 1 (record 2 of 2): FRAME_ID: duplicate id"},
      {[](ColmapModel* m) { m->frames[1].rig_id = 4; }, "RIG_ID: rig 4 does not exist"},
      {[](ColmapModel* m) { m->frames[1].rig_from_world.qvec[0] = INFINITY; },
       "RIG_FROM_WORLD QW: expected a finite number"},
      {[](ColmapModel* m) {
         m->frames[1].data[0].sensor = {kColmapSensorImu, 5};
       },
       "DATA_IDS[0] (IMU 5, data 6): the sensor is not in the frame's rig 1"},
      {[](ColmapModel* m) { m->frames[1].data[0].data_id = 12; },
       "DATA_ID: image 12 does not exist"},
      {[](ColmapModel* m) { m->frames[1].data[0].data_id = 9; },
       "image 9 is of camera 8 in model, expected camera 3"},
      {[](ColmapModel* m) { m->frames[1].data[0].data_id = 4; }, "image 4 is already in frame 1"},
      {[](ColmapModel* m) { m->frames[1].data.clear(); }, "image 6 of model is in no frame"},
  };
  for (const Case& c : cases) {
    ColmapModel m = stereo_model();
    c.edit(&m);
    EXPECT_THAT(validate_error(m), HasSubstr(c.message)) << c.message;
  }
}

TEST(ColmapRigsBadModel, ReadingNamesTheFileAndRecordLocation) {
  ColmapModel m = stereo_model();
  m.frames[1].data.push_back({{kColmapSensorCamera, 8}, 6});
  const std::string dir = fresh_dir("links");
  write_colmap_model(dir, stereo_model(), ColmapFormat::kText);
  // The invalid model cannot be written; write its frames through a valid twin and edit the text.
  std::string frames = read_bytes(dir + "/frames.txt");
  const std::string from = "1 CAMERA 3 6";
  frames.replace(frames.find(from), from.size(), "1 CAMERA 3 12");
  write_bytes(dir + "/frames.txt", frames);
  EXPECT_THAT(read_error(dir),
              HasSubstr("frames.txt: frame 2 (record 2 of 2, line 5): DATA_IDS[0] "
                        "(CAMERA 3, data 12): DATA_ID: image 12 does not exist in "));
  EXPECT_THROW(write_colmap_model(fresh_dir("refused"), m, ColmapFormat::kBinary), FileFormatError);
}

}  // namespace
}  // namespace se3ba
