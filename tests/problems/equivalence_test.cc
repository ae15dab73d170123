// Every parameterization, convention and update side solves the same well-conditioned synthetic
// scene from the same start to the same optimum: the same final cost (free gauge) and, with the
// gauge held by two fixed cameras, the same scene after to_scene(). The pinhole model (k1 = k2 = 0,
// intrinsics fixed) reaches the BAL model's optimum.
#include <ceres/rotation.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/bal_camera.h"
#include "common/numeric_diff.h"
#include "common/scenes.h"
#include "common/solver.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/generator.h"

namespace se3ba {
namespace {

using testing::bal_world_to_camera_matrix;
using testing::kSeed;

BalScene start_scene(double k1 = 0.01, double k2 = 0.001) {
  GeneratorOptions options;
  options.num_cameras = 10;
  options.num_points = 200;
  options.pixel_noise = 0.5;
  options.k1 = k1;
  options.k2 = k2;
  options.seed = kSeed;
  return testing::perturbed(generate_scene(options), 1.0, 0.1, 0.1, kSeed + 1);
}

struct Solved {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  BalScene scene;
  std::string report;
};

Solved solve(const BalScene& start, const BuildOptions& options) {
  BaProblem problem(start, options);
  ceres::Solver::Options solver_options =
      testing::tight_solver_options(ceres::DENSE_SCHUR, 200, 1e-15, 1e-16, 1e-15);
  problem.set_ordering(&solver_options);
  ceres::Solver::Summary summary;
  Solved solved;
  solved.initial_cost = problem.cost();
  ceres::Solve(solver_options, &problem.problem(), &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  solved.final_cost = problem.cost();
  solved.scene = problem.to_scene();
  solved.report = summary.BriefReport();
  return solved;
}

// Max difference between two solved scenes: poses, points (relative to the scene size), f, k1, k2.
::testing::AssertionResult scenes_agree(const BalScene& a, const BalScene& b, double tol) {
  double scene_size = 1.0;
  for (const Vec3& p : b.points) scene_size = std::max(scene_size, p.cwiseAbs().maxCoeff());
  for (int i = 0; i < b.num_cameras(); ++i) {
    const double pose_error =
        (bal_world_to_camera_matrix(a.cameras[i]) - bal_world_to_camera_matrix(b.cameras[i]))
            .cwiseAbs()
            .maxCoeff() /
        scene_size;
    const double f_error = std::abs(a.cameras[i].f - b.cameras[i].f) / b.cameras[i].f;
    const double k_error = std::max(std::abs(a.cameras[i].k1 - b.cameras[i].k1),
                                    std::abs(a.cameras[i].k2 - b.cameras[i].k2));
    if (pose_error > tol || f_error > tol || k_error > tol) {
      return ::testing::AssertionFailure()
             << "camera " << i << ": pose error " << pose_error << ", f error " << f_error
             << ", k error " << k_error << "\nT_a=\n"
             << bal_world_to_camera_matrix(a.cameras[i]) << "\nT_b=\n"
             << bal_world_to_camera_matrix(b.cameras[i]);
    }
  }
  for (int j = 0; j < b.num_points(); ++j) {
    const double error = (a.points[j] - b.points[j]).cwiseAbs().maxCoeff() / scene_size;
    if (error > tol) {
      return ::testing::AssertionFailure()
             << "point " << j << ": error " << error << "\na=" << a.points[j].transpose()
             << "\nb=" << b.points[j].transpose();
    }
  }
  return ::testing::AssertionSuccess();
}

struct Case {
  Parameterization parameterization;
  Convention convention;
  UpdateSide update;
};

std::string case_name(const Case& c) {
  return to_string(c.parameterization) + " " + to_string(c.convention) + " " +
         (c.update == UpdateSide::kLeft ? "left" : "right");
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      cases.push_back({p, c, UpdateSide::kLeft});
      if (has_update_side(p)) cases.push_back({p, c, UpdateSide::kRight});
    }
  }
  return cases;
}

BuildOptions options_for(const Case& c, bool fix_gauge) {
  BuildOptions options;
  options.parameterization = c.parameterization;
  options.convention = c.convention;
  options.update = c.update;
  if (fix_gauge) options.fixed_cameras = {0, 1};  // holds rotation, translation and scale
  return options;
}

// The baseline every other run is compared with: Ceres' own bundle_adjuster formulation.
const Case kBaseline = {Parameterization::kAngleAxisAutodiff, Convention::kWorldToCamera,
                        UpdateSide::kLeft};

// One test per property, looping over the cases: each solve is a few milliseconds, a process
// per case (ctest) would cost more than the solves.
TEST(Equivalence, EveryParameterizationReachesTheSameFinalCost) {
  const BalScene start = start_scene();
  const Solved reference = solve(start, options_for(kBaseline, false));
  ASSERT_LT(reference.final_cost, 1e-2 * reference.initial_cost) << reference.report;
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(case_name(c));
    const Solved solved = solve(start, options_for(c, false));
    ASSERT_NEAR(solved.initial_cost, reference.initial_cost, 1e-9 * reference.initial_cost);
    EXPECT_NEAR(solved.final_cost, reference.final_cost, 1e-6 * reference.final_cost)
        << solved.report << "\nbaseline: " << reference.report;
  }
}

TEST(Equivalence, WithTheGaugeFixedEveryParameterizationReachesTheSameScene) {
  const BalScene start = start_scene();
  const Solved reference = solve(start, options_for(kBaseline, true));
  ASSERT_LT(reference.final_cost, 1e-2 * reference.initial_cost) << reference.report;
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(case_name(c));
    const Solved solved = solve(start, options_for(c, true));
    EXPECT_NEAR(solved.final_cost, reference.final_cost, 1e-6 * reference.final_cost)
        << solved.report << "\nbaseline: " << reference.report;
    EXPECT_TRUE(scenes_agree(solved.scene, reference.scene, 1e-6))
        << solved.report << "\nbaseline: " << reference.report;
  }
}

TEST(PinholeEquivalence, ReachesTheBalOptimumWithoutDistortion) {
  const BalScene start = start_scene(0.0, 0.0);
  BuildOptions options;
  options.fix_intrinsics = true;  // pinhole intrinsics (fx, fy, cx, cy) differ from BAL's f
  options.fixed_cameras = {0, 1};
  const Solved bal = solve(start, options);
  ASSERT_LT(bal.final_cost, 1e-2 * bal.initial_cost) << bal.report;
  options.camera_model = CameraModel::kPinhole;
  for (Parameterization p : {Parameterization::kSE3, Parameterization::kSE3Decoupled}) {
    for (Convention c : kAllConventions) {
      options.parameterization = p;
      options.convention = c;
      const Solved pinhole = solve(start, options);
      EXPECT_NEAR(pinhole.initial_cost, bal.initial_cost, 1e-9 * bal.initial_cost);
      EXPECT_NEAR(pinhole.final_cost, bal.final_cost, 1e-6 * bal.final_cost)
          << to_string(p) << " " << to_string(c) << "\n"
          << pinhole.report;
      EXPECT_TRUE(scenes_agree(pinhole.scene, bal.scene, 1e-6))
          << to_string(p) << " " << to_string(c);
    }
  }
}

}  // namespace
}  // namespace se3ba
