// libFuzzer target: read_colmap_model on a fixed valid binary model with arbitrary rigs and
// frames files (split from the input as colmap_fuzz_common.h describes). Only FileFormatError
// may come out; an accepted model must validate and round-trip through both formats bit for bit
// (binary rigs and frames files byte-identical).
#include <cstddef>
#include <cstdint>

#include "colmap_fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  se3ba::fuzz::read_and_check_rigs(data, size, se3ba::ColmapFormat::kBinary, "colmap_rigs_bin");
  return 0;
}
