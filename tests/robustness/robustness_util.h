// Helpers of the robustness tests: a per-test scratch directory, raw file writers (so broken
// files can be written at all), a child-process runner (fork + exec on a pseudo-terminal when
// there is one, so the child's progress lines arrive as it prints them; optional SIGINT when a
// marker appears; peak RSS; optional address-space limit; optional drop to an unprivileged user),
// and the checks that a directory holds no partial output.
#pragma once

#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "se3ba/io/bal_io.h"
#include "se3ba/io/scene.h"

namespace se3ba {
namespace robustness {

namespace fs = std::filesystem;

// Sanitizer builds reserve terabytes of address space: RLIMIT_AS cannot be used there.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

// uid/gid of "nobody" on Debian: the unprivileged user the permission tests run as under root.
constexpr uid_t kNobody = 65534;

// A fresh directory per test, removed afterwards: <tmp>/se3ba_robustness_<suite>_<test>_<pid>.
class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    dir_ =
        fs::temp_directory_path() / ("se3ba_robustness_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    fs::permissions(dir_, fs::perms::all);  // the unprivileged child must get in
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << "cannot write " << path;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Every entry of `dir` (names only), sorted.
inline std::vector<std::string> list_dir(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

inline std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// No temporary of write_file_atomically (".<name>.tmp-XXXXXX") is left in `dir`.
inline ::testing::AssertionResult no_temporaries(const fs::path& dir) {
  for (const std::string& name : list_dir(dir)) {
    if (name.find(".tmp") != std::string::npos) {
      return ::testing::AssertionFailure() << "a temporary is left in " << dir << ": " << name
                                           << " (all: " << join(list_dir(dir)) << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

// A token of a text output that is not a finite number: nan, inf (any case), as C++ and
// std::to_chars print them.
inline bool has_non_finite_token(const std::string& text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* bad : {"nan", "inf"}) {
    for (std::size_t at = lower.find(bad); at != std::string::npos; at = lower.find(bad, at + 1)) {
      const bool left_ok = at == 0 || !std::isalpha(static_cast<unsigned char>(lower[at - 1]));
      const std::size_t end = at + std::strlen(bad);
      const bool right_ok = end >= lower.size() ||
                            !std::isalpha(static_cast<unsigned char>(lower[end])) ||
                            lower.compare(at, 8, "infinity") == 0;
      if (left_ok && right_ok) return true;
    }
  }
  return false;
}

// A BAL file written by se3ba is complete: read_bal reads it, validate_scene passes, no NaN/Inf.
inline ::testing::AssertionResult complete_bal_file(const std::string& path) {
  try {
    const BalScene scene = read_bal(path);
    validate_scene(scene, path);
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << path << " is not a complete BAL file: " << e.what();
  }
  if (has_non_finite_token(read_bytes(path))) {
    return ::testing::AssertionFailure() << path << " holds a NaN/Inf token";
  }
  return ::testing::AssertionSuccess();
}

struct ChildOptions {
  // Send SIGINT once the output contains this (empty: never); `interrupts` times, each after a
  // new occurrence of the marker.
  std::string interrupt_after;
  int interrupts = 1;
  double timeout_s = 120;             // then SIGKILL, timed_out = true
  bool as_nobody = false;             // setgid/setuid(kNobody) before running (needs root)
  long long address_space_limit = 0;  // RLIMIT_AS in bytes on top of the current size (0: none)
};

struct ChildResult {
  int exit_code = -1;   // exit status, or -1 when killed by a signal
  int signal = 0;       // the signal that killed it, or 0
  std::string output;   // stdout and stderr, interleaved, "\r\n" → "\n"
  long max_rss_kb = 0;  // the child's peak resident set (getrusage via wait4)
  bool timed_out = false;
  int interrupts_sent = 0;
};

inline long long current_address_space_bytes() {
  std::ifstream in("/proc/self/statm");
  long long pages = 0;
  in >> pages;
  return pages * ::sysconf(_SC_PAGESIZE);
}

// What the child does before running its body.
inline void prepare_child(const ChildOptions& options) {
  if (options.as_nobody) {
    if (::setgroups(0, nullptr) != 0 || ::setgid(kNobody) != 0 || ::setuid(kNobody) != 0)
      _exit(125);
  }
  if (options.address_space_limit > 0) {
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max =
        static_cast<rlim_t>(current_address_space_bytes() + options.address_space_limit);
    if (::setrlimit(RLIMIT_AS, &limit) != 0) _exit(126);
  }
}

// Whether pseudo-terminals can be opened here (containers without /dev/pts cannot).
inline bool have_pty() {
  static const bool ok = [] {
    const int fd = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (fd < 0) return false;
    ::close(fd);
    return true;
  }();
  return ok;
}

// Forks; the child runs `body` and exits with its return value. The child's stdout and stderr
// go to a pseudo-terminal (line-buffered, so output arrives as printed) when there is one, else
// to a pipe.
inline ChildResult run_child(const std::function<int()>& body, const ChildOptions& options = {}) {
  ChildResult result;
  int master = -1;
  pid_t pid = -1;
  if (have_pty()) {
    pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  } else {
    int fds[2];
    if (::pipe(fds) == 0) {
      pid = ::fork();
      if (pid == 0) {
        ::dup2(fds[1], STDOUT_FILENO);
        ::dup2(fds[1], STDERR_FILENO);
        const int null = ::open("/dev/null", O_RDONLY);
        if (null >= 0) ::dup2(null, STDIN_FILENO);
      }
      if (pid != 0) master = fds[0];
      ::close(fds[1]);
      if (pid == 0) ::close(fds[0]);
    }
  }
  if (pid < 0) {
    result.output = std::string("cannot start a child: ") + std::strerror(errno);
    if (master >= 0) ::close(master);
    return result;
  }
  if (pid == 0) {
    prepare_child(options);
    int code = 127;
    try {
      code = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: uncaught %s\n", e.what());
      code = 124;
    }
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(code);
  }
  const auto start = std::chrono::steady_clock::now();
  std::size_t marker_from = 0;
  char buffer[4096];
  for (;;) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > options.timeout_s) {
      ::kill(pid, SIGKILL);
      result.timed_out = true;
      break;
    }
    pollfd fd{master, POLLIN, 0};
    const int ready = ::poll(&fd, 1, 100);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = ::read(master, buffer, sizeof(buffer));
    if (n <= 0) break;  // EIO: the child closed the terminal (exited)
    for (ssize_t i = 0; i < n; ++i) {
      if (buffer[i] != '\r') result.output += buffer[i];
    }
    if (!options.interrupt_after.empty() && result.interrupts_sent < options.interrupts) {
      const std::size_t at = result.output.find(options.interrupt_after, marker_from);
      if (at != std::string::npos) {
        ::kill(pid, SIGINT);
        ++result.interrupts_sent;
        marker_from = at + options.interrupt_after.size();
      }
    }
  }
  int status = 0;
  rusage usage{};
  while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  ::close(master);
  result.max_rss_kb = usage.ru_maxrss;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

// Runs the executable argv[0] with argv in a child (see run_child).
inline ChildResult run_program(const std::vector<std::string>& argv,
                               const ChildOptions& options = {}) {
  return run_child(
      [&argv]() {
        std::vector<char*> args;
        for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        ::execv(args[0], args.data());
        std::fprintf(stderr, "cannot exec %s: %s\n", args[0], std::strerror(errno));
        return 127;
      },
      options);
}

// Whether a child can switch to "nobody" (needs root, and a user namespace that maps it).
inline bool can_become_nobody() {
  static const bool ok = [] {
    if (::geteuid() != 0) return false;
    ChildOptions options;
    options.as_nobody = true;
    return run_child([] { return ::geteuid() == kNobody ? 0 : 1; }, options).exit_code == 0;
  }();
  return ok;
}

inline std::string describe(const ChildResult& r) {
  std::ostringstream os;
  os << "exit " << r.exit_code << ", signal " << r.signal << (r.timed_out ? " (timed out)" : "")
     << ", peak RSS " << r.max_rss_kb << " kB, output:\n"
     << r.output;
  return os.str();
}

}  // namespace robustness
}  // namespace se3ba
