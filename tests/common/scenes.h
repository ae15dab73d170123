// Generated scenes of the tests: a ring of cameras (generate_scene's "ring" layout) and a scene
// perturbed by perturb_scene.
#pragma once

#include <cstdint>

#include "se3ba/io/scene.h"
#include "se3ba/problems/generator.h"

namespace se3ba::testing {

// generate_scene with layout "ring", these counts and seed, the other options at their defaults.
inline BalScene ring_scene(int num_cameras, int num_points,
                           std::uint32_t seed = GeneratorOptions().seed) {
  GeneratorOptions g;
  g.layout = "ring";
  g.num_cameras = num_cameras;
  g.num_points = num_points;
  g.seed = seed;
  return generate_scene(g);
}

// `scene` after perturb_scene with these σ (rotation in degrees) and seed.
inline BalScene perturbed(BalScene scene, double rotation_sigma, double translation_sigma,
                          double point_sigma, std::uint32_t seed = PerturbOptions().seed) {
  PerturbOptions p;
  p.rotation_sigma = rotation_sigma;
  p.translation_sigma = translation_sigma;
  p.point_sigma = point_sigma;
  p.seed = seed;
  perturb_scene(&scene, p);
  return scene;
}

// `scene` with only the first observation of `camera` kept: that camera sees one point, so its
// free intrinsics are not observable (a rank-deficient covariance problem).
inline BalScene with_one_observation_of(BalScene scene, int camera) {
  std::vector<BalObservation> kept;
  int seen = 0;
  for (const BalObservation& o : scene.observations) {
    if (o.camera == camera && ++seen > 1) continue;
    kept.push_back(o);
  }
  scene.observations = kept;
  return scene;
}

}  // namespace se3ba::testing
