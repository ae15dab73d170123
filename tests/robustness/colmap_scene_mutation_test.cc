// The COLMAP model → BaScene → BaProblem → model path on models the readers accept but the
// usual pipeline rarely writes: seeded structural mutations of a generated model (keypoints
// losing their 3D point, points removed, images without observations, cameras unused, shared,
// or of a model se3ba does not support, principal points held or not). Every mutated model must
// validate; then ba_scene_from_colmap either refuses it with InvalidValueError (only for an image
// of an unsupported camera) or gives a consistent scene, set_colmap_gauge holds observed images
// only, the problem builds and evaluates a finite cost, and update_colmap_model gives a model that
// validates and keeps every camera the scene left out as it was.
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "apps/colmap_test_util.h"
#include "se3ba/core/errors.h"
#include "se3ba/io/colmap.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/camera_models.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"

namespace se3ba {
namespace {

ColmapModel start_model(std::uint32_t seed, bool shared) {
  GeneratorOptions g;
  g.layout = seed % 2 == 0 ? "ring" : "trajectory";
  g.num_cameras = 6;
  g.num_points = 60;
  g.seed = seed;
  const std::vector<CameraModel>& models = testing::colmap_test_models();
  return generate_colmap_model(g, models[seed % models.size()], shared);
}

// Unlinks keypoint k of image i from its 3D point (and the point's track from it).
void unlink_keypoint(ColmapModel* model, std::size_t i, std::size_t k) {
  ColmapPoint2D& p = model->images[i].points2D[k];
  if (!p.has_point3D()) return;
  ColmapPoint3D& point =
      model->points3D[static_cast<std::size_t>(model->point3D_index(p.point3D_id))];
  const std::uint32_t image_id = model->images[i].image_id;
  point.track.erase(std::remove_if(point.track.begin(), point.track.end(),
                                   [&](const ColmapTrackElement& t) {
                                     return t.image_id == image_id && t.point2D_idx == k;
                                   }),
                    point.track.end());
  p.point3D_id = kColmapInvalidPoint3DId;
}

// Removes points left without a track (COLMAP refuses an empty track).
void remove_empty_points(ColmapModel* model) {
  model->points3D.erase(std::remove_if(model->points3D.begin(), model->points3D.end(),
                                       [](const ColmapPoint3D& p) { return p.track.empty(); }),
                        model->points3D.end());
  model->build_index();
}

// One seeded mutation of `model`; returns what it did, for messages.
std::string mutate(ColmapModel* model, std::mt19937* rng) {
  std::uniform_int_distribution<int> kind(0, 6);
  const auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(*rng);
  };
  const std::size_t i = pick(model->images.size());
  switch (kind(*rng)) {
    case 0: {  // an image sees nothing
      for (std::size_t k = 0; k < model->images[i].points2D.size(); ++k)
        unlink_keypoint(model, i, k);
      remove_empty_points(model);
      return "image " + std::to_string(model->images[i].image_id) + " sees nothing";
    }
    case 1: {  // a tenth of the keypoints lose their point
      for (std::size_t n = 0; n < model->num_observations() / 10; ++n) {
        const std::size_t a = pick(model->images.size());
        if (model->images[a].points2D.empty()) continue;
        unlink_keypoint(model, a, pick(model->images[a].points2D.size()));
      }
      remove_empty_points(model);
      return "keypoints unlinked";
    }
    case 2: {  // an image moves to another camera of the same model
      const ColmapCamera& from =
          model->cameras[static_cast<std::size_t>(model->camera_index(model->images[i].camera_id))];
      const ColmapCamera& to = model->cameras[pick(model->cameras.size())];
      if (to.model_id == from.model_id) model->images[i].camera_id = to.camera_id;
      return "image " + std::to_string(model->images[i].image_id) + " to camera " +
             std::to_string(model->images[i].camera_id);
    }
    case 3: {  // a camera no image uses, of a model se3ba does not support
      ColmapCamera panorama = model->cameras[0];
      panorama.camera_id = 1000 + static_cast<std::uint32_t>(model->cameras.size());
      panorama.model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
      panorama.params = {640.0, 480.0};  // width, height
      model->cameras.insert(model->cameras.begin() + static_cast<long>(pick(model->cameras.size())),
                            panorama);
      model->build_index();
      return "unused EQUIRECTANGULAR camera";
    }
    case 4: {  // a camera no image uses, of a supported model
      ColmapCamera copy = model->cameras[pick(model->cameras.size())];
      copy.camera_id = 2000 + static_cast<std::uint32_t>(model->cameras.size());
      model->cameras.push_back(copy);
      model->build_index();
      return "unused camera";
    }
    case 5: {  // points removed with their keypoint links
      const std::size_t j = pick(model->points3D.size());
      for (const ColmapTrackElement& t :
           std::vector<ColmapTrackElement>(model->points3D[j].track)) {
        unlink_keypoint(model, static_cast<std::size_t>(model->image_index(t.image_id)),
                        t.point2D_idx);
      }
      remove_empty_points(model);
      return "a point removed";
    }
    default: {  // an image's camera becomes unsupported (the scene must refuse it)
      ColmapCamera& camera =
          model->cameras[static_cast<std::size_t>(model->camera_index(model->images[i].camera_id))];
      camera.model_id = find_colmap_camera_model("EQUIRECTANGULAR")->id;
      camera.params = {640.0, 480.0};
      return "used EQUIRECTANGULAR camera";
    }
  }
}

TEST(ColmapSceneMutations, EveryAcceptedModelBuildsSolvesAndWritesBack) {
  int refused = 0, built = 0;
  for (std::uint32_t seed = 0; seed < 300; ++seed) {
    ColmapModel model = start_model(seed, seed % 3 != 0);
    std::mt19937 rng(seed);
    std::string history;
    for (int m = 0; m < 1 + static_cast<int>(seed % 4); ++m) history += mutate(&model, &rng) + "; ";
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + history);
    ASSERT_NO_THROW(validate_colmap_model(model, "mutated"));

    std::set<std::uint32_t> used;
    for (const ColmapImage& image : model.images) used.insert(image.camera_id);
    bool used_unsupported = false;
    std::size_t supported = 0;
    for (const ColmapCamera& camera : model.cameras) {
      const bool ok = camera_model_from_colmap_id(camera.model_id).has_value();
      supported += ok;
      used_unsupported = used_unsupported || (!ok && used.count(camera.camera_id) > 0);
    }
    BaScene scene;
    try {
      scene = ba_scene_from_colmap(model);
    } catch (const InvalidValueError& e) {
      EXPECT_TRUE(used_unsupported) << e.what();
      EXPECT_NE(std::string(e.what()).find("is not supported"), std::string::npos) << e.what();
      ++refused;
      continue;
    }
    ASSERT_FALSE(used_unsupported);
    ++built;
    ASSERT_EQ(scene.intrinsics.size(), supported);
    ASSERT_EQ(scene.num_images(), static_cast<int>(model.images.size()));
    ASSERT_EQ(scene.num_observations(), static_cast<int>(model.num_observations()));
    std::vector<char> observed(model.images.size(), 0);
    for (const BalObservation& o : scene.observations) observed[o.camera] = 1;
    for (const BaImage& image : scene.images) {
      ASSERT_GE(image.intrinsics, 0);
      ASSERT_LT(image.intrinsics, static_cast<int>(scene.intrinsics.size()));
    }

    BuildOptions options;
    options.parameterization = Parameterization::kSE3Chart;
    set_colmap_gauge(scene, &options);
    for (int i : options.fixed_poses) EXPECT_TRUE(observed[i]) << "fixed image " << i;
    for (int i : options.fixed_translation_x_cameras) EXPECT_TRUE(observed[i]) << "held x " << i;
    BaProblem problem(scene, options);
    EXPECT_TRUE(std::isfinite(problem.cost()));

    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    solver.max_num_iterations = 3;
    problem.set_ordering(&solver);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem.problem(), &summary);
    EXPECT_NE(summary.termination_type, ceres::FAILURE) << summary.message;

    ColmapModel written = model;
    update_colmap_model(problem, &written);
    ASSERT_NO_THROW(validate_colmap_model(written, "written"));
    for (std::size_t k = 0; k < model.cameras.size(); ++k) {
      if (!camera_model_from_colmap_id(model.cameras[k].model_id)) {
        EXPECT_EQ(written.cameras[k].params, model.cameras[k].params);
      }
    }
  }
  // The mutations reach both outcomes.
  EXPECT_GT(refused, 0);
  EXPECT_GT(built, 150);
}

}  // namespace
}  // namespace se3ba
