// BaScene and BaProblem on scenes whose images share intrinsics (COLMAP's usual case), held
// intrinsics by kind, and the held translation-x gauge coordinate.
#include "se3ba/problems/ba_scene.h"

#include <ceres/solver.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "se3ba/problems/builder.h"
#include "se3ba/problems/generator.h"

namespace se3ba {
namespace {

BalScene small_scene() {
  GeneratorOptions options;
  options.num_cameras = 6;
  options.num_points = 80;
  options.seed = 3;
  return generate_scene(options);
}

// The pinhole version of the scene with one intrinsics block shared by every image.
BaScene shared_pinhole(const BalScene& bal) {
  BaScene scene = ba_scene_from_bal(bal, CameraModel::kPinhole);
  scene.intrinsics.resize(1);
  for (BaImage& image : scene.images) image.intrinsics = 0;
  return scene;
}

ceres::Solver::Summary solve(BaProblem* problem) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = 20;
  problem->set_ordering(&options);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem->problem(), &summary);
  return summary;
}

TEST(BaScene, FromBalAndBackIsTheSameScene) {
  const BalScene bal = small_scene();
  for (CameraModel model : {CameraModel::kBal, CameraModel::kPinhole}) {
    const BalScene back = ba_scene_to_bal(ba_scene_from_bal(bal, model));
    ASSERT_EQ(back.num_cameras(), bal.num_cameras());
    for (int i = 0; i < bal.num_cameras(); ++i) {
      EXPECT_LT((back.cameras[i].angle_axis - bal.cameras[i].angle_axis).norm(), 1e-12);
      EXPECT_LT((back.cameras[i].t - bal.cameras[i].t).norm(), 1e-12);
      EXPECT_EQ(back.cameras[i].f, bal.cameras[i].f);
    }
    for (int k = 0; k < bal.num_observations(); ++k) {
      EXPECT_EQ(back.observations[k].uv, bal.observations[k].uv);
    }
  }
  EXPECT_THROW(ba_scene_from_bal(bal, CameraModel::kOpenCV), InvalidValueError);
}

TEST(BaProblem, SharedIntrinsicsAreOneSplitBlockWithTheSameCost) {
  const BalScene bal = small_scene();
  BuildOptions options;
  options.parameterization = Parameterization::kSE3Chart;
  BaProblem per_image(ba_scene_from_bal(bal, CameraModel::kPinhole), options);
  BaProblem shared(shared_pinhole(bal), options);
  EXPECT_EQ(per_image.camera_block(), CameraBlock::kJoint);
  EXPECT_EQ(shared.camera_block(), CameraBlock::kSplit);
  EXPECT_EQ(shared.num_intrinsics(), 1);
  EXPECT_EQ(shared.intrinsics_block(0), shared.intrinsics_block(5));
  EXPECT_EQ(shared.problem().NumParameterBlocks(), bal.num_points() + bal.num_cameras() + 1);
  EXPECT_NEAR(shared.cost(), per_image.cost(), 1e-12 * per_image.cost());
  // The per-observation errors give the RMS.
  double sum = 0;
  for (double e : shared.reprojection_errors_px()) sum += e * e;
  EXPECT_NEAR(std::sqrt(sum / bal.num_observations()), shared.rms_reprojection_error_px(), 1e-12);
}

TEST(BaProblem, FixedPrincipalPointStaysAndFocalLengthMoves) {
  const BalScene bal = small_scene();
  BaScene scene = shared_pinhole(bal);
  scene.intrinsics[0].params = {480.0, 520.0, 3.0, -2.0};  // off the truth: something to refine
  BuildOptions options;
  options.parameterization = Parameterization::kSE3Chart;
  options.fix_principal_point = true;
  options.fixed_cameras = {0};
  options.fixed_translation_x_cameras = {1};
  BaProblem problem(scene, options);
  const PoseMat T0 = problem.camera_world_to_camera(0);
  EXPECT_EQ(problem.problem().ParameterBlockTangentSize(problem.intrinsics_block(0)), 2);
  EXPECT_EQ(problem.problem().ParameterBlockTangentSize(problem.pose_block(1)), 5);
  const ceres::Solver::Summary summary = solve(&problem);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  const double* k = problem.intrinsics_block(0);
  EXPECT_EQ(k[2], 3.0);
  EXPECT_EQ(k[3], -2.0);
  EXPECT_NE(k[0], 480.0);
  EXPECT_NE(k[1], 520.0);
  EXPECT_EQ(problem.camera_world_to_camera(0), T0);
  EXPECT_EQ(problem.pose_block(1)[0], 0.0);  // se3_chart: ρ_x of the second image held at 0
}

TEST(BaProblem, HeldTranslationXOnAManifoldParameterization) {
  const BalScene bal = small_scene();
  for (CameraBlock block : {CameraBlock::kJoint, CameraBlock::kSplit}) {
    BuildOptions options;
    options.parameterization = Parameterization::kSE3;
    options.camera_block = block;
    options.fixed_translation_x_cameras = {2};
    BaProblem problem(bal, options);
    const int tangent = problem.problem().ParameterBlockTangentSize(problem.pose_block(2));
    const int other = problem.problem().ParameterBlockTangentSize(problem.pose_block(3));
    EXPECT_EQ(tangent, other - 1) << to_string(block);
    const ceres::Solver::Summary summary = solve(&problem);
    EXPECT_TRUE(summary.IsSolutionUsable());
  }
}

// fixed_poses holds the pose alone (COLMAP's SetConstantPose): the camera's own intrinsics are
// still refined, in the joint and the split layout.
TEST(BaProblem, FixedPoseKeepsItsIntrinsicsFree) {
  BalScene bal = small_scene();
  bal.cameras[0].f *= 1.05;  // off the truth: something to refine
  for (CameraBlock block : {CameraBlock::kJoint, CameraBlock::kSplit}) {
    for (Parameterization p : {Parameterization::kSE3Chart, Parameterization::kSE3}) {
      BuildOptions options;
      options.parameterization = p;
      options.camera_block = block;
      options.fixed_poses = {0};
      BaProblem problem(bal, options);
      const PoseMat T0 = problem.camera_world_to_camera(0);
      const double f0 = problem.intrinsics_block(0)[0];
      const ceres::Solver::Summary summary = solve(&problem);
      ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
      EXPECT_EQ(problem.camera_world_to_camera(0), T0) << to_string(block) << " " << to_string(p);
      EXPECT_NE(problem.intrinsics_block(0)[0], f0) << to_string(block) << " " << to_string(p);
    }
  }
}

TEST(BaProblem, ToBaSceneKeepsStructureAndReadsThePoses) {
  const BalScene bal = small_scene();
  BuildOptions options;
  options.parameterization = Parameterization::kSE3Chart;
  const BaScene scene = shared_pinhole(bal);
  BaProblem problem(scene, options);
  const BaScene back = problem.to_ba_scene();
  ASSERT_EQ(back.num_images(), scene.num_images());
  for (int i = 0; i < scene.num_images(); ++i) {
    EXPECT_LT((back.images[i].T_cam_world - scene.images[i].T_cam_world).norm(), 1e-12);
    EXPECT_EQ(back.images[i].intrinsics, 0);
  }
  EXPECT_EQ(back.intrinsics[0].params, scene.intrinsics[0].params);
  EXPECT_EQ(back.observations.size(), scene.observations.size());
  EXPECT_THROW(BaProblem(BaScene{{{CameraModel::kPinhole, {1.0, 2.0}}}, {}, {}, {}, {}}, options),
               InvalidValueError);
}

// A non-finite value is refused with its place named, for every parameterization (with a
// manifold, Ceres would abort on it: its PlusJacobian is not finite).
TEST(BaProblem, RefusesNonFiniteValuesNamingThem) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const BaScene good = shared_pinhole(small_scene());
  struct Case {
    std::function<void(BaScene*)> edit;
    std::string what;
  };
  const std::vector<Case> cases = {
      {[&](BaScene* s) { s->images[1].T_cam_world(0, 2) = nan; }, "image 1: T_cam_world"},
      {[&](BaScene* s) { s->intrinsics[0].params[1] = -nan; }, "intrinsics 0: a parameter"},
      {[&](BaScene* s) { s->points[2].z() = HUGE_VAL; }, "point 2"},
  };
  for (const Parameterization p : {Parameterization::kSE3, Parameterization::kSE3Chart,
                                   Parameterization::kQuatManifold, Parameterization::kYPR}) {
    BuildOptions options;
    options.parameterization = p;
    for (const Case& c : cases) {
      BaScene scene = good;
      c.edit(&scene);
      try {
        BaProblem problem(scene, options);
        ADD_FAILURE() << to_string(p) << ": no InvalidValueError for " << c.what;
      } catch (const InvalidValueError& e) {
        EXPECT_THAT(e.what(), ::testing::StartsWith(c.what + " is not finite")) << to_string(p);
      }
    }
  }
  // A BAL camera whose angle-axis vector has an overflowing squared norm gives no rotation.
  BalScene bal = small_scene();
  bal.cameras[0].angle_axis = Vec3(-1.1e308, 0.0, 0.2);
  EXPECT_THROW(BaProblem(bal, BuildOptions{}), InvalidValueError);
}

}  // namespace
}  // namespace se3ba
