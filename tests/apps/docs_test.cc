// docs/cli.md, the tools' reference, names every flag that a tool's --help lists.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>

#include "apps/process.h"
#include "common/files.h"

namespace se3ba {
namespace {

// The flag names of a gflags --help listing: its lines "    -name (description) ...".
std::set<std::string> listed_flags(const std::string& help) {
  std::set<std::string> names;
  std::istringstream in(help);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("    -", 0) != 0) continue;
    const std::size_t end = line.find(' ', 5);
    if (end == std::string::npos || end + 1 >= line.size() || line[end + 1] != '(') continue;
    names.insert(line.substr(5, end - 5));
  }
  return names;
}

TEST(CliReference, NamesEveryFlagOfEveryTool) {
  const std::string reference = testing::read_bytes(SE3BA_SOURCE_DIR "/docs/cli.md");
  ASSERT_FALSE(reference.empty());
  for (const char* tool : {SE3BA_BA_SOLVE, SE3BA_BA_COMPARE, SE3BA_BAL_TOOL}) {
    SCOPED_TRACE(tool);
    const ProcessResult help = run_process({tool, "--help"});
    ASSERT_EQ(help.exit_code, 0) << help.output;
    const std::set<std::string> flags = listed_flags(help.output);
    EXPECT_GT(flags.size(), 10u) << help.output;
    for (const std::string& flag : flags) {
      // `--name` followed by what ends a flag's name in the text: '=', '`', ' ', ',', ')'.
      bool found = false;
      for (std::size_t at = reference.find("--" + flag); at != std::string::npos && !found;
           at = reference.find("--" + flag, at + 1)) {
        const std::size_t after = at + 2 + flag.size();
        found = after < reference.size() &&
                std::string("=` ,)").find(reference[after]) != std::string::npos;
      }
      EXPECT_TRUE(found) << "docs/cli.md does not name --" << flag;
    }
  }
}

}  // namespace
}  // namespace se3ba
