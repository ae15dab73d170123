// Tests for version.h: the version string and the commit the library was built from.
#include "se3ba/core/version.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>

namespace se3ba {
namespace {

// The exit status of a shell command, its output discarded.
int run_quietly(const std::string& command) {
  return std::system((command + " >/dev/null 2>&1").c_str());
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_lower_hex(char c) { return is_digit(c) || (c >= 'a' && c <= 'f'); }

// True when `text` is one or more characters, each satisfying `pred`.
template <class Pred>
bool all_of_nonempty(const std::string& text, Pred pred) {
  return !text.empty() && std::all_of(text.begin(), text.end(), pred);
}

// git_commit() without its "+dirty" mark.
std::string commit_hash() {
  std::string commit = git_commit();
  const std::string dirty = "+dirty";
  if (commit.size() > dirty.size() &&
      commit.compare(commit.size() - dirty.size(), dirty.size(), dirty) == 0) {
    commit.resize(commit.size() - dirty.size());
  }
  return commit;
}

TEST(Version, IsMajorMinorPatch) {
  const std::string v = version();
  const auto first = v.find('.');
  const auto second = first == std::string::npos ? first : v.find('.', first + 1);
  ASSERT_NE(second, std::string::npos) << v;
  EXPECT_TRUE(all_of_nonempty(v.substr(0, first), is_digit)) << v;
  EXPECT_TRUE(all_of_nonempty(v.substr(first + 1, second - first - 1), is_digit)) << v;
  EXPECT_TRUE(all_of_nonempty(v.substr(second + 1), is_digit)) << v;
}

TEST(GitCommit, IsAShortHashWithAnOptionalDirtyMarkOrUnknown) {
  const std::string commit = commit_hash();
  if (commit == "unknown") return;
  EXPECT_TRUE(commit.size() >= 4 && commit.size() <= 40 && all_of_nonempty(commit, is_lower_hex))
      << git_commit();
}

// The hash is a commit of the checkout the library was built from (written at build time, so a
// commit made after configuring is named, not the one cmake saw).
TEST(GitCommit, NamesACommitOfTheSourceCheckout) {
  const std::string source = SE3BA_SOURCE_DIR;
  if (run_quietly("git -C '" + source + "' rev-parse --git-dir") != 0) {
    GTEST_SKIP() << source << " is not a git checkout";
  }
  const std::string commit = commit_hash();
  ASSERT_NE(commit, "unknown") << "built from a git checkout, the commit must be known";
  EXPECT_EQ(run_quietly("git -C '" + source + "' cat-file -e " + commit + "^{commit}"), 0)
      << commit << " is not a commit of " << source;
}

}  // namespace
}  // namespace se3ba
