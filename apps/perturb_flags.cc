#include "apps/perturb_flags.h"

#include <gflags/gflags.h>

#include <cmath>

#include "apps/app_common.h"

DEFINE_double(rotation_sigma, 0.0,
              "Standard deviation of the camera rotation perturbation, "
              "in degrees.");
DEFINE_double(translation_sigma, 0.0,
              "Standard deviation of the camera translation "
              "perturbation.");
DEFINE_double(point_sigma, 0.0, "Standard deviation of the point perturbation.");
DEFINE_int32(random_seed, 38401, "Random seed of the perturbation.");

namespace se3ba {

PerturbOptions perturb_options_from_flags() {
  const auto check = [](double value, const char* flag) {
    if (!std::isfinite(value) || value < 0) {
      throw UsageError(std::string("--") + flag + " must be a finite value >= 0");
    }
    return value;
  };
  PerturbOptions options;
  options.rotation_sigma = check(FLAGS_rotation_sigma, "rotation_sigma");
  options.translation_sigma = check(FLAGS_translation_sigma, "translation_sigma");
  options.point_sigma = check(FLAGS_point_sigma, "point_sigma");
  options.seed = static_cast<uint32_t>(FLAGS_random_seed);
  return options;
}

bool perturbs(const PerturbOptions& options) {
  return options.rotation_sigma > 0 || options.translation_sigma > 0 || options.point_sigma > 0;
}

nlohmann::json perturb_options_json(const PerturbOptions& options) {
  return {{"rotation_sigma_deg", options.rotation_sigma},
          {"translation_sigma", options.translation_sigma},
          {"point_sigma", options.point_sigma},
          {"random_seed", options.seed}};
}

}  // namespace se3ba
