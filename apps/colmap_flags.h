// The flags ba_solve and ba_compare take for COLMAP input, with COLMAP's bundle_adjuster defaults
// (src/exe/sfm.cc, BundleAdjustmentOptions in src/optim/bundle_adjustment.h):
//   --input_format=bin|txt        which model to read when the folder holds both (default: bin)
//   --refine_focal_length=true    --refine_principal_point=false   --refine_extra_params=true
//   --fix_images=ID|NAME,...      images whose pose is held constant (with rigs: the image's
//                                 frame and its camera's pose in the rig)
//   --refine_sensor_from_rig=true rigs: refine each rig camera's pose in its rig (COLMAP 3.12)
//   --refine_rig_from_world=true  refine each frame's pose (without rigs each image's); false
//                                 holds them and the gauge with them (COLMAP 3.12)
//   --gauge=colmap|none           colmap: the first image's pose fixed and the second image's
//                                 translation x held (COLMAP's bundle_adjuster gauge)
// For BAL input they keep today's behaviour: every intrinsic refined unless --fix_intrinsics; an
// explicitly given --refine_* is applied; --input_format, --fix_images and --gauge=colmap are
// refused (UsageError).
#pragma once

#include <ceres/solver.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "se3ba/io/colmap.h"
#include "se3ba/problems/ba_scene.h"
#include "se3ba/problems/builder.h"

namespace se3ba {

// The --help text of --gauge.
extern const char kGaugeHelp[];

// Checks the COLMAP flags' values (--input_format, --gauge, --fix_images) before any reading;
// UsageError naming the flag.
void check_colmap_flag_values();

// COLMAP input's solver defaults where the flag is not given: --num_iterations=100 (COLMAP's
// max_num_iterations) and --function_tolerance=1e-8. COLMAP runs every solve to 100 iterations
// with zero tolerances; 1e-8 stops once a step gains less than 1e-8 of the cost, so that the
// final cost is within ~1e-6 of COLMAP's even on slowly converging (e.g. planar) scenes.
void apply_colmap_solver_defaults(ceres::Solver::Options* options);

// --input_format as parse_colmap_format_flag gives it.
std::optional<ColmapFormat> colmap_input_format_from_flags();

// For BAL input: throws UsageError for --input_format, --fix_images or --gauge=colmap, and sets
// fix_focal_length / fix_principal_point / fix_extra_params from an explicitly given
// --refine_*.
void apply_colmap_flags_to_bal(BuildOptions* build);

// For COLMAP input (`model` and the scene built from it): fix_* = !--refine_* (and
// fix_sensor_from_rig = !--refine_sensor_from_rig, fix_rig_from_world = !--refine_rig_from_world);
// fixed_cameras =
// --fix_images (colmap_image_indices) and, with --gauge=colmap, set_colmap_gauge. Throws
// UsageError for --camera_model (a COLMAP model brings its own) and for an unknown image.
void apply_colmap_flags(const ColmapModel& model, const BaScene& scene, BuildOptions* build);

// The COLMAP options of a report: refine_*, gauge, fixed image ids, held-translation-x image
// ids, and the camera block layout in use.
nlohmann::json colmap_options_json(const ColmapModel& model, const BuildOptions& build,
                                   CameraBlock camera_block_used);

}  // namespace se3ba
