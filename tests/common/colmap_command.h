// COLMAP's command lines in the tests. COLMAP logs through glog, which writes several files per
// run to /tmp unless told otherwise; these send them to a directory of the test's own (created
// here), so they go with its scratch directory.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace se3ba::testing {

// argv of `colmap args...` with GLOG_log_dir=log_dir, through env(1).
inline std::vector<std::string> colmap_command(const std::string& log_dir,
                                               const std::vector<std::string>& args) {
  std::filesystem::create_directories(log_dir);
  std::vector<std::string> argv = {"env", "GLOG_log_dir=" + log_dir, "colmap"};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

// The same for sh -c: "GLOG_log_dir='log_dir' colmap", to which the caller appends the arguments.
inline std::string colmap_shell_command(const std::string& log_dir) {
  std::filesystem::create_directories(log_dir);
  return "GLOG_log_dir='" + log_dir + "' colmap";
}

}  // namespace se3ba::testing
