// COLMAP models of the apps tests: small generated models (perturbed so a solve has work), the
// tools' paths, and model comparisons.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "apps/colmap_app.h"
#include "apps/process.h"
#include "se3ba/io/colmap.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"

namespace se3ba::testing {

// The COLMAP models se3ba supports, with their flag names.
inline const std::vector<CameraModel>& colmap_test_models() {
  static const std::vector<CameraModel> models = {CameraModel::kSimplePinhole,
                                                  CameraModel::kPinhole,
                                                  CameraModel::kSimpleRadial,
                                                  CameraModel::kRadial,
                                                  CameraModel::kOpenCV,
                                                  CameraModel::kOpenCVFisheye,
                                                  CameraModel::kFullOpenCV,
                                                  CameraModel::kFov,
                                                  CameraModel::kSimpleRadialFisheye,
                                                  CameraModel::kRadialFisheye,
                                                  CameraModel::kThinPrismFisheye,
                                                  CameraModel::kRadTanThinPrismFisheye,
                                                  CameraModel::kSimpleDivision,
                                                  CameraModel::kDivision,
                                                  CameraModel::kSimpleFisheye,
                                                  CameraModel::kFisheye,
                                                  CameraModel::kEucm};
  return models;
}

// Those COLMAP 3.8 (Debian's colmap, the oracle) knows: ids 0..10.
inline std::vector<CameraModel> colmap38_test_models() {
  std::vector<CameraModel> models;
  for (CameraModel m : colmap_test_models()) {
    if (camera_model_info(m).colmap_id <= 10) models.push_back(m);
  }
  return models;
}

// generate_colmap_model on a small ring (6 images, 60 points), then perturbed (points and poses)
// so that a solve lowers the cost; ERROR set at the perturbed values.
inline ColmapModel small_colmap_model(CameraModel camera_model, bool shared_camera,
                                      std::uint32_t seed = 5, double rotation_sigma = 0.3) {
  GeneratorOptions g;
  g.layout = "ring";
  g.num_cameras = 6;
  g.num_points = 60;
  g.seed = seed;
  ColmapModel model = generate_colmap_model(g, camera_model, shared_camera);
  BaScene scene = ba_scene_from_colmap(model);
  PerturbOptions p;
  p.rotation_sigma = rotation_sigma;
  p.translation_sigma = 0.03;
  p.point_sigma = 0.03;
  p.seed = seed;
  perturb_ba_scene(&scene, p);
  const BaProblem problem(scene, BuildOptions{});
  update_colmap_model(problem, &model);
  return model;
}

inline ProcessResult run_tool_process(const char* tool, std::vector<std::string> args) {
  args.insert(args.begin(), tool);
  return run_process(args);
}

// The pose of image i as [qvec; tvec] with qvec normalized and qw >= 0.
inline Eigen::Matrix<double, 7, 1> image_pose(const ColmapModel& model, std::size_t i) {
  Vec4 q = model.images[i].qvec.normalized();
  if (q[0] < 0) q = -q;
  Eigen::Matrix<double, 7, 1> pose;
  pose << q, model.images[i].tvec;
  return pose;
}

}  // namespace se3ba::testing
