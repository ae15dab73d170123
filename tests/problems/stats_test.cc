// Tests of compute_stats / format_stats.
#include "se3ba/problems/stats.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "se3ba/problems/generator.h"

namespace se3ba {
namespace {

using ::testing::HasSubstr;

// Two cameras looking down −z, three points; residuals worked out by hand below.
BalScene tiny_scene() {
  BalScene s;
  BalCamera c0;  // identity pose, f = 100, no distortion
  c0.f = 100;
  BalCamera c1;  // t = (0, 0, −1), f = 100, k1 = 0.5
  c1.t = Vec3(0, 0, -1);
  c1.f = 100;
  c1.k1 = 0.5;
  s.cameras = {c0, c1};
  s.points = {Vec3(1, 2, -4), Vec3(0, 0, -2), Vec3(0, 0, 3)};
  // Point 0 in camera 0: P = (1, 2, −4), q = −P/P_z = (0.25, 0.5), uv = (25, 50); r = (−1, 0).
  // Point 0 in camera 1: P = (1, 2, −5), q = (0.2, 0.4), |q|² = 0.2, r = 1 + 0.5·0.2 = 1.1,
  //   uv = 100·1.1·q = (22, 44); r = (0, −3).
  // Point 1 in camera 0: P = (0, 0, −2), uv = (0, 0); r = (0, 0).
  // Point 2 in camera 1: P = (0, 0, 2) is behind the camera; uv = (0, 0); r = (2, 0).
  s.observations = {
      {0, 0, Vec2(26, 50)}, {1, 0, Vec2(22, 47)}, {0, 1, Vec2(0, 0)}, {1, 2, Vec2(-2, 0)}};
  return s;
}

TEST(ComputeStats, TinyHandMadeScene) {
  const SceneStats s = compute_stats(tiny_scene());
  EXPECT_EQ(s.num_cameras, 2);
  EXPECT_EQ(s.num_points, 3);
  EXPECT_EQ(s.num_observations, 4);
  EXPECT_EQ(s.min_obs_per_camera, 2);
  EXPECT_EQ(s.mean_obs_per_camera, 2);
  EXPECT_EQ(s.max_obs_per_camera, 2);
  EXPECT_EQ(s.min_obs_per_point, 1);
  EXPECT_DOUBLE_EQ(s.mean_obs_per_point, 4.0 / 3.0);
  EXPECT_EQ(s.max_obs_per_point, 2);
  EXPECT_EQ(s.num_behind_camera, 1);
  const double sum_sq = 1 + 9 + 0 + 4;
  EXPECT_NEAR(s.initial_cost, 0.5 * sum_sq, 1e-12);
  EXPECT_NEAR(s.initial_rms_px, std::sqrt(sum_sq / 4), 1e-12);
}

TEST(ComputeStats, EmptySceneIsAllZero) {
  const SceneStats s = compute_stats(BalScene());
  EXPECT_EQ(s.num_observations, 0);
  EXPECT_EQ(s.initial_rms_px, 0);
  EXPECT_EQ(s.initial_cost, 0);
  EXPECT_EQ(s.max_obs_per_camera, 0);
}

TEST(ComputeStats, NoiseFreeGeneratedSceneHasZeroError) {
  GeneratorOptions options;
  options.pixel_noise = 0;
  options.k1 = -0.1;
  options.k2 = 0.01;
  const SceneStats s = compute_stats(generate_scene(options));
  EXPECT_LT(s.initial_rms_px, 1e-9);
  EXPECT_EQ(s.num_behind_camera, 0);
  EXPECT_GE(s.min_obs_per_point, 2);
}

TEST(ComputeStats, RmsOfGaussianPixelNoiseIsSigmaTimesSqrtTwo) {
  // E|r|² = 2σ² for independent N(0, σ²) noise on u and v.
  GeneratorOptions options;
  options.pixel_noise = 1.5;
  options.num_points = 2000;
  const SceneStats s = compute_stats(generate_scene(options));
  EXPECT_NEAR(s.initial_rms_px, options.pixel_noise * std::sqrt(2.0),
              0.03 * options.pixel_noise * std::sqrt(2.0));
  EXPECT_NEAR(s.initial_cost, 0.5 * s.num_observations * s.initial_rms_px * s.initial_rms_px,
              1e-9 * s.initial_cost);
}

TEST(ComputeStats, RejectsIndicesOutOfRange) {
  BalScene scene = tiny_scene();
  scene.observations[1].point = 5;
  EXPECT_THROW(compute_stats(scene), FileFormatError);
}

TEST(FormatStats, MentionsEveryField) {
  const std::string text = format_stats(compute_stats(tiny_scene()));
  for (const char* part :
       {"cameras: 2", "points: 3", "observations: 4",
        "observations per camera: min 2, mean 2.00, max 2",
        "observations per point: min 1, mean 1.33, max 2", "behind their camera: 1",
        "RMS reprojection error: 1.87083 px", "initial cost (1/2 sum |r|^2): 7"}) {
    EXPECT_THAT(text, HasSubstr(part));
  }
}

}  // namespace
}  // namespace se3ba
