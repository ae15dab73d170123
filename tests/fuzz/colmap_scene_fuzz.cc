// libFuzzer target: the COLMAP model → BaScene → BaProblem → model path that ba_solve runs, on an
// arbitrary text model (split from the input as colmap_fuzz_common.h describes), checked as
// colmap_solve_fuzz_common.h describes. The input's size picks the parameterization, the
// convention and whether the principal point is held, so every cost family is reached; for one
// input in four it also runs the covariance estimate at the scene as read, checked as
// bal_covariance checks it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "colmap_solve_fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace se3ba::fuzz;
  const std::string work = scratch_dir("colmap_scene");
  const std::string in = work + "/in";
  std::filesystem::create_directory(in);
  put_model_files(in, se3ba::ColmapFormat::kText, split_model_input(data, size));
  solve_colmap_model(work, in, size, ColmapSolveChoices{});
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
  return 0;
}
