// The COLMAP pieces of the apps and problems, in process: generate_colmap_model, the input /
// output helpers of apps/colmap_app.h, perturb_ba_scene, the report figures, the statistics, and
// the PLY writer for camera centres and points.
#include "apps/colmap_app.h"

#include <ceres/rotation.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "apps/app_common.h"
#include "colmap_test_util.h"
#include "common/files.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using testing::colmap_test_models;
using ::testing::HasSubstr;
using testing::list_dir;
using testing::read_bytes;

class ColmapAppTest : public testing::ScratchDirTest {
 protected:
  ColmapAppTest() : ScratchDirTest("se3ba_colmap_app_") {}
};

GeneratorOptions ring(int cameras, int points, std::uint32_t seed) {
  GeneratorOptions g;
  g.layout = "ring";
  g.num_cameras = cameras;
  g.num_points = points;
  g.seed = seed;
  return g;
}

TEST(GenerateColmapModel, EveryModelSharedAndPerImageHoldsTogether) {
  for (CameraModel m : colmap_test_models()) {
    for (bool shared : {true, false}) {
      SCOPED_TRACE(to_string(m) + (shared ? " shared" : " per image"));
      const ColmapModel model = generate_colmap_model(ring(5, 40, 3), m, shared);
      ASSERT_NO_THROW(validate_colmap_model(model, "generated"));
      ASSERT_EQ(model.images.size(), 5u);
      ASSERT_EQ(model.points3D.size(), 40u);
      ASSERT_EQ(model.cameras.size(), shared ? 1u : 5u);
      const CameraModelInfo& info = camera_model_info(m);
      std::set<double> focals;
      for (const ColmapCamera& camera : model.cameras) {
        EXPECT_EQ(camera.model_id, info.colmap_id);
        ASSERT_EQ(camera.params.size(), static_cast<std::size_t>(info.num_params));
        // Principal point at the image centre.
        EXPECT_EQ(camera.params[info.principal_point[0]], 0.5 * camera.width);
        EXPECT_EQ(camera.params[info.principal_point[1]], 0.5 * camera.height);
        focals.insert(camera.params[info.focal[0]]);
        for (int k : info.extra) EXPECT_NE(camera.params[k], 0.0) << "mild distortion";
      }
      EXPECT_EQ(focals.size(), model.cameras.size()) << "per-image cameras differ";
      EXPECT_EQ(model.images[0].name, "image_000001.jpg");
      EXPECT_EQ(model.images[4].name, "image_000005.jpg");
      for (const ColmapImage& image : model.images) {
        EXPECT_EQ(image.camera_id, shared ? 1u : image.image_id);
        int unmatched = 0;
        for (const ColmapPoint2D& p : image.points2D) {
          unmatched += p.has_point3D() ? 0 : 1;
          const ColmapCamera& camera = model.cameras[model.camera_index(image.camera_id)];
          EXPECT_GE(p.xy.x(), 0.0);
          EXPECT_LE(p.xy.x(), static_cast<double>(camera.width));
          EXPECT_GE(p.xy.y(), 0.0);
          EXPECT_LE(p.xy.y(), static_cast<double>(camera.height));
        }
        EXPECT_EQ(unmatched, 5);
        EXPECT_NEAR(image.qvec.norm(), 1.0, 1e-15);
        EXPECT_GE(image.qvec[0], 0.0);
      }
      std::set<int> reds;
      for (const ColmapPoint3D& p : model.points3D) {
        reds.insert(p.rgb[0]);
        EXPECT_GE(p.track.size(), 2u);
      }
      EXPECT_GT(reds.size(), 10u) << "colours are drawn";
      // ERROR is the mean |noise| over the track: what update_colmap_model recomputes.
      const BaProblem problem(ba_scene_from_colmap(model), BuildOptions{});
      ColmapModel recomputed = model;
      update_colmap_model(problem, &recomputed);
      for (std::size_t j = 0; j < model.points3D.size(); ++j) {
        ASSERT_NEAR(recomputed.points3D[j].error, model.points3D[j].error, 1e-9) << j;
        ASSERT_GT(model.points3D[j].error, 0.0);
      }
      EXPECT_NEAR(problem.rms_reprojection_error_px(), 0.5 * std::sqrt(2.0), 0.1);
    }
  }
}

TEST(GenerateColmapModel, IsDeterministicAndSeedDependent) {
  const ColmapModel a = generate_colmap_model(ring(4, 30, 9), CameraModel::kOpenCV, false);
  const ColmapModel b = generate_colmap_model(ring(4, 30, 9), CameraModel::kOpenCV, false);
  const ColmapModel c = generate_colmap_model(ring(4, 30, 10), CameraModel::kOpenCV, false);
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  for (std::size_t j = 0; j < a.points3D.size(); ++j) {
    EXPECT_EQ(a.points3D[j].xyz, b.points3D[j].xyz);
    EXPECT_EQ(a.points3D[j].rgb, b.points3D[j].rgb);
    EXPECT_EQ(a.points3D[j].error, b.points3D[j].error);
  }
  for (std::size_t i = 0; i < a.images.size(); ++i) {
    ASSERT_EQ(a.images[i].points2D.size(), b.images[i].points2D.size());
    for (std::size_t k = 0; k < a.images[i].points2D.size(); ++k) {
      EXPECT_EQ(a.images[i].points2D[k].xy, b.images[i].points2D[k].xy);
    }
  }
  EXPECT_NE(a.points3D[0].xyz, c.points3D[0].xyz);
}

TEST(GenerateColmapModel, PosesAreBalPosesTurnedByF) {
  const GeneratorOptions g = ring(4, 30, 2);
  const BalScene bal = generate_scene(g);
  const ColmapModel model = generate_colmap_model(g, CameraModel::kRadial, true);
  for (std::size_t i = 0; i < bal.cameras.size(); ++i) {
    const BalCamera& c = bal.cameras[i];
    EXPECT_NEAR(model.images[i].tvec.x(), c.t.x(), 1e-12);
    EXPECT_NEAR(model.images[i].tvec.y(), -c.t.y(), 1e-12);
    EXPECT_NEAR(model.images[i].tvec.z(), -c.t.z(), 1e-12);
    // Same centre: F changes the camera frame, not where the camera is.
    const BaScene scene = ba_scene_from_colmap(model);
    EXPECT_LT((camera_centers(scene)[i] - bal_camera_center(c)).norm(), 1e-12);
  }
}

TEST(GenerateColmapModel, RefusesTheBalModelAndBadOptions) {
  EXPECT_THROW(generate_colmap_model(ring(4, 30, 1), CameraModel::kBal, true), InvalidValueError);
  GeneratorOptions bad = ring(4, 30, 1);
  bad.num_cameras = 0;
  EXPECT_THROW(generate_colmap_model(bad, CameraModel::kRadial, true), InvalidValueError);
}

TEST_F(ColmapAppTest, InputDetectionAndFormatFlag) {
  EXPECT_TRUE(is_colmap_input(dir_.string()));
  EXPECT_FALSE(is_colmap_input(path("missing")));
  EXPECT_FALSE(is_colmap_input(""));
  testing::write_bytes(path("scene.txt"), "0 0 0\n");
  EXPECT_FALSE(is_colmap_input(path("scene.txt")));
  EXPECT_EQ(parse_colmap_format_flag("", "input_format"), std::nullopt);
  EXPECT_EQ(parse_colmap_format_flag("bin", "input_format"), ColmapFormat::kBinary);
  EXPECT_EQ(parse_colmap_format_flag("txt", "input_format"), ColmapFormat::kText);
  try {
    parse_colmap_format_flag("text", "output_format");
    FAIL() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--output_format=text"));
    EXPECT_THAT(e.what(), HasSubstr("bin or txt"));
  }
  EXPECT_THAT(describe_colmap_format(ColmapFormat::kText), HasSubstr("points3D.txt"));
}

TEST_F(ColmapAppTest, OutputDirectoryChecks) {
  EXPECT_NO_THROW(check_colmap_output_dir(path("new"), "output"));
  EXPECT_NO_THROW(check_colmap_output_dir(path("new") + "/", "output"));
  fs::create_directories(path("empty"));
  EXPECT_NO_THROW(check_colmap_output_dir(path("empty"), "output"));
  EXPECT_THROW(check_colmap_output_dir(path("missing/new"), "output"), FileIoError);
  testing::write_bytes(path("file"), "x");
  EXPECT_THROW(check_colmap_output_dir(path("file"), "output"), UsageError);
  fs::create_directories(path("full"));
  testing::write_bytes(path("full/x"), "x");
  try {
    check_colmap_output_dir(path("full"), "output");
    FAIL() << "no UsageError";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--output=" + path("full")));
    EXPECT_THAT(e.what(), HasSubstr("not empty"));
  }
}

TEST_F(ColmapAppTest, WriteOutputIntoNewAndEmptyDirectoriesLeavesNoTemporary) {
  const ColmapModel model = generate_colmap_model(ring(3, 20, 4), CameraModel::kPinhole, true);
  write_colmap_output(path("new/"), model, ColmapFormat::kText);
  EXPECT_THAT(list_dir(path("new")),
              ::testing::ElementsAre("cameras.txt", "images.txt", "points3D.txt"));
  fs::create_directories(path("empty"));
  write_colmap_output(path("empty"), model, ColmapFormat::kBinary);
  EXPECT_THAT(list_dir(path("empty")),
              ::testing::ElementsAre("cameras.bin", "images.bin", "points3D.bin"));
  EXPECT_THAT(list_dir(dir_), ::testing::ElementsAre("empty", "new"));
  const ColmapModel back = read_colmap_model(path("empty"));
  EXPECT_EQ(back.points3D.size(), model.points3D.size());
  // An invalid model: nothing is written, no temporary is left.
  ColmapModel invalid = model;
  invalid.images[0].camera_id = 99;
  EXPECT_THROW(write_colmap_output(path("bad"), invalid, ColmapFormat::kBinary), FileFormatError);
  EXPECT_THAT(list_dir(dir_), ::testing::ElementsAre("empty", "new"));
}

TEST_F(ColmapAppTest, InputSceneNamesTheFileAndAnUnsupportedModel) {
  ColmapModel model = generate_colmap_model(ring(3, 20, 4), CameraModel::kRadial, true);
  model.cameras[0].model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
  model.cameras[0].params = {640.0, 480.0};
  write_colmap_output(path("panorama"), model, ColmapFormat::kText);
  const ColmapInput input = read_colmap_input(path("panorama"), std::nullopt);
  EXPECT_EQ(input.format, ColmapFormat::kText);
  try {
    colmap_input_scene(input);
    FAIL() << "no InvalidValueError";
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cameras.txt: camera 1 (record 1 of 1)"));
    EXPECT_THAT(e.what(), HasSubstr("EQUIRECTANGULAR"));
    EXPECT_THAT(e.what(), HasSubstr(supported_colmap_camera_models()));
  }
  model.cameras[0].model_id = find_colmap_camera_model("RADIAL")->id;
  model.cameras[0].params.resize(5);
  model.cameras[0].params[0] = -1;  // fx
  write_colmap_output(path("negative"), model, ColmapFormat::kBinary);
  try {
    colmap_input_scene(read_colmap_input(path("negative"), std::nullopt));
    FAIL() << "no InvalidValueError";
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith(path("negative") +
                                                "/cameras.bin: camera 1 (record 1 of 1) (RADIAL)"));
  }
}

TEST_F(ColmapAppTest, AnUnusedCameraOfAnUnsupportedModelIsLeftOutAndKept) {
  ColmapModel model = generate_colmap_model(ring(4, 30, 4), CameraModel::kPinhole, false);
  // Camera 2 becomes an EQUIRECTANGULAR panorama that no image uses; image 2 moves to camera 3.
  ColmapCamera& panorama = model.cameras[1];
  panorama.model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
  panorama.params = {320, 240};
  model.images[1].camera_id = model.cameras[2].camera_id;
  write_colmap_output(path("unused_panorama"), model, ColmapFormat::kText);
  const ColmapInput input = read_colmap_input(path("unused_panorama"), std::nullopt);
  const BaScene scene = colmap_input_scene(input);
  ASSERT_EQ(scene.intrinsics.size(), 3u);  // cameras 1, 3 and 4
  const std::vector<int> expected_block = {0, 1, 1, 2};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(scene.images[i].intrinsics, expected_block[i]) << "image " << i;
    const ColmapCamera& camera = input.model.cameras[static_cast<std::size_t>(
        input.model.camera_index(input.model.images[i].camera_id))];
    EXPECT_EQ(scene.intrinsics[static_cast<std::size_t>(expected_block[i])].params, camera.params);
  }
  // The solution goes back to the supported cameras; the panorama stays as it was.
  BaProblem problem(scene, BuildOptions{});
  double* block = problem.intrinsics_parameters(1);
  block[0] += 5.0;  // camera 3's fx
  ColmapModel written = input.model;
  update_colmap_model(problem, &written);
  EXPECT_EQ(written.cameras[1].params, input.model.cameras[1].params);
  EXPECT_EQ(written.cameras[1].model_id, input.model.cameras[1].model_id);
  EXPECT_EQ(written.cameras[2].params[0], input.model.cameras[2].params[0] + 5.0);
  EXPECT_EQ(written.cameras[0].params, input.model.cameras[0].params);

  // Used by an image, the same camera is refused.
  model.images[1].camera_id = panorama.camera_id;
  write_colmap_output(path("used_panorama"), model, ColmapFormat::kText);
  EXPECT_THROW(colmap_input_scene(read_colmap_input(path("used_panorama"), std::nullopt)),
               InvalidValueError);
}

// ba_scene_from_colmap's checks, without and with the origin that names the folder and file.
TEST(ColmapScene, ChecksEveryCameraAndNamesItsRecordAndOrigin) {
  const ColmapModel good = generate_colmap_model(ring(3, 20, 5), CameraModel::kRadial, false);
  const ColmapOrigin origin{"some/model", ColmapFormat::kText};
  const auto message = [](const ColmapModel& m, const ColmapOrigin* o) -> std::string {
    try {
      ba_scene_from_colmap(m, o);
    } catch (const InvalidValueError& e) {
      return e.what();
    }
    return "no InvalidValueError";
  };
  ASSERT_EQ(good.cameras.size(), 3u);
  EXPECT_NO_THROW(ba_scene_from_colmap(good, &origin));

  ColmapModel unsupported = good;  // image 2's camera becomes EQUIRECTANGULAR
  unsupported.cameras[1].model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
  unsupported.cameras[1].params = {640.0, 480.0};
  const std::string id = std::to_string(unsupported.cameras[1].camera_id);
  EXPECT_THAT(message(unsupported, nullptr),
              ::testing::StartsWith("camera " + id +
                                    " (record 2 of 3): camera model EQUIRECTANGULAR "
                                    "is not supported; supported: " +
                                    supported_colmap_camera_models()));
  EXPECT_THAT(message(unsupported, &origin),
              ::testing::StartsWith("some/model/cameras.txt: camera " + id + " (record 2 of 3)"));
  const ColmapOrigin slash{"some/model/", ColmapFormat::kBinary};
  EXPECT_THAT(message(unsupported, &slash),
              ::testing::StartsWith("some/model/cameras.bin: camera " + id + " (record 2 of 3)"));

  // A focal length <= 0 is refused, also in a camera no image uses.
  ColmapModel zero_focal = good;
  zero_focal.cameras[2].params[0] = 0.0;
  zero_focal.images[2].camera_id = zero_focal.cameras[0].camera_id;
  const std::string zero_id = std::to_string(zero_focal.cameras[2].camera_id);
  EXPECT_THAT(message(zero_focal, nullptr),
              ::testing::StartsWith("camera " + zero_id + " (record 3 of 3) (RADIAL): "));
  EXPECT_THAT(message(zero_focal, &origin),
              ::testing::StartsWith("some/model/cameras.txt: camera " + zero_id));
  ColmapModel negative = good;
  negative.cameras[0].params[0] = -1.0;
  EXPECT_THAT(message(negative, &origin),
              HasSubstr("cameras.txt: camera " + std::to_string(negative.cameras[0].camera_id) +
                        " (record 1 of 3) (RADIAL)"));

  // check_colmap_camera_params alone (ba_solve's check of the solved model) skips the cameras of
  // models se3ba does not support and names the record of the first bad one.
  EXPECT_NO_THROW(check_colmap_camera_params(good));
  ColmapModel solved = unsupported;  // its EQUIRECTANGULAR camera is skipped
  EXPECT_NO_THROW(check_colmap_camera_params(solved));
  solved.cameras[2].params[0] = -3.0;
  EXPECT_THROW(check_colmap_camera_params(solved), InvalidValueError);
  try {
    check_colmap_camera_params(solved);
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(),
                ::testing::StartsWith("camera " + std::to_string(solved.cameras[2].camera_id) +
                                      " (record 3 of 3) (RADIAL): "));
  }

  // The model's other faults name the folder.
  ColmapModel missing_camera = good;
  missing_camera.images[0].camera_id = 77;
  missing_camera.build_index();
  EXPECT_THAT(message(missing_camera, &origin),
              ::testing::StartsWith("some/model: image " +
                                    std::to_string(missing_camera.images[0].image_id) +
                                    ": camera 77 does not exist"));
  ColmapModel missing_point = good;
  for (ColmapPoint2D& p : missing_point.images[1].points2D) {
    if (p.has_point3D()) {
      p.point3D_id = 123456;
      break;
    }
  }
  EXPECT_THAT(message(missing_point, &origin),
              ::testing::StartsWith("some/model: image " +
                                    std::to_string(missing_point.images[1].image_id) +
                                    ": a keypoint claims 3D point 123456"));
  EXPECT_THAT(message(missing_point, nullptr), ::testing::StartsWith("image "));
}

TEST(PerturbBaScene, ZeroSigmaIsIdentityAndMatchesPerturbScene) {
  const ColmapModel model = generate_colmap_model(ring(5, 30, 6), CameraModel::kRadial, true);
  const BaScene scene = ba_scene_from_colmap(model);
  BaScene same = scene;
  perturb_ba_scene(&same, PerturbOptions{});
  for (int i = 0; i < scene.num_images(); ++i) {
    EXPECT_EQ(same.images[i].T_cam_world, scene.images[i].T_cam_world);
  }
  EXPECT_EQ(same.points, scene.points);

  PerturbOptions p;
  p.rotation_sigma = 1.0;
  p.translation_sigma = 0.1;
  p.point_sigma = 0.1;
  p.seed = 11;
  BaScene perturbed = scene;
  perturb_ba_scene(&perturbed, p);
  // perturb_scene on the same poses held as BAL cameras: the same centres and points.
  BalScene bal;
  for (const BaImage& image : scene.images) {
    BalCamera c;
    const Mat3 R = image.T_cam_world.leftCols<3>();
    ceres::RotationMatrixToAngleAxis(R.data(), c.angle_axis.data());
    c.t = image.T_cam_world.col(3);
    bal.cameras.push_back(c);
  }
  bal.points = scene.points;
  perturb_scene(&bal, p);
  const std::vector<Vec3> centers = camera_centers(perturbed);
  for (int i = 0; i < scene.num_images(); ++i) {
    EXPECT_LT((centers[i] - bal_camera_center(bal.cameras[i])).norm(), 1e-12) << i;
    EXPECT_GT((centers[i] - camera_centers(scene)[i]).norm(), 1e-3) << i;
  }
  EXPECT_EQ(perturbed.points, bal.points);
  EXPECT_EQ(perturbed.observations.size(), scene.observations.size());
}

TEST(ColmapFigures, CostUnitCentresBehindAndMeanError) {
  EXPECT_DOUBLE_EQ(colmap_cost_px(50.0, 200), 0.5);
  EXPECT_TRUE(std::isnan(colmap_cost_px(1.0, 0)));
  EXPECT_TRUE(std::isnan(colmap_cost_px(-1.0, 10)));

  const ColmapModel model = generate_colmap_model(ring(4, 30, 8), CameraModel::kSimpleRadial, true);
  BaScene scene = ba_scene_from_colmap(model);
  EXPECT_EQ(count_behind_camera(scene), 0);
  scene.points[0] = -scene.points[0] * 50.0;  // far behind every ring camera
  EXPECT_GT(count_behind_camera(scene), 0);

  const BaProblem problem(ba_scene_from_colmap(model), BuildOptions{});
  const std::vector<double> errors = problem.reprojection_errors_px();
  double sum = 0;
  for (double e : errors) sum += e;
  EXPECT_DOUBLE_EQ(
      reprojection_error_means_px(problem, ba_scene_from_colmap(model)).per_observation_px,
      sum / errors.size());
  const std::vector<Vec3> centers = camera_centers(ba_scene_from_colmap(model));
  ASSERT_EQ(centers.size(), 4u);
  EXPECT_NEAR(centers[0].head<2>().norm(), 10.0, 0.5);  // the ring's radius
}

TEST(ColmapFigures, MeanPointErrorIsTheMeanOfTheWrittenErrors) {
  const ColmapModel model = generate_colmap_model(ring(5, 40, 8), CameraModel::kOpenCV, true);
  BaScene scene = ba_scene_from_colmap(model);
  for (Vec3& p : scene.points) p += Vec3(0.01, -0.02, 0.015);  // errors of a few px
  // Tracks of different lengths: even points lose their first two observations.
  std::vector<BalObservation> kept;
  std::map<int, int> dropped;
  for (const BalObservation& o : scene.observations) {
    if (o.point % 2 == 0 && dropped[o.point] < 2) {
      ++dropped[o.point];
      continue;
    }
    kept.push_back(o);
  }
  scene.observations = kept;
  const BaProblem problem(scene, BuildOptions{});
  // By hand: each point's mean |r| over its track, then the mean over the points.
  const std::vector<double> errors = problem.reprojection_errors_px();
  std::map<int, std::pair<double, int>> per_point;
  for (std::size_t o = 0; o < errors.size(); ++o) {
    auto& [sum, count] = per_point[scene.observations[o].point];
    sum += errors[o];
    ++count;
  }
  double by_hand = 0;
  for (const auto& [point, sum_count] : per_point) by_hand += sum_count.first / sum_count.second;
  by_hand /= static_cast<double>(per_point.size());
  const ReprojectionErrorMeans means = reprojection_error_means_px(problem, scene);
  const double mean_point = means.per_point_px;
  double sum = 0;
  for (double e : errors) sum += e;
  EXPECT_DOUBLE_EQ(means.per_observation_px, sum / errors.size());
  EXPECT_NEAR(mean_point, by_hand, 1e-12 * by_hand);
  // The same as model_analyzer's figure for the model ba_solve writes: the mean stored ERROR.
  ColmapModel written = model;
  update_colmap_model(problem, &written);
  const ColmapStats stats = compute_colmap_stats({"dir", written, ColmapFormat::kBinary});
  EXPECT_NEAR(mean_point, stats.mean_reprojection_error_px, 1e-12 * mean_point);
  // Tracks of different lengths weigh differently than in the mean over the observations.
  EXPECT_GT(std::abs(mean_point - means.per_observation_px), 1e-6 * mean_point);
  // The per-point means themselves; a point without observations has none.
  const std::vector<std::optional<double>> point_means = mean_point_errors_px(scene, errors);
  ASSERT_EQ(point_means.size(), scene.points.size());
  for (const auto& [point, sum_count] : per_point) {
    ASSERT_TRUE(point_means[static_cast<std::size_t>(point)].has_value());
    EXPECT_DOUBLE_EQ(*point_means[static_cast<std::size_t>(point)],
                     sum_count.first / sum_count.second);
  }
  BaScene lone = scene;
  lone.points.push_back(Vec3(0, 0, 0));  // a point no observation refers to
  EXPECT_FALSE(mean_point_errors_px(lone, errors).back().has_value());
}

TEST(ColmapFigures, CamerasJsonAndInputJson) {
  const ColmapModel initial = generate_colmap_model(ring(3, 20, 8), CameraModel::kPinhole, false);
  ColmapModel final_model = initial;
  final_model.cameras[1].params[0] += 1.0;
  const nlohmann::json cameras = colmap_cameras_json(initial, final_model);
  ASSERT_EQ(cameras.size(), 3u);
  EXPECT_EQ(cameras[1]["camera_id"], 2);
  EXPECT_EQ(cameras[1]["model"], "PINHOLE");
  EXPECT_EQ(cameras[1]["param_names"], nlohmann::json({"fx", "fy", "cx", "cy"}));
  EXPECT_EQ(cameras[1]["final"][0].get<double>(), initial.cameras[1].params[0] + 1.0);
  EXPECT_EQ(cameras[1]["initial"][0].get<double>(), initial.cameras[1].params[0]);
  ColmapInput input{"dir", initial, ColmapFormat::kText};
  const nlohmann::json json = colmap_input_json(input);
  EXPECT_EQ(json["format"], "colmap");
  EXPECT_EQ(json["colmap_format"], "txt");
  EXPECT_EQ(json["num_cameras"], 3);
  EXPECT_EQ(json["num_images"], 3);
  EXPECT_EQ(json["num_points"], 20);
  EXPECT_EQ(json["num_observations"], initial.num_observations());
  EXPECT_EQ(json["num_points2D"], initial.num_points2D());
  EXPECT_FALSE(json.contains("num_rigs"));
  add_one_rig_per_camera(&input.model);
  const nlohmann::json with_rigs = colmap_input_json(input);
  EXPECT_EQ(with_rigs["num_rigs"], 3);
  EXPECT_EQ(with_rigs["num_frames"], 3);
}

TEST(ColmapStats, ModelAnalyzerFiguresAndTheRecomputedError) {
  ColmapModel model = generate_colmap_model(ring(4, 30, 8), CameraModel::kRadial, true);
  model.points3D[0].error = -1;  // "no error": left out of the mean, as COLMAP does
  double sum = 0;
  for (std::size_t j = 1; j < model.points3D.size(); ++j) sum += model.points3D[j].error;
  const ColmapStats s = compute_colmap_stats({"dir", model, ColmapFormat::kBinary});
  EXPECT_EQ(s.num_cameras, 1);
  EXPECT_EQ(s.num_images, 4);
  EXPECT_EQ(s.num_registered_images, 4);
  EXPECT_EQ(s.num_points, 30);
  EXPECT_EQ(s.num_observations, static_cast<long long>(model.num_observations()));
  EXPECT_EQ(s.num_points2D, static_cast<long long>(model.num_points2D()));
  EXPECT_DOUBLE_EQ(s.mean_track_length, static_cast<double>(model.num_observations()) / 30);
  EXPECT_DOUBLE_EQ(s.mean_observations_per_image,
                   static_cast<double>(model.num_observations()) / 4);
  EXPECT_NEAR(s.mean_reprojection_error_px, sum / 29, 1e-12);
  ASSERT_TRUE(s.recomputed);
  const BaProblem problem(ba_scene_from_colmap(model), BuildOptions{});
  EXPECT_NEAR(s.cost, problem.cost(), 1e-12 * problem.cost());
  EXPECT_NEAR(s.recomputed_rms_px, problem.rms_reprojection_error_px(), 1e-12);
  EXPECT_DOUBLE_EQ(s.cost_px, std::sqrt(s.cost / (2.0 * model.num_observations())));
  const std::string text = format_colmap_stats(s);
  EXPECT_THAT(text, HasSubstr("Registered images: 4\n"));
  EXPECT_THAT(text, HasSubstr("Mean track length: "));
  EXPECT_EQ(colmap_stats_json(s)["recomputed"]["cost"].get<double>(), s.cost);

  model.cameras[0].model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
  model.cameras[0].params = {640.0, 480.0};
  const ColmapStats unsupported = compute_colmap_stats({"dir", model, ColmapFormat::kBinary});
  EXPECT_FALSE(unsupported.recomputed);
  EXPECT_THAT(unsupported.not_recomputed_reason, HasSubstr("EQUIRECTANGULAR"));
  EXPECT_EQ(unsupported.num_points, 30);
  EXPECT_THAT(format_colmap_stats(unsupported), HasSubstr("n/a"));
}

// scene_residuals, from the camera models alone, is what the problem's costs evaluate: |r| per
// observation to rounding, for every COLMAP model, shared and per image, and with rigs.
TEST_F(ColmapAppTest, SceneResidualsAreTheProblemsResiduals) {
  std::vector<ColmapModel> models;
  for (CameraModel m : colmap_test_models()) {
    for (bool shared : {true, false}) models.push_back(testing::small_colmap_model(m, shared));
  }
  models.push_back(generate_colmap_rig_model(ring(6, 40, 3), CameraModel::kOpenCV, 3));
  for (const ColmapModel& model : models) {
    const BaScene scene = ba_scene_from_colmap(model);
    const SceneResiduals r = scene_residuals(scene);
    EXPECT_EQ(r.first_unprojectable, -1);
    const std::vector<double> expected = BaProblem(scene, BuildOptions{}).reprojection_errors_px();
    ASSERT_EQ(r.residuals.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      ASSERT_NEAR(r.residuals[k].norm(), expected[k], 1e-9 * (1.0 + expected[k]))
          << model.cameras[0].model_id << " observation " << k;
    }
  }
}

// A division camera with a large positive k has no image of points far off its axis
// (1 − 4k·r² ≤ 0), and a point at a camera's centre has none in any model: the first such
// observation is found and named, and the stats say why they cannot recompute the error.
TEST_F(ColmapAppTest, FindsAndNamesTheFirstObservationItsCameraCannotProject) {
  ColmapModel model = generate_colmap_model(ring(4, 30, 8), CameraModel::kDivision, true);
  EXPECT_EQ(first_unprojectable_observation(ba_scene_from_colmap(model)), -1);
  model.cameras[0].params[4] = 1e4;  // k: only points within r < 0.005 of the axis project
  const BaScene scene = ba_scene_from_colmap(model);
  const int k = first_unprojectable_observation(scene);
  ASSERT_EQ(k, 0);
  const std::string what = describe_unprojectable_observation(model, scene, k);
  EXPECT_THAT(what,
              ::testing::StartsWith("image " + std::to_string(model.images[0].image_id) + " (" +
                                    model.images[0].name + "), its keypoint of 3D point "));
  EXPECT_THAT(what, HasSubstr("camera 1 (DIVISION) has no image of the point"));
  EXPECT_THAT(what, HasSubstr("outside the camera model's domain"));
  const ColmapStats stats = compute_colmap_stats({"dir", model, ColmapFormat::kBinary});
  EXPECT_FALSE(stats.recomputed);
  EXPECT_THAT(stats.not_recomputed_reason, HasSubstr("a residual cannot be evaluated: " + what));

  ColmapModel centre = generate_colmap_model(ring(4, 30, 8), CameraModel::kPinhole, true);
  // An image at the identity pose and a point it sees at the origin, its centre: P_cam = 0.
  const ColmapTrackElement& seen = centre.points3D[4].track[0];
  ColmapImage& image = centre.images[static_cast<std::size_t>(centre.image_index(seen.image_id))];
  image.qvec = Vec4(1.0, 0.0, 0.0, 0.0);
  image.tvec.setZero();
  centre.points3D[4].xyz.setZero();
  const BaScene at_centre = ba_scene_from_colmap(centre);
  const int c = first_unprojectable_observation(at_centre);
  ASSERT_GE(c, 0);
  EXPECT_EQ(at_centre.observations[static_cast<std::size_t>(c)].point, 4);
  EXPECT_THAT(describe_unprojectable_observation(centre, at_centre, c),
              HasSubstr("on the camera's focal plane"));
}

TEST_F(ColmapAppTest, PlyOfCentresAndPoints) {
  write_ply(path("a.ply"), {Vec3(1, 2, 3)}, {Vec3(4, 5, 6), Vec3(7, 8, 9)});
  const std::string text = read_bytes(path("a.ply"));
  EXPECT_THAT(text, HasSubstr("element vertex 3\n"));
  EXPECT_THAT(text, HasSubstr("1 2 3 0 255 0\n"));
  EXPECT_THAT(text, HasSubstr("7 8 9 255 255 255\n"));
  // The BAL overload writes the same file as the centres it computes.
  BalScene scene;
  scene.cameras.resize(1);
  scene.cameras[0].t = Vec3(1, 2, 3);
  scene.points = {Vec3(4, 5, 6)};
  write_ply(path("b.ply"), scene);
  write_ply(path("c.ply"), {bal_camera_center(scene.cameras[0])}, scene.points);
  EXPECT_EQ(read_bytes(path("b.ply")), read_bytes(path("c.ply")));
  const double nan = std::nan("");
  EXPECT_THROW(write_ply(path("d.ply"), {Vec3(nan, 0, 0)}, {}), FileFormatError);
  EXPECT_THROW(write_ply(path("d.ply"), {}, {Vec3(0, nan, 0)}), FileFormatError);
  EXPECT_FALSE(fs::exists(path("d.ply")));
}

}  // namespace
}  // namespace se3ba
