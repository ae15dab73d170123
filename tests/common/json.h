// JSON files of the tests: the apps' reports.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace se3ba::testing {

// The parsed file; nlohmann::json::parse_error when it cannot be read or is not JSON.
inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace se3ba::testing
