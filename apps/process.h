// Running a child process (gnuplot for ba_compare's plots; the tools themselves in the tests).
#pragma once

#include <string>
#include <vector>

namespace se3ba {

struct ProcessResult {
  int exit_code = -1;  // the exit status; 128 + signal if killed; -1 if it could not start
  std::string output;  // stdout and stderr, interleaved
};

// Runs argv[0] (looked up in PATH when it has no '/') with argv, stdin from /dev/null, and
// waits for it.
ProcessResult run_process(const std::vector<std::string>& argv);

// The full path of an executable: `name` itself if it contains '/' and is executable, else the
// first match in PATH; "" when there is none.
std::string find_executable(const std::string& name);

}  // namespace se3ba
