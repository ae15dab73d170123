// The solver and model flags ba_solve and ba_compare share (gflags; names as in Ceres'
// examples/bundle_adjuster.cc where it has them), their parsing into ceres::Solver::Options and
// BuildOptions, and their JSON form for reports. The defaults live in solver_flags.cc, in one
// place (DEFINE_* block at its top).
#pragma once

#include <ceres/solver.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "se3ba/problems/builder.h"

namespace se3ba {

// Solver::Options from --linear_solver, --preconditioner, --trust_region_strategy, --dogleg,
// --sparse_linear_algebra_library, --num_iterations, --num_threads, --max_solver_time,
// --function_tolerance, --gradient_tolerance, --parameter_tolerance, --nonmonotonic_steps,
// --inner_iterations. Throws UsageError naming the flag and the valid values on a bad value.
// --linear_solver=auto (the default) picks by problem shape: DENSE_SCHUR for at most
// kDenseSchurMaxCameras cameras (the reduced camera system is small and, in BA, nearly dense),
// SPARSE_SCHUR above or when num_cameras < 0 (unknown).
// --sparse_linear_algebra_library=auto (the default) is choose_sparse_library_for_schur of the
// reduced camera system of `observations` for SPARSE_SCHUR, SUITE_SPARSE otherwise or without
// observations. Figures: bench/RESULTS.md.
constexpr int kDenseSchurMaxCameras = 100;
ceres::Solver::Options solver_options_from_flags(
    int num_cameras = -1, const std::vector<BalObservation>* observations = nullptr);

// BuildOptions from --convention, --update, --loss, --loss_scale, --fix_intrinsics,
// --camera_model, with the given parameterization. Throws UsageError naming the flag.
BuildOptions build_options_from_flags(Parameterization parameterization);

// Parses a --parameterization value; throws UsageError naming `flag` and the valid names.
Parameterization parse_parameterization_flag(const std::string& value,
                                             const std::string& flag = "parameterization");

// "left" | "right" ↔ UpdateSide; parse throws UsageError naming --update.
UpdateSide parse_update_side(const std::string& value);
std::string update_side_name(UpdateSide side);

// The options a report records.
nlohmann::json solver_options_json(const ceres::Solver::Options& options);
nlohmann::json build_options_json(const BuildOptions& options);

}  // namespace se3ba
