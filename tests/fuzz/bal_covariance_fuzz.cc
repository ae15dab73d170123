// libFuzzer target: ba_solve --covariance's estimate on arbitrary bytes as a BAL file: read_bal,
// validate_scene, then estimate_camera_covariances at the scene as read (any point of the
// problem will do; the input's size picks the parameterization, the convention, the update side,
// the gauge and whether the intrinsics are held). A file read_bal refuses is the reader targets'
// business. The estimate either refuses with CovarianceRequestError or CovarianceError, or gives
// what covariance.h promises: the requested cameras in order, at most max_cameras of them, the
// gauge camera held and zero, tangent_cov of the update's tangent size, every matrix finite and
// symmetric, and no negative variance.
#include <cstddef>
#include <cstdint>
#include <string>

#include "covariance_fuzz_common.h"
#include "fuzz_common.h"
#include "se3ba/problems/covariance.h"
#include "solve_fuzz_common.h"

namespace se3ba {
namespace fuzz {
namespace {

BuildOptions build_options(std::size_t size) {
  BuildOptions options = bal_build_options(size);
  options.fix_intrinsics = (size / 64) % 2 == 1;
  return options;
}

void estimate_and_check(const std::uint8_t* data, std::size_t size) {
  BalScene scene;
  if (!read_valid_bal(data, size, "bal_covariance.txt", &scene)) return;
  const BuildOptions build = build_options(size);
  const CovarianceOptions options = covariance_options(size / 32);
  const ExpectedCovariances expected = bal_expected_covariances(scene, build, options);
  estimate_and_check_covariances(scene, scene.num_cameras(), build, options, expected);
}

}  // namespace
}  // namespace fuzz
}  // namespace se3ba

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  se3ba::fuzz::estimate_and_check(data, size);
  return 0;
}
