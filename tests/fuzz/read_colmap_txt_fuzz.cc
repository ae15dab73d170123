// libFuzzer target: read_colmap_model on an arbitrary text model (cameras.txt, images.txt,
// points3D.txt split from the input as colmap_fuzz_common.h describes). Only FileFormatError may
// come out; an accepted model must validate and round-trip through both formats bit for bit, and
// its text must be reproduced exactly when read and written again.
#include <cstddef>
#include <cstdint>

#include "colmap_fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  se3ba::fuzz::read_and_check_model(data, size, se3ba::ColmapFormat::kText, "colmap_txt");
  return 0;
}
