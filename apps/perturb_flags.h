// The perturbation flags (--rotation_sigma, --translation_sigma, --point_sigma, --random_seed;
// names and meaning as in Ceres' bundle_adjuster) shared by ba_solve, ba_compare and
// bal_tool perturb.
#pragma once

#include <nlohmann/json.hpp>

#include "se3ba/problems/generator.h"

namespace se3ba {

// PerturbOptions from the flags; throws UsageError on a negative or non-finite sigma.
PerturbOptions perturb_options_from_flags();

// True when any sigma is positive (so the scene is perturbed at all).
bool perturbs(const PerturbOptions& options);

nlohmann::json perturb_options_json(const PerturbOptions& options);

}  // namespace se3ba
