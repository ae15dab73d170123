// bal_tool on COLMAP models end to end: generate --format=colmap for every camera model,
// convert BAL ↔ COLMAP (the cost is kept) and bin ↔ txt (bit for bit), to PLY, stats (the
// figures of colmap model_analyzer, checked against it when installed), perturb, and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "apps/app_common.h"
#include "apps/process.h"
#include "colmap_test_util.h"
#include "common/colmap_command.h"
#include "common/files.h"
#include "common/json.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using testing::colmap_test_models;
using ::testing::HasSubstr;
using testing::line_after;
using testing::list_dir;
using testing::read_bytes;
using testing::read_json;

class ColmapBalToolTest : public testing::ScratchDirTest {
 protected:
  ColmapBalToolTest() : ScratchDirTest("se3ba_colmap_bal_tool_") {}

  static ProcessResult tool(const std::vector<std::string>& args) {
    return testing::run_tool_process(SE3BA_BAL_TOOL, args);
  }
};

double cost_of(const ColmapModel& model) {
  return BaProblem(ba_scene_from_colmap(model), BuildOptions{}).cost();
}

TEST_F(ColmapBalToolTest, GeneratesEveryCameraModelSharedOrPerImage) {
  for (CameraModel m : colmap_test_models()) {
    for (bool shared : {true, false}) {
      const std::string name = to_string(m) + (shared ? "_shared" : "_per_image");
      SCOPED_TRACE(name);
      const ProcessResult r =
          tool({"generate", "--format=colmap", "--camera_model=" + to_string(m),
                std::string("--shared_camera=") + (shared ? "true" : "false"), "--num_cameras=5",
                "--num_points=40", "--seed=3", "--output=" + path(name)});
      ASSERT_EQ(r.exit_code, kExitOk) << r.output;
      ASSERT_EQ(colmap_formats_in(path(name)), std::vector<ColmapFormat>{ColmapFormat::kBinary});
      const ColmapModel model = read_colmap_model(path(name));
      EXPECT_EQ(model.cameras.size(), shared ? 1u : 5u);
      EXPECT_EQ(model.cameras[0].model_id, camera_model_info(m).colmap_id);
      EXPECT_EQ(model.images.size(), 5u);
      EXPECT_EQ(model.points3D.size(), 40u);
      EXPECT_EQ(model.images[0].name, "image_000001.jpg");
      EXPECT_EQ(model.num_points2D(), model.num_observations() + 5 * 5);
      // What the library generates, bit for bit.
      GeneratorOptions g;
      g.num_cameras = 5;
      g.num_points = 40;
      g.seed = 3;
      const ColmapModel expected = generate_colmap_model(g, m, shared);
      EXPECT_EQ(model.points3D[7].xyz, expected.points3D[7].xyz);
      EXPECT_EQ(model.images[2].points2D[4].xy, expected.images[2].points2D[4].xy);
    }
  }
  const ProcessResult r = tool({"generate", "--format=colmap", "--output_format=txt",
                                "--num_cameras=3", "--num_points=20", "--output=" + path("txt")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_EQ(colmap_formats_in(path("txt")), std::vector<ColmapFormat>{ColmapFormat::kText});
  EXPECT_EQ(read_colmap_model(path("txt")).cameras[0].model_id,
            camera_model_info(CameraModel::kSimpleRadial).colmap_id);  // the default
}

TEST_F(ColmapBalToolTest, GenerateRefusesFlagsThatDoNotApply) {
  fs::create_directories(path("full"));
  testing::write_bytes(path("full/x"), "x");
  const std::vector<std::vector<std::string>> cases = {
      {"generate", "--camera_model=radial", "--output=" + path("a.txt")},
      {"generate", "--shared_camera=false", "--output=" + path("a.txt")},
      {"generate", "--output_format=txt", "--output=" + path("a.txt")},
      {"generate", "--format=colmap", "--camera_model=bal", "--output=" + path("d")},
      {"generate", "--format=colmap", "--camera_model=equirectangular", "--output=" + path("d")},
      {"generate", "--format=colmap", "--k1=0.1", "--output=" + path("d")},
      {"generate", "--format=nvm", "--output=" + path("d")},
      {"generate", "--format=colmap", "--output=" + path("full")},
      {"stats", "--input=" + path("full"), "--output_format=txt"},
  };
  for (const auto& args : cases) {
    SCOPED_TRACE(::testing::PrintToString(args));
    const ProcessResult r = tool(args);
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
    EXPECT_FALSE(fs::exists(path("a.txt")));
    EXPECT_FALSE(fs::exists(path("d")));
  }
  EXPECT_THAT(list_dir(path("full")), ::testing::ElementsAre("x"));
  // The refusal of a model COLMAP does not have lists those it has, from camera_models.h.
  const ProcessResult bal =
      tool({"generate", "--format=colmap", "--camera_model=bal", "--output=" + path("d")});
  EXPECT_THAT(bal.output, HasSubstr("expected one of: " + supported_colmap_camera_model_names()));
  const std::string help = tool({"--help"}).output;  // gflags wraps the list: two of its names
  EXPECT_THAT(help, HasSubstr("rad_tan_thin_prism_fisheye"));
  EXPECT_THAT(help, HasSubstr("eucm"));
}

// BAL → COLMAP (RADIAL, F-turned frames, shifted pixels) keeps the cost to rounding, and so does
// the way back; every point's ERROR is its mean reprojection error.
TEST_F(ColmapBalToolTest, ConvertBalToColmapAndBackKeepsTheCost) {
  GeneratorOptions g;
  g.layout = "trajectory";
  g.num_cameras = 6;
  g.num_points = 80;
  g.k1 = -0.05;
  g.k2 = 0.01;
  g.seed = 12;
  BalScene scene = generate_scene(g);
  PerturbOptions p;
  p.rotation_sigma = 0.2;
  p.point_sigma = 0.02;
  perturb_scene(&scene, p);
  write_bal(path("s.txt"), scene);
  const double bal_cost = BaProblem(scene, BuildOptions{}).cost();
  for (const std::string format : {"bin", "txt"}) {
    SCOPED_TRACE(format);
    const std::string dir = path("colmap_" + format);
    ProcessResult r = tool(
        {"convert", "--input=" + path("s.txt"), "--output=" + dir, "--output_format=" + format});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const ColmapModel model = read_colmap_model(dir);
    EXPECT_EQ(to_string(colmap_formats_in(dir).at(0)), format);
    EXPECT_EQ(model.cameras[0].model_id, camera_model_info(CameraModel::kRadial).colmap_id);
    EXPECT_NEAR(cost_of(model), bal_cost, 1e-12 * bal_cost);
    const BaProblem problem(ba_scene_from_colmap(model), BuildOptions{});
    const std::vector<double> errors = problem.reprojection_errors_px();
    const BaScene ba = ba_scene_from_colmap(model);
    std::vector<double> sum(model.points3D.size(), 0.0);
    std::vector<int> n(model.points3D.size(), 0);
    for (std::size_t o = 0; o < errors.size(); ++o) {
      sum[ba.observations[o].point] += errors[o];
      ++n[ba.observations[o].point];
    }
    for (std::size_t j = 0; j < model.points3D.size(); ++j) {
      ASSERT_DOUBLE_EQ(model.points3D[j].error, sum[j] / n[j]) << j;
    }
    r = tool({"convert", "--input=" + dir, "--output=" + path("back_" + format + ".txt")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const BalScene back = read_bal(path("back_" + format + ".txt"));
    EXPECT_EQ(back.num_observations(), scene.num_observations());
    EXPECT_NEAR(BaProblem(back, BuildOptions{}).cost(), bal_cost, 1e-12 * bal_cost);
  }
  // An existing empty folder, or a trailing '/', selects COLMAP output without --format.
  fs::create_directories(path("empty"));
  ASSERT_EQ(tool({"convert", "--input=" + path("s.txt"), "--output=" + path("empty")}).exit_code,
            kExitOk);
  EXPECT_EQ(colmap_formats_in(path("empty")), std::vector<ColmapFormat>{ColmapFormat::kBinary});
  ASSERT_EQ(
      tool({"convert", "--input=" + path("s.txt"), "--output=" + path("slash") + "/"}).exit_code,
      kExitOk);
  EXPECT_TRUE(is_colmap_model_dir(path("slash")));
}

TEST_F(ColmapBalToolTest, ConvertColmapBinTxtBinIsBitForBitAndToPly) {
  write_colmap_model(path("a"), testing::small_colmap_model(CameraModel::kOpenCV, false),
                     ColmapFormat::kBinary);
  ProcessResult r =
      tool({"convert", "--input=" + path("a"), "--output=" + path("b"), "--output_format=txt"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  r = tool({"convert", "--input=" + path("b"), "--output=" + path("c"), "--format=colmap",
            "--output_format=bin"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  for (const std::string& file : colmap_file_names(ColmapFormat::kBinary)) {
    EXPECT_EQ(read_bytes(path("a/" + file)), read_bytes(path("c/" + file))) << file;
  }
  // Without --output_format a COLMAP folder keeps its format.
  r = tool({"convert", "--input=" + path("b"), "--output=" + path("d/")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_EQ(colmap_formats_in(path("d")), std::vector<ColmapFormat>{ColmapFormat::kText});
  r = tool({"convert", "--input=" + path("a"), "--output=" + path("a.ply")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_THAT(read_bytes(path("a.ply")), HasSubstr("element vertex 66\n"));
  // OPENCV has no BAL form: the message names the model.
  r = tool({"convert", "--input=" + path("a"), "--output=" + path("a.txt")});
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_THAT(r.output, HasSubstr("OPENCV"));
  EXPECT_FALSE(fs::exists(path("a.txt")));
  // A non-empty folder is refused.
  r = tool({"convert", "--input=" + path("a"), "--output=" + path("b"), "--format=colmap"});
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not empty"));
}

TEST_F(ColmapBalToolTest, StatsPrintsModelAnalyzersFigures) {
  const ColmapModel model = testing::small_colmap_model(CameraModel::kRadial, true);
  write_colmap_model(path("m"), model, ColmapFormat::kText);
  const ProcessResult r = tool({"stats", "--input=" + path("m"), "--json=" + path("s.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Cameras: 1\nImages: 6\nRegistered images: 6\nPoints: 60\n"));
  EXPECT_THAT(r.output,
              HasSubstr("Observations: " + std::to_string(model.num_observations()) + "\n"));
  const nlohmann::json json = read_json(path("s.json"));
  EXPECT_EQ(json["colmap_format"], "txt");
  EXPECT_EQ(json["num_points2D"], model.num_points2D());
  EXPECT_NEAR(json["recomputed"]["cost"].get<double>(), cost_of(model), 1e-12 * cost_of(model));
  // The same lines as COLMAP's own model_analyzer.
  const std::string colmap = find_executable("colmap");
  if (colmap.empty()) GTEST_SKIP() << "colmap is not installed";
  const ProcessResult c = run_process(
      testing::colmap_command(path("colmap_log"), {"model_analyzer", "--path", path("m")}));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  for (const char* key :
       {"Cameras", "Images", "Registered images", "Points", "Observations", "Mean track length",
        "Mean observations per image", "Mean reprojection error"}) {
    const std::optional<std::string> theirs = line_after(c.output, std::string(key) + ": ");
    const std::optional<std::string> ours = line_after(r.output, std::string(key) + ": ");
    ASSERT_TRUE(theirs) << key << c.output;
    ASSERT_TRUE(ours) << key << r.output;
    EXPECT_EQ(*ours, *theirs) << key;
  }
}

TEST_F(ColmapBalToolTest, PerturbAColmapModel) {
  const ColmapModel model = testing::small_colmap_model(CameraModel::kSimplePinhole, true, 5, 0);
  write_colmap_model(path("m"), model, ColmapFormat::kText);
  const ProcessResult r = tool({"perturb", "--input=" + path("m"), "--output=" + path("p"),
                                "--rotation_sigma=1", "--point_sigma=0.05"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_EQ(colmap_formats_in(path("p")), std::vector<ColmapFormat>{ColmapFormat::kText});
  const ColmapModel perturbed = read_colmap_model(path("p"));
  EXPECT_GT(cost_of(perturbed), 10 * cost_of(model));
  EXPECT_EQ(perturbed.cameras[0].params, model.cameras[0].params);
  EXPECT_GT(perturbed.points3D[0].error, model.points3D[0].error);
  const ProcessResult bad =
      tool({"perturb", "--input=" + path("m"), "--output=" + path("m"), "--rotation_sigma=1"});
  EXPECT_EQ(bad.exit_code, kExitBadInput) << bad.output;
}

TEST_F(ColmapBalToolTest, BalInputRefusesTheColmapInputFormat) {
  GeneratorOptions g;
  g.num_cameras = 3;
  g.num_points = 20;
  write_bal(path("s.txt"), generate_scene(g));
  for (const std::string command : {"stats", "convert"}) {
    std::vector<std::string> args = {command, "--input=" + path("s.txt"), "--input_format=bin"};
    if (command == "convert") args.push_back("--output=" + path("o.txt"));
    const ProcessResult r = tool(args);
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
    EXPECT_THAT(r.output, HasSubstr("--input_format"));
  }
}

TEST_F(ColmapBalToolTest, StatsOnTheStatue40Model) {
  const std::string statue = SE3BA_SOURCE_DIR "/../shared/data/colmap/statue40";
  if (!fs::exists(statue + "/points3D.bin")) GTEST_SKIP() << statue << " is absent";
  const ProcessResult r = tool({"stats", "--input=" + statue});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  // colmap model_analyzer's figures for this model.
  EXPECT_THAT(r.output, HasSubstr("Points: 9066\nObservations: 37739\n"));
  EXPECT_THAT(r.output, HasSubstr("Mean track length: 4.162696\n"));
  EXPECT_THAT(r.output, HasSubstr("Mean reprojection error: 1.267632px\n"));
}

}  // namespace
}  // namespace se3ba
