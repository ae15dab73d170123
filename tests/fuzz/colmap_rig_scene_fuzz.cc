// libFuzzer target: colmap_scene's path on a text model with rigs and frames (COLMAP 3.12), the
// input split into cameras, images, points3D, rigs and frames by split_files<5>
// (colmap_fuzz_common.h), checked as colmap_solve_fuzz_common.h describes. The input's size picks
// the parameterization, the convention, whether the principal point is held, and, through a hash
// of it, whether the rig cameras' poses (1 in 2) or the frames' (1 in 4) are held; for one input
// in two the covariance estimate runs at the scene as read, each image reported as held exactly
// when its frame's block (the gauge's frame, or every frame) and its rig camera's are constant.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "colmap_solve_fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace se3ba::fuzz;
  const std::string work = scratch_dir("colmap_rig_scene");
  const std::string in = work + "/in";
  std::filesystem::create_directory(in);
  const std::array<std::string, 5> files = split_files<5>(data, size);
  put_model_files(in, se3ba::ColmapFormat::kText, {files[0], files[1], files[2]});
  put_rig_files(in, se3ba::ColmapFormat::kText, files[3], files[4]);
  const std::uint64_t hash = static_cast<std::uint64_t>(size) * 0x9E3779B97F4A7C15ull;
  ColmapSolveChoices choices;
  choices.fix_sensor_from_rig = (hash >> 63) != 0;
  choices.fix_rig_from_world = ((hash >> 61) & 3) == 0;
  choices.covariance_every = 2;
  solve_colmap_model(work, in, size, choices);
  std::error_code ec;
  std::filesystem::remove_all(work, ec);
  return 0;
}
