// Camera covariances of a multi-camera rig: the tangent → ε map of a rig camera's image
// (pose_tangent_to_eps, [J_frame | Ad(T_world_rig)·J_rig_camera]) against central differences
// through both blocks' updates, in every parameterization and convention; and the estimate, the
// same ε covariance in every parameterization, symmetric positive semi-definite.
#include <ceres/manifold.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <string>
#include <vector>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "eps_oracle.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"
#include "se3ba/problems/covariance.h"

namespace se3ba {
namespace {

// A rig of 3 cameras in 6 frames, intrinsics held, solved.
const BaScene& solved_rig_scene() {
  static const BaScene scene = [] {
    GeneratorOptions g;
    g.num_cameras = 6;
    g.num_points = 80;
    g.seed = 5;
    const BaScene start =
        ba_scene_from_colmap(generate_colmap_rig_model(g, CameraModel::kSimpleRadial, 3));
    BuildOptions options;
    options.fix_intrinsics = true;
    BaProblem problem(start, options);
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    solver.max_num_iterations = 100;
    solver.function_tolerance = solver.gradient_tolerance = 1e-15;
    solver.parameter_tolerance = 1e-14;
    problem.set_ordering(&solver);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem.problem(), &summary);
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    return problem.to_ba_scene();
  }();
  return scene;
}

BuildOptions build(Parameterization p, Convention c) {
  BuildOptions options;
  options.parameterization = p;
  options.convention = c;
  options.fix_intrinsics = true;
  return options;
}

// Off the storages' special points: se3_chart away from ξ = 0, quat off unit norm.
void move_off_special_points(Parameterization p, double* block, double shift) {
  if (p == Parameterization::kSE3Chart) {
    const Vec6 xi(0.03, -0.02, 0.05, 0.04, -0.03, 0.06);
    for (int i = 0; i < 6; ++i) block[i] = shift * xi[i];
  } else if (p == Parameterization::kQuat) {
    for (int i = 3; i < 7; ++i) block[i] *= 1.0 + shift;
  }
}

TEST(RigCovariance, TangentToEpsOfARigCamerasImageMatchesCentralDifferences) {
  const BaScene& scene = solved_rig_scene();
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      SCOPED_TRACE(to_string(p) + " " + to_string(c));
      BaProblem problem(scene, build(p, c));
      ASSERT_TRUE(problem.has_rigs());
      for (int s = 0; s < problem.num_rig_sensors(); ++s) {
        move_off_special_points(p, problem.sensor_block(s), 0.3 + 0.1 * s);
      }
      for (int f = 1; f < problem.num_frames(); f += 2) {
        move_off_special_points(p, problem.frame_block(f), 0.5);
      }
      for (int camera = 0; camera < problem.num_cameras(); ++camera) {
        SCOPED_TRACE("image " + std::to_string(camera));
        std::vector<double*> blocks = {problem.pose_block(camera)};
        if (problem.image_sensor(camera) >= 0) {
          blocks.push_back(problem.sensor_block(problem.image_sensor(camera)));
        }
        const Eigen::MatrixXd J = pose_tangent_to_eps(problem, camera);
        ASSERT_EQ(J.cols(), static_cast<int>(blocks.size()) * problem.pose_tangent_size());
        const Eigen::MatrixXd oracle = testing::central_difference_eps(&problem, camera, blocks);
        EXPECT_LT(testing::relative_error(J, oracle), 1e-7) << "analytic\n"
                                                            << J << "\ncentral diff\n"
                                                            << oracle;
      }
    }
  }
}

::testing::AssertionResult IsSymmetricPsd(const Eigen::MatrixXd& m) {
  return testing::is_symmetric_psd(m, 1e-12);
}

TEST(RigCovariance, EveryParameterizationGivesTheSamePoseCovariancesWithTheFixedGauge) {
  const BaScene& scene = solved_rig_scene();
  for (const CovarianceGauge gauge :
       {CovarianceGauge::kFixFirstCamera, CovarianceGauge::kNullSpace}) {
    CovarianceOptions options;
    options.gauge = gauge;
    const CovarianceResult reference = estimate_camera_covariances(
        scene, build(Parameterization::kSE3Decoupled, Convention::kWorldToCamera), options);
    ASSERT_EQ(reference.cameras.size(), 18u);
    for (const CameraCovariance& cam : reference.cameras) {
      EXPECT_EQ(cam.tangent_cov.rows(), cam.camera < 6 ? 6 : 12) << cam.camera;
      EXPECT_TRUE(IsSymmetricPsd(cam.tangent_cov)) << cam.camera;
      EXPECT_TRUE(IsSymmetricPsd(cam.se3_cov)) << cam.camera;
      // Only the gauge's frame is held, and its rig cameras' images still move with the rig.
      EXPECT_EQ(cam.se3_cov.norm() == 0.0, cam.held_by_gauge) << cam.camera;
    }
    // The null-space gauge is the minimum-norm one in each parameterization's own tangent
    // coordinates, so only the fixed gauge gives every parameterization the same covariances.
    if (gauge == CovarianceGauge::kNullSpace) continue;
    for (Parameterization p : {Parameterization::kSE3, Parameterization::kSE3Chart,
                               Parameterization::kQuat, Parameterization::kQuatManifold,
                               Parameterization::kYPR, Parameterization::kAngleAxisAutodiff}) {
      for (Convention c : kAllConventions) {
        SCOPED_TRACE(to_string(p) + " " + to_string(c) + " " + to_string(gauge));
        const CovarianceResult other = estimate_camera_covariances(scene, build(p, c), options);
        ASSERT_EQ(other.cameras.size(), reference.cameras.size());
        for (std::size_t i = 0; i < reference.cameras.size(); ++i) {
          const Mat6& a = other.cameras[i].se3_cov;
          const Mat6& b = reference.cameras[i].se3_cov;
          EXPECT_LE((a - b).norm(), 1e-6 * (1e-30 + b.norm())) << "image " << i << "\n"
                                                               << a << "\nvs\n"
                                                               << b;
        }
      }
    }
  }
}

// Rig cameras held (COLMAP's refine_sensor_from_rig off): T_world_cam = T_world_rig·T_rig_cam
// with T_rig_cam constant, so a rig camera's image has its frame's left perturbation and the
// se(3) covariance of its frame's reference image; its tangent_cov keeps both blocks' tangent
// sizes, the held one zero. Frames held too (with rigs or without): every image held, every
// covariance zero.
TEST(RigCovariance, HeldRigCamerasGiveTheirImagesTheFramesCovariance) {
  const BaScene& scene = solved_rig_scene();
  std::vector<int> reference_of_frame(scene.rigs.T_rig_world.size(), -1);
  for (int i = 0; i < scene.num_images(); ++i) {
    if (scene.rigs.image_sensor[i] < 0) reference_of_frame[scene.rigs.image_frame[i]] = i;
  }
  CovarianceOptions options;
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      SCOPED_TRACE(to_string(p) + " " + to_string(c));
      BuildOptions held = build(p, c);
      held.fix_sensor_from_rig = true;
      const CovarianceResult result = estimate_camera_covariances(scene, held, options);
      ASSERT_EQ(result.cameras.size(), 18u);
      const int tangent = p == Parameterization::kQuat ? 6 : pose_tangent_size(p);
      for (const CameraCovariance& cam : result.cameras) {
        const int i = cam.camera;
        const bool rig_camera = scene.rigs.image_sensor[i] >= 0;
        ASSERT_EQ(cam.tangent_cov.rows(), rig_camera ? 2 * tangent : tangent) << i;
        if (!rig_camera) continue;
        EXPECT_EQ(cam.tangent_cov.rightCols(tangent).norm(), 0.0) << i;
        const Mat6& frame_cov =
            result.cameras[reference_of_frame[scene.rigs.image_frame[i]]].se3_cov;
        EXPECT_LE((cam.se3_cov - frame_cov).norm(), 1e-9 * (1e-30 + frame_cov.norm())) << i;
        EXPECT_EQ(cam.held_by_gauge, frame_cov.norm() == 0.0) << i;
      }
      // Every frame held too; and the same images on their own, every image held.
      held.fix_rig_from_world = true;
      BaScene on_their_own = scene;
      on_their_own.rigs = BaRigs();
      for (const BaScene* s : {&scene, static_cast<const BaScene*>(&on_their_own)}) {
        for (const CameraCovariance& cam : estimate_camera_covariances(*s, held, options).cameras) {
          EXPECT_TRUE(cam.held_by_gauge) << cam.camera;
          EXPECT_EQ(cam.tangent_cov.rows(), s->rigs.empty() || s->rigs.image_sensor[cam.camera] < 0
                                                ? tangent
                                                : 2 * tangent);
          EXPECT_EQ(cam.tangent_cov.norm(), 0.0) << cam.camera;
          EXPECT_EQ(cam.se3_cov.norm(), 0.0) << cam.camera;
        }
      }
    }
  }
}

}  // namespace
}  // namespace se3ba
