// Multi-camera rigs through the library: generate_colmap_rig_model, ba_scene_from_colmap's rig
// layout, BaProblem's frame and rig-camera blocks, update_colmap_model and set_colmap_gauge.
// Oracles: the same images posed on their own (equal cost at the start, for every
// parameterization and convention), and noise-free scenes solved back to their truth.
#include <ceres/solver.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"

namespace se3ba {
namespace {

using ::testing::HasSubstr;

ColmapModel rig_model(CameraModel camera_model, int num_rig_cameras, double pixel_noise = 0.5) {
  GeneratorOptions g;
  g.layout = "ring";
  g.num_cameras = 8;
  g.num_points = 150;
  g.seed = 11;
  g.pixel_noise = pixel_noise;
  return generate_colmap_rig_model(g, camera_model, num_rig_cameras);
}

// Solves `problem` with dense Schur for at most `max_iterations`; to_convergence: with every
// tolerance at 1e-16.
ceres::Solver::Summary solve(BaProblem* problem, int max_iterations, bool to_convergence = false) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = max_iterations;
  if (to_convergence) {
    solver.function_tolerance = solver.gradient_tolerance = solver.parameter_tolerance = 1e-16;
  }
  problem->set_ordering(&solver);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem->problem(), &summary);
  return summary;
}

std::string error_of(const ColmapModel& model) {
  try {
    ba_scene_from_colmap(model);
  } catch (const InvalidValueError& e) {
    return e.what();
  }
  return "";
}

PoseMat turned(const PoseMat& T, double angle, const Vec3& shift) {
  PoseMat out = T;
  out.leftCols<3>() = Eigen::AngleAxisd(angle, Vec3(0.3, -0.5, 0.8).normalized()) * T.leftCols<3>();
  out.col(3) += shift;
  return out;
}

TEST(RigModel, GeneratedRigIsConsistentAndComposes) {
  const ColmapModel model = rig_model(CameraModel::kSimpleRadial, 3);
  ASSERT_TRUE(model.has_rigs);
  ASSERT_EQ(model.rigs.size(), 1u);
  EXPECT_EQ(model.rigs[0].sensors.size(), 3u);
  EXPECT_EQ(model.frames.size(), 8u);
  EXPECT_EQ(model.images.size(), 24u);
  EXPECT_EQ(model.cameras.size(), 3u);
  for (const ColmapFrame& frame : model.frames) EXPECT_EQ(frame.data.size(), 3u);
  const BaScene scene = ba_scene_from_colmap(model);
  ASSERT_FALSE(scene.rigs.empty());
  EXPECT_EQ(scene.rigs.T_rig_world.size(), 8u);
  EXPECT_EQ(scene.rigs.T_cam_rig.size(), 2u);
  for (int i = 0; i < scene.num_images(); ++i) {
    const int s = scene.rigs.image_sensor[i];
    const PoseMat& T = scene.rigs.T_rig_world[scene.rigs.image_frame[i]];
    const PoseMat expected = s < 0 ? T : compose(scene.rigs.T_cam_rig[s], T);
    EXPECT_LT((scene.images[i].T_cam_world - expected).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(s, i < 8 ? -1 : i / 8 - 1);
  }
  // Every rig camera sees points: its images have observations.
  std::vector<int> seen(scene.num_images(), 0);
  for (const BalObservation& o : scene.observations) ++seen[o.camera];
  for (int i = 0; i < scene.num_images(); ++i) EXPECT_GT(seen[i], 20) << "image " << i;
}

TEST(RigProblem, StartsAtTheCostOfTheImagesPosedOnTheirOwn) {
  const BaScene rig = ba_scene_from_colmap(rig_model(CameraModel::kOpenCV, 3));
  BaScene alone = rig;
  alone.rigs = BaRigs();
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      SCOPED_TRACE(to_string(p) + " " + to_string(c));
      BuildOptions options;
      options.parameterization = p;
      options.convention = c;
      BaProblem a(rig, options);
      BaProblem b(alone, options);
      ASSERT_TRUE(a.has_rigs());
      EXPECT_EQ(a.num_frames(), 8);
      EXPECT_EQ(a.num_rig_sensors(), 2);
      EXPECT_NEAR(a.cost(), b.cost(), 1e-12 * b.cost());
      // 8 frames and 2 rig cameras against 24 images.
      EXPECT_EQ(a.problem().NumParameterBlocks(), b.problem().NumParameterBlocks() - 14);
      for (int i = 0; i < rig.num_images(); ++i) {
        EXPECT_LT((a.camera_world_to_camera(i) - rig.images[i].T_cam_world).cwiseAbs().maxCoeff(),
                  1e-12);
      }
    }
  }
}

// A noise-free rig whose rig cameras, frames (but the gauge's) and points are moved: the solve
// brings them back, in every parameterization, and keeps each frame's images rigid.
TEST(RigProblem, SolvesANoiseFreeRigBackToItsTruth) {
  const BaScene truth = ba_scene_from_colmap(rig_model(CameraModel::kSimpleRadial, 3, 0.0));
  BaScene start = truth;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (PoseMat& T : start.rigs.T_cam_rig) T = turned(T, 0.02, 0.05 * Vec3(n(rng), n(rng), n(rng)));
  for (std::size_t f = 1; f < start.rigs.T_rig_world.size(); ++f) {
    // Frame 0 is the gauge's, and frame 1's translation x with it.
    const Vec3 shift = 0.1 * Vec3(f == 1 ? 0.0 : n(rng), n(rng), n(rng));
    start.rigs.T_rig_world[f] = turned(start.rigs.T_rig_world[f], 0.02, shift);
  }
  for (Vec3& p : start.points) p += 0.05 * Vec3(n(rng), n(rng), n(rng));
  for (Parameterization p :
       {Parameterization::kSE3Decoupled, Parameterization::kSE3, Parameterization::kSE3Chart,
        Parameterization::kSE3Quat, Parameterization::kQuatManifold,
        Parameterization::kAngleAxisAutodiff}) {
    for (Convention c : kAllConventions) {
      SCOPED_TRACE(to_string(p) + " " + to_string(c));
      BuildOptions options;
      options.parameterization = p;
      options.convention = c;
      options.fix_intrinsics = true;
      set_colmap_gauge(start, &options);
      ASSERT_EQ(options.fixed_poses, std::vector<int>{0});
      ASSERT_EQ(options.fixed_translation_x_cameras, std::vector<int>{1});
      BaProblem problem(start, options);
      const double initial = problem.cost();
      const ceres::Solver::Summary summary = solve(&problem, 50, true);
      EXPECT_GT(initial, 1e3);
      EXPECT_LT(problem.cost(), 1e-12) << summary.BriefReport();
      // The truth up to the scale about frame 0 (held exactly): the held coordinate of the
      // tangent updates (se3, se3_chart, camera-pose) fixes the scale to first order only.
      const auto centre = [](const PoseMat& T) { return Vec3(inverse(T).col(3)); };
      const Vec3 c0 = centre(truth.rigs.T_rig_world[0]);
      EXPECT_LT((problem.T_rig_world(0) - start.rigs.T_rig_world[0]).cwiseAbs().maxCoeff(), 1e-14);
      const double scale = (centre(problem.T_rig_world(1)) - c0).norm() /
                           (centre(truth.rigs.T_rig_world[1]) - c0).norm();
      EXPECT_NEAR(scale, 1.0, 0.2);
      for (int s = 0; s < 2; ++s) {
        const PoseMat S = problem.T_cam_rig(s), S_truth = truth.rigs.T_cam_rig[s];
        EXPECT_LT((S.leftCols<3>() - S_truth.leftCols<3>()).cwiseAbs().maxCoeff(), 1e-7);
        EXPECT_LT((S.col(3) / scale - S_truth.col(3)).cwiseAbs().maxCoeff(), 1e-7);
      }
      for (int f = 0; f < 8; ++f) {
        const PoseMat T = problem.T_rig_world(f), T_truth = truth.rigs.T_rig_world[f];
        EXPECT_LT((T.leftCols<3>() - T_truth.leftCols<3>()).cwiseAbs().maxCoeff(), 1e-7);
        EXPECT_LT((c0 + (centre(T) - c0) / scale - centre(T_truth)).cwiseAbs().maxCoeff(), 1e-6);
      }
      const BaScene solved = problem.to_ba_scene();
      ASSERT_EQ(solved.rigs.T_cam_rig.size(), 2u);
      for (int i = 0; i < solved.num_images(); ++i) {
        const int s = solved.rigs.image_sensor[i];
        const PoseMat& T = solved.rigs.T_rig_world[solved.rigs.image_frame[i]];
        const PoseMat expected = s < 0 ? T : compose(solved.rigs.T_cam_rig[s], T);
        EXPECT_LT((solved.images[i].T_cam_world - expected).cwiseAbs().maxCoeff(), 1e-14);
      }
    }
  }
}

TEST(RigProblem, HeldRigCamerasAndFixedImagesStayPut) {
  const BaScene scene = ba_scene_from_colmap(rig_model(CameraModel::kPinhole, 2));
  BaScene start = scene;
  start.rigs.T_cam_rig[0] = turned(start.rigs.T_cam_rig[0], 0.01, Vec3(0.02, 0.0, 0.0));
  for (const bool fix_sensor : {true, false}) {
    BuildOptions options;
    options.parameterization = Parameterization::kSE3Decoupled;
    options.fix_sensor_from_rig = fix_sensor;
    options.fixed_poses = {9};  // rig camera 0's image of frame 1: frame 1 and the rig camera
    BaProblem problem(start, options);
    const ceres::Solver::Summary summary = solve(&problem, 5);
    EXPECT_EQ(problem.T_rig_world(1), start.rigs.T_rig_world[1]);
    EXPECT_EQ(problem.T_cam_rig(0), start.rigs.T_cam_rig[0]);
    EXPECT_NE(problem.T_rig_world(2), start.rigs.T_rig_world[2]);
    EXPECT_LT(problem.cost(), summary.initial_cost);
  }
  // fixed_cameras as fixed_poses; fix_sensor_from_rig alone holds the rig cameras only.
  BuildOptions options;
  options.fix_sensor_from_rig = true;
  BaProblem problem(start, options);
  solve(&problem, 3);
  EXPECT_EQ(problem.T_cam_rig(0), start.rigs.T_cam_rig[0]);
  EXPECT_NE(problem.T_rig_world(1), start.rigs.T_rig_world[1]);
}

// fix_rig_from_world: the frames stay, the rig cameras move (a rig calibration on a known
// trajectory), and the gauge adds nothing; without rigs every image's pose stays.
TEST(RigProblem, HeldFramesCalibrateTheRigCameras) {
  const BaScene truth = ba_scene_from_colmap(rig_model(CameraModel::kSimpleRadial, 3, 0.0));
  BaScene start = truth;
  for (PoseMat& T : start.rigs.T_cam_rig) T = turned(T, 0.01, Vec3(0.02, -0.01, 0.03));
  BuildOptions options;
  options.parameterization = Parameterization::kSE3Decoupled;
  options.fix_rig_from_world = true;
  options.fix_intrinsics = true;
  set_colmap_gauge(start, &options);
  EXPECT_TRUE(options.fixed_poses.empty());
  EXPECT_TRUE(options.fixed_translation_x_cameras.empty());
  BaProblem problem(start, options);
  solve(&problem, 50, true);
  for (int f = 0; f < problem.num_frames(); ++f) {
    EXPECT_EQ(problem.T_rig_world(f), start.rigs.T_rig_world[f]);
  }
  // Noise-free, with the frames at their truth: the rig cameras come back exactly.
  for (int s = 0; s < problem.num_rig_sensors(); ++s) {
    EXPECT_LT((problem.T_cam_rig(s) - truth.rigs.T_cam_rig[s]).cwiseAbs().maxCoeff(), 1e-7);
  }
  EXPECT_LT(problem.cost(), 1e-12);

  BaScene alone = start;
  alone.rigs = BaRigs();
  BaProblem held(alone, options);
  solve(&held, 50, true);
  for (int i = 0; i < held.num_cameras(); ++i) {
    EXPECT_EQ(held.camera_world_to_camera(i), alone.images[i].T_cam_world);
  }
}

TEST(RigProblem, GaugeHoldsTheFirstReferenceFrameAndTheScale) {
  BaScene scene = ba_scene_from_colmap(rig_model(CameraModel::kSimplePinhole, 2));
  // Images listed rig camera first: the gauge still takes a reference camera's image.
  scene.rigs.image_sensor[0] = 0;
  BuildOptions options;
  set_colmap_gauge(scene, &options);
  EXPECT_EQ(options.fixed_poses, std::vector<int>{1});
  EXPECT_EQ(options.fixed_translation_x_cameras, std::vector<int>{0});
  // Held rig baselines set the scale: only the frame is fixed.
  BuildOptions held;
  held.fix_sensor_from_rig = true;
  set_colmap_gauge(scene, &held);
  EXPECT_EQ(held.fixed_poses, std::vector<int>{1});
  EXPECT_TRUE(held.fixed_translation_x_cameras.empty());
}

// Removes every observation of image i.
void drop_observations_of(int i, BaScene* scene) {
  std::vector<BalObservation> kept;
  for (const BalObservation& o : scene->observations) {
    if (o.camera != i) kept.push_back(o);
  }
  scene->observations = kept;
}

TEST(ColmapGauge, SkipsImagesAndFramesWithoutObservations) {
  // Without rigs: images 0 and 2 see nothing, so image 1 is fixed and image 3's x held.
  GeneratorOptions g;
  g.layout = "ring";
  g.num_cameras = 6;
  g.num_points = 100;
  g.seed = 3;
  BaScene plain = ba_scene_from_colmap(generate_colmap_model(g, CameraModel::kPinhole, true));
  BuildOptions all_observed;
  set_colmap_gauge(plain, &all_observed);
  EXPECT_EQ(all_observed.fixed_poses, std::vector<int>{0});
  EXPECT_EQ(all_observed.fixed_translation_x_cameras, std::vector<int>{1});
  drop_observations_of(0, &plain);
  drop_observations_of(2, &plain);
  BuildOptions options;
  set_colmap_gauge(plain, &options);
  EXPECT_EQ(options.fixed_poses, std::vector<int>{1});
  EXPECT_EQ(options.fixed_translation_x_cameras, std::vector<int>{3});
  // The held image does not move in a solve (an image without observations would have held
  // nothing).
  BaProblem problem(plain, options);
  const PoseMat before = problem.camera_world_to_camera(1);
  solve(&problem, 20);
  EXPECT_LT((problem.camera_world_to_camera(1) - before).cwiseAbs().maxCoeff(), 1e-12);

  // With rigs: the first frame's images see nothing, so the next frame holds the gauge.
  BaScene rig = ba_scene_from_colmap(rig_model(CameraModel::kSimplePinhole, 2));
  const int first_frame = rig.rigs.image_frame[0];
  for (int i = 0; i < rig.num_images(); ++i) {
    if (rig.rigs.image_frame[i] == first_frame) drop_observations_of(i, &rig);
  }
  BuildOptions rig_options;
  set_colmap_gauge(rig, &rig_options);
  ASSERT_EQ(rig_options.fixed_poses.size(), 1u);
  const int fixed = rig_options.fixed_poses[0];
  EXPECT_NE(rig.rigs.image_frame[fixed], first_frame);
  EXPECT_LT(rig.rigs.image_sensor[fixed], 0) << "a reference camera's image";
  ASSERT_EQ(rig_options.fixed_translation_x_cameras.size(), 1u);
  const int scale = rig_options.fixed_translation_x_cameras[0];
  EXPECT_NE(rig.rigs.image_frame[scale], first_frame);
  EXPECT_NE(rig.rigs.image_frame[scale], rig.rigs.image_frame[fixed]);
}

TEST(RigModel, UpdateWritesFramesRigCamerasAndImagesThatAgree) {
  ColmapModel model = rig_model(CameraModel::kRadial, 3);
  BaScene start = ba_scene_from_colmap(model);
  start.rigs.T_cam_rig[1] = turned(start.rigs.T_cam_rig[1], 0.01, Vec3(0.0, 0.03, 0.0));
  BuildOptions options;
  options.parameterization = Parameterization::kSE3Decoupled;
  set_colmap_gauge(start, &options);
  BaProblem problem(start, options);
  const ceres::Solver::Summary summary = solve(&problem, 10);
  update_colmap_model(problem, &model);
  // Read back: every image's pose is its frame's, through its rig camera; the same cost.
  ASSERT_EQ(error_of(model), "");
  const BaProblem back(ba_scene_from_colmap(model), options);
  EXPECT_NEAR(back.cost(), problem.cost(), 1e-9 * problem.cost());
  EXPECT_LT(problem.cost(), summary.initial_cost);
  const PoseMat S = problem.T_cam_rig(1);
  const ColmapRigidPose& written = *model.rigs[0].sensors[2].sensor_from_rig;
  EXPECT_LT((quat_to_rotation(Quat(written.qvec)) - S.leftCols<3>()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((written.tvec - S.col(3)).cwiseAbs().maxCoeff(), 1e-15);
}

// A frame may hold two images of one camera (COLMAP's frames hold a set of sensor data): with
// only reference cameras the two still share their frame's pose, so a solve moves them together
// and the model written back loads again.
TEST(RigModel, TwoImagesOfTheReferenceCameraInOneFrameShareItsPose) {
  ColmapModel model = rig_model(CameraModel::kSimpleRadial, 1);
  ColmapFrame& first = model.frames[0];
  const ColmapFrame second = model.frames[1];
  first.data.push_back(second.data[0]);
  model.frames.erase(model.frames.begin() + 1);
  const int moved = model.image_index(static_cast<std::uint32_t>(second.data[0].data_id));
  model.images[moved].qvec = first.rig_from_world.qvec;
  model.images[moved].tvec = first.rig_from_world.tvec;
  const BaScene scene = ba_scene_from_colmap(model);
  ASSERT_FALSE(scene.rigs.empty());
  EXPECT_EQ(scene.rigs.T_rig_world.size(), model.frames.size());
  EXPECT_TRUE(scene.rigs.T_cam_rig.empty());
  EXPECT_EQ(
      scene.rigs.image_frame[moved],
      scene.rigs.image_frame[model.image_index(static_cast<std::uint32_t>(first.data[0].data_id))]);
  BuildOptions options;
  set_colmap_gauge(scene, &options);
  BaProblem problem(scene, options);
  EXPECT_EQ(problem.num_frames(), static_cast<int>(model.frames.size()));
  const ceres::Solver::Summary summary = solve(&problem, 5);
  EXPECT_LT(problem.cost(), summary.initial_cost);
  update_colmap_model(problem, &model);
  ASSERT_EQ(error_of(model), "");
  const BaProblem back(ba_scene_from_colmap(model), options);
  EXPECT_NEAR(back.cost(), problem.cost(), 1e-9 * problem.cost());
}

TEST(RigModel, RefusesRigCamerasWithoutAPoseAndImagesOffTheirRig) {
  ColmapModel unknown = rig_model(CameraModel::kSimpleRadial, 2);
  unknown.rigs[0].sensors[1].sensor_from_rig.reset();
  EXPECT_THAT(error_of(unknown), HasSubstr("rig 1: camera 2 has no sensor_from_rig"));
  ColmapModel moved = rig_model(CameraModel::kSimpleRadial, 2);
  moved.images[10].tvec[2] += 1e-6;
  EXPECT_THAT(error_of(moved),
              HasSubstr("frame 3 (rig 1): image 11's pose is not its camera's sensor_from_rig · "
                        "rig_from_world (quaternions differ by"));
  ColmapModel lost = rig_model(CameraModel::kSimpleRadial, 2);
  lost.frames[2].data.pop_back();
  EXPECT_THAT(error_of(lost), HasSubstr("image 11 is in no frame"));
}

}  // namespace
}  // namespace se3ba
