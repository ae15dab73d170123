// Running a child process: gnuplot for ba_compare's plots; the tools themselves in the tests, with
// the time limit, a signal on a marker, redirected stdin and stdout, peak RSS, address-space limit
// and unprivileged user the robustness tests need.
#pragma once

#include <csignal>
#include <functional>
#include <string>
#include <vector>

namespace se3ba {

struct ProcessOptions {
  double timeout_s = 0;  // > 0: SIGKILL after this many seconds (ProcessResult::timed_out)
  // `interrupt_signal` once the output contains this (empty: never), up to `interrupts` times,
  // each after a new occurrence of it.
  std::string interrupt_after;
  int interrupts = 1;
  int interrupt_signal = SIGINT;
  // Non-empty: the child's stdin is read from this file (else /dev/null, or the terminal).
  std::string stdin_path;
  // Non-empty: the child's stdout is written to this file (created or truncated, mode 0644);
  // ProcessResult::output then holds stderr only.
  std::string stdout_path;
  // stdin, stdout and stderr on a pseudo-terminal when one can be opened (the child's stdout is
  // then line-buffered: its output arrives as printed); else stdin from /dev/null, output on a
  // pipe.
  bool terminal = false;
  int uid = -1;  // >= 0: setgroups(0, {}), setgid(uid), setuid(uid) in the child (needs root)
  long long address_space_limit = 0;  // > 0: RLIMIT_AS = the current size + this many bytes
  long long address_space_total = 0;  // > 0: RLIMIT_AS = this many bytes (wins over the above)
};

struct ProcessResult {
  int exit_code = -1;   // the exit status; 128 + signal if killed; -1 if it could not start
  int signal = 0;       // the signal that killed it, or 0
  std::string output;   // stdout and stderr, interleaved; with `terminal`, every '\r' dropped
  long max_rss_kb = 0;  // the child's peak resident set (wait4's rusage)
  bool timed_out = false;
  int interrupts_sent = 0;
};

// Child exit codes of a failed set-up: the uid switch (125), the address-space limit or the
// stdin/stdout redirection (126), exec (127); an exception escaping run_in_child's body (124).
constexpr int kChildUncaught = 124, kChildUidFailed = 125, kChildLimitFailed = 126,
              kChildExecFailed = 127;

// Runs argv[0] (looked up in PATH when it has no '/') with argv and waits for it.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {});

// Forks; the child runs `body` and exits with its return value. Only for single-threaded callers
// (the tests): the child runs more than async-signal-safe code.
ProcessResult run_in_child(const std::function<int()>& body, const ProcessOptions& options = {});

// Whether a pseudo-terminal can be opened here (containers without /dev/pts cannot).
bool terminal_available();

// The full path of an executable: `name` itself if it contains '/' and is executable, else the
// first match in PATH; "" when there is none.
std::string find_executable(const std::string& name);

}  // namespace se3ba
