// Tests for version.h: the version string and the commit the library was built from.
#include "se3ba/core/version.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <string>

namespace se3ba {
namespace {

// The exit status of a shell command, its output discarded.
int run_quietly(const std::string& command) {
  return std::system((command + " >/dev/null 2>&1").c_str());
}

TEST(Version, IsMajorMinorPatch) {
  EXPECT_TRUE(std::regex_match(std::string(version()), std::regex(R"(\d+\.\d+\.\d+)")))
      << version();
}

TEST(GitCommit, IsAShortHashWithAnOptionalDirtyMarkOrUnknown) {
  const std::string commit = git_commit();
  EXPECT_TRUE(commit == "unknown" ||
              std::regex_match(commit, std::regex("[0-9a-f]{4,40}(\\+dirty)?")))
      << commit;
}

// The hash is a commit of the checkout the library was built from (written at build time, so a
// commit made after configuring is named, not the one cmake saw).
TEST(GitCommit, NamesACommitOfTheSourceCheckout) {
  const std::string source = SE3BA_SOURCE_DIR;
  if (run_quietly("git -C '" + source + "' rev-parse --git-dir") != 0) {
    GTEST_SKIP() << source << " is not a git checkout";
  }
  std::string commit = git_commit();
  ASSERT_NE(commit, "unknown") << "built from a git checkout, the commit must be known";
  const auto plus = commit.find('+');
  if (plus != std::string::npos) commit.resize(plus);
  EXPECT_EQ(run_quietly("git -C '" + source + "' cat-file -e " + commit + "^{commit}"), 0)
      << commit << " is not a commit of " << source;
}

}  // namespace
}  // namespace se3ba
