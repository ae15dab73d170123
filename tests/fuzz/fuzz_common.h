// Shared by the fuzz targets: a per-process scratch file for read_bal (which takes a path), the
// BAL targets' reading (read_valid_bal), a bit-exact scene comparison, an independent oracle for
// validate_scene, and the "this must never happen" abort that libFuzzer reports as a finding.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <typeinfo>

#include "se3ba/core/errors.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/scene.h"

namespace se3ba {
namespace fuzz {

// Prints what went wrong and aborts: libFuzzer (and the replay driver) report it as a crash.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// A scratch path unique to this process, on tmpfs when there is one.
inline std::string scratch_path(const char* suffix) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return dir + "/se3ba_fuzz_" + std::to_string(getpid()) + "_" + suffix;
}

inline void write_bytes(const std::string& path, const void* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) finding("cannot create scratch file " + path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) finding("cannot write " + path);
  if (std::fclose(f) != 0) finding("cannot close " + path);
}

// The fuzz input as a BAL file (a scratch file named after `name`, removed again) through read_bal
// and validate_scene; false for a file either refuses (the reader targets' business).
inline bool read_valid_bal(const std::uint8_t* data, std::size_t size, const char* name,
                           BalScene* scene) {
  const std::string path = scratch_path(name);
  write_bytes(path, data, size);
  bool valid = true;
  try {
    *scene = read_bal(path);
    validate_scene(*scene, path);
  } catch (const InputError&) {
    valid = false;
  }
  std::remove(path.c_str());
  return valid;
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// Bit-for-bit equality of two scenes (write_bal promises a bit-exact round trip).
inline bool same_scene(const BalScene& a, const BalScene& b) {
  if (a.cameras.size() != b.cameras.size() || a.points.size() != b.points.size() ||
      a.observations.size() != b.observations.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.observations.size(); ++i) {
    const BalObservation &x = a.observations[i], &y = b.observations[i];
    if (x.camera != y.camera || x.point != y.point || !same_bits(x.uv.x(), y.uv.x()) ||
        !same_bits(x.uv.y(), y.uv.y())) {
      return false;
    }
  }
  for (std::size_t j = 0; j < a.cameras.size(); ++j) {
    const BalCamera &x = a.cameras[j], &y = b.cameras[j];
    for (int k = 0; k < 3; ++k) {
      if (!same_bits(x.angle_axis[k], y.angle_axis[k]) || !same_bits(x.t[k], y.t[k])) return false;
    }
    if (!same_bits(x.f, y.f) || !same_bits(x.k1, y.k1) || !same_bits(x.k2, y.k2)) return false;
  }
  for (std::size_t j = 0; j < a.points.size(); ++j) {
    for (int k = 0; k < 3; ++k) {
      if (!same_bits(a.points[j][k], b.points[j][k])) return false;
    }
  }
  return true;
}

// What validate_scene documents (bal_io.h): every value finite, every angle-axis vector's squared
// norm finite, f != 0, observation indices in range. Returns 1 for valid, 0 for invalid, -1 for a
// valid scene with a camera whose f < 0 (validate_scene and write_bal accept it, a solve can
// produce it; read_bal rejects it in a file, so it cannot round-trip). An earlier oracle rejected
// every f <= 0, so its −1 branch was dead and the fuzzer reported validate_scene accepting f < 0 as
// a finding (corpus/validate_scene/finding-negative-focal).
inline int oracle_valid(const BalScene& scene) {
  bool negative_focal = false;
  for (const BalObservation& o : scene.observations) {
    if (o.camera < 0 || o.camera >= scene.num_cameras()) return 0;
    if (o.point < 0 || o.point >= scene.num_points()) return 0;
    if (!std::isfinite(o.uv.x()) || !std::isfinite(o.uv.y())) return 0;
  }
  for (const BalCamera& c : scene.cameras) {
    if (!c.angle_axis.allFinite() || !c.t.allFinite()) return 0;
    const double w2 = c.angle_axis[0] * c.angle_axis[0] + c.angle_axis[1] * c.angle_axis[1] +
                      c.angle_axis[2] * c.angle_axis[2];
    if (!std::isfinite(w2)) return 0;  // no rotation
    if (!std::isfinite(c.f) || !std::isfinite(c.k1) || !std::isfinite(c.k2)) return 0;
    if (c.f == 0.0) return 0;  // also −0
    if (c.f < 0.0) negative_focal = true;
  }
  for (const Vec3& p : scene.points) {
    if (!p.allFinite()) return 0;
  }
  return negative_focal ? -1 : 1;
}

// A scene read_bal returned must pass validate_scene and survive write_bal → read_bal bit for bit.
inline void check_accepted_scene(const BalScene& scene, const std::string& path) {
  try {
    validate_scene(scene, path);
  } catch (const std::exception& e) {
    finding(std::string("read_bal accepted a scene validate_scene rejects: ") + e.what());
  }
  const std::string copy = scratch_path("roundtrip.txt");
  try {
    write_bal(copy, scene);
    const BalScene back = read_bal(copy);
    std::remove(copy.c_str());
    if (!same_scene(scene, back)) finding("write_bal → read_bal is not bit-exact");
  } catch (const std::exception& e) {
    finding(std::string("round trip of an accepted scene threw: ") + e.what());
  }
}

// read_bal on `path`: a FileFormatError is the expected answer to a broken file; anything else
// (another exception type, a non-monotonic progress callback, a scene that does not round-trip)
// is a finding.
inline void read_and_check(const std::string& path) {
  double last_fraction = 0.0;
  bool saw_one = false;
  auto progress = [&](double fraction) {
    if (!(fraction >= last_fraction) || fraction > 1.0) {
      finding("progress went from " + std::to_string(last_fraction) + " to " +
              std::to_string(fraction));
    }
    last_fraction = fraction;
    saw_one = fraction == 1.0;
  };
  BalScene scene;
  try {
    scene = read_bal(path, progress);
  } catch (const FileFormatError& e) {
    if (std::strstr(e.what(), path.c_str()) != e.what()) {
      finding(std::string("error message does not start with the path: ") + e.what());
    }
    return;
  } catch (const std::exception& e) {
    finding(std::string("read_bal threw ") + typeid(e).name() + " on a regular file: " + e.what());
  }
  if (!saw_one) finding("read_bal succeeded without reporting progress 1.0");
  check_accepted_scene(scene, path);
}

}  // namespace fuzz
}  // namespace se3ba
