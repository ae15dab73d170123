#include "apps/app_common.h"

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "se3ba/core/version.h"
#include "se3ba/io/atomic_file.h"
#include "se3ba/io/scene.h"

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

volatile std::sig_atomic_t g_sigint = 0;

extern "C" void on_sigint(int) { g_sigint = 1; }

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

}  // namespace

void init_tool(const char* usage, int* argc, char*** argv) {
  gflags::SetUsageMessage(usage);
  gflags::SetVersionString(std::string(version()) + " (" + git_commit() + ")");
  FLAGS_logtostderr = true;
  std::atexit(remap_gflags_exit);
  g_parse_phase = ParsePhase::kFlags;
  gflags::ParseCommandLineNonHelpFlags(argc, argv, true);
  g_parse_phase = ParsePhase::kHelp;
  gflags::HandleCommandLineHelpFlags();
  g_parse_phase = ParsePhase::kNone;
  google::InitGoogleLogging((*argv)[0]);
}

int run_tool(const std::string& tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const FileIoError& e) {
    std::cerr << tool << ": I/O error: " << e.what() << "\n";
    return kExitIoError;
  } catch (const InputError& e) {
    std::cerr << tool << ": bad input: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << tool << ": internal error: " << e.what() << "\n";
    return kExitInternalError;
  }
}

void install_sigint_handler() {
  struct sigaction action {};
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // a second Ctrl-C terminates as usual
  sigaction(SIGINT, &action, nullptr);
}

bool sigint_received() { return g_sigint != 0; }

void raise_sigint_for_testing() { std::raise(SIGINT); }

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
  return {{"cpu_model", cpu_model()},
          {"num_cores", num_cores()},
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
  std::error_code ec;
  const fs::path parent = fs::path(path).parent_path();
  const fs::path dir = parent.empty() ? fs::path(".") : parent;
  if (!fs::is_directory(dir, ec)) {
    throw FileIoError("--" + flag + "=" + path + ": cannot write: directory '" + dir.string() +
                      "' does not exist");
  }
  if (fs::is_directory(path, ec)) {
    throw FileIoError("--" + flag + "=" + path + ": cannot write: it is a directory");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw FileIoError("--" + flag + "=" + path + ": cannot write in '" + dir.string() +
                      "': " + std::strerror(errno));
  }
}

void check_not_same_file(const std::string& input, const std::string& output,
                         const std::string& flag) {
  namespace fs = std::filesystem;
  if (output.empty()) return;
  std::error_code ec;
  const bool same = fs::exists(output, ec)
                        ? fs::equivalent(input, output, ec)
                        : fs::weakly_canonical(input, ec) == fs::weakly_canonical(output, ec);
  if (same) {
    throw UsageError("--" + flag + "=" + output +
                     " names the input file; refusing to overwrite the input");
  }
}

std::function<void(double)> make_read_progress(const std::string& path, long long min_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || static_cast<long long>(size) < min_bytes) return {};
  auto next = std::make_shared<int>(1);
  return [path, next](double fraction) {
    if (*next == 1) std::cerr << "reading " << path << ":";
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
