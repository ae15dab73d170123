// Reading and writing BAL files ("Bundle Adjustment in the Large", Agarwal et al. 2010).
//
// Format (plain text, whitespace-separated; BAL puts one value per line after the observations):
//   num_cameras num_points num_observations
//   num_observations × "camera_index point_index u v"
//   num_cameras × 9 values [angle-axis(3), t(3), f, k1, k2]   (world-to-camera, P = R·X + t)
//   num_points × 3 values [X Y Z]
// Files may be bzip2-compressed (.txt.bz2, as the dataset is distributed); the reader detects
// compression by the "BZh" magic, not by the name.
#pragma once

#include <functional>
#include <ostream>
#include <string>

#include "se3ba/io/scene.h"

namespace se3ba {

// Reads a BAL file, plain or bzip2-compressed, in one streaming pass. Every value is checked:
// a truncated file, a non-numeric token, an index out of range, NaN/Inf, an angle-axis vector
// whose squared norm overflows (no rotation), a zero or negative focal length, trailing data, or
// header counts the file cannot hold throw FileFormatError naming file, line and what was expected;
// a missing, unreadable or directory path throws FileIoError. `progress`, when set, is called with
// the fraction of the (compressed) file consumed so far, non-decreasing, ending with 1.0.
// "-" reads standard input (messages then name "standard input").
BalScene read_bal(const std::string& path,
                  const std::function<void(double fraction)>& progress = {});

// Writes `scene` as BAL text, bzip2-compressed when `path` ends in ".bz2", atomically (see
// write_file_atomically). Values are printed in the shortest form that reads back to the same
// double (std::to_chars), so read_bal(write_bal(s)) == s bit for bit. Throws FileFormatError
// (via validate_scene) for a scene that would not read back, FileIoError on I/O failure.
void write_bal(const std::string& path, const BalScene& scene);

// Writes `scene` as plain BAL text to `out` (what write_bal writes before compression).
void write_bal(std::ostream& out, const BalScene& scene);

// Checks an in-memory scene: finite values, angle-axis vectors with a finite squared norm, f != 0
// (read_bal also rejects f < 0 in input files), observation indices in range. Throws
// FileFormatError whose message starts with `name` and names the offending element.
void validate_scene(const BalScene& scene, const std::string& name);

}  // namespace se3ba
