// Tests of generate_scene and perturb_scene.
#include "se3ba/problems/generator.h"

#include <ceres/rotation.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "se3ba/io/ply.h"
#include "se3ba/problems/camera_models.h"

namespace se3ba {
namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kLayouts[] = {"ring", "trajectory", "nadir"};

Mat3 rotation(const BalCamera& c) {  // R_cam_world
  Mat3 R;
  ceres::AngleAxisToRotationMatrix(c.angle_axis.data(), R.data());
  return R;
}

// World direction the camera looks along: its −z axis, R_world_cam·(0, 0, −1).
Vec3 view_direction(const BalCamera& c) { return -rotation(c).row(2).transpose(); }

Vec3 to_camera(const BalCamera& c, const Vec3& p_world) {
  const double extrinsics[6] = {c.angle_axis[0], c.angle_axis[1], c.angle_axis[2],
                                c.t[0],          c.t[1],          c.t[2]};
  return bal_world_to_camera<double>(extrinsics, p_world);
}

Vec2 project(const BalCamera& c, const Vec3& p_world) {
  const double intrinsics[3] = {c.f, c.k1, c.k2};
  return bal_project_camera_point<double>(to_camera(c, p_world), intrinsics);
}

bool bit_identical(const BalScene& a, const BalScene& b) {
  if (a.num_cameras() != b.num_cameras() || a.num_points() != b.num_points() ||
      a.num_observations() != b.num_observations()) {
    return false;
  }
  for (int i = 0; i < a.num_cameras(); ++i) {
    const BalCamera &x = a.cameras[i], &y = b.cameras[i];
    if (std::memcmp(x.angle_axis.data(), y.angle_axis.data(), 3 * sizeof(double)) != 0 ||
        std::memcmp(x.t.data(), y.t.data(), 3 * sizeof(double)) != 0 || x.f != y.f ||
        x.k1 != y.k1 || x.k2 != y.k2) {
      return false;
    }
  }
  for (int i = 0; i < a.num_points(); ++i) {
    if (std::memcmp(a.points[i].data(), b.points[i].data(), 3 * sizeof(double)) != 0) return false;
  }
  for (int i = 0; i < a.num_observations(); ++i) {
    const BalObservation &x = a.observations[i], &y = b.observations[i];
    if (x.camera != y.camera || x.point != y.point ||
        std::memcmp(x.uv.data(), y.uv.data(), 2 * sizeof(double)) != 0) {
      return false;
    }
  }
  return true;
}

// Angle of the rotation R_a·R_bᵀ, radians.
double angle_between(const BalCamera& a, const BalCamera& b) {
  const Mat3 dR = rotation(a) * rotation(b).transpose();
  return std::acos(std::clamp((dR.trace() - 1.0) / 2.0, -1.0, 1.0));
}

TEST(GenerateScene, SameSeedGivesTheSameSceneBitForBit) {
  for (const char* layout : kLayouts) {
    GeneratorOptions options;
    options.layout = layout;
    options.seed = 42;
    const BalScene a = generate_scene(options);
    const BalScene b = generate_scene(options);
    EXPECT_TRUE(bit_identical(a, b)) << layout;
    options.seed = 43;
    EXPECT_FALSE(bit_identical(a, generate_scene(options))) << layout;
  }
}

TEST(GenerateScene, HasTheRequestedSizesAndIntrinsics) {
  for (const char* layout : kLayouts) {
    GeneratorOptions options;
    options.layout = layout;
    options.num_cameras = 7;
    options.num_points = 123;
    options.focal = 321;
    options.k1 = -0.05;
    options.k2 = 0.002;
    const BalScene s = generate_scene(options);
    EXPECT_EQ(s.num_cameras(), 7) << layout;
    EXPECT_EQ(s.num_points(), 123) << layout;
    for (const BalCamera& c : s.cameras) {
      ASSERT_EQ(c.f, 321) << layout;
      ASSERT_EQ(c.k1, -0.05) << layout;
      ASSERT_EQ(c.k2, 0.002) << layout;
    }
  }
}

TEST(GenerateScene, EveryPointHasAtLeastMinTrackObservations) {
  for (const char* layout : kLayouts) {
    for (const double min_track : {2.0, 3.0, 5.0}) {
      GeneratorOptions options;
      options.layout = layout;
      options.num_cameras = 9;
      options.num_points = 300;
      options.min_track = min_track;
      const BalScene s = generate_scene(options);
      std::vector<int> track(s.num_points(), 0);
      std::vector<std::vector<int>> cameras_of(s.num_points());
      for (const BalObservation& o : s.observations) {
        ++track[o.point];
        cameras_of[o.point].push_back(o.camera);
      }
      for (int p = 0; p < s.num_points(); ++p) {
        ASSERT_GE(track[p], min_track) << layout << " point " << p;
        // A camera observes a point at most once.
        std::vector<int> cams = cameras_of[p];
        std::sort(cams.begin(), cams.end());
        ASSERT_TRUE(std::adjacent_find(cams.begin(), cams.end()) == cams.end())
            << layout << " point " << p;
      }
    }
  }
}

TEST(GenerateScene, ObservationsAreInFrontAndInsideTheImage) {
  for (const char* layout : kLayouts) {
    GeneratorOptions options;
    options.layout = layout;
    options.pixel_noise = 0;
    options.k1 = -0.1;
    options.k2 = 0.01;
    const BalScene s = generate_scene(options);
    const double half = 0.8 * options.focal;
    for (const BalObservation& o : s.observations) {
      const BalCamera& c = s.cameras[o.camera];
      const Vec3& p = s.points[o.point];
      ASSERT_LT(to_camera(c, p).z(), 0.0) << layout << ": point behind camera";
      ASSERT_LE(o.uv.cwiseAbs().maxCoeff(), half) << layout;
      ASSERT_LT((project(c, p) - o.uv).norm(), 1e-9) << layout;  // noise-free: exact projection
    }
  }
}

// Every normalized image point (x, y) that passes the generator's visibility test (inside the
// image, where the distortion does not fold) lies within max_visible_image_radius.
TEST(MaxVisibleImageRadius, BoundsEveryVisibleImagePointAndIsTightWithoutDistortion) {
  const double f = 500, h = 400;
  struct Case {
    double k1, k2;
  };
  for (const Case c : {Case{0, 0}, Case{-0.1, 0}, Case{0.2, 0}, Case{-0.1, 0.01}, Case{0, -0.05},
                       Case{0.1, -0.02}, Case{0.05, 0.3}, Case{-0.3, 0.5}}) {
    const double tau = max_visible_image_radius(f, h, c.k1, c.k2);
    ASSERT_GT(tau, 0.0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> coord(-6.0, 6.0);
    int visible = 0;
    for (int n = 0; n < 200000; ++n) {
      const double x = coord(rng) * coord(rng) / 6, y = coord(rng) * coord(rng) / 6;
      const double r2 = x * x + y * y;
      if (1.0 + 3.0 * c.k1 * r2 + 5.0 * c.k2 * r2 * r2 <= 0.0) continue;
      const double d = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
      if (std::abs(f * d * x) > h || std::abs(f * d * y) > h) continue;
      ++visible;
      ASSERT_LE(std::sqrt(r2), tau) << "k1 " << c.k1 << " k2 " << c.k2;
    }
    EXPECT_GT(visible, 1000);
  }
  EXPECT_NEAR(max_visible_image_radius(f, h, 0, 0), std::sqrt(2.0) * h / f, 1e-8);
  // k1 < 0, k2 > 0 with a fold between two roots: the distortion unfolds again, no bound.
  EXPECT_TRUE(std::isinf(max_visible_image_radius(f, h, -0.3, 0.01)));
}

// The cameras the generator skips after a cheap projection (depth, and image radius against
// max_visible_image_radius) are ones the exact test would reject: a brute-force visibility count
// over every camera agrees with the scene.
TEST(GenerateScene, SkippingFarCamerasKeepsEveryObservation) {
  for (const char* layout : kLayouts) {
    GeneratorOptions options;
    options.layout = layout;
    options.num_cameras = 40;
    options.num_points = 400;
    options.pixel_noise = 0;
    options.k1 = -0.05;
    options.k2 = 0.01;
    options.max_depth = 12;
    const BalScene s = generate_scene(options);
    const double half = 0.8 * options.focal;
    std::vector<int> seen(s.points.size(), 0);
    for (std::size_t j = 0; j < s.points.size(); ++j) {
      for (const BalCamera& c : s.cameras) {
        const Vec3 p_cam = to_camera(c, s.points[j]);
        if (-p_cam.z() < 0.05 * options.scale || -p_cam.z() > options.max_depth) continue;
        const double r2 = p_cam.head<2>().squaredNorm() / (p_cam.z() * p_cam.z());
        if (1.0 + 3.0 * c.k1 * r2 + 5.0 * c.k2 * r2 * r2 <= 0.0) continue;
        if (project(c, s.points[j]).cwiseAbs().maxCoeff() > half) continue;
        ++seen[j];
      }
    }
    std::vector<int> observed(s.points.size(), 0);
    for (const BalObservation& o : s.observations) ++observed[o.point];
    EXPECT_EQ(observed, seen) << layout;
  }
}

TEST(GenerateScene, PixelNoiseIsGaussianWithTheRequestedSigma) {
  GeneratorOptions options;
  options.pixel_noise = 0.7;
  options.num_points = 1000;
  const BalScene s = generate_scene(options);
  double sum = 0, sum_sq = 0;
  int n = 0;
  for (const BalObservation& o : s.observations) {
    const Vec2 e = o.uv - project(s.cameras[o.camera], s.points[o.point]);
    for (int k = 0; k < 2; ++k) {
      sum += e[k];
      sum_sq += e[k] * e[k];
      ++n;
    }
  }
  const double sigma = std::sqrt(sum_sq / n);
  EXPECT_NEAR(sigma, 0.7, 0.03 * 0.7);
  EXPECT_NEAR(sum / n, 0.0, 5 * 0.7 / std::sqrt(n));
}

TEST(GenerateScene, RingCamerasLookAtTheCentre) {
  GeneratorOptions options;
  options.layout = "ring";
  options.num_cameras = 12;
  const BalScene s = generate_scene(options);
  for (int i = 0; i < s.num_cameras(); ++i) {
    const Vec3 center = bal_camera_center(s.cameras[i]);
    EXPECT_NEAR(center.head<2>().norm(), options.scale, 0.02 * options.scale) << "camera " << i;
    EXPECT_GT(view_direction(s.cameras[i]).dot(-center.normalized()), 0.99) << "camera " << i;
  }
}

TEST(GenerateScene, TrajectoryCamerasMoveForwardAndLookAhead) {
  GeneratorOptions options;
  options.layout = "trajectory";
  options.num_cameras = 15;
  const BalScene s = generate_scene(options);
  for (int i = 0; i < s.num_cameras(); ++i) {
    EXPECT_GT(view_direction(s.cameras[i]).x(), 0.99) << "camera " << i;
    if (i > 0) {
      EXPECT_GT(bal_camera_center(s.cameras[i]).x(), bal_camera_center(s.cameras[i - 1]).x());
    }
  }
}

TEST(GenerateScene, NadirCamerasLookStraightDown) {
  GeneratorOptions options;
  options.layout = "nadir";
  options.num_cameras = 9;
  const BalScene s = generate_scene(options);
  for (int i = 0; i < s.num_cameras(); ++i) {
    const Vec3 view = view_direction(s.cameras[i]);
    EXPECT_LT((view - Vec3(0, 0, -1)).norm(), 1e-12) << "camera " << i << ": " << view.transpose();
    EXPECT_GT(bal_camera_center(s.cameras[i]).z(), 0.9 * options.scale) << "camera " << i;
  }
  for (const Vec3& p : s.points) ASSERT_LT(std::abs(p.z()), 0.1 * options.scale);
}

TEST(GenerateScene, NadirWithUpAxisXIsTheYprGimbalLock) {
  // pitch = −asin(R(2,0)) for R = Rz(yaw)·Ry(pitch)·Rx(roll)  [Blanco10, (2.18)]; |R(2,0)| = 1
  // is pitch = ±90°, for both R_cam_world (world-to-camera) and R_world_cam (camera pose).
  GeneratorOptions options;
  options.layout = "nadir";
  options.up_axis = "x";
  const BalScene s = generate_scene(options);
  for (int i = 0; i < s.num_cameras(); ++i) {
    const Mat3 R_cam_world = rotation(s.cameras[i]);
    EXPECT_NEAR(std::abs(R_cam_world(2, 0)), 1.0, 1e-12) << "camera " << i;
    EXPECT_NEAR(std::abs(R_cam_world.transpose()(2, 0)), 1.0, 1e-12) << "camera " << i;
    // Still looking "down", i.e. along −x, the relabelled up axis.
    EXPECT_LT((view_direction(s.cameras[i]) - Vec3(-1, 0, 0)).norm(), 1e-12) << "camera " << i;
  }
  // With up = z the nadir cameras are not at the gimbal lock (pitch 0).
  options.up_axis = "z";
  const BalScene z_up = generate_scene(options);
  EXPECT_LT(std::abs(rotation(z_up.cameras[0])(2, 0)), 1e-12);
}

TEST(GenerateScene, RejectsBadOptions) {
  const auto with = [](auto edit) {
    GeneratorOptions options;
    edit(&options);
    return options;
  };
  const std::vector<GeneratorOptions> bad = {
      with([](GeneratorOptions* o) { o->layout = "spiral"; }),
      with([](GeneratorOptions* o) { o->up_axis = "y"; }),
      with([](GeneratorOptions* o) { o->num_cameras = 0; }),
      with([](GeneratorOptions* o) { o->num_points = -1; }),
      with([](GeneratorOptions* o) { o->focal = 0; }),
      with([](GeneratorOptions* o) { o->pixel_noise = -1; }),
      with([](GeneratorOptions* o) { o->k1 = std::numeric_limits<double>::quiet_NaN(); }),
      with([](GeneratorOptions* o) { o->scale = 0; }),
      with([](GeneratorOptions* o) { o->min_track = 0.5; }),
      with([](GeneratorOptions* o) { o->min_track = 11; }),  // more than num_cameras = 10
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_THROW(generate_scene(bad[i]), InvalidValueError) << "case " << i;
  }
}

TEST(GenerateScene, ThrowsWhenPointsCannotBePlaced) {
  GeneratorOptions options;
  options.layout = "nadir";
  options.num_cameras = 4;
  options.min_track = 4;
  options.image_half_size = 1;  // a 2-pixel image: no point is seen by all four cameras
  options.max_attempts_per_point = 10;
  try {
    generate_scene(options);
    ADD_FAILURE() << "expected InvalidValueError";
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("placed only"));
  }
}

BalScene base_scene() {
  GeneratorOptions options;
  options.num_cameras = 400;
  options.num_points = 50;
  options.min_track = 1;
  return generate_scene(options);
}

TEST(PerturbScene, ZeroSigmasLeaveTheSceneBitIdentical) {
  const BalScene original = base_scene();
  BalScene scene = original;
  perturb_scene(&scene, PerturbOptions());
  EXPECT_TRUE(bit_identical(scene, original));
}

TEST(PerturbScene, SameSeedSamePerturbation) {
  PerturbOptions options;
  options.rotation_sigma = 1;
  options.translation_sigma = 0.1;
  options.point_sigma = 0.2;
  options.seed = 5;
  BalScene a = base_scene(), b = base_scene();
  perturb_scene(&a, options);
  perturb_scene(&b, options);
  EXPECT_TRUE(bit_identical(a, b));
  options.seed = 6;
  BalScene c = base_scene();
  perturb_scene(&c, options);
  EXPECT_FALSE(bit_identical(a, c));
}

TEST(PerturbScene, RotationNoiseKeepsCentresAndHasTheRequestedSigmaInDegrees) {
  const BalScene original = base_scene();
  BalScene scene = original;
  PerturbOptions options;
  options.rotation_sigma = 2.0;  // degrees
  perturb_scene(&scene, options);
  const double sigma = options.rotation_sigma * kPi / 180.0;
  double sum_sq = 0;
  for (int i = 0; i < scene.num_cameras(); ++i) {
    const Vec3 c0 = bal_camera_center(original.cameras[i]);
    ASSERT_LT((bal_camera_center(scene.cameras[i]) - c0).norm(), 1e-9 * (1 + c0.norm()));
    const double angle = angle_between(scene.cameras[i], original.cameras[i]);
    sum_sq += angle * angle;
  }
  // |δ|² of δ ~ N(0, σ²·I₃) has mean 3σ²; 400 samples: relative standard error ≈ 4%.
  EXPECT_NEAR(sum_sq / scene.num_cameras(), 3 * sigma * sigma, 0.2 * 3 * sigma * sigma);
  EXPECT_TRUE(bit_identical(BalScene{{}, scene.points, scene.observations},
                            BalScene{{}, original.points, original.observations}));
}

TEST(PerturbScene, TranslationNoiseMovesCentresKeepsRotations) {
  const BalScene original = base_scene();
  BalScene scene = original;
  PerturbOptions options;
  options.translation_sigma = 0.3;
  perturb_scene(&scene, options);
  double sum_sq = 0;
  for (int i = 0; i < scene.num_cameras(); ++i) {
    ASSERT_EQ(scene.cameras[i].angle_axis, original.cameras[i].angle_axis);
    ASSERT_EQ(scene.cameras[i].f, original.cameras[i].f);
    sum_sq += (bal_camera_center(scene.cameras[i]) - bal_camera_center(original.cameras[i]))
                  .squaredNorm();
  }
  EXPECT_NEAR(sum_sq / scene.num_cameras(), 3 * 0.09, 0.2 * 3 * 0.09);
}

TEST(PerturbScene, PointNoiseMovesOnlyPoints) {
  const BalScene original = base_scene();
  BalScene scene = original;
  PerturbOptions options;
  options.point_sigma = 0.5;
  perturb_scene(&scene, options);
  double sum_sq = 0;
  for (int i = 0; i < scene.num_points(); ++i) {
    sum_sq += (scene.points[i] - original.points[i]).squaredNorm();
  }
  EXPECT_NEAR(sum_sq / scene.num_points(), 3 * 0.25, 0.35 * 3 * 0.25);  // 50 points
  EXPECT_TRUE(bit_identical(BalScene{scene.cameras, {}, {}}, BalScene{original.cameras, {}, {}}));
}

TEST(PerturbScene, RejectsNegativeOrNonFiniteSigma) {
  BalScene scene = base_scene();
  PerturbOptions options;
  options.rotation_sigma = -1;
  EXPECT_THROW(perturb_scene(&scene, options), InvalidValueError);
  options.rotation_sigma = 0;
  options.point_sigma = std::numeric_limits<double>::infinity();
  EXPECT_THROW(perturb_scene(&scene, options), InvalidValueError);
  EXPECT_THROW(perturb_scene(nullptr, PerturbOptions()), InvalidValueError);
}

}  // namespace
}  // namespace se3ba
