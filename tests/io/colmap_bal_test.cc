// BAL ↔ COLMAP conversion: conventions (F = diag(1, −1, −1), y negated, RADIAL cameras, ids,
// names, image sizes), the round trip on generated scenes, and the two camera models projecting
// every observation to the same pixel.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "se3ba/core/lie.h"
#include "se3ba/core/quaternion.h"
#include "se3ba/io/colmap.h"
#include "se3ba/problems/generator.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kStatue40 = std::string(SE3BA_SOURCE_DIR) + "/../shared/data/colmap/statue40";

// BAL: P = R(aa)·X + t, q = −P/P_z, r = 1 + k1·|q|² + k2·|q|⁴, uv = f·r·q   (Agarwal et al.)
Vec2 bal_project(const BalCamera& c, const Vec3& X) {
  const Vec3 P = so3_exp<double>(c.angle_axis) * X + c.t;
  const Vec2 q = -P.head<2>() / P.z();
  const double n2 = q.squaredNorm();
  return c.f * (1.0 + c.k1 * n2 + c.k2 * n2 * n2) * q;
}

// COLMAP RADIAL [f, cx, cy, k1, k2] (camera_models.h): p = R(q)·X + t, (u, v) = p_xy/p_z,
// d = k1·r² + k2·r⁴ with r² = u² + v², (x, y) = f·(1 + d)·(u, v) + (cx, cy). SIMPLE_RADIAL is
// k2 = 0.
Vec2 colmap_radial_project(const ColmapImage& im, const ColmapCamera& c, const Vec3& X) {
  const Vec3 p = quat_to_rotation<double>(quat_normalize<double>(im.qvec)) * X + im.tvec;
  const Vec2 uv = p.head<2>() / p.z();
  const double r2 = uv.squaredNorm();
  const double k2 = c.params.size() > 4 ? c.params[4] : 0.0;
  const double d = c.params[3] * r2 + k2 * r2 * r2;
  return c.params[0] * (1.0 + d) * uv + Vec2(c.params[1], c.params[2]);
}

BalScene generated_scene(const std::string& layout, std::uint32_t seed) {
  GeneratorOptions o;
  o.layout = layout;
  o.num_cameras = 6;
  o.num_points = 80;
  o.k1 = -0.05;
  o.k2 = 0.01;
  o.seed = seed;
  BalScene s = generate_scene(o);
  // BAL files list observations camera by camera, as colmap_to_bal does.
  std::stable_sort(
      s.observations.begin(), s.observations.end(),
      [](const BalObservation& a, const BalObservation& b) { return a.camera < b.camera; });
  return s;
}

TEST(BalToColmap, ConventionsIdsNamesAndImageSizes) {
  BalScene s;
  BalCamera c0;
  c0.angle_axis = Vec3(0.1, -0.2, 0.3);
  c0.t = Vec3(1, 2, 3);
  c0.f = 700;
  c0.k1 = 0.01;
  c0.k2 = -0.002;
  s.cameras = {c0, BalCamera(), BalCamera()};  // camera 2 observes nothing
  s.points = {Vec3(0, 0, -5), Vec3(1, 1, -6)};
  s.observations = {{1, 1, Vec2(3.5, -7.25)}, {0, 0, Vec2(-100.2, 50)}, {0, 1, Vec2(20, -60.5)}};
  const ColmapModel m = bal_to_colmap(s);
  validate_colmap_model(m, "converted");
  ASSERT_EQ(m.cameras.size(), 3u);
  ASSERT_EQ(m.images.size(), 3u);
  ASSERT_EQ(m.points3D.size(), 2u);
  // Camera 0: max |u| = 100.2 → width 201 (⌈200.4⌉), max |v| = 60.5 → height 121.
  const ColmapCamera& cam = m.cameras[0];
  EXPECT_EQ(cam.camera_id, 1u);
  EXPECT_STREQ(find_colmap_camera_model(cam.model_id)->name, "RADIAL");
  EXPECT_EQ(cam.width, 201u);
  EXPECT_EQ(cam.height, 121u);
  EXPECT_EQ(cam.params, (std::vector<double>{700, 100.5, 60.5, 0.01, -0.002}));
  EXPECT_EQ(m.cameras[1].width, 7u);    // ⌈2·3.5⌉
  EXPECT_EQ(m.cameras[1].height, 15u);  // ⌈2·7.25⌉
  EXPECT_EQ(m.cameras[2].width, 1u);    // no observations
  EXPECT_EQ(m.cameras[2].height, 1u);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(m.images[j].image_id, j + 1);
    EXPECT_EQ(m.images[j].camera_id, j + 1);
  }
  EXPECT_EQ(m.images[0].name, "image_000001.jpg");
  EXPECT_EQ(m.images[2].name, "image_000003.jpg");
  // Pose: R_colmap = F·R_bal, t_colmap = F·t (F = diag(1, −1, −1)).
  const Mat3 F = Vec3(1, -1, -1).asDiagonal();
  const Mat3 R = quat_to_rotation<double>(m.images[0].qvec);
  EXPECT_LT((R - F * so3_exp<double>(c0.angle_axis)).norm(), 1e-15);
  EXPECT_EQ(m.images[0].tvec, Vec3(1, -2, -3));
  EXPECT_GE(m.images[0].qvec[0], 0.0);
  // Keypoints in observation order, (u + cx, −v + cy), with their point's id.
  ASSERT_EQ(m.images[0].points2D.size(), 2u);
  EXPECT_EQ(m.images[0].points2D[0].xy, Vec2(-100.2 + 100.5, -50 + 60.5));
  EXPECT_EQ(m.images[0].points2D[0].point3D_id, 1u);
  EXPECT_EQ(m.images[0].points2D[1].xy, Vec2(20 + 100.5, 60.5 + 60.5));
  EXPECT_EQ(m.images[0].points2D[1].point3D_id, 2u);
  EXPECT_EQ(m.images[1].points2D[0].xy, Vec2(3.5 + 3.5, 7.25 + 7.5));
  EXPECT_TRUE(m.images[2].points2D.empty());
  // Points: ids from 1, grey, error 0, tracks in observation order.
  EXPECT_EQ(m.points3D[0].point3D_id, 1u);
  EXPECT_EQ(m.points3D[1].point3D_id, 2u);
  EXPECT_EQ(m.points3D[1].xyz, Vec3(1, 1, -6));
  EXPECT_EQ(m.points3D[1].rgb, (std::array<std::uint8_t, 3>{128, 128, 128}));
  EXPECT_EQ(m.points3D[1].error, 0.0);
  ASSERT_EQ(m.points3D[1].track.size(), 2u);
  EXPECT_EQ(m.points3D[1].track[0].image_id, 2u);
  EXPECT_EQ(m.points3D[1].track[0].point2D_idx, 0u);
  EXPECT_EQ(m.points3D[1].track[1].image_id, 1u);
  EXPECT_EQ(m.points3D[1].track[1].point2D_idx, 1u);
  EXPECT_EQ(m.num_observations(), 3u);
  EXPECT_EQ(m.image_index(3), 2);  // indexed
  EXPECT_EQ(m.point3D_index(2), 1);
}

TEST(BalToColmap, BalAndRadialProjectionsAgree) {
  for (const std::string layout : {"ring", "trajectory", "nadir"}) {
    const BalScene s = generated_scene(layout, 7);
    const ColmapModel m = bal_to_colmap(s);
    std::vector<std::size_t> next(s.cameras.size(), 0);
    for (const BalObservation& o : s.observations) {
      const std::size_t j = static_cast<std::size_t>(o.camera);
      const ColmapImage& im = m.images[j];
      const ColmapCamera& c = m.cameras[j];
      const Vec2 uv = bal_project(s.cameras[j], s.points[static_cast<std::size_t>(o.point)]);
      const Vec2 xy = colmap_radial_project(im, c, s.points[static_cast<std::size_t>(o.point)]);
      ASSERT_LT((xy - Vec2(uv.x() + c.params[1], -uv.y() + c.params[2])).norm(), 1e-9)
          << layout << " camera " << j;
      // The keypoint is the observation in COLMAP's pixel frame, inside the image.
      const ColmapPoint2D& k = im.points2D[next[j]++];
      ASSERT_EQ(k.xy, Vec2(o.uv.x() + c.params[1], -o.uv.y() + c.params[2]));
      ASSERT_GE(k.xy.x(), 0.0);
      ASSERT_LE(k.xy.x(), static_cast<double>(c.width));
      ASSERT_GE(k.xy.y(), 0.0);
      ASSERT_LE(k.xy.y(), static_cast<double>(c.height));
    }
  }
}

void expect_same_scene(const BalScene& a, const BalScene& b, double tol) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (std::size_t j = 0; j < a.cameras.size(); ++j) {
    const BalCamera &x = a.cameras[j], &y = b.cameras[j];
    EXPECT_LT((x.angle_axis - y.angle_axis).norm(), tol) << "camera " << j;
    EXPECT_LT((x.t - y.t).norm(), tol) << "camera " << j;
    EXPECT_EQ(x.f, y.f);
    EXPECT_EQ(x.k1, y.k1);
    EXPECT_EQ(x.k2, y.k2);
  }
  for (std::size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]);
  for (std::size_t k = 0; k < a.observations.size(); ++k) {
    EXPECT_EQ(a.observations[k].camera, b.observations[k].camera) << k;
    EXPECT_EQ(a.observations[k].point, b.observations[k].point) << k;
    EXPECT_LT((a.observations[k].uv - b.observations[k].uv).norm(), tol) << k;
  }
}

TEST(BalColmapRoundTrip, GeneratedScenesComeBack) {
  for (const std::string layout : {"ring", "trajectory", "nadir"}) {
    for (std::uint32_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(layout + " seed " + std::to_string(seed));
      const BalScene s = generated_scene(layout, seed);
      expect_same_scene(colmap_to_bal(bal_to_colmap(s)), s, 1e-12);
    }
  }
}

TEST(BalColmapRoundTrip, ThroughBothFileFormats) {
  const BalScene s = generated_scene("ring", 11);
  const ColmapModel m = bal_to_colmap(s);
  for (ColmapFormat f : {ColmapFormat::kBinary, ColmapFormat::kText}) {
    const fs::path dir = fs::path(::testing::TempDir()) /
                         ("se3ba_colmap_bal_" + std::to_string(getpid()) + to_string(f));
    fs::remove_all(dir);
    write_colmap_model(dir.string(), m, f);
    expect_same_scene(colmap_to_bal(read_colmap_model(dir.string(), f)), s, 1e-12);
    fs::remove_all(dir);
  }
}

// Three images on two cameras of every BAL-expressible kind, points out of id order.
ColmapModel mixed_model() {
  ColmapModel m;
  m.cameras.push_back({4, 0, 100, 80, {300, 50, 40}});              // SIMPLE_PINHOLE
  m.cameras.push_back({2, 1, 100, 80, {310, 310, 49, 41}});         // PINHOLE, fx == fy
  m.cameras.push_back({9, 2, 100, 80, {320, 51, 42, -0.1}});        // SIMPLE_RADIAL
  m.cameras.push_back({1, 3, 100, 80, {330, 52, 43, -0.2, 0.05}});  // RADIAL
  m.cameras.push_back({5, 4, 100, 80, {1, 1, 1, 1, 0, 0, 0, 0}});   // OPENCV, unused
  const Vec4 q = Vec4(2, 0.2, -0.4, 0.6);  // not unit: colmap_to_bal normalizes
  auto image = [&](std::uint32_t id, std::uint32_t cam) {
    ColmapImage im;
    im.image_id = id;
    im.qvec = q;
    im.tvec = Vec3(0.5 * id, -1, 2);
    im.camera_id = cam;
    im.name = "im" + std::to_string(id);
    return im;
  };
  m.images = {image(30, 4), image(10, 2), image(20, 9), image(40, 1), image(50, 9)};
  ColmapPoint3D a, b;
  a.point3D_id = 77;
  a.xyz = Vec3(0.1, 0.2, 5);
  b.point3D_id = 12;
  b.xyz = Vec3(-0.3, 0.1, 6);
  m.points3D = {a, b};
  auto add = [&](std::size_t i, double x, double y, int point) {
    ColmapPoint2D p;
    p.xy = Vec2(x, y);
    if (point >= 0) {
      ColmapPoint3D& pt = m.points3D[static_cast<std::size_t>(point)];
      p.point3D_id = pt.point3D_id;
      pt.track.push_back(
          {m.images[i].image_id, static_cast<std::uint32_t>(m.images[i].points2D.size())});
    }
    m.images[i].points2D.push_back(p);
  };
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    add(i, 10 + i, 20, 1);
    add(i, 11, 21 + i, -1);  // dropped
    add(i, 12, 22, 0);
  }
  m.build_index();
  return m;
}

TEST(ColmapToBal, MapsEveryBalExpressibleModel) {
  const ColmapModel m = mixed_model();
  const BalScene s = colmap_to_bal(m);
  ASSERT_EQ(s.cameras.size(), 5u);  // one per image; camera 9 is duplicated
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[0], Vec3(0.1, 0.2, 5));  // file order, not id order
  EXPECT_EQ(s.points[1], Vec3(-0.3, 0.1, 6));
  const double f[5] = {300, 310, 320, 330, 320};
  const double k1[5] = {0, 0, -0.1, -0.2, -0.1};
  const double k2[5] = {0, 0, 0, 0.05, 0};
  const Vec2 c[5] = {Vec2(50, 40), Vec2(49, 41), Vec2(51, 42), Vec2(52, 43), Vec2(51, 42)};
  const Mat3 F = Vec3(1, -1, -1).asDiagonal();
  const Mat3 R = quat_to_rotation<double>(quat_normalize<double>(m.images[0].qvec));
  ASSERT_EQ(s.observations.size(), 10u);
  for (int j = 0; j < 5; ++j) {
    const BalCamera& b = s.cameras[static_cast<std::size_t>(j)];
    EXPECT_EQ(b.f, f[j]);
    EXPECT_EQ(b.k1, k1[j]);
    EXPECT_EQ(b.k2, k2[j]);
    EXPECT_LT((so3_exp<double>(b.angle_axis) - F * R).norm(), 1e-14);
    EXPECT_EQ(b.t, F * m.images[static_cast<std::size_t>(j)].tvec);
    // Image by image, keypoint order, without the keypoint that has no 3D point.
    const BalObservation& o0 = s.observations[static_cast<std::size_t>(2 * j)];
    const BalObservation& o1 = s.observations[static_cast<std::size_t>(2 * j + 1)];
    EXPECT_EQ(o0.camera, j);
    EXPECT_EQ(o0.point, 1);
    EXPECT_EQ(o0.uv, Vec2(10 + j - c[j].x(), c[j].y() - 20));
    EXPECT_EQ(o1.camera, j);
    EXPECT_EQ(o1.point, 0);
    EXPECT_EQ(o1.uv, Vec2(12 - c[j].x(), c[j].y() - 22));
  }
  // Projections agree with COLMAP's models (SIMPLE_PINHOLE/PINHOLE: no distortion).
  for (const BalObservation& o : s.observations) {
    const std::size_t j = static_cast<std::size_t>(o.camera);
    const ColmapImage& im = m.images[j];
    ColmapCamera cam = m.cameras[static_cast<std::size_t>(m.camera_index(im.camera_id))];
    if (cam.model_id == 0) cam.params.push_back(0.0);        // k = 0
    if (cam.model_id == 1) cam.params = {310, 49, 41, 0.0};  // f = fx = fy
    const Vec3& X = s.points[static_cast<std::size_t>(o.point)];
    const Vec2 uv = bal_project(s.cameras[j], X);
    const Vec2 xy = colmap_radial_project(im, cam, X);
    EXPECT_LT((xy - Vec2(uv.x() + cam.params[1], cam.params[2] - uv.y())).norm(), 1e-9);
  }
}

TEST(ColmapToBal, RejectsCamerasBalCannotExpress) {
  ColmapModel m = mixed_model();
  m.images[2].camera_id = 5;  // OPENCV
  try {
    colmap_to_bal(m);
    FAIL() << "no exception";
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera 5"));
    EXPECT_THAT(e.what(), HasSubstr("OPENCV"));
    EXPECT_THAT(e.what(), HasSubstr("image 20"));
  }
  m = mixed_model();
  m.cameras[1].params[1] = 311;  // PINHOLE fx != fy
  try {
    colmap_to_bal(m);
    FAIL() << "no exception";
  } catch (const InvalidValueError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera 2"));
    EXPECT_THAT(e.what(), HasSubstr("PINHOLE"));
    EXPECT_THAT(e.what(), HasSubstr("fy = 311"));
  }
  m = mixed_model();
  m.cameras[0].params[0] = 0.0;
  EXPECT_THROW(colmap_to_bal(m), InvalidValueError);
  m = mixed_model();
  m.points3D[0].track.clear();  // keypoints now claim a point whose track does not list them
  EXPECT_THROW(colmap_to_bal(m), FileFormatError);
}

TEST(BalToColmap, RejectsInvalidScenes) {
  BalScene s;
  s.cameras.resize(1);
  s.points = {Vec3(0, 0, -1)};
  s.observations = {{0, 0, Vec2(1e300, 0)}};
  EXPECT_THROW(bal_to_colmap(s), InvalidValueError);
  s.observations = {{0, 0, Vec2(std::nan(""), 0)}};
  EXPECT_THROW(bal_to_colmap(s), FileFormatError);
  s.observations = {{0, 1, Vec2(0, 0)}};
  EXPECT_THROW(bal_to_colmap(s), FileFormatError);
}

TEST(ColmapToBal, Statue40ProjectsLikeColmap) {
  if (!fs::exists(kStatue40 + "/images.bin")) GTEST_SKIP() << kStatue40 << " is absent";
  const ColmapModel m = read_colmap_model(kStatue40);
  const BalScene s = colmap_to_bal(m);
  ASSERT_EQ(s.cameras.size(), 40u);
  ASSERT_EQ(s.points.size(), 9066u);
  ASSERT_EQ(s.observations.size(), 37739u);
  const ColmapCamera& cam = m.cameras[0];
  double sum_bal = 0, sum_colmap = 0;
  for (const BalObservation& o : s.observations) {
    const std::size_t j = static_cast<std::size_t>(o.camera);
    const Vec3& X = s.points[static_cast<std::size_t>(o.point)];
    const Vec2 uv = bal_project(s.cameras[j], X);
    const Vec2 xy = colmap_radial_project(m.images[j], cam, X);
    ASSERT_LT((xy - Vec2(uv.x() + cam.params[1], cam.params[2] - uv.y())).norm(), 1e-9);
    const Vec2 keypoint(o.uv.x() + cam.params[1], cam.params[2] - o.uv.y());
    sum_bal += (uv - o.uv).norm();
    sum_colmap += (xy - keypoint).norm();
  }
  EXPECT_NEAR(sum_bal, sum_colmap, 1e-6);
  // The model is a converged reconstruction: the mean reprojection error is about a pixel.
  EXPECT_LT(sum_bal / s.observations.size(), 2.0);
}

}  // namespace
}  // namespace se3ba
