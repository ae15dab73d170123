// libFuzzer target: the BAL path that ba_solve runs, on arbitrary bytes as a BAL file: read_bal,
// validate_scene, BaProblem, a two-iteration solve, and the solution written and read back. A
// file read_bal refuses is the reader targets' business; an accepted scene must build (with
// every parameterization: the input's size picks it, the convention, the update side and the
// loss) and solve without a crash or sanitizer report, and, unless the solve failed or drove a
// focal length to <= 0 (ba_solve writes nothing then), the solution validates, and write_bal and
// read_bal give it back bit for bit.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_common.h"
#include "se3ba/core/errors.h"
#include "se3ba/problems/builder.h"
#include "solve_fuzz_common.h"

namespace se3ba {
namespace fuzz {
namespace {

BuildOptions build_options(std::size_t size) {
  BuildOptions options = bal_build_options(size);
  options.loss = (size / 32) % 2 == 0 ? "none" : "huber";
  return options;
}

void solve_and_write_back(const std::uint8_t* data, std::size_t size) {
  BalScene scene;
  if (!read_valid_bal(data, size, "bal_solve.txt", &scene)) return;
  BaProblem problem(scene, build_options(size));
  const ceres::Solver::Summary summary = short_solve(&problem);
  if (summary.termination_type == ceres::FAILURE) return;
  const BalScene solved = problem.to_scene();
  for (const BalCamera& camera : solved.cameras) {
    if (!(camera.f > 0.0)) return;
  }
  try {
    validate_scene(solved, "solved");
  } catch (const InputError& e) {
    finding(std::string("a solve that did not fail gave an invalid scene: ") + e.what());
  }
  const std::string out = scratch_path("bal_solve_out.txt");
  BalScene back;
  try {
    write_bal(out, solved);
    back = read_bal(out);
  } catch (const InputError& e) {
    finding(std::string("the solution does not write and read back: ") + e.what());
  }
  std::remove(out.c_str());
  if (!same_scene(solved, back)) finding("the solution read back differs from the one written");
}

}  // namespace
}  // namespace fuzz
}  // namespace se3ba

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  se3ba::fuzz::solve_and_write_back(data, size);
  return 0;
}
