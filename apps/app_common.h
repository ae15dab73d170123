// What every se3ba command-line tool shares: exit codes, flag parsing with gflags (bad flags exit
// with kBadInput), the top-level exception → exit-code mapping, stop-signal handling, the machine
// description written into reports, and the read-progress indicator.
#pragma once

#include <cstddef>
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
  kExitInterrupted = 5,    // stopped by SIGINT, SIGTERM or SIGHUP (outputs: the last accepted
                           // iterate)
  kExitOutOfMemory = 6,    // an allocation failed (std::bad_alloc): nothing partial written
};

// A bad command line: a missing or contradictory flag, an unknown flag value.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

// Huge pages for the heap. A solve touches tens of MB of fresh heap (Ceres' Jacobian, its
// residual blocks, the costs), and on 4 KiB pages each first touch is a page fault: ≈ 8000 of
// them on Ladybug-49, a quarter of a 5-iteration command (bench/RESULTS.md). With the kernel's
// transparent huge pages in "madvise" mode glibc's malloc asks for 2 MiB pages only under the
// tunable glibc.malloc.hugetlb=1, which it reads at start-up; so if the mode is "madvise" and
// GLIBC_TUNABLES does not mention glibc.malloc.hugetlb, this adds it, and
// glibc.malloc.mmap_threshold=33554432 unless named (blocks up to 32 MiB then come from the heap,
// whose freed memory is reused without page faults), and re-executes the program
// (/proc/self/exe, same argv and pid) before anything else has run. Nothing is done under
// SE3BA_HUGE_PAGES=0, with LD_PRELOAD set (valgrind, a preloaded allocator), or in modes
// "always" and "never"; if the exec fails the program runs on unchanged.
void use_huge_pages_for_the_heap(char** argv);
// True if GLIBC_TUNABLES holds glibc.malloc.hugetlb=1 (reports: machine_json).
bool malloc_uses_huge_pages();

// Calls use_huge_pages_for_the_heap, initialises glog, ignores SIGPIPE (a closed pipe is then
// EPIPE, an I/O error), installs the
// memory reserve (below) and parses the gflags of argv (removing them). An unknown flag or an
// unparsable value prints gflags' message naming it and exits with kExitBadInput; --help (and
// gflags' other help flags) print the usage and exit with kExitOk.
void init_tool(const char* usage, int* argc, char*** argv);

// Runs body() and maps what it throws to an exit code, printing "<tool>: error: <what>" to
// stderr: FileIoError → kExitIoError, other InputError → kExitBadInput, std::bad_alloc (and a
// thread that cannot be started) → kExitOutOfMemory, anything else → kExitInternalError. Returns
// body()'s own code when it does not throw.
int run_tool(const std::string& tool, const std::function<int()>& body);

// Out of memory: Ceres allocates in destructors (its timers), where a failed allocation would
// call std::terminate. So a reserve of address space is held, and the first failed operator new
// frees it (the allocation is retried) and records the failure; the solvers stop at the next
// iteration and the tools then exit with kExitOutOfMemory (throw_if_allocation_failed), writing
// nothing. A second failure throws std::bad_alloc as usual.
// Failures inside SuiteSparse (C allocations Ceres then CHECKs, an OpenMP thread that cannot
// start) are recognized by memory_nearly_exhausted() and end with kExitOutOfMemory too.
void install_memory_reserve(std::size_t bytes = std::size_t{32} << 20);
bool allocation_failed();
void throw_if_allocation_failed();  // std::bad_alloc once an allocation failed
// The peak address space is within 96 MB (or a quarter) of RLIMIT_AS, or the machine has less
// than 96 MB available: what a failure that does not name its cause is taken to mean.
bool memory_nearly_exhausted();
void set_in_solver(bool in_solver);  // around ceres::Solve

// Stop signals (SIGINT, SIGTERM, SIGHUP): the first sets a flag that the solvers poll at each
// iteration (so they stop cleanly and write their outputs); a second of the same kind kills the
// process as usual.
void install_stop_signal_handlers();
bool stop_signal_received();
std::string stop_signal_name();  // "SIGINT", "SIGTERM", "SIGHUP"; "" before any
void raise_stop_signal_for_testing(int signal_number);  // what a Ctrl-C or kill does (test hook)

// The machine a report was made on: CPU model (from /proc/cpuinfo), number of cores, the
// transparent-huge-page mode and whether malloc uses huge pages (use_huge_pages_for_the_heap),
// and the se3ba version and git commit.
nlohmann::json machine_json();

// The "input" object of a report: the scene file's path and its sizes.
nlohmann::json input_json(const std::string& path, const BalScene& scene);
std::string cpu_model();
int num_cores();

// Throws FileIoError (naming --flag and the path) unless `path` is empty or can be written the
// way write_file_atomically will: a file's (resolved) directory exists and is writable and the
// path is not a directory; a device, FIFO or socket is writable; a descriptor ("-",
// /dev/stdout, …) is open for writing. Checked before a solve so a long run cannot end with its
// result lost.
void check_output_writable(const std::string& path, const std::string& flag);

// Throws UsageError when `output` names the same file as `input` (so a solve never overwrites
// its own input), comparing canonical paths; `flag` names the offending flag. Standard input and
// output are never the same file.
void check_not_same_file(const std::string& input, const std::string& output,
                         const std::string& flag);

// An output flag of a tool and its value ("" when not given).
struct OutputFlag {
  std::string flag;  // without the dashes
  std::string path;
};

// Every check of a tool's outputs, before any work: none names an input, each is writable
// (check_output_writable), at most one goes to standard output and no two name the same file
// (UsageError; two outputs to a character device such as /dev/null are allowed). When one
// output is standard output, the tool's log (std::cout) is sent to standard error.
void check_outputs(const std::vector<std::string>& inputs, const std::vector<OutputFlag>& outputs);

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
