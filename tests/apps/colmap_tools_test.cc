// ba_solve and ba_compare on COLMAP sparse models end to end: every camera model, shared and
// per-image cameras, binary and text; the report; the refine flags, --fix_images and the gauge;
// bad input (exit 2, nothing written); COLMAP's own bundle_adjuster as an oracle when installed;
// the real statue40 model when present.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/app_common.h"
#include "apps/process.h"
#include "colmap_test_util.h"
#include "common/colmap_command.h"
#include "common/files.h"
#include "common/json.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/colmap_scene.h"
#include "se3ba/problems/covariance.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using testing::colmap_test_models;
using ::testing::HasSubstr;
using testing::image_pose;
using testing::list_dir;
using testing::read_bytes;
using testing::read_json;
using testing::small_colmap_model;

const std::string kStatue40 = SE3BA_SOURCE_DIR "/../shared/data/colmap/statue40";

class ColmapToolsTest : public testing::ScratchDirTest {
 protected:
  ColmapToolsTest() : ScratchDirTest("se3ba_colmap_tools_") {}

  static ProcessResult solve(std::vector<std::string> args) {
    args.push_back("--progress=false");
    return testing::run_tool_process(SE3BA_BA_SOLVE, args);
  }

  // `model` written as `format` into a new folder `name`; its path.
  std::string write_model(const std::string& name, const ColmapModel& model,
                          ColmapFormat format = ColmapFormat::kBinary) const {
    write_colmap_model(path(name), model, format);
    return path(name);
  }
};

// The params of `camera` at `indices`.
std::vector<double> params_at(const ColmapCamera& camera, const std::vector<int>& indices) {
  std::vector<double> out;
  for (int k : indices) out.push_back(camera.params[static_cast<std::size_t>(k)]);
  return out;
}

// The image indices whose camera only they use (their intrinsics are held with their pose).
bool camera_of_fixed_image(const ColmapModel& model, std::uint32_t camera_id,
                           const std::vector<std::uint32_t>& fixed_images) {
  int users = 0;
  bool fixed = false;
  for (const ColmapImage& image : model.images) {
    if (image.camera_id != camera_id) continue;
    ++users;
    fixed = fixed || std::find(fixed_images.begin(), fixed_images.end(), image.image_id) !=
                         fixed_images.end();
  }
  return fixed && users == 1;
}

TEST_F(ColmapToolsTest, SolvesEveryCameraModelSharedAndPerImageInBothFormats) {
  for (CameraModel m : colmap_test_models()) {
    for (bool shared : {true, false}) {
      for (ColmapFormat format : {ColmapFormat::kBinary, ColmapFormat::kText}) {
        const std::string name =
            to_string(m) + (shared ? "_shared_" : "_per_image_") + to_string(format);
        SCOPED_TRACE(name);
        const ColmapModel input = small_colmap_model(m, shared);
        const std::string in = write_model("in_" + name, input, format);
        const std::string out = path("out_" + name);
        const ProcessResult r =
            solve({"--input=" + in, "--output=" + out, "--report=" + path(name + ".json"),
                   "--trace=" + path(name + ".csv"), "--initial_ply=" + path(name + "_i.ply"),
                   "--final_ply=" + path(name + "_f.ply")});
        ASSERT_EQ(r.exit_code, kExitOk) << r.output;
        EXPECT_THAT(r.output, HasSubstr(format == ColmapFormat::kBinary ? "read the COLMAP binary"
                                                                        : "read the COLMAP text"));
        // The output: the input's format, the same records.
        ASSERT_EQ(colmap_formats_in(out), std::vector<ColmapFormat>{format});
        const ColmapModel solved = read_colmap_model(out);
        ASSERT_EQ(solved.cameras.size(), input.cameras.size());
        ASSERT_EQ(solved.images.size(), input.images.size());
        ASSERT_EQ(solved.points3D.size(), input.points3D.size());
        EXPECT_EQ(solved.num_points2D(), input.num_points2D());
        EXPECT_EQ(solved.images[2].name, input.images[2].name);

        const nlohmann::json report = read_json(path(name + ".json"));
        for (const char* key : {"tool", "machine", "input", "model", "parameterization",
                                "perturbation", "solver_options", "outputs", "exit_code", "problem",
                                "initial_cost", "final_cost", "initial_rms_px", "final_rms_px",
                                "iterations", "termination", "time_seconds", "colmap"}) {
          EXPECT_TRUE(report.contains(key)) << key;
        }
        // COLMAP input's default: se3_chart turning the cameras about the world origin.
        EXPECT_EQ(report["parameterization"], "se3_chart");
        EXPECT_EQ(report["model"]["chart_pivot"], "world_origin");
        EXPECT_EQ(report["input"]["path"], in);
        EXPECT_EQ(report["input"]["format"], "colmap");
        EXPECT_EQ(report["input"]["colmap_format"], to_string(format));
        EXPECT_EQ(report["input"]["num_images"], 6);
        EXPECT_EQ(report["input"]["num_points"], 60);
        EXPECT_EQ(report["input"]["num_observations"], input.num_observations());
        const double initial = report["initial_cost"].get<double>();
        const double final_cost = report["final_cost"].get<double>();
        EXPECT_LT(final_cost, initial);
        const nlohmann::json& colmap = report["colmap"];
        EXPECT_EQ(colmap["counts"]["cameras"], input.cameras.size());
        EXPECT_EQ(colmap["counts"]["images"], 6);
        EXPECT_EQ(colmap["counts"]["observations"], input.num_observations());
        const int residuals = colmap["num_residuals"].get<int>();
        EXPECT_EQ(residuals, 2 * static_cast<int>(input.num_observations()));
        EXPECT_DOUBLE_EQ(colmap["cost_px"]["initial"].get<double>(),
                         std::sqrt(initial / residuals));
        EXPECT_DOUBLE_EQ(colmap["cost_px"]["final"].get<double>(),
                         std::sqrt(final_cost / residuals));
        EXPECT_LT(colmap["mean_reprojection_error_px"]["final"].get<double>(),
                  colmap["mean_reprojection_error_px"]["initial"].get<double>());
        EXPECT_EQ(colmap["rms_reprojection_error_px"]["final"], report["final_rms_px"]);
        EXPECT_EQ(colmap["options"]["camera_block_used"], shared ? "split" : "joint");
        ASSERT_EQ(colmap["cameras"].size(), input.cameras.size());
        const CameraModelInfo& info = camera_model_info(m);
        EXPECT_EQ(colmap["cameras"][0]["model"], info.colmap_name);
        EXPECT_EQ(colmap["cameras"][0]["param_names"], nlohmann::json(info.param_names));

        // COLMAP's defaults: principal point held, focal length and distortion refined (except
        // a camera used only by the gauge's fixed first image: held with its pose).
        for (std::size_t k = 0; k < input.cameras.size(); ++k) {
          SCOPED_TRACE("camera " + std::to_string(k));
          EXPECT_EQ(params_at(solved.cameras[k], info.principal_point),
                    params_at(input.cameras[k], info.principal_point));
          EXPECT_EQ(colmap["cameras"][k]["final"].get<std::vector<double>>(),
                    solved.cameras[k].params);
          if (camera_of_fixed_image(input, input.cameras[k].camera_id, {1})) continue;
          EXPECT_NE(params_at(solved.cameras[k], info.focal),
                    params_at(input.cameras[k], info.focal));
          if (!info.extra.empty()) {
            EXPECT_NE(params_at(solved.cameras[k], info.extra),
                      params_at(input.cameras[k], info.extra));
          }
        }
        // The gauge: the first image's pose unchanged; the others moved.
        EXPECT_LT((image_pose(solved, 0) - image_pose(input, 0)).norm(), 1e-12);
        EXPECT_GT((image_pose(solved, 3) - image_pose(input, 3)).norm(), 1e-6);
        // ERROR: each point's mean reprojection error at the solution.
        EXPECT_NE(solved.points3D[0].error, input.points3D[0].error);
        EXPECT_GT(solved.points3D[0].error, 0.0);

        // Trace rows = iterations; PLY: camera centres + points.
        std::istringstream trace(read_bytes(path(name + ".csv")));
        std::string line;
        int rows = -1;
        while (std::getline(trace, line)) ++rows;
        EXPECT_EQ(rows, report["iterations"]["total"].get<int>());
        for (const char* ply : {"_i.ply", "_f.ply"}) {
          EXPECT_THAT(read_bytes(path(name + ply)), HasSubstr("element vertex 66\n")) << ply;
        }
      }
    }
  }
}

TEST_F(ColmapToolsTest, RefineFlagsChooseTheIntrinsicsThatMove) {
  const ColmapModel input = small_colmap_model(CameraModel::kRadial, true);
  const std::string in = write_model("in", input);
  const CameraModelInfo& info = camera_model_info(CameraModel::kRadial);
  ProcessResult r =
      solve({"--input=" + in, "--output=" + path("pp"), "--refine_principal_point=true",
             "--refine_focal_length=false", "--report=" + path("pp.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  ColmapModel solved = read_colmap_model(path("pp"));
  EXPECT_NE(params_at(solved.cameras[0], info.principal_point),
            params_at(input.cameras[0], info.principal_point));
  EXPECT_EQ(params_at(solved.cameras[0], info.focal), params_at(input.cameras[0], info.focal));
  EXPECT_NE(params_at(solved.cameras[0], info.extra), params_at(input.cameras[0], info.extra));
  const nlohmann::json options = read_json(path("pp.json"))["colmap"]["options"];
  EXPECT_EQ(options["refine_principal_point"], true);
  EXPECT_EQ(options["refine_focal_length"], false);
  EXPECT_EQ(options["refine_extra_params"], true);

  r = solve({"--input=" + in, "--output=" + path("noextra"), "--refine_extra_params=false"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  solved = read_colmap_model(path("noextra"));
  EXPECT_EQ(params_at(solved.cameras[0], info.extra), params_at(input.cameras[0], info.extra));
  EXPECT_NE(params_at(solved.cameras[0], info.focal), params_at(input.cameras[0], info.focal));

  r = solve({"--input=" + in, "--output=" + path("none"), "--fix_intrinsics"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_EQ(read_colmap_model(path("none")).cameras[0].params, input.cameras[0].params);
}

TEST_F(ColmapToolsTest, FixImagesHoldsThoseImagesByIdOrName) {
  const ColmapModel input = small_colmap_model(CameraModel::kSimpleRadial, true);
  const std::string in = write_model("in", input);
  const ProcessResult r = solve({"--input=" + in, "--output=" + path("out"),
                                 "--fix_images=3, image_000005.jpg", "--report=" + path("r.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const ColmapModel solved = read_colmap_model(path("out"));
  for (std::size_t i : {0u, 2u, 4u}) {
    EXPECT_LT((image_pose(solved, i) - image_pose(input, i)).norm(), 1e-12) << i;
  }
  for (std::size_t i : {1u, 3u, 5u}) {
    EXPECT_GT((image_pose(solved, i) - image_pose(input, i)).norm(), 1e-6) << i;
  }
  EXPECT_EQ(read_json(path("r.json"))["colmap"]["options"]["fixed_images"],
            nlohmann::json({1, 3, 5}));
}

// --covariance on a COLMAP model: the images named by id or name, each entry with its image id,
// name and camera id, and the figures the library gives for the written solution.
TEST_F(ColmapToolsTest, CovarianceReportsImagesByIdOrNameAsTheLibraryEstimatesThem) {
  const ColmapModel input = small_colmap_model(CameraModel::kSimpleRadial, true);
  const std::string in = write_model("in", input);
  const ProcessResult r =
      solve({"--input=" + in, "--output=" + path("out"), "--covariance=" + path("c.json"),
             "--covariance_cameras=image_000004.jpg,2", "--report=" + path("r.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const nlohmann::json cov = read_json(path("c.json"));
  ASSERT_EQ(cov["cameras"].size(), 2u);
  EXPECT_EQ(cov["cameras"][0]["camera"], 1);
  EXPECT_EQ(cov["cameras"][0]["image_id"], 2);
  EXPECT_EQ(cov["cameras"][0]["image_name"], "image_000002.jpg");
  EXPECT_EQ(cov["cameras"][0]["camera_id"], 1);
  EXPECT_EQ(cov["cameras"][1]["image_id"], 4);
  EXPECT_THAT(cov["conventions"]["se3"].get<std::string>(), HasSubstr("+z"));
  EXPECT_EQ(cov["gauge"]["type"], "fix_first_camera");
  const nlohmann::json report = read_json(path("r.json"));
  EXPECT_TRUE(report["covariance"]["ok"].get<bool>());
  EXPECT_EQ(report["outputs"]["covariance"], path("c.json"));

  // The library on the written model, with ba_solve's defaults (se3_chart, COLMAP's refine
  // options; the gauge holds give way to the covariance gauge).
  BuildOptions build;
  build.parameterization = Parameterization::kSE3Chart;
  build.fix_principal_point = true;
  CovarianceOptions options;
  options.cameras = {1, 3};
  const CovarianceResult expected = estimate_camera_covariances(
      ba_scene_from_colmap(read_colmap_model(path("out"))), build, options);
  ASSERT_EQ(expected.cameras.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const Mat6& se3 = expected.cameras[static_cast<std::size_t>(k)].se3_cov;
    for (int a = 0; a < 6; ++a) {
      for (int b = 0; b < 6; ++b) {
        EXPECT_NEAR(cov["cameras"][k]["se3"]["covariance"][a][b].get<double>(), se3(a, b),
                    1e-9 * se3.norm())
            << k << " (" << a << ", " << b << ")";
      }
    }
  }
}

// --gauge=colmap holds the first pose and the second image's translation x: with a
// parameterization that stores t itself (quat: [t, q]) t_x stays exactly; --gauge=none frees
// both.
TEST_F(ColmapToolsTest, GaugeColmapHoldsTheFirstPoseAndTheSecondTranslationX) {
  const ColmapModel input = small_colmap_model(CameraModel::kPinhole, true);
  const std::string in = write_model("in", input);
  ProcessResult r = solve({"--input=" + in, "--output=" + path("colmap"), "--parameterization=quat",
                           "--report=" + path("r.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  ColmapModel solved = read_colmap_model(path("colmap"));
  EXPECT_LT((image_pose(solved, 0) - image_pose(input, 0)).norm(), 1e-12);
  EXPECT_NEAR(solved.images[1].tvec.x(), input.images[1].tvec.x(), 1e-12);
  EXPECT_GT(std::abs(solved.images[1].tvec.y() - input.images[1].tvec.y()), 1e-6);
  const nlohmann::json options = read_json(path("r.json"))["colmap"]["options"];
  EXPECT_EQ(options["gauge"], "colmap");
  EXPECT_EQ(options["fixed_images"], nlohmann::json({1}));
  EXPECT_EQ(options["held_translation_x_images"], nlohmann::json({2}));

  r = solve({"--input=" + in, "--output=" + path("none"), "--gauge=none"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  solved = read_colmap_model(path("none"));
  EXPECT_GT((image_pose(solved, 0) - image_pose(input, 0)).norm(), 1e-9);
}

TEST_F(ColmapToolsTest, InputFormatChoosesWhenBothArePresentAndOutputFormatConverts) {
  const ColmapModel a = small_colmap_model(CameraModel::kRadial, true, 5);
  const ColmapModel b = small_colmap_model(CameraModel::kRadial, true, 6);
  write_model("both", a, ColmapFormat::kBinary);
  write_model("both", b, ColmapFormat::kText);
  ProcessResult r =
      solve({"--input=" + path("both"), "--num_iterations=0", "--report=" + path("bin.json"),
             "--output=" + path("as_txt"), "--output_format=txt"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_THAT(r.output, HasSubstr("read the COLMAP binary"));
  EXPECT_EQ(read_json(path("bin.json"))["input"]["colmap_format"], "bin");
  EXPECT_EQ(colmap_formats_in(path("as_txt")), std::vector<ColmapFormat>{ColmapFormat::kText});
  // No iteration: the text output is the binary input (ERROR recomputed).
  EXPECT_EQ(read_colmap_model(path("as_txt")).points3D[3].xyz, a.points3D[3].xyz);

  r = solve({"--input=" + path("both"), "--input_format=txt", "--num_iterations=0",
             "--report=" + path("txt.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_THAT(r.output, HasSubstr("read the COLMAP text"));
  const nlohmann::json txt = read_json(path("txt.json"));
  EXPECT_EQ(txt["input"]["colmap_format"], "txt");
  EXPECT_NE(txt["initial_cost"], read_json(path("bin.json"))["initial_cost"]);
}

TEST_F(ColmapToolsTest, PerturbationFlagsPerturbTheStart) {
  const std::string in = write_model("in", small_colmap_model(CameraModel::kRadial, true, 5, 0));
  ProcessResult r = solve({"--input=" + in, "--report=" + path("plain.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  r = solve({"--input=" + in, "--rotation_sigma=1", "--point_sigma=0.05",
             "--report=" + path("perturbed.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const nlohmann::json plain = read_json(path("plain.json"));
  const nlohmann::json perturbed = read_json(path("perturbed.json"));
  EXPECT_GT(perturbed["initial_cost"].get<double>(), 10 * plain["initial_cost"].get<double>());
  EXPECT_EQ(perturbed["perturbation"]["rotation_sigma_deg"], 1.0);
  EXPECT_LT(perturbed["final_cost"].get<double>(), perturbed["initial_cost"].get<double>());
}

// Bad input: exit 2, a message naming the problem, and nothing written (no output folder, no
// report).
TEST_F(ColmapToolsTest, AModelWithoutObservationsIsWrittenAsReadWithAWarning) {
  ColmapModel model = small_colmap_model(CameraModel::kSimpleRadial, true);
  model.points3D.clear();
  for (ColmapImage& image : model.images) {
    for (ColmapPoint2D& p : image.points2D) p.point3D_id = kColmapInvalidPoint3DId;
  }
  model.build_index();
  const std::string input = write_model("no_observations", model);
  const ProcessResult r = solve({"--input=" + input, "--output=" + path("out")});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no keypoint has a 3D point: nothing to solve"));
  const ColmapModel back = read_colmap_model(path("out"));
  EXPECT_EQ(back.images.size(), model.images.size());
  EXPECT_EQ(back.num_points2D(), model.num_points2D());
  EXPECT_EQ(back.cameras[0].params, model.cameras[0].params);
  const ProcessResult usual =
      solve({"--input=" + write_model("usual", small_colmap_model(CameraModel::kPinhole, true))});
  EXPECT_THAT(usual.output, ::testing::Not(HasSubstr("nothing to solve")));
}

TEST_F(ColmapToolsTest, BadInputExitsTwoAndWritesNothing) {
  const ColmapModel model = small_colmap_model(CameraModel::kRadial, true);
  const std::string in = write_model("in", model, ColmapFormat::kText);
  fs::create_directories(path("full"));
  testing::write_bytes(path("full/keep.txt"), "mine");
  testing::write_bytes(path("file"), "mine");

  ColmapModel panorama = model;
  panorama.cameras[0].model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
  panorama.cameras[0].params = {640.0, 480.0};
  const std::string panorama_bin = write_model("panorama_bin", panorama, ColmapFormat::kBinary);
  const std::string panorama_txt = write_model("panorama_txt", panorama, ColmapFormat::kText);
  const std::string truncated = write_model("truncated", model, ColmapFormat::kBinary);
  const std::string points = truncated + "/points3D.bin";
  fs::resize_file(points, fs::file_size(points) - 13);
  const std::string truncated_txt = write_model("truncated_txt", model, ColmapFormat::kText);
  const std::string images_txt = read_bytes(truncated_txt + "/images.txt");
  testing::write_bytes(truncated_txt + "/images.txt",
                       images_txt.substr(0, images_txt.size() - images_txt.size() / 3));

  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> message;
    int exit_code = kExitBadInput;
  };
  const std::vector<Case> cases = {
      {{"--input=" + in, "--output=" + path("full")}, {"--output=", "not empty"}},
      {{"--input=" + in, "--output=" + path("file")}, {"--output=", "not a directory"}},
      {{"--input=" + panorama_bin, "--output=" + path("o")},
       {"cameras.bin", "camera 1", "EQUIRECTANGULAR", supported_colmap_camera_models()}},
      {{"--input=" + panorama_txt, "--output=" + path("o")},
       {"cameras.txt", "EQUIRECTANGULAR", supported_colmap_camera_models()}},
      {{"--input=" + truncated, "--output=" + path("o")}, {"points3D.bin"}},
      {{"--input=" + truncated_txt, "--output=" + path("o")}, {"images.txt"}},
      {{"--input=" + in, "--covariance=" + path("c.json"), "--covariance_cameras=nope.jpg"},
       {"--covariance_cameras=nope.jpg", "nope.jpg"}},
      {{"--input=" + in, "--fix_images=image_000099.jpg"}, {"--fix_images", "image_000099.jpg"}},
      {{"--input=" + in, "--gauge=first"}, {"--gauge=first"}},
      // Only text here: a missing file is an I/O error, as for BAL.
      {{"--input=" + in, "--input_format=bin"}, {"cameras.bin"}, kExitIoError},
      {{"--input=" + in, "--output_format=bin"}, {"--output_format needs --output"}},
      {{"--input=" + in, "--camera_model=pinhole"}, {"--camera_model"}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    args.push_back("--report=" + path("report.json"));
    SCOPED_TRACE(::testing::PrintToString(args));
    const ProcessResult r = solve(args);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.output;
    for (const std::string& m : c.message) EXPECT_THAT(r.output, HasSubstr(m));
    EXPECT_FALSE(fs::exists(path("o")));
    EXPECT_FALSE(fs::exists(path("report.json")));
  }
  EXPECT_THAT(list_dir(path("full")), ::testing::ElementsAre("keep.txt"));
  EXPECT_EQ(read_bytes(path("file")), "mine");
  // No temporary folder left next to the outputs.
  for (const std::string& name : list_dir(dir_)) EXPECT_NE(name[0], '.') << name;
}

TEST_F(ColmapToolsTest, ColmapFlagsAreRefusedOrKeptForBalInput) {
  GeneratorOptions g;
  g.num_cameras = 5;
  g.num_points = 60;
  g.seed = 4;
  BalScene scene = generate_scene(g);
  PerturbOptions p;
  p.rotation_sigma = 0.5;
  perturb_scene(&scene, p);
  write_bal(path("s.txt"), scene);
  for (const std::string flag :
       {"--input_format=bin", "--fix_images=1", "--gauge=colmap", "--output_format=txt",
        "--refine_sensor_from_rig=false", "--refine_rig_from_world=false"}) {
    const ProcessResult r = solve({"--input=" + path("s.txt"), flag});
    EXPECT_EQ(r.exit_code, kExitBadInput) << flag << r.output;
    EXPECT_THAT(r.output, HasSubstr(flag.substr(0, flag.find('=')))) << r.output;
  }
  // An explicit --refine_focal_length=false holds BAL's f; by default it is refined.
  ProcessResult r = solve({"--input=" + path("s.txt"), "--output=" + path("held.txt"),
                           "--refine_focal_length=false", "--gauge=none"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  r = solve({"--input=" + path("s.txt"), "--output=" + path("free.txt")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const BalScene held = read_bal(path("held.txt"));
  const BalScene free = read_bal(path("free.txt"));
  for (int c = 0; c < scene.num_cameras(); ++c) {
    EXPECT_EQ(held.cameras[c].f, scene.cameras[c].f);
    EXPECT_NE(held.cameras[c].k1, scene.cameras[c].k1);
    EXPECT_NE(free.cameras[c].f, scene.cameras[c].f);
  }
}

// A camera whose model has no image of a point it sees (here DIVISION's 1 − 4k·r² ≤ 0): ba_solve
// names the observation before solving, the solve fails (exit 3) and nothing is written.
TEST_F(ColmapToolsTest, AnObservationTheCameraCannotProjectIsNamedAndTheSolveFails) {
  ColmapModel model = small_colmap_model(CameraModel::kDivision, true);
  model.cameras[0].params[4] = 1e4;  // k
  const std::string in = write_model("in", model);
  const ProcessResult r =
      solve({"--input=" + in, "--output=" + path("out"), "--report=" + path("report.json")});
  EXPECT_EQ(r.exit_code, kExitSolverFailure) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ba_solve: warning: " + in + ": image " +
                                  std::to_string(model.images[0].image_id) + " (" +
                                  model.images[0].name + "), its keypoint of 3D point "));
  EXPECT_THAT(r.output, HasSubstr("camera 1 (DIVISION) has no image of the point"));
  EXPECT_THAT(r.output, HasSubstr("so the solve will fail"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("nan")));
  EXPECT_FALSE(fs::exists(path("out")));
  EXPECT_EQ(read_json(path("report.json"))["termination"]["type"], "FAILURE");
  // ba_compare warns the same way.
  const ProcessResult c = testing::run_tool_process(
      SE3BA_BA_COMPARE, {"--input=" + in, "--out_dir=" + path("cmp"),
                         "--gnuplot=", "--parameterizations=se3_chart,quat"});
  EXPECT_THAT(c.output, HasSubstr("ba_compare: warning: " + in + ": image "));
  EXPECT_THAT(c.output, HasSubstr("so every run will fail"));
}

TEST_F(ColmapToolsTest, BaCompareComparesParameterizationsOnAColmapModel) {
  const std::string in = write_model("in", small_colmap_model(CameraModel::kSimpleRadial, false));
  const ProcessResult r = testing::run_tool_process(
      SE3BA_BA_COMPARE, {"--input=" + in, "--out_dir=" + path("cmp"),
                         "--gnuplot=", "--parameterizations=se3_chart,quat,angle_axis_autodiff",
                         "--rotation_sigma=0.2"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_THAT(r.output, HasSubstr("read the COLMAP binary"));
  const nlohmann::json report = read_json(path("cmp/report.json"));
  EXPECT_EQ(report["input"]["format"], "colmap");
  EXPECT_EQ(report["input"]["num_images"], 6);
  ASSERT_EQ(report["runs"].size(), 3u);
  const double start = report["runs"][0]["initial_cost"].get<double>();
  for (const auto& run : report["runs"]) {
    // The identical start (each parameterization stores it in its own rounding).
    EXPECT_NEAR(run["initial_cost"].get<double>(), start, 1e-12 * start);
    EXPECT_LT(run["final_cost"].get<double>(), start);
    EXPECT_NEAR(run["final_cost"].get<double>(), report["best_final_cost"].get<double>(),
                1e-6 * start);
    EXPECT_TRUE(run.contains("colmap_cost_px"));
  }
  EXPECT_EQ(report["colmap"]["options"]["gauge"], "colmap");
  EXPECT_EQ(report["colmap"]["options"]["camera_block_used"], "joint");
  EXPECT_THAT(read_bytes(path("cmp/summary.md")), HasSubstr("COLMAP cameras, 6 images"));
  EXPECT_THAT(read_bytes(path("cmp/trace.csv")), HasSubstr("\nquat,"));
}

// COLMAP's own bundle_adjuster (same problem, same defaults and gauge) reaches the same cost;
// its "Final cost" is printed to 6 digits in px.
TEST_F(ColmapToolsTest, FinalCostMatchesColmapBundleAdjuster) {
  const std::string colmap = find_executable("colmap");
  if (colmap.empty()) GTEST_SKIP() << "colmap is not installed";
  for (CameraModel m : {CameraModel::kSimpleRadial, CameraModel::kOpenCV}) {
    SCOPED_TRACE(to_string(m));
    const std::string name = to_string(m);
    const std::string in = write_model("in_" + name, small_colmap_model(m, true));
    fs::create_directories(path("colmap_" + name));
    const ProcessResult c = run_process(testing::colmap_command(
        path("colmap_log"),
        {"bundle_adjuster", "--input_path", in, "--output_path", path("colmap_" + name)}));
    ASSERT_EQ(c.exit_code, 0) << c.output;
    const std::size_t at = c.output.find("Final cost : ");
    ASSERT_NE(at, std::string::npos) << c.output;
    const double colmap_final_px = std::stod(c.output.substr(at + 13));
    ASSERT_NE(c.output.find(" [px]", at), std::string::npos) << c.output;
    const ProcessResult r =
        solve({"--input=" + in, "--report=" + path(name + ".json"), "--function_tolerance=1e-12",
               "--gradient_tolerance=1e-14", "--parameter_tolerance=1e-12"});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const double ours = read_json(path(name + ".json"))["colmap"]["cost_px"]["final"].get<double>();
    EXPECT_NEAR(ours, colmap_final_px, 1e-5 * colmap_final_px + 1e-6);
    // The same solution: the intrinsics agree, and so does the shape of the camera layout
    // (COLMAP normalizes the scene after its solve, a similarity; it also writes the images in
    // its own order).
    const ColmapModel theirs = read_colmap_model(path("colmap_" + name));
    const ProcessResult w =
        solve({"--input=" + in, "--output=" + path("ours_" + name), "--function_tolerance=1e-12",
               "--gradient_tolerance=1e-14", "--parameter_tolerance=1e-12"});
    ASSERT_EQ(w.exit_code, kExitOk) << w.output;
    const ColmapModel mine = read_colmap_model(path("ours_" + name));
    ASSERT_EQ(theirs.cameras.size(), 1u);
    for (std::size_t k = 0; k < mine.cameras[0].params.size(); ++k) {
      EXPECT_NEAR(theirs.cameras[0].params[k], mine.cameras[0].params[k],
                  1e-5 * std::abs(mine.cameras[0].params[k]) + 1e-7)
          << k;
    }
    const std::vector<Vec3> a = camera_centers(ba_scene_from_colmap(theirs));
    const std::vector<Vec3> b = camera_centers(ba_scene_from_colmap(mine));
    ASSERT_EQ(a.size(), b.size());
    const auto centre = [](const ColmapModel& m, const std::vector<Vec3>& c, std::uint32_t id) {
      return c[static_cast<std::size_t>(m.image_index(id))];
    };
    const double unit_a = (centre(theirs, a, 1) - centre(theirs, a, 2)).norm();
    const double unit_b = (centre(mine, b, 1) - centre(mine, b, 2)).norm();
    for (std::uint32_t id = 3; id <= mine.images.size(); ++id) {
      EXPECT_NEAR((centre(theirs, a, 1) - centre(theirs, a, id)).norm() / unit_a,
                  (centre(mine, b, 1) - centre(mine, b, id)).norm() / unit_b, 1e-6)
          << id;
    }
  }
}

TEST_F(ColmapToolsTest, SolvesTheStatue40Model) {
  if (!fs::exists(kStatue40 + "/points3D.bin")) GTEST_SKIP() << kStatue40 << " is absent";
  const ProcessResult r =
      solve({"--input=" + kStatue40, "--output=" + path("out"), "--report=" + path("r.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const nlohmann::json report = read_json(path("r.json"));
  const double initial = report["initial_cost"].get<double>();
  const double final_cost = report["final_cost"].get<double>();
  // COLMAP 3.8's bundle_adjuster: 49638.664421 → 49628.340152 (../shared/data/colmap/README.md).
  EXPECT_NEAR(initial, 49638.664421, 1e-6);
  EXPECT_LT(final_cost, initial);
  EXPECT_NEAR(final_cost, 49628.340152, 1e-6 * 49628.340152 * 5);
  EXPECT_EQ(report["colmap"]["counts"]["images"], 40);
  EXPECT_EQ(report["colmap"]["cameras"][0]["model"], "SIMPLE_RADIAL");
  const ColmapModel solved = read_colmap_model(path("out"));
  EXPECT_EQ(solved.images.size(), 40u);
  EXPECT_EQ(solved.points3D.size(), 9066u);
  EXPECT_EQ(solved.num_observations(), 37739u);
  EXPECT_EQ(solved.num_points2D(), 111735u);
}

}  // namespace
}  // namespace se3ba
