// libFuzzer target: read_colmap_model on an arbitrary binary model (cameras.bin, images.bin,
// points3D.bin split from the input as colmap_fuzz_common.h describes). Only FileFormatError may
// come out; an accepted model must validate, write back byte-identical, and round-trip through
// the text format bit for bit.
#include <cstddef>
#include <cstdint>

#include "colmap_fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  se3ba::fuzz::read_and_check_model(data, size, se3ba::ColmapFormat::kBinary, "colmap_bin");
  return 0;
}
