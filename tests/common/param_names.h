// Names for parameterized gtest cases: gtest allows only [A-Za-z0-9_], our names carry '-'
// (world-to-camera, camera-pose).
#pragma once

#include <string>

namespace se3ba::testing {

inline std::string gtest_name(std::string name) {
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

}  // namespace se3ba::testing
