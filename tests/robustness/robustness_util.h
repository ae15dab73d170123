// Helpers of the robustness tests: the scratch directory (open to the unprivileged child), the
// shared child-process runner (apps/process.h) on a pseudo-terminal with a 120 s limit, the
// switch to an unprivileged user, and the checks that a directory holds no partial output.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cstring>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/process.h"
#include "common/files.h"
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

// The shared scratch directory <tmp>/se3ba_robustness_<suite>_<test>_<pid>, open to all.
class ScratchDirTest : public testing::ScratchDirTest {
 protected:
  ScratchDirTest() : testing::ScratchDirTest("se3ba_robustness_") {
    fs::permissions(dir_, fs::perms::all);  // the unprivileged child must get in
  }
};

using testing::list_dir;
using testing::read_bytes;
using testing::write_bytes;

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

// The runner's options as these tests use them: on a pseudo-terminal (so a marker can be seen
// as soon as the child prints it), killed after 120 s.
struct ChildOptions : ProcessOptions {
  ChildOptions() {
    terminal = true;
    timeout_s = 120;
  }
};
using ChildResult = ProcessResult;

inline ChildResult run_child(const std::function<int()>& body, const ChildOptions& options = {}) {
  return run_in_child(body, options);
}

inline ChildResult run_program(const std::vector<std::string>& argv,
                               const ChildOptions& options = {}) {
  return run_process(argv, options);
}

inline bool have_pty() { return terminal_available(); }

// Whether a child can switch to "nobody" (needs root, and a user namespace that maps it).
inline bool can_become_nobody() {
  static const bool ok = [] {
    if (::geteuid() != 0) return false;
    ChildOptions options;
    options.uid = kNobody;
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
