// A user's own Ceres program embedding se3ba's manifolds and analytic costs. The blocks between
// `// [readme:NAME]` and `// [/readme:NAME]` are quoted verbatim in the top-level README (a test
// checks they match), so the README's embedding examples are compiled and run.
#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/costs.h"

namespace {

struct Scene {
  std::vector<se3ba::PoseMat> T_cam_world;  // ground truth, world-to-camera
  std::vector<se3ba::Vec3> p_world;
  std::vector<std::array<double, 3>> intrinsics;  // BAL [f, k1, k2]
};

// Three cameras on a circle looking at a cloud of points around the origin. BAL cameras look
// down their −z axis.
Scene make_scene(std::mt19937& rng) {
  Scene s;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 40; ++i) s.p_world.emplace_back(u(rng), u(rng), u(rng));
  for (int c = 0; c < 3; ++c) {
    const double a = 2.0 * M_PI * c / 3.0;
    const se3ba::Vec3 centre(6.0 * std::cos(a), 6.0 * std::sin(a), 0.5);
    // Camera −z axis points at the origin.
    const se3ba::Vec3 z = centre.normalized();  // −z looks at −centre
    const se3ba::Vec3 x = se3ba::Vec3::UnitZ().cross(z).normalized();
    const se3ba::Vec3 y = z.cross(x);
    se3ba::Mat3 R_world_cam;
    R_world_cam << x, y, z;
    se3ba::PoseMat T;
    T << R_world_cam.transpose(), -R_world_cam.transpose() * centre;
    s.T_cam_world.push_back(T);
    s.intrinsics.push_back({500.0, 0.0, 0.0});
  }
  return s;
}

se3ba::Vec2 observe(const Scene& s, int cam, int pt) {
  const se3ba::Vec3 p_cam =
      s.T_cam_world[cam].leftCols<3>() * s.p_world[pt] + s.T_cam_world[cam].col(3);
  return se3ba::bal_project_camera_point(p_cam, s.intrinsics[cam].data());
}

// Noise-free observations: a solve from the perturbed start must reach zero cost.
bool solves_to_zero_cost(ceres::Problem* problem, const char* label) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  std::printf("%s: %s\n", label, summary.BriefReport().c_str());
  return summary.IsSolutionUsable() && summary.final_cost < 1e-12;
}

// Solves BA with cameras stored as 3×4 matrices on the SE(3) manifold, world-to-camera.
bool solve_world_to_camera(const Scene& s, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 0.05);
  std::vector<se3ba::Vec12> cameras;
  // Camera 0 and point 0 hold the gauge and the scale, so they start (and stay) exact.
  for (const auto& T : s.T_cam_world) {
    se3ba::Vec6 eps;
    for (int k = 0; k < 6; ++k) eps[k] = cameras.empty() ? 0.0 : n(rng);
    cameras.push_back(se3ba::vec(se3ba::compose(se3ba::se3_exp(eps), T)));
  }
  std::vector<se3ba::Vec3> points = s.p_world;
  std::vector<std::array<double, 3>> intrinsics = s.intrinsics;
  for (size_t j = 1; j < points.size(); ++j) points[j] += se3ba::Vec3(n(rng), n(rng), n(rng));

  // [readme:embed-world-to-camera]
  ceres::Problem problem;
  for (int c = 0; c < 3; ++c) {
    double* camera = cameras[c].data();  // vec([R|t]) of T_cam_world, 12 doubles
    for (int j = 0; j < static_cast<int>(points.size()); ++j) {
      // r = uv(D ⊕ p) − observed, analytic Jacobians w.r.t. [camera, f k1 k2, point].
      problem.AddResidualBlock(
          new se3ba::BalSE3Cost<se3ba::Convention::kWorldToCamera>(observe(s, c, j)), nullptr,
          camera, intrinsics[c].data(), points[j].data());
    }
    problem.SetManifold(camera, new se3ba::SE3Manifold);  // x ← e^ε·x, ε = [t; ω]
    problem.SetParameterBlockConstant(intrinsics[c].data());
  }
  problem.SetParameterBlockConstant(cameras[0].data());  // fix the gauge
  // [/readme:embed-world-to-camera]
  problem.SetParameterBlockConstant(points[0].data());  // and the scale

  return solves_to_zero_cost(&problem, "world-to-camera");
}

// The same problem in Ceres' bundle_adjuster layout: one block per camera, [vec([R|t]) | f k1 k2],
// whose manifold is SE(3) × R³ (Schur elimination gets Ceres' fixed-size <2, 3, 9> path).
bool solve_joint_camera_block(const Scene& s, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 0.05);
  std::vector<std::array<double, 15>> cameras;
  for (size_t c = 0; c < s.T_cam_world.size(); ++c) {
    se3ba::Vec6 eps;
    for (int k = 0; k < 6; ++k) eps[k] = c == 0 ? 0.0 : n(rng);
    const se3ba::Vec12 pose = se3ba::vec(se3ba::compose(se3ba::se3_exp(eps), s.T_cam_world[c]));
    std::array<double, 15> camera;
    std::copy(pose.data(), pose.data() + 12, camera.begin());
    std::copy(s.intrinsics[c].begin(), s.intrinsics[c].end(), camera.begin() + 12);
    cameras.push_back(camera);
  }
  std::vector<se3ba::Vec3> points = s.p_world;
  for (size_t j = 1; j < points.size(); ++j) points[j] += se3ba::Vec3(n(rng), n(rng), n(rng));

  // [readme:embed-joint-camera-block]
  using CameraManifold = ceres::ProductManifold<se3ba::SE3Manifold, ceres::EuclideanManifold<3>>;
  ceres::Problem problem;
  for (int c = 0; c < 3; ++c) {
    double* camera = cameras[c].data();  // [vec([R|t]) of T_cam_world | f k1 k2], 15 doubles
    for (int j = 0; j < static_cast<int>(points.size()); ++j) {
      problem.AddResidualBlock(
          new se3ba::BalSE3Cost<se3ba::Convention::kWorldToCamera, se3ba::CameraBlock::kJoint>(
              observe(s, c, j)),
          nullptr, camera, points[j].data());
    }
    problem.SetManifold(camera, new CameraManifold);  // tangent [ε (6) | δf δk1 δk2]
  }
  // [/readme:embed-joint-camera-block]
  problem.SetParameterBlockConstant(cameras[0].data());
  problem.SetParameterBlockConstant(points[0].data());

  return solves_to_zero_cost(&problem, "joint camera block");
}

// The same problem with the cameras stored as camera poses T_world_cam (p_cam = p ⊖ D).
bool solve_camera_pose(const Scene& s, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 0.05);
  std::vector<se3ba::Vec12> poses;
  for (const auto& T : s.T_cam_world) {
    se3ba::Vec6 eps;
    for (int k = 0; k < 6; ++k) eps[k] = poses.empty() ? 0.0 : n(rng);
    poses.push_back(se3ba::vec(se3ba::compose(se3ba::se3_exp(eps), se3ba::inverse(T))));
  }
  std::vector<se3ba::Vec3> points = s.p_world;
  std::vector<std::array<double, 3>> intrinsics = s.intrinsics;
  for (size_t j = 1; j < points.size(); ++j) points[j] += se3ba::Vec3(n(rng), n(rng), n(rng));

  ceres::Problem problem;
  for (int c = 0; c < 3; ++c) {
    // [readme:embed-camera-pose]
    double* pose = poses[c].data();  // vec([R|t]) of T_world_cam: the camera's pose
    for (int j = 0; j < static_cast<int>(points.size()); ++j) {
      problem.AddResidualBlock(
          new se3ba::BalSE3Cost<se3ba::Convention::kCameraPose>(observe(s, c, j)), nullptr, pose,
          intrinsics[c].data(), points[j].data());
    }
    problem.SetManifold(pose, new se3ba::SE3Manifold);
    // [/readme:embed-camera-pose]
    problem.SetParameterBlockConstant(intrinsics[c].data());
  }
  problem.SetParameterBlockConstant(poses[0].data());
  problem.SetParameterBlockConstant(points[0].data());

  return solves_to_zero_cost(&problem, "camera-pose");
}

// [readme:embed-eigen-quat]
// Point-set alignment on a pose stored the way many Ceres projects do: a translation followed by
// Eigen::Quaterniond::coeffs(), [x y z qx qy qz qw], in one 7-double block.
struct AlignmentError {
  AlignmentError(const se3ba::Vec3& a, const se3ba::Vec3& b) : a_(a), b_(b) {}
  template <typename T>
  bool operator()(const T* pose, T* residual) const {  // r = R(q)·a + t − b
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = q * a_.cast<T>() + t - b_.cast<T>();
    return true;
  }
  se3ba::Vec3 a_, b_;
};
// [/readme:embed-eigen-quat]

bool solve_eigen_quat_alignment(std::mt19937& rng) {
  const Eigen::Quaterniond q_true(Eigen::AngleAxisd(1.2, se3ba::Vec3(1, 2, 3).normalized()));
  const se3ba::Vec3 t_true(0.3, -1.0, 2.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double pose[7] = {0, 0, 0, 0, 0, 0, 1};  // identity: 69° from the answer
  ceres::Problem problem;
  for (int i = 0; i < 20; ++i) {
    const se3ba::Vec3 a(u(rng), u(rng), u(rng));
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AlignmentError, 3, 7>(
                                 new AlignmentError(a, q_true * a + t_true)),
                             nullptr, pose);
  }
  // [readme:embed-eigen-quat-manifold]
  problem.SetManifold(pose, new se3ba::SE3EigenQuatManifold);  // [x y z qx qy qz qw], e^ε·x
  // [/readme:embed-eigen-quat-manifold]
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Eigen::Quaterniond q(pose[6], pose[3], pose[4], pose[5]);
  const double angle_error = q.angularDistance(q_true);
  const double t_error = (se3ba::Vec3(pose[0], pose[1], pose[2]) - t_true).norm();
  std::printf("eigen-quat alignment: angle error %.3g rad, translation error %.3g\n", angle_error,
              t_error);
  return angle_error < 1e-7 && t_error < 1e-7;  // Ceres' default tolerances
}

}  // namespace

int main() {
  std::mt19937 rng(7);
  const Scene scene = make_scene(rng);
  bool ok = solve_world_to_camera(scene, rng);
  ok = solve_camera_pose(scene, rng) && ok;
  ok = solve_joint_camera_block(scene, rng) && ok;
  ok = solve_eigen_quat_alignment(rng) && ok;
  std::printf("%s\n", ok ? "consumer: OK" : "consumer: FAILED");
  return ok ? 0 : 1;
}
