// Random intrinsics near a real camera for the cost tests.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "se3ba/problems/camera_models.h"

namespace se3ba::testing {

// Camera model M's parameters: focal ~ 1000 px, principal point near (640, 480), mild distortion
// (up to the OPENCV model's tangential terms).
template <class M>
std::vector<double> random_intrinsics(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> k(M::kNumParams);
  for (int i : M::kFocal) k[i] = 1000.0 + 300.0 * u(rng);
  int n = 0;
  for (int i : M::kPrincipalPoint) k[i] = (n++ == 0 ? 640.0 : 480.0) + 20.0 * u(rng);
  n = 0;
  for (int i : M::kExtra) k[i] = (n++ < 2 ? 0.1 : 0.01) * u(rng);
  // FOV switches to COLMAP's series, discontinuously, at |ω| = √ε = 0.01 (camera_models.h);
  // Ridders' first steps (3.2e-3 here) must not straddle it, so |ω| stays 0.005 clear of it.
  if constexpr (M::kModel == CameraModel::kFov) {
    double& omega = k[M::kExtra[0]];
    if (std::abs(std::abs(omega) - std::sqrt(M::kSeriesEpsilon)) < 0.005) omega *= 3.0;
  }
  // EUCM near a real fisheye's: α around 0.5 (in [0, 1]), β around 1 (> 0).
  if constexpr (M::kModel == CameraModel::kEucm) {
    k[4] += 0.5;
    k[5] += 1.0;
  }
  return k;
}

}  // namespace se3ba::testing
