// A small COLMAP model shared by the io tests and the COLMAP fuzz targets (and mirrored by
// make_colmap_corpus.py's CAMERAS, IMAGES and POINTS): two cameras (ids 1, 7), three images
// (5 and 9 of camera 1, 2 of camera 7; 9 without keypoints, one keypoint of 5 without a 3D
// point), three points (10, 3, and 7 with an empty track); ids out of order, values that exercise
// the formatting. No index is built.
#pragma once

#include <cstdint>

#include "se3ba/io/colmap.h"

namespace se3ba::testing {

inline ColmapPoint2D kp(double x, double y, std::uint64_t id = kColmapInvalidPoint3DId) {
  ColmapPoint2D p;
  p.xy = Vec2(x, y);
  p.point3D_id = id;
  return p;
}

inline ColmapModel colmap_small_model() {
  ColmapModel m;
  m.cameras.push_back({1, 2, 640, 480, {500.25, 320, 240, -0.015625}});
  m.cameras.push_back({7, 1, 1024, 768, {800.5, 801.25, 512.125, 383.875}});
  ColmapImage a;
  a.image_id = 5;
  a.qvec = Vec4(0.9, 0.1, -0.3, 0.2);
  a.tvec = Vec3(1.0 / 3.0, -2, 0.5);
  a.camera_id = 1;
  a.name = "a.jpg";
  a.points2D = {kp(10.5, 20.25, 10), kp(11, 12), kp(1e-300, -0.0, 3)};
  ColmapImage b;
  b.image_id = 2;
  b.camera_id = 7;
  b.name = "dir/b.png";
  b.points2D = {kp(100.125, 200.5, 10), kp(300, 400, 3)};
  ColmapImage c;
  c.image_id = 9;
  c.qvec = Vec4(0.5, 0.5, 0.5, 0.5);
  c.tvec = Vec3(1e10, -1e-10, 3);
  c.camera_id = 1;
  c.name = "c.jpg";
  m.images = {a, b, c};
  ColmapPoint3D p10;
  p10.point3D_id = 10;
  p10.xyz = Vec3(1, 2, 3);
  p10.rgb = {255, 0, 17};
  p10.error = 0.75;
  p10.track = {{2, 0}, {5, 0}};
  ColmapPoint3D p3;
  p3.point3D_id = 3;
  p3.xyz = Vec3(-1.0 / 3.0, 0.1, 1e20);
  p3.rgb = {1, 2, 3};
  p3.error = -1;
  p3.track = {{5, 2}, {2, 1}};
  ColmapPoint3D p7;
  p7.point3D_id = 7;
  m.points3D = {p10, p3, p7};
  return m;
}

}  // namespace se3ba::testing
