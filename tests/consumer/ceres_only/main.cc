// Links se3ba::ceres alone: aligns a point set with a pose stored as vec([R|t]) on
// se3ba::SE3Manifold (autodiff cost r = R·a + t − b), then checks Minus(Plus(x, ε), x) = ε.
#include <ceres/ceres.h>

#include <cmath>
#include <cstdio>

#include "se3ba/ceres/manifolds.h"

namespace {

struct PointAlignment {
  PointAlignment(const double* a, const double* b) : a_{a[0], a[1], a[2]}, b_{b[0], b[1], b[2]} {}
  template <typename T>
  bool operator()(const T* pose, T* r) const {  // pose = [r1; r2; r3; t], column-major [R|t]
    for (int i = 0; i < 3; ++i) {
      r[i] = pose[i] * a_[0] + pose[3 + i] * a_[1] + pose[6 + i] * a_[2] + pose[9 + i] - b_[i];
    }
    return true;
  }
  double a_[3], b_[3];
};

}  // namespace

int main() {
  // b = R_z(90°)·a + (1, 2, 3).
  const double a[4][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  double pose[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};  // identity
  ceres::Problem problem;
  for (const auto& p : a) {
    const double b[3] = {-p[1] + 1, p[0] + 2, p[2] + 3};
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PointAlignment, 3, 12>(new PointAlignment(p, b)), nullptr,
        pose);
  }
  problem.SetManifold(pose, new se3ba::SE3Manifold);
  ceres::Solver::Options options;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const double expected[12] = {0, 1, 0, -1, 0, 0, 0, 0, 1, 1, 2, 3};
  double pose_error = 0.0;
  for (int k = 0; k < 12; ++k) pose_error = std::fmax(pose_error, std::fabs(pose[k] - expected[k]));

  const se3ba::SE3Manifold manifold;
  const double eps[6] = {0.1, -0.2, 0.3, 0.2, -0.1, 0.05};
  double moved[12], back[6];
  double roundtrip_error = 0.0;
  const bool ok_ops = manifold.Plus(pose, eps, moved) && manifold.Minus(moved, pose, back);
  for (int k = 0; k < 6; ++k)
    roundtrip_error = std::fmax(roundtrip_error, std::fabs(back[k] - eps[k]));

  const bool ok =
      summary.IsSolutionUsable() && pose_error < 1e-8 && ok_ops && roundtrip_error < 1e-12;
  std::printf("pose error %.3g, Minus(Plus(x, e), x) - e: %.3g\n%s\n", pose_error, roundtrip_error,
              ok ? "ceres consumer: OK" : "ceres consumer: FAILED");
  return ok ? 0 : 1;
}
