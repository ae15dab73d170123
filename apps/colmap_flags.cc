#include "apps/colmap_flags.h"

#include <gflags/gflags.h>

#include <algorithm>

#include "apps/app_common.h"
#include "apps/colmap_app.h"
#include "se3ba/problems/colmap_scene.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
const char kGaugeHelp[] =
    "colmap (default: first image's pose fixed, second image's translation x held — COLMAP's "
    "bundle_adjuster gauge; for se3_chart the held coordinate is ρ_x of the chart, which moves "
    "t_x alone along the scale direction) or none (nothing held: the 7-dof gauge stays free). "
    "COLMAP input only.";
}  // namespace se3ba

DEFINE_string(input_format, "",
              "COLMAP input: bin or txt, the model to read when the folder holds both (default: "
              "bin when cameras.bin, images.bin and points3D.bin are there, else txt, as COLMAP "
              "reads).");
DEFINE_bool(refine_focal_length, true,
            "COLMAP input: refine the focal length(s) (COLMAP's default true). BAL input: "
            "applied only when given.");
DEFINE_bool(refine_principal_point, false,
            "COLMAP input: refine the principal point (COLMAP's default false). BAL input: "
            "applied only when given.");
DEFINE_bool(refine_extra_params, true,
            "COLMAP input: refine the distortion parameters (COLMAP's default true). BAL input: "
            "applied only when given.");
DEFINE_bool(refine_sensor_from_rig, true,
            "COLMAP input with multi-camera rigs: refine each rig camera's pose in its rig "
            "(sensor_from_rig; COLMAP's default true). false holds them as read.");
DEFINE_bool(refine_rig_from_world, true,
            "COLMAP input: refine each frame's pose (rig_from_world; without rigs each image's; "
            "COLMAP's default true). false holds them: rig cameras, intrinsics and points move.");
DEFINE_string(fix_images, "",
              "COLMAP input: comma-separated image ids or names whose pose is held constant.");
DEFINE_string(gauge, "colmap", se3ba::kGaugeHelp);
DECLARE_string(camera_model);  // solver_flags.cc
DECLARE_string(chart_pivot);   // solver_flags.cc

namespace se3ba {
namespace {

bool flag_given(const char* name) { return !gflags::GetCommandLineFlagInfoOrDie(name).is_default; }

bool colmap_gauge() {
  if (FLAGS_gauge == "colmap") return true;
  if (FLAGS_gauge == "none") return false;
  throw UsageError("--gauge=" + FLAGS_gauge + " is not a valid value; expected colmap or none");
}

}  // namespace

void check_colmap_flag_values() {
  parse_colmap_format_flag(FLAGS_input_format, "input_format");
  colmap_gauge();
  if (flag_given("fix_images") && split_list(FLAGS_fix_images).empty()) {
    throw UsageError("--fix_images names no image; expected comma-separated image ids or names");
  }
}

std::optional<ColmapFormat> colmap_input_format_from_flags() {
  return parse_colmap_format_flag(FLAGS_input_format, "input_format");
}

void apply_colmap_flags_to_bal(BuildOptions* build) {
  if (flag_given("input_format")) {
    throw UsageError("--input_format applies to COLMAP input (a model folder), not to a BAL file");
  }
  if (flag_given("fix_images")) {
    throw UsageError("--fix_images applies to COLMAP input (a model folder), not to a BAL file");
  }
  if (flag_given("refine_rig_from_world")) {
    throw UsageError(
        "--refine_rig_from_world applies to COLMAP input (a model folder), not to a "
        "BAL file");
  }
  if (flag_given("refine_sensor_from_rig")) {
    throw UsageError(
        "--refine_sensor_from_rig applies to COLMAP input with rigs (a model folder), not to a BAL "
        "file");
  }
  if (flag_given("gauge") && colmap_gauge()) {
    throw UsageError(
        "--gauge=colmap applies to COLMAP input (a model folder); a BAL solve holds no gauge");
  }
  if (flag_given("refine_focal_length")) build->fix_focal_length = !FLAGS_refine_focal_length;
  if (flag_given("refine_principal_point")) {
    build->fix_principal_point = !FLAGS_refine_principal_point;
  }
  if (flag_given("refine_extra_params")) build->fix_extra_params = !FLAGS_refine_extra_params;
}

void apply_colmap_flags(const ColmapModel& model, const BaScene& scene, BuildOptions* build) {
  if (flag_given("camera_model")) {
    throw UsageError("--camera_model=" + FLAGS_camera_model +
                     " applies to BAL input; a COLMAP model brings its own camera models");
  }
  build->fix_focal_length = !FLAGS_refine_focal_length;
  build->fix_principal_point = !FLAGS_refine_principal_point;
  build->fix_extra_params = !FLAGS_refine_extra_params;
  build->fix_sensor_from_rig = !FLAGS_refine_sensor_from_rig;
  build->fix_rig_from_world = !FLAGS_refine_rig_from_world;
  try {
    build->fixed_cameras = colmap_image_indices(model, split_list(FLAGS_fix_images));
  } catch (const InputError& e) {
    throw UsageError("--fix_images=" + FLAGS_fix_images + ": " + e.what());
  }
  if (colmap_gauge()) set_colmap_gauge(scene, build);
  // se3_chart on COLMAP input turns a camera about the world origin by default: COLMAP's own
  // update (R ← Exp(ω)·R, t ← t + δt), so the iterates follow colmap bundle_adjuster's.
  if (FLAGS_chart_pivot == "auto") build->chart_pivot = ChartPivot::kWorldOrigin;
}

void apply_colmap_solver_defaults(ceres::Solver::Options* options) {
  if (gflags::GetCommandLineFlagInfoOrDie("num_iterations").is_default) {
    options->max_num_iterations = 100;
  }
  if (gflags::GetCommandLineFlagInfoOrDie("function_tolerance").is_default) {
    options->function_tolerance = 1e-8;
  }
}

nlohmann::json colmap_options_json(const ColmapModel& model, const BuildOptions& build,
                                   CameraBlock camera_block_used) {
  const auto image_ids = [&model](std::vector<int> indices) {
    std::sort(indices.begin(), indices.end());
    indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
    nlohmann::json ids = nlohmann::json::array();
    for (int i : indices) ids.push_back(model.images[static_cast<std::size_t>(i)].image_id);
    return ids;
  };
  nlohmann::json options = {
      {"refine_focal_length", !build.fix_intrinsics && !build.fix_focal_length},
      {"refine_principal_point", !build.fix_intrinsics && !build.fix_principal_point},
      {"refine_extra_params", !build.fix_intrinsics && !build.fix_extra_params},
      {"gauge", FLAGS_gauge},
      // Images whose pose is held: --fix_images (pose and own intrinsics) and the gauge's first
      // image (pose only).
      {"fixed_images", image_ids([&] {
         std::vector<int> held = build.fixed_cameras;
         held.insert(held.end(), build.fixed_poses.begin(), build.fixed_poses.end());
         return held;
       }())},
      {"held_translation_x_images", image_ids(build.fixed_translation_x_cameras)},
      {"camera_block_used", to_string(camera_block_used)}};
  if (model.has_rigs) options["refine_sensor_from_rig"] = !build.fix_sensor_from_rig;
  if (model.has_rigs || build.fix_rig_from_world) {
    options["refine_rig_from_world"] = !build.fix_rig_from_world;
  }
  return options;
}

}  // namespace se3ba
