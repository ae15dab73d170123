// Random and hand-built test poses shared by the tests: YPR poses (some near gimbal lock),
// non-unit quaternions, 3×4 poses in every rotation regime, and the 4×4 of a 3×4 pose.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "common/numeric_diff.h"
#include "se3ba/core/types.h"

namespace se3ba::testing {

// Random YPR pose; every 4th one has pitch within [1e-6, 1e-4] rad of ±90°.
inline PoseYPR random_ypr_pose(std::mt19937& rng, int trial) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), half(-M_PI / 2, M_PI / 2),
      log_offset(-6.0, -4.0);
  PoseYPR p;
  p << random_vec3(rng, 5.0), angle(rng), half(rng), angle(rng);
  if (trial % 4 == 0) {
    const double sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
    p[4] = sign * (M_PI / 2 - std::pow(10.0, log_offset(rng)));
  }
  return p;
}

// A non-unit quaternion with random norm in [0.2, 5] and random sign (so qr < 0 occurs).
inline Quat random_nonunit_quat(std::mt19937& rng) {
  std::uniform_real_distribution<double> scale(0.2, 5.0);
  const double sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
  return sign * scale(rng) * random_quat(rng);
}

inline PoseMat make_pose(const Mat3& R, const Vec3& t) {
  PoseMat m;
  m.leftCols<3>() = R;
  m.col(3) = t;
  return m;
}

inline Mat3 rotation_about(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// [R(q) | t]: q uniformly random (R by Eigen, not by the library), t uniform in [−5, 5]³.
inline PoseMat random_pose(std::mt19937& rng) {
  const Quat q = random_quat(rng);
  return make_pose(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix(),
                   random_vec3(rng, 5.0));
}

// Test poses: 100 uniform rotations, 20 large rotations (θ ∈ [2.5, π)), 20 within 1e-6 of π
// (the first exactly π), 10 tiny rotations, the identity. Rotations are built with Eigen, not
// lie.h.
inline std::vector<PoseMat> test_poses(std::mt19937& rng) {
  constexpr double kPi = 3.14159265358979323846;
  std::uniform_real_distribution<double> large(2.5, kPi);
  std::uniform_real_distribution<double> near_pi(0.0, 1e-6);
  std::uniform_real_distribution<double> log_tiny(-12.0, -3.0);
  std::vector<PoseMat> poses;
  for (int i = 0; i < 100; ++i) poses.push_back(random_pose(rng));
  for (int i = 0; i < 20; ++i) {
    poses.push_back(make_pose(rotation_about(random_vec3(rng), large(rng)), random_vec3(rng, 5.0)));
  }
  for (int i = 0; i < 20; ++i) {
    const double angle = (i == 0) ? kPi : kPi - near_pi(rng);
    poses.push_back(make_pose(rotation_about(random_vec3(rng), angle), random_vec3(rng, 5.0)));
  }
  for (int i = 0; i < 10; ++i) {
    const double angle = std::pow(10.0, log_tiny(rng));
    poses.push_back(make_pose(rotation_about(random_vec3(rng), angle), random_vec3(rng, 5.0)));
  }
  poses.push_back(make_pose(Mat3::Identity(), Vec3::Zero()));
  return poses;
}

// [R t; 0 0 0 1], written out here so tests need not use the library's to_homogeneous.
inline Mat4 to_4x4(const PoseMat& m) {
  Mat4 h = Mat4::Identity();
  h.topRows<3>() = m;
  return h;
}

}  // namespace se3ba::testing
