#include "apps/app_common.h"

#include <fcntl.h>
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>

#include "se3ba/core/version.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/scene.h"

DECLARE_bool(help);

namespace se3ba {
namespace {

// gflags reports a bad flag by calling exit(1); while it parses, this atexit hook turns that into
// kExitBadInput (and the exit(1) after --help into kExitOk).
enum class ParsePhase { kNone, kFlags, kHelp };
volatile ParsePhase g_parse_phase = ParsePhase::kNone;

void remap_gflags_exit() {
  if (g_parse_phase == ParsePhase::kNone) return;
  std::fflush(stdout);
  std::fflush(stderr);
  _exit(g_parse_phase == ParsePhase::kFlags ? kExitBadInput : kExitOk);
}

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int signal_number) {
  if (g_stop_signal == 0) g_stop_signal = signal_number;
}

// The memory reserve: freed by the new-handler at the first failed allocation, so that what
// runs next (the solver's own bookkeeping, destructors during unwinding) still gets memory.
std::atomic<void*> g_memory_reserve{nullptr};
std::atomic<bool> g_allocation_failed{false};

void on_allocation_failure() {
  g_allocation_failed = true;
  if (void* reserve = g_memory_reserve.exchange(nullptr)) {
    std::free(reserve);
    return;  // operator new retries
  }
  throw std::bad_alloc();
}

// A field of a /proc file in kB ("VmPeak:", "MemAvailable:"), read with system calls only
// (no allocation: this runs when memory is gone); -1 when absent.
long long proc_field_kb(const char* file, const char* field) {
  const int fd = ::open(file, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  char text[8192];
  ssize_t size = 0;
  for (ssize_t n;
       size < static_cast<ssize_t>(sizeof(text)) - 1 &&
       (n = ::read(fd, text + size, sizeof(text) - 1 - static_cast<std::size_t>(size))) > 0;) {
    size += n;
  }
  ::close(fd);
  text[size] = '\0';
  const char* at = std::strstr(text, field);
  if (at == nullptr) return -1;
  return std::strtoll(at + std::strlen(field), nullptr, 10);
}

std::atomic<bool> g_in_solver{false};
const char* g_tool_name = "se3ba";

void write_stderr(const char* text) {
  [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, text, std::strlen(text));
}

[[noreturn]] void exit_out_of_memory(const char* where) {
  write_stderr(g_tool_name);
  write_stderr(": out of memory: ");
  write_stderr(where);
  write_stderr(
      " (the process's address-space limit or the machine's memory is exhausted); no "
      "output file is partial\n");
  _exit(kExitOutOfMemory);
}

// glog's fatal-error hook: SuiteSparse reports a failed allocation to Ceres, which may then stop
// on one of its CHECKs; that is out of memory, not a crash. Any other fatal error aborts.
void on_fatal_log() {
  if (void* reserve = g_memory_reserve.exchange(nullptr)) std::free(reserve);
  if (memory_nearly_exhausted()) exit_out_of_memory("Ceres stopped after a failed allocation");
  std::abort();
}

// OpenMP (SuiteSparse's threads) calls exit(1) when it cannot start a thread: during a solve
// with the memory gone, that is out of memory too.
void on_exit_during_solve() {
  if (g_in_solver && memory_nearly_exhausted()) {
    exit_out_of_memory("a solver thread could not be started");
  }
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

// The kernel's transparent-huge-page mode, the bracketed word of
// /sys/kernel/mm/transparent_hugepage/enabled ("always", "madvise", "never"; "" if unknown).
std::string transparent_huge_page_mode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  const auto open = line.find('[');
  const auto close = line.find(']', open);
  if (open == std::string::npos || close == std::string::npos) return "";
  return line.substr(open + 1, close - open - 1);
}

constexpr const char* kHugetlbTunable = "glibc.malloc.hugetlb=1";
// Allocations up to 32 MiB (the most glibc's dynamic threshold would reach) come from the heap,
// whose freed memory malloc reuses, on huge pages, without new page faults.
constexpr const char* kMmapThresholdTunable = "glibc.malloc.mmap_threshold=33554432";

}  // namespace

bool malloc_uses_huge_pages() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return tunables != nullptr && std::strstr(tunables, kHugetlbTunable) != nullptr;
}

void use_huge_pages_for_the_heap(char** argv) {
  const char* opt_out = std::getenv("SE3BA_HUGE_PAGES");
  if (opt_out != nullptr && std::strcmp(opt_out, "0") == 0) return;
  // Set already, to any value (by the user, or by this exec).
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb") != nullptr) return;
  // "always": the kernel backs the heap with huge pages anyway; "never": nothing to gain.
  if (transparent_huge_page_mode() != "madvise") return;
  // A preloaded allocator or tool (valgrind's vgpreload) would not follow the exec knowingly.
  if (const char* preload = std::getenv("LD_PRELOAD"); preload != nullptr && *preload != '\0') {
    return;
  }
  // A copy: setenv may free the string getenv pointed to.
  const bool had_tunables = tunables != nullptr;
  const std::string before = had_tunables ? tunables : "";
  std::string value = before;
  for (const std::string_view tunable : {kHugetlbTunable, kMmapThresholdTunable}) {
    const std::string_view name_and_equals = tunable.substr(0, tunable.find('=') + 1);
    if (value.find(name_and_equals) != std::string::npos) continue;  // the user's value stays
    value += (value.empty() ? "" : ":") + std::string(tunable);
  }
  if (::setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // The exec failed (no /proc): run on as we are, without the tunable in the environment.
  if (had_tunables) {
    ::setenv("GLIBC_TUNABLES", before.c_str(), 1);
  } else {
    ::unsetenv("GLIBC_TUNABLES");
  }
}

void init_tool(const char* usage, int* argc, char*** argv) {
  use_huge_pages_for_the_heap(*argv);
  gflags::SetUsageMessage(usage);
  gflags::SetVersionString(std::string(version()) + " (" + git_commit() + ")");
  FLAGS_logtostderr = true;
  // A closed pipe on an output is a write error (EPIPE, exit kExitIoError), not a silent death.
  std::signal(SIGPIPE, SIG_IGN);
  install_memory_reserve();
  std::atexit(on_exit_during_solve);
  std::atexit(remap_gflags_exit);
  g_parse_phase = ParsePhase::kFlags;
  gflags::ParseCommandLineNonHelpFlags(argc, argv, true);
  g_parse_phase = ParsePhase::kHelp;
  if (FLAGS_help) {
    // The tools' flags, their own and the shared ones, are all defined in this file's folder;
    // --helpfull adds glog's and gflags'.
    const std::string here = __FILE__;
    gflags::ShowUsageWithFlagsRestrict((*argv)[0], here.substr(0, here.rfind('/') + 1).c_str());
    std::exit(kExitOk);
  }
  gflags::HandleCommandLineHelpFlags();
  g_parse_phase = ParsePhase::kNone;
  google::InitGoogleLogging((*argv)[0]);
  google::InstallFailureFunction(&on_fatal_log);
}

int run_tool(const std::string& tool, const std::function<int()>& body) {
  static const std::string name = tool;  // for the out-of-memory hooks, which cannot allocate
  g_tool_name = name.c_str();
  try {
    return body();
  } catch (const FileIoError& e) {
    std::cerr << tool << ": I/O error: " << e.what() << "\n";
    return kExitIoError;
  } catch (const std::system_error& e) {
    // A thread that cannot be started (no memory for its stack) is the same failure.
    if (e.code() != std::errc::resource_unavailable_try_again &&
        e.code() != std::errc::not_enough_memory) {
      std::cerr << tool << ": internal error: " << e.what() << "\n";
      return kExitInternalError;
    }
    std::cerr << tool << ": out of memory: " << e.what() << "; no output file is partial\n";
    return kExitOutOfMemory;
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": out of memory: an allocation failed (the process's address-space "
              << "limit or the machine's memory is exhausted); no output file is partial\n";
    return kExitOutOfMemory;
  } catch (const InputError& e) {
    std::cerr << tool << ": bad input: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << tool << ": internal error: " << e.what() << "\n";
    return kExitInternalError;
  }
}

void install_memory_reserve(std::size_t bytes) {
  void* reserve = std::malloc(bytes);  // address space only: its pages are never touched
  if (void* old = g_memory_reserve.exchange(reserve)) std::free(old);
  std::set_new_handler(on_allocation_failure);
}

bool allocation_failed() { return g_allocation_failed; }

bool memory_nearly_exhausted() {
  constexpr long long kMargin = 96LL << 20;
  const long long peak = proc_field_kb("/proc/self/status", "VmPeak:") * 1024;
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY && peak > 0) {
    const auto cap = static_cast<long long>(limit.rlim_cur);
    if (peak > cap - kMargin || peak > cap / 4 * 3) return true;
  }
  const long long available = proc_field_kb("/proc/meminfo", "MemAvailable:") * 1024;
  return available >= 0 && available < kMargin;
}

void set_in_solver(bool in_solver) { g_in_solver = in_solver; }

void throw_if_allocation_failed() {
  if (g_allocation_failed) throw std::bad_alloc();
}

void install_stop_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND | SA_RESTART;  // a second signal terminates as usual
  for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) sigaction(signal_number, &action, nullptr);
}

bool stop_signal_received() { return g_stop_signal != 0; }

std::string stop_signal_name() {
  switch (g_stop_signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return g_stop_signal == 0 ? "" : "signal " + std::to_string(g_stop_signal);
  }
}

void raise_stop_signal_for_testing(int signal_number) { std::raise(signal_number); }

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return trim(line.substr(colon + 1));
    }
  }
  return "unknown";
}

int num_cores() {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  if (n > 0) return static_cast<int>(n);
  return static_cast<int>(std::thread::hardware_concurrency());
}

nlohmann::json machine_json() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return {{"cpu_model", cpu_model()},
          {"num_cores", num_cores()},
          {"transparent_huge_pages", transparent_huge_page_mode()},
          {"malloc_huge_pages", malloc_uses_huge_pages()},
          {"glibc_tunables", tunables != nullptr ? tunables : ""},
          {"se3ba_version", version()},
          {"se3ba_commit", git_commit()}};
}

nlohmann::json input_json(const std::string& path, const BalScene& scene) {
  return {{"path", path},
          {"num_cameras", scene.num_cameras()},
          {"num_points", scene.num_points()},
          {"num_observations", scene.num_observations()}};
}

void check_output_writable(const std::string& path, const std::string& flag) {
  namespace fs = std::filesystem;
  if (path.empty()) return;
  const std::string name = "--" + flag + "=" + path;
  OutputTarget target;
  try {
    target = resolve_output_target(path);
  } catch (const FileIoError& e) {
    throw FileIoError("--" + flag + "=" + e.what());
  }
  switch (target.kind) {
    case OutputTarget::Kind::kDescriptor: {
      const int mode = ::fcntl(target.fd, F_GETFL);
      if (mode == -1) {
        throw FileIoError(name + ": cannot write: file descriptor " + std::to_string(target.fd) +
                          " is not open");
      }
      if ((mode & O_ACCMODE) == O_RDONLY) {
        throw FileIoError(name + ": cannot write: " + describe_output(path) +
                          " is open for reading only");
      }
      return;
    }
    case OutputTarget::Kind::kWriteThrough:
      if (::access(target.path.c_str(), W_OK) != 0) {
        throw FileIoError(name + ": cannot write: " + std::strerror(errno));
      }
      return;
    case OutputTarget::Kind::kReplace:
      break;
  }
  std::error_code ec;
  const fs::path parent = fs::path(target.path).parent_path();
  const fs::path dir = parent.empty() ? fs::path(".") : parent;
  if (!fs::is_directory(dir, ec)) {
    throw FileIoError(name + ": cannot write: directory '" + dir.string() + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw FileIoError(name + ": cannot write in '" + dir.string() + "': " + std::strerror(errno));
  }
}

void check_not_same_file(const std::string& input, const std::string& output,
                         const std::string& flag) {
  namespace fs = std::filesystem;
  if (output.empty() || input.empty() || input == "-") return;
  if (resolve_output_target(output).kind == OutputTarget::Kind::kDescriptor) return;
  std::error_code ec;
  const bool same = fs::exists(output, ec)
                        ? fs::equivalent(input, output, ec)
                        : fs::weakly_canonical(input, ec) == fs::weakly_canonical(output, ec);
  if (same) {
    throw UsageError("--" + flag + "=" + output +
                     " names the input file; refusing to overwrite the input");
  }
}

namespace {

// What two outputs must not share: "fd:N" for a descriptor, "node:dev:ino" for an existing
// file, FIFO or socket, "path:<canonical path>" for a new file; "" for a character device (two
// outputs to /dev/null destroy nothing).
std::string output_identity(const OutputTarget& target) {
  namespace fs = std::filesystem;
  if (target.kind == OutputTarget::Kind::kDescriptor) return "fd:" + std::to_string(target.fd);
  struct stat st {};
  if (::stat(target.path.c_str(), &st) == 0) {
    if (S_ISCHR(st.st_mode)) return "";
    return "node:" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  }
  std::error_code ec;
  return "path:" + fs::weakly_canonical(target.path, ec).string();
}

}  // namespace

void check_outputs(const std::vector<std::string>& inputs, const std::vector<OutputFlag>& outputs) {
  std::vector<std::pair<std::string, const OutputFlag*>> seen;
  bool to_standard_output = false;
  for (const OutputFlag& output : outputs) {
    if (output.path.empty()) continue;
    for (const std::string& input : inputs) check_not_same_file(input, output.path, output.flag);
    check_output_writable(output.path, output.flag);
    const OutputTarget target = resolve_output_target(output.path);
    to_standard_output |= target.kind == OutputTarget::Kind::kDescriptor && target.fd == 1;
    const std::string identity = output_identity(target);
    if (identity.empty()) continue;
    for (const auto& [other_identity, other] : seen) {
      if (other_identity != identity) continue;
      const std::string both =
          "--" + other->flag + "=" + other->path + " and --" + output.flag + "=" + output.path;
      if (target.kind == OutputTarget::Kind::kDescriptor) {
        throw UsageError(both + " both write to " + describe_output(output.path) +
                         "; at most one output can go there");
      }
      throw UsageError(both + " name the same file; give each output its own");
    }
    seen.emplace_back(identity, &output);
  }
  // The log must not mix with an output on standard output.
  if (to_standard_output) std::cout.rdbuf(std::cerr.rdbuf());
}

std::function<void(double)> make_read_progress(const std::string& path, long long min_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || static_cast<long long>(size) < min_bytes) return {};
  auto next = std::make_shared<int>(0);  // 0: nothing printed yet; k: k·10 % is next
  return [path, next](double fraction) {
    if (*next == 0) {
      std::cerr << "reading " << path << ":";
      *next = 1;
    }
    while (*next <= 10 && fraction >= 0.1 * *next - 1e-12) {
      std::cerr << " " << 10 * *next << "%";
      ++*next;
      if (*next > 10) std::cerr << "\n";
    }
    std::cerr.flush();
  };
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == ',') {
      item = trim(item);
      if (!item.empty()) items.push_back(item);
      item.clear();
    } else {
      item += text[i];
    }
  }
  return items;
}

void write_json_file(const std::string& path, const nlohmann::json& json) {
  write_file_atomically(path, [&json](std::ostream& out) { out << json.dump(2) << "\n"; });
}

}  // namespace se3ba
