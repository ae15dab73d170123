// What every se3ba command-line tool shares: exit codes, flag parsing with gflags (bad flags exit
// with kBadInput), the top-level exception → exit-code mapping, SIGINT handling, the machine
// description written into reports, and the read-progress indicator.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "se3ba/core/errors.h"
#include "se3ba/io/scene.h"

namespace se3ba {

// Exit status of ba_solve, ba_compare and bal_tool (documented in their --help).
enum ExitCode : int {
  kExitOk = 0,             // converged, or hit a limit with a usable solution
  kExitInternalError = 1,  // a bug: an unexpected exception
  kExitBadInput = 2,       // bad flag, flag value, malformed or invalid scene file
  kExitSolverFailure = 3,  // the solver (or the covariance estimation) failed
  kExitIoError = 4,        // a file cannot be opened, read or written
  kExitInterrupted = 5,    // stopped by SIGINT (outputs hold the last accepted iterate)
};

// A bad command line: a missing or contradictory flag, an unknown flag value.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

// Initialises glog and parses the gflags of argv (removing them). An unknown flag or an
// unparsable value prints gflags' message naming it and exits with kExitBadInput; --help (and
// gflags' other help flags) print the usage and exit with kExitOk.
void init_tool(const char* usage, int* argc, char*** argv);

// Runs body() and maps what it throws to an exit code, printing "<tool>: error: <what>" to
// stderr: FileIoError → kExitIoError, other InputError → kExitBadInput, anything else →
// kExitInternalError. Returns body()'s own code when it does not throw.
int run_tool(const std::string& tool, const std::function<int()>& body);

// SIGINT handling: the first Ctrl-C sets a flag that the solvers poll at each iteration (so they
// stop cleanly and write their outputs); a second Ctrl-C kills the process as usual.
void install_sigint_handler();
bool sigint_received();
void raise_sigint_for_testing();  // what a Ctrl-C does (test hook)

// The machine a report was made on: CPU model (from /proc/cpuinfo), number of cores, and the
// se3ba version and git commit.
nlohmann::json machine_json();

// The "input" object of a report: the scene file's path and its sizes.
nlohmann::json input_json(const std::string& path, const BalScene& scene);
std::string cpu_model();
int num_cores();

// Throws UsageError when `output` names the same file as `input` (so a solve never overwrites
// its own input), comparing canonical paths; `flag` names the offending flag.
// Throws FileIoError (naming --flag and the path) unless `path` is empty or can be created:
// its directory exists and is writable, and the path is not a directory. Checked before a solve
// so a long run cannot end with its result lost.
void check_output_writable(const std::string& path, const std::string& flag);

void check_not_same_file(const std::string& input, const std::string& output,
                         const std::string& flag);

// A progress callback for read_bal: prints "reading <path>: 10% 20% … 100%" to stderr, but only
// when the file is at least min_bytes long (small files load instantly).
std::function<void(double)> make_read_progress(const std::string& path,
                                               long long min_bytes = 4 << 20);

// Splits "a,b,c" into {"a","b","c"} (empty items dropped, spaces trimmed).
std::vector<std::string> split_list(const std::string& text);

// Writes `json` to `path` atomically (pretty-printed, 2-space indent). JSON has no NaN: a
// non-finite number would be written as null, so callers keep their figures finite.
void write_json_file(const std::string& path, const nlohmann::json& json);

}  // namespace se3ba
