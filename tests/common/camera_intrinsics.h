// Random intrinsics near a real camera for the cost tests.
#pragma once

#include <random>
#include <vector>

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
  return k;
}

}  // namespace se3ba::testing
