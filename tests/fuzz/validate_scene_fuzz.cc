// libFuzzer target: validate_scene on in-memory scenes built from the fuzz bytes (any int index,
// any double bit pattern: NaN, ±Inf, subnormals, −0). Checks:
//   - validate_scene throws exactly FileFormatError, with a message starting with the name, iff the
//     documented rules (fuzz_common.h: oracle_valid) say the scene is invalid;
//   - a valid scene survives write_bal → read_bal bit for bit, and compute_stats does not crash;
//   - write_bal refuses an invalid scene and leaves no file.
#include <fuzzer/FuzzedDataProvider.h>
#include <sys/stat.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "fuzz_common.h"
#include "se3ba/problems/stats.h"

namespace {

// Mostly small in-range values, sometimes an arbitrary bit pattern.
double fuzz_double(FuzzedDataProvider* in) {
  switch (in->ConsumeIntegralInRange<int>(0, 7)) {
    case 0: {
      const std::uint64_t bits = in->ConsumeIntegral<std::uint64_t>();
      double v;
      std::memcpy(&v, &bits, sizeof(v));
      return v;
    }
    case 1:
      return std::numeric_limits<double>::quiet_NaN();
    case 2:
      return in->ConsumeBool() ? std::numeric_limits<double>::infinity()
                               : -std::numeric_limits<double>::infinity();
    case 3:
      return in->ConsumeBool() ? 0.0 : -0.0;
    default:
      return in->ConsumeFloatingPointInRange<double>(-1e3, 1e3);
  }
}

int fuzz_index(FuzzedDataProvider* in, int count) {
  if (in->ConsumeIntegralInRange<int>(0, 9) == 0) return in->ConsumeIntegral<int>();
  return in->ConsumeIntegralInRange<int>(-1, count);
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using se3ba::fuzz::finding;
  FuzzedDataProvider in(data, size);
  se3ba::BalScene scene;
  scene.cameras.resize(in.ConsumeIntegralInRange<std::size_t>(0, 6));
  scene.points.resize(in.ConsumeIntegralInRange<std::size_t>(0, 12));
  scene.observations.resize(in.ConsumeIntegralInRange<std::size_t>(0, 24));
  for (se3ba::BalCamera& c : scene.cameras) {
    for (int k = 0; k < 3; ++k) c.angle_axis[k] = fuzz_double(&in);
    for (int k = 0; k < 3; ++k) c.t[k] = fuzz_double(&in);
    c.f = in.ConsumeBool() ? fuzz_double(&in) : 500.0;
    c.k1 = fuzz_double(&in);
    c.k2 = fuzz_double(&in);
  }
  for (se3ba::Vec3& p : scene.points) {
    for (int k = 0; k < 3; ++k) p[k] = fuzz_double(&in);
  }
  for (se3ba::BalObservation& o : scene.observations) {
    o.camera = fuzz_index(&in, scene.num_cameras());
    o.point = fuzz_index(&in, scene.num_points());
    o.uv = se3ba::Vec2(fuzz_double(&in), fuzz_double(&in));
  }

  const std::string name = "fuzz-scene";
  bool valid = true;
  try {
    se3ba::validate_scene(scene, name);
  } catch (const se3ba::FileFormatError& e) {
    if (typeid(e) != typeid(se3ba::FileFormatError)) finding("not exactly FileFormatError");
    if (std::strncmp(e.what(), name.c_str(), name.size()) != 0) {
      finding(std::string("message does not start with the name: ") + e.what());
    }
    valid = false;
  } catch (const std::exception& e) {
    finding(std::string("validate_scene threw ") + typeid(e).name() + ": " + e.what());
  }
  const int expected = se3ba::fuzz::oracle_valid(scene);
  if (expected == 1 && !valid) finding("validate_scene rejected a valid scene");
  if (expected == 0 && valid) finding("validate_scene accepted an invalid scene");

  const std::string path = se3ba::fuzz::scratch_path("scene.txt");
  if (valid && expected == -1) {
    // f < 0: a solve can produce it, so validate_scene and write_bal accept it, but read_bal
    // rejects it in a file (a BAL camera with f < 0 is a flipped camera).
    try {
      se3ba::write_bal(path, scene);
    } catch (const std::exception& e) {
      finding(std::string("write_bal refused a scene validate_scene accepts: ") + e.what());
    }
    try {
      (void)se3ba::read_bal(path);
      finding("read_bal accepted a camera with f < 0");
    } catch (const se3ba::FileFormatError&) {
    } catch (const std::exception& e) {
      finding(std::string("read_bal threw ") + typeid(e).name() + " for f < 0: " + e.what());
    }
    std::remove(path.c_str());
  } else if (valid) {
    se3ba::fuzz::check_accepted_scene(scene, name);
    try {
      (void)se3ba::compute_stats(scene);
    } catch (const std::exception& e) {
      finding(std::string("compute_stats threw on a valid scene: ") + e.what());
    }
  } else {
    try {
      se3ba::write_bal(path, scene);
      finding("write_bal wrote a scene validate_scene rejects");
    } catch (const se3ba::FileFormatError&) {
      if (exists(path)) finding("write_bal left a file behind after refusing");
    }
  }
  return 0;
}
