// COLMAP 3.12 models with rigs and frames through the library and the tools: one rig per camera
// (COLMAP's standard pipeline) solves as the same model without them and writes the frames back
// at the solved poses; multi-camera rigs solve with their cameras' poses in the rig and write
// frames, rigs and images that agree; inconsistent frames are refused (exit 2, nothing
// written); bal_tool converts keep them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "apps/app_common.h"
#include "apps/process.h"
#include "colmap_test_util.h"
#include "common/files.h"
#include "common/json.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_json;
using testing::small_colmap_model;

ColmapModel rig_model(bool shared_camera) {
  ColmapModel model = small_colmap_model(CameraModel::kSimpleRadial, shared_camera);
  add_one_rig_per_camera(&model);
  return model;
}

// Images 0 and 1 of a per-image-camera model in one frame of a two-camera rig, camera 2 at
// sensor_from_rig = T_1·T_0⁻¹.
ColmapModel two_camera_rig_model() {
  ColmapModel model = rig_model(false);
  ColmapRig& rig = model.rigs[0];
  const auto pose = [&](std::size_t i) {
    PoseMat T;
    T << quat_to_rotation(quat_normalize(Quat(model.images[i].qvec))), model.images[i].tvec;
    return T;
  };
  const PoseMat S = compose(pose(1), inverse(pose(0)));
  ColmapRigidPose sensor_from_rig;
  sensor_from_rig.qvec = rotation_to_quat(Mat3(S.leftCols<3>()));
  sensor_from_rig.tvec = S.col(3);
  rig.sensors.push_back({model.rigs[1].sensors[0].sensor, sensor_from_rig});
  model.rigs.erase(model.rigs.begin() + 1);
  model.frames[0].data.push_back(model.frames[1].data[0]);
  model.frames.erase(model.frames.begin() + 1);
  return model;
}

std::string error_of(const ColmapModel& model) {
  try {
    ba_scene_from_colmap(model);
  } catch (const InvalidValueError& e) {
    return e.what();
  }
  return "";
}

TEST(ColmapRigsScene, OneRigPerCameraIsTheSameSceneAndFramesFollowTheSolve) {
  for (bool shared : {true, false}) {
    const ColmapModel legacy = small_colmap_model(CameraModel::kSimpleRadial, shared);
    ColmapModel model = rig_model(shared);
    const BaProblem a(ba_scene_from_colmap(legacy), BuildOptions{});
    BaProblem b(ba_scene_from_colmap(model), BuildOptions{});
    EXPECT_EQ(a.cost(), b.cost());
    // Move every pose, then write back: each frame is its image's new pose.
    BaScene moved = ba_scene_from_colmap(model);
    for (BaImage& image : moved.images) image.T_cam_world(0, 3) += 0.25;
    update_colmap_model(BaProblem(moved, BuildOptions{}), &model);
    for (std::size_t i = 0; i < model.images.size(); ++i) {
      EXPECT_EQ(model.frames[i].rig_from_world.qvec, model.images[i].qvec);
      EXPECT_EQ(model.frames[i].rig_from_world.tvec, model.images[i].tvec);
      EXPECT_NE(model.frames[i].rig_from_world.tvec, legacy.images[i].tvec);
    }
    EXPECT_EQ(error_of(model), "");
  }
}

TEST(ColmapRigsScene, TakesMultiCameraRigsAndOtherSensorsRefusesInconsistentFrames) {
  const ColmapModel stereo = two_camera_rig_model();
  EXPECT_EQ(error_of(stereo), "");
  EXPECT_FALSE(ba_scene_from_colmap(stereo).rigs.empty());
  ColmapModel off_rig = stereo;
  off_rig.images[1].tvec[0] += 1e-6;
  EXPECT_THAT(error_of(off_rig),
              HasSubstr("frame 1 (rig 1): image 2's pose is not its camera's sensor_from_rig · "
                        "rig_from_world (quaternions differ by"));
  ColmapModel other_sensor = two_camera_rig_model();
  other_sensor.frames[0].data.erase(other_sensor.frames[0].data.begin());
  ColmapFrame alone = other_sensor.frames[0];
  alone.frame_id = 1;
  alone.data = {{{kColmapSensorCamera, 1}, 1}};
  other_sensor.frames[0].frame_id = 2;
  other_sensor.frames.insert(other_sensor.frames.begin(), alone);
  // A frame of the rig's second camera alone: its pose is sensor_from_rig · rig_from_world.
  other_sensor.frames[1].rig_from_world = other_sensor.frames[0].rig_from_world;
  EXPECT_EQ(error_of(other_sensor), "");
  const BaScene posed = ba_scene_from_colmap(other_sensor);
  EXPECT_EQ(posed.rigs.image_sensor[1], 0);
  EXPECT_EQ(posed.rigs.image_frame[1], 1);
  ColmapModel moved = rig_model(true);
  moved.frames[3].rig_from_world.tvec[1] += 1e-6;
  EXPECT_THAT(error_of(moved),
              HasSubstr("frame 4 (rig 1): its rig_from_world is not image 4's pose (quaternions "
                        "differ by 0, translations by 1e-06)"));
  ColmapModel flipped = rig_model(true);
  flipped.frames[3].rig_from_world.qvec *= -2.0;  // the same rotation
  EXPECT_EQ(error_of(flipped), "");
}

// --linear_solver=auto sizes a rig's reduced camera system by its pose blocks.
TEST(ColmapRigsScene, PoseBlockShapeCountsFramesAndRigCameras) {
  GeneratorOptions g;
  g.num_cameras = 5;
  g.num_points = 40;
  const BaScene rig = ba_scene_from_colmap(generate_colmap_rig_model(g, CameraModel::kPinhole, 3));
  const PoseBlockShape shape = pose_block_shape(rig);
  EXPECT_EQ(shape.num_pose_blocks, 5 + 2);
  ASSERT_EQ(shape.observations.size(), rig.observations.size());
  for (std::size_t o = 0; o < rig.observations.size(); ++o) {
    EXPECT_EQ(shape.observations[o].camera, rig.rigs.image_frame[rig.observations[o].camera]);
    EXPECT_EQ(shape.observations[o].point, rig.observations[o].point);
  }
  const BaScene alone = ba_scene_from_colmap(rig_model(true));
  EXPECT_EQ(pose_block_shape(alone).num_pose_blocks, alone.num_images());
  EXPECT_EQ(pose_block_shape(alone).observations[7].camera, alone.observations[7].camera);
}

class ColmapRigsToolsTest : public testing::ScratchDirTest {
 protected:
  ColmapRigsToolsTest() : ScratchDirTest("se3ba_colmap_rigs_") {}
  std::string write_model(const std::string& name, const ColmapModel& model,
                          ColmapFormat format) const {
    write_colmap_model(path(name), model, format);
    return path(name);
  }
};

TEST_F(ColmapRigsToolsTest, BaSolveKeepsRigsAndFramesInEitherFormat) {
  const ColmapModel model = rig_model(true);
  const ColmapModel legacy = small_colmap_model(CameraModel::kSimpleRadial, true);
  const std::string legacy_in = write_model("legacy", legacy, ColmapFormat::kBinary);
  const ProcessResult base = testing::run_tool_process(
      SE3BA_BA_SOLVE,
      {"--input=" + legacy_in, "--report=" + path("legacy.json"), "--progress=false"});
  ASSERT_EQ(base.exit_code, 0) << base.output;
  for (const ColmapFormat in_format : {ColmapFormat::kBinary, ColmapFormat::kText}) {
    for (const ColmapFormat out_format : {ColmapFormat::kBinary, ColmapFormat::kText}) {
      const std::string tag = to_string(in_format) + "_" + to_string(out_format);
      SCOPED_TRACE(tag);
      const std::string in = write_model("in_" + tag, model, in_format);
      const ProcessResult r = testing::run_tool_process(
          SE3BA_BA_SOLVE, {"--input=" + in, "--output=" + path("out_" + tag),
                           "--output_format=" + to_string(out_format),
                           "--report=" + path(tag + ".json"), "--progress=false"});
      ASSERT_EQ(r.exit_code, 0) << r.output;
      const std::string ext = "." + to_string(in_format);
      EXPECT_THAT(r.output, HasSubstr("rigs" + ext + ", frames" + ext));
      ColmapFormat read_as = ColmapFormat::kBinary;
      const ColmapModel solved = read_colmap_model(path("out_" + tag), std::nullopt, &read_as);
      EXPECT_EQ(read_as, out_format);
      ASSERT_TRUE(solved.has_rigs);
      ASSERT_EQ(solved.frames.size(), solved.images.size());
      for (std::size_t i = 0; i < solved.images.size(); ++i) {
        EXPECT_EQ(solved.frames[i].rig_from_world.qvec, solved.images[i].qvec);
        EXPECT_EQ(solved.frames[i].rig_from_world.tvec, solved.images[i].tvec);
      }
      EXPECT_EQ(solved.rigs.size(), model.rigs.size());
      const nlohmann::json report = read_json(path(tag + ".json"));
      const nlohmann::json legacy_report = read_json(path("legacy.json"));
      EXPECT_LT(report["final_cost"].get<double>(), report["initial_cost"].get<double>());
      // Equal up to rounding: Eigen's reductions start where the heap puts the vectors.
      EXPECT_NEAR(report["final_cost"].get<double>(), legacy_report["final_cost"].get<double>(),
                  1e-12 * legacy_report["final_cost"].get<double>());
      EXPECT_EQ(report["iterations"], legacy_report["iterations"]);
    }
  }
}

// A three-camera rig: ba_solve refines the frames and the rig cameras' poses in the rig (held
// with --refine_sensor_from_rig=false, here with se3, whose held blocks Ceres sizes by their 12
// stored parameters), and writes a model whose images, frames and rigs agree.
TEST_F(ColmapRigsToolsTest, BaSolveSolvesAMultiCameraRig) {
  GeneratorOptions g;
  g.num_cameras = 8;
  g.num_points = 120;
  g.seed = 3;
  const ColmapModel model = generate_colmap_rig_model(g, CameraModel::kSimpleRadial, 3);
  const std::string in = write_model("rig", model, ColmapFormat::kBinary);
  for (const bool refine : {true, false}) {
    SCOPED_TRACE(refine);
    const std::string tag = refine ? "refined" : "held";
    const ProcessResult r = testing::run_tool_process(
        SE3BA_BA_SOLVE, {"--input=" + in, "--output=" + path(tag), "--progress=false",
                         "--report=" + path(tag + ".json"), "--rotation_sigma=0.5",
                         "--covariance=" + path(tag + "_cov.json"),
                         std::string("--refine_sensor_from_rig=") + (refine ? "true" : "false"),
                         std::string("--parameterization=") + (refine ? "se3_chart" : "se3")});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("24 images in 8 rig frames (2 rig cameras posed in their rig" +
                                    std::string(refine ? ")" : ", held)")));
    // Every image's pose covariance; a rig camera's image's tangent is [frame; rig camera] (its
    // rig camera's part zero where held).
    const nlohmann::json cov = read_json(path(tag + "_cov.json"));
    ASSERT_EQ(cov["cameras"].size(), 24u);
    const nlohmann::json& tangent = cov["cameras"][20]["tangent"]["covariance"];
    ASSERT_EQ(tangent.size(), 12u);
    double rig_camera_part = 0;
    for (std::size_t row = 0; row < 12; ++row) {
      ASSERT_EQ(tangent[row].size(), 12u);
      for (std::size_t col = 6; col < 12; ++col) {
        rig_camera_part += std::abs(tangent[row][col].get<double>());
      }
    }
    EXPECT_EQ(rig_camera_part == 0.0, !refine);
    const ColmapModel solved = read_colmap_model(path(tag));
    ASSERT_TRUE(solved.has_rigs);
    EXPECT_EQ(error_of(solved), "");  // every image's pose is its frame's through its camera
    const nlohmann::json report = read_json(path(tag + ".json"));
    EXPECT_LT(report["final_cost"].get<double>(), 0.05 * report["initial_cost"].get<double>());
    EXPECT_EQ(report["colmap"]["options"]["refine_sensor_from_rig"], refine);
    for (std::size_t k = 1; k < 3; ++k) {
      const ColmapRigidPose& before = *model.rigs[0].sensors[k].sensor_from_rig;
      const ColmapRigidPose& after = *solved.rigs[0].sensors[k].sensor_from_rig;
      EXPECT_EQ(after.tvec == before.tvec, !refine);
    }
  }
}

// bal_tool generate --rig_cameras writes a rig model; ba_compare solves it in every
// parameterization to one final cost.
TEST_F(ColmapRigsToolsTest, GenerateWritesARigThatBaCompareSolvesInEveryParameterization) {
  const ProcessResult g = testing::run_tool_process(
      SE3BA_BAL_TOOL, {"generate", "--format=colmap", "--rig_cameras=2", "--num_cameras=6",
                       "--num_points=80", "--camera_model=pinhole", "--output=" + path("rig")});
  ASSERT_EQ(g.exit_code, 0) << g.output;
  EXPECT_THAT(g.output, HasSubstr("a rig of 2 cameras in 6 frames, 12 images"));
  EXPECT_THAT(g.output, HasSubstr("rigs.bin, frames.bin"));
  const ColmapModel model = read_colmap_model(path("rig"));
  ASSERT_TRUE(model.has_rigs);
  EXPECT_EQ(model.frames.size(), 6u);
  EXPECT_EQ(model.rigs[0].sensors.size(), 2u);
  // bal_tool perturb moves the frames and keeps the rig: the images follow their frames.
  const ProcessResult moved = testing::run_tool_process(
      SE3BA_BAL_TOOL, {"perturb", "--input=" + path("rig"), "--output=" + path("moved"),
                       "--rotation_sigma=1", "--translation_sigma=0.05"});
  ASSERT_EQ(moved.exit_code, 0) << moved.output;
  EXPECT_THAT(moved.output, HasSubstr("rigs.bin, frames.bin"));
  const ColmapModel perturbed = read_colmap_model(path("moved"));
  EXPECT_EQ(error_of(perturbed), "");
  EXPECT_EQ(perturbed.rigs[0].sensors[1].sensor_from_rig->tvec,
            model.rigs[0].sensors[1].sensor_from_rig->tvec);
  EXPECT_NE(perturbed.frames[3].rig_from_world.tvec, model.frames[3].rig_from_world.tvec);
  const ProcessResult bad = testing::run_tool_process(
      SE3BA_BAL_TOOL, {"generate", "--format=colmap", "--rig_cameras=2", "--shared_camera=true",
                       "--output=" + path("bad")});
  EXPECT_EQ(bad.exit_code, kExitBadInput) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("without --shared_camera"));

  const ProcessResult r = testing::run_tool_process(
      SE3BA_BA_COMPARE,
      {"--input=" + path("rig"), "--out_dir=" + path("cmp"), "--gnuplot=", "--rotation_sigma=0.3"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("12 images in 6 rig frames"));
  const nlohmann::json report = read_json(path("cmp/report.json"));
  ASSERT_EQ(report["runs"].size(), 8u);
  const double best = report["runs"][0]["final_cost"].get<double>();
  for (const auto& run : report["runs"]) {
    EXPECT_LT(run["final_cost"].get<double>(), 0.1 * run["initial_cost"].get<double>());
    EXPECT_NEAR(run["final_cost"].get<double>(), best, 1e-6 * best);
  }
}

// --refine_rig_from_world=false keeps every frame where it is and reports the option.
TEST_F(ColmapRigsToolsTest, BaSolveHoldsTheFramesWhenAsked) {
  GeneratorOptions g;
  g.num_cameras = 6;
  g.num_points = 80;
  const ColmapModel model = generate_colmap_rig_model(g, CameraModel::kSimpleRadial, 2);
  const std::string in = write_model("rig", model, ColmapFormat::kBinary);
  const ProcessResult r = testing::run_tool_process(
      SE3BA_BA_SOLVE, {"--input=" + in, "--output=" + path("out"), "--progress=false",
                       "--report=" + path("r.json"), "--refine_rig_from_world=false"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ColmapModel solved = read_colmap_model(path("out"));
  for (std::size_t f = 0; f < model.frames.size(); ++f) {
    const ColmapRigidPose& a = solved.frames[f].rig_from_world;
    const ColmapRigidPose& b = model.frames[f].rig_from_world;
    EXPECT_LT((a.tvec - b.tvec).cwiseAbs().maxCoeff(), 1e-14) << f;
    EXPECT_LT((a.qvec - b.qvec).cwiseAbs().maxCoeff(), 1e-15) << f;
  }
  EXPECT_NE(solved.rigs[0].sensors[1].sensor_from_rig->tvec,
            model.rigs[0].sensors[1].sensor_from_rig->tvec);
  const nlohmann::json report = read_json(path("r.json"));
  EXPECT_EQ(report["colmap"]["options"]["refine_rig_from_world"], false);
  EXPECT_TRUE(report["colmap"]["options"]["held_translation_x_images"].empty());
}

TEST_F(ColmapRigsToolsTest, BaSolveRefusesARigWhoseImagesAreOffItAndWritesNothing) {
  ColmapModel model = two_camera_rig_model();
  model.images[1].qvec[1] += 1e-3;
  const std::string in = write_model("stereo", model, ColmapFormat::kBinary);
  const ProcessResult r = testing::run_tool_process(
      SE3BA_BA_SOLVE,
      {"--input=" + in, "--output=" + path("o"), "--report=" + path("r.json"), "--progress=false"});
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_THAT(r.output, HasSubstr(in + ": frame 1 (rig 1): image 2's pose is not its camera's "
                                       "sensor_from_rig · rig_from_world"));
  EXPECT_FALSE(fs::exists(path("o")));
  EXPECT_FALSE(fs::exists(path("r.json")));
}

TEST_F(ColmapRigsToolsTest, BalToolConvertKeepsRigsAcrossFormats) {
  const ColmapModel model = two_camera_rig_model();  // conversion needs no solve
  const std::string in = write_model("in", model, ColmapFormat::kBinary);
  const ProcessResult r = testing::run_tool_process(
      SE3BA_BAL_TOOL,
      {"convert", "--input=" + in, "--output=" + path("txt"), "--output_format=txt"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("rigs.txt, frames.txt"));
  const ColmapModel back = read_colmap_model(path("txt"));
  ASSERT_TRUE(back.has_rigs);
  ASSERT_EQ(back.rigs.size(), model.rigs.size());
  EXPECT_EQ(back.rigs[0].sensors.size(), 2u);
  ASSERT_EQ(back.frames.size(), model.frames.size());
  EXPECT_EQ(back.frames[0].data.size(), 2u);
  EXPECT_EQ(back.frames[0].rig_from_world.tvec, model.frames[0].rig_from_world.tvec);
  // Into BAL the images become cameras at their own poses, and the output says so.
  const ProcessResult bal = testing::run_tool_process(
      SE3BA_BAL_TOOL, {"convert", "--input=" + in, "--output=" + path("rig.txt")});
  ASSERT_EQ(bal.exit_code, 0) << bal.output;
  EXPECT_THAT(bal.output, HasSubstr("the rigs and frames are not kept: BAL has none"));
}

TEST_F(ColmapRigsToolsTest, Statue40AsColmap312WritesItSolvesAsTheModelWithoutRigs) {
  const std::string statue40 = SE3BA_SOURCE_DIR "/../shared/data/colmap/statue40";
  if (!fs::is_directory(statue40)) GTEST_SKIP() << statue40 << " is absent";
  ColmapModel model = read_colmap_model(statue40);
  add_one_rig_per_camera(&model);
  const std::string in = write_model("statue40_rigs", model, ColmapFormat::kBinary);
  auto solve = [&](const std::string& input, const std::string& name) {
    const ProcessResult r = testing::run_tool_process(
        SE3BA_BA_SOLVE, {"--input=" + input, "--output=" + path(name),
                         "--report=" + path(name + ".json"), "--progress=false"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_json(path(name + ".json"));
  };
  const nlohmann::json with_rigs = solve(in, "rigs_out");
  const nlohmann::json without = solve(statue40, "plain_out");
  EXPECT_EQ(with_rigs["input"]["num_frames"], 40);
  EXPECT_NEAR(with_rigs["final_cost"].get<double>(), without["final_cost"].get<double>(),
              1e-12 * without["final_cost"].get<double>());
  EXPECT_EQ(with_rigs["iterations"], without["iterations"]);
  const ColmapModel solved = read_colmap_model(path("rigs_out"));
  const ColmapModel plain = read_colmap_model(path("plain_out"));
  ASSERT_TRUE(solved.has_rigs);
  for (std::size_t i = 0; i < solved.images.size(); ++i) {
    EXPECT_EQ(solved.frames[i].rig_from_world.tvec, solved.images[i].tvec);
    EXPECT_LT((solved.images[i].tvec - plain.images[i].tvec).norm(),
              1e-9 * (1 + plain.images[i].tvec.norm()));
  }
}

}  // namespace
}  // namespace se3ba
