#include "apps/process.h"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace se3ba {
namespace {

long long address_space_bytes() {
  std::ifstream in("/proc/self/statm");
  long long pages = 0;
  in >> pages;
  return pages * ::sysconf(_SC_PAGESIZE);
}

// What the child does first: only async-signal-safe calls (the parent may have threads).
void prepare_child(const ProcessOptions& options, long long address_space_limit) {
  if (options.uid >= 0) {
    const auto id = static_cast<uid_t>(options.uid);
    if (::setgroups(0, nullptr) != 0 || ::setgid(id) != 0 || ::setuid(id) != 0) {
      _exit(kChildUidFailed);
    }
  }
  if (!options.stdin_path.empty()) {
    const int in = ::open(options.stdin_path.c_str(), O_RDONLY);
    if (in < 0 || ::dup2(in, STDIN_FILENO) < 0) _exit(kChildLimitFailed);
    ::close(in);
  }
  if (!options.stdout_path.empty()) {
    const int out = ::open(options.stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || ::dup2(out, STDOUT_FILENO) < 0) _exit(kChildLimitFailed);
    ::close(out);
  }
  if (address_space_limit > 0) {
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = static_cast<rlim_t>(address_space_limit);
    if (::setrlimit(RLIMIT_AS, &limit) != 0) _exit(kChildLimitFailed);
  }
}

// Forks with the child's stdout and stderr on a pseudo-terminal or a pipe; `*output` is the
// parent's end. Returns the pid (0 in the child, < 0 on failure).
pid_t fork_with_output(bool terminal, int* output) {
  if (terminal && terminal_available()) return ::forkpty(output, nullptr, nullptr, nullptr);
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    ::close(fds[0]);
  } else {
    *output = fds[0];
  }
  ::close(fds[1]);
  if (pid < 0) ::close(fds[0]);
  return pid;
}

// Forks; the child runs `child` (which must not return). The parent collects the output until
// the child closes it or has exited (a process it started may keep it open), sending the interrupt
// signal / SIGKILL as `options` says, and reaps it.
template <typename Child>
ProcessResult run(const ProcessOptions& options, Child&& child) {
  ProcessResult result;
  const long long limit =
      options.address_space_total > 0
          ? options.address_space_total
          : (options.address_space_limit > 0 ? address_space_bytes() + options.address_space_limit
                                             : 0);
  int output = -1;
  const pid_t pid = fork_with_output(options.terminal, &output);
  if (pid < 0) {
    result.output = std::string("cannot start a child: ") + std::strerror(errno);
    return result;
  }
  if (pid == 0) {
    prepare_child(options, limit);
    child();
  }
  int status = 0;
  rusage usage{};
  bool reaped = false;
  std::size_t marker_from = 0;
  char buffer[4096];
  // Reads what is there; false at EOF (or EIO: the child closed the terminal) or on an error.
  const auto read_some = [&](int wait_ms) {
    pollfd fd{output, POLLIN, 0};
    if (::poll(&fd, 1, wait_ms) <= 0) return true;
    const ssize_t n = ::read(output, buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) return true;
    if (n <= 0) return false;
    for (ssize_t i = 0; i < n; ++i) {
      if (!options.terminal || buffer[i] != '\r') result.output += buffer[i];
    }
    return true;
  };
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    if (options.timeout_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
            options.timeout_s) {
      ::kill(pid, SIGKILL);
      result.timed_out = true;
      break;
    }
    const std::size_t before = result.output.size();
    if (!read_some(100)) break;
    if (result.output.size() == before) {
      // Nothing new: the child may have exited while a process it started keeps the output open.
      if (::wait4(pid, &status, WNOHANG, &usage) == pid) {
        reaped = true;
        for (std::size_t seen = before; read_some(0) && result.output.size() > seen;
             seen = result.output.size()) {
        }
        break;
      }
      continue;
    }
    if (!options.interrupt_after.empty() && result.interrupts_sent < options.interrupts) {
      const std::size_t at = result.output.find(options.interrupt_after, marker_from);
      if (at != std::string::npos) {
        ::kill(pid, options.interrupt_signal);
        ++result.interrupts_sent;
        marker_from = at + options.interrupt_after.size();
      }
    }
  }
  while (!reaped && ::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  ::close(output);
  result.max_rss_kb = usage.ru_maxrss;
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
    result.exit_code = 128 + result.signal;
  }
  return result;
}

}  // namespace

bool terminal_available() {
  static const bool ok = [] {
    const int fd = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (fd < 0) return false;
    ::close(fd);
    return true;
  }();
  return ok;
}

std::string find_executable(const std::string& name) {
  if (name.empty()) return "";
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    struct stat st {};
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return "";
}

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options) {
  if (argv.empty()) return {};
  const std::string exe = find_executable(argv[0]);
  if (exe.empty()) {
    ProcessResult result;
    result.output = argv[0] + ": not found";
    return result;
  }
  // Built before the fork: the child only calls execv and write.
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string exec_failed = "cannot exec " + exe + "\n";
  return run(options, [&] {
    ::execv(exe.c_str(), args.data());
    [[maybe_unused]] const ssize_t n =
        ::write(STDERR_FILENO, exec_failed.data(), exec_failed.size());
    _exit(kChildExecFailed);
  });
}

ProcessResult run_in_child(const std::function<int()>& body, const ProcessOptions& options) {
  // What this process has buffered is not the child's to print.
  std::fflush(stdout);
  std::fflush(stderr);
  return run(options, [&] {
    int code = kChildUncaught;
    try {
      code = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: uncaught %s\n", e.what());
    }
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(code);
  });
}

}  // namespace se3ba
