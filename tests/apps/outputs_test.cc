// Outputs never destroy what they point at, for every output flag of every tool: a FIFO or a
// character device is written through and stays what it was; a symlink to a file keeps pointing
// at it while the file is replaced; "-" is standard output (the log then goes to standard
// error) and standard input for --input; two outputs on standard output, or two flags naming one
// file, are refused; concurrent writers of one --output leave one complete file. Devices are
// our own (mknod in the scratch directory, as root), never the real /dev nodes.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <future>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/app_common.h"
#include "apps/process.h"
#include "common/files.h"
#include "common/json.h"
#include "common/scenes.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/colmap.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_bytes;

constexpr uid_t kNobody = 65534;

class OutputsTest : public testing::ScratchDirTest {
 protected:
  OutputsTest() : ScratchDirTest("se3ba_outputs_") {
    fs::permissions(dir_, fs::perms::all);  // the unprivileged runs must get in
    write_bal(path("in.txt"), testing::perturbed(testing::ring_scene(4, 40, 5), 1.0, 0.1, 0.1));
  }

  static ProcessResult run(const char* tool, std::vector<std::string> args,
                           const ProcessOptions& options = {}) {
    args.insert(args.begin(), tool);
    ProcessOptions o = options;
    if (o.timeout_s == 0) o.timeout_s = 120;
    return run_process(args, o);
  }
  ProcessResult solve(std::vector<std::string> args, const ProcessOptions& options = {}) {
    args.insert(args.begin(), {"--input=" + path("in.txt"), "--progress=false"});
    return run(SE3BA_BA_SOLVE, args, options);
  }

  // A character device of our own; false where mknod is not allowed (not root, no CAP_MKNOD).
  bool make_device(const std::string& name, unsigned major_number, unsigned minor_number) {
    return ::mknod(path(name).c_str(), S_IFCHR | 0666, ::makedev(major_number, minor_number)) ==
               0 &&
           ::chmod(path(name).c_str(), 0666) == 0;  // (mknod's mode is under the umask)
  }
  // The node is still a character device with this number.
  ::testing::AssertionResult still_device(const std::string& name, unsigned major_number,
                                          unsigned minor_number) {
    struct stat st {};
    if (::lstat(path(name).c_str(), &st) != 0) return ::testing::AssertionFailure() << "gone";
    if (!S_ISCHR(st.st_mode)) return ::testing::AssertionFailure() << name << " was replaced";
    if (st.st_rdev != ::makedev(major_number, minor_number))
      return ::testing::AssertionFailure() << name << " has another device number";
    return ::testing::AssertionSuccess();
  }
  ::testing::AssertionResult still_fifo(const std::string& name) {
    struct stat st {};
    if (::lstat(path(name).c_str(), &st) != 0 || !S_ISFIFO(st.st_mode))
      return ::testing::AssertionFailure() << name << " is no longer a FIFO";
    return ::testing::AssertionSuccess();
  }
  std::vector<std::string> names() { return testing::list_dir(dir_); }
  // Opens and closes the FIFO for writing, so a reader still waiting in open(2) (the tool failed
  // before it opened it) sees end-of-file instead of waiting forever.
  void release_fifo_reader(const std::string& name) {
    const int fd = ::open(path(name).c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  }
};

// Each output flag of ba_solve, with a check that what it received is that output, whole.
struct FlagCase {
  const char* flag;
  bool (*looks_complete)(const std::string& bytes);
};

bool is_json(const std::string& bytes) {
  return nlohmann::json::accept(bytes) && !nlohmann::json::parse(bytes).empty();
}
bool is_bal(const std::string& bytes) {
  return bytes.rfind("4 40 ", 0) == 0 && bytes.back() == '\n';
}
bool is_ply(const std::string& bytes) { return bytes.rfind("ply\n", 0) == 0; }
bool is_csv(const std::string& bytes) {
  return bytes.find("iteration") != std::string::npos && bytes.back() == '\n';
}

const std::vector<FlagCase>& ba_solve_outputs() {
  static const std::vector<FlagCase> cases = {{"output", is_bal},    {"report", is_json},
                                              {"trace", is_csv},     {"initial_ply", is_ply},
                                              {"final_ply", is_ply}, {"covariance", is_json}};
  return cases;
}

// The uids the node tests run as: this one, and "nobody" when this is root.
std::vector<int> test_uids() {
  std::vector<int> uids = {-1};
  if (::geteuid() == 0) uids.push_back(static_cast<int>(kNobody));
  return uids;
}

TEST_F(OutputsTest, EveryBaSolveOutputIsWrittenThroughAFifoThatStaysAFifo) {
  for (int uid : test_uids()) {
    for (const FlagCase& c : ba_solve_outputs()) {
      SCOPED_TRACE(std::string(c.flag) + (uid >= 0 ? " as nobody" : ""));
      const std::string fifo = std::string(c.flag) + (uid >= 0 ? ".nobody" : "") + ".fifo";
      ASSERT_EQ(::mkfifo(path(fifo).c_str(), 0666), 0);
      ASSERT_EQ(::chmod(path(fifo).c_str(), 0666), 0);  // (mkfifo's mode is under the umask)
      auto reader = std::async(std::launch::async, [&] { return read_bytes(path(fifo)); });
      ProcessOptions options;
      options.uid = uid;
      const ProcessResult r = solve({"--" + std::string(c.flag) + "=" + path(fifo)}, options);
      release_fifo_reader(fifo);
      const std::string got = reader.get();
      if (r.exit_code == kChildUidFailed) GTEST_SKIP() << "cannot switch to nobody here";
      EXPECT_EQ(r.exit_code, kExitOk) << r.output;
      EXPECT_TRUE(c.looks_complete(got)) << got.substr(0, 200);
      EXPECT_TRUE(still_fifo(fifo));
    }
  }
  // The FIFOs and in.txt, nothing else.
  EXPECT_EQ(names().size(), test_uids().size() * ba_solve_outputs().size() + 1);
}

TEST_F(OutputsTest, AFullDeviceIsAnIoErrorAndStaysADeviceAsRootAndAsNobody) {
  if (!make_device("full", 1, 7)) GTEST_SKIP() << "cannot mknod here: " << std::strerror(errno);
  const std::vector<std::string> before = names();
  for (int uid : test_uids()) {
    for (const FlagCase& c : ba_solve_outputs()) {
      SCOPED_TRACE(std::string(c.flag) + (uid >= 0 ? " as nobody" : ""));
      ProcessOptions options;
      options.uid = uid;
      const ProcessResult r = solve({"--" + std::string(c.flag) + "=" + path("full")}, options);
      if (r.exit_code == kChildUidFailed) GTEST_SKIP() << "cannot switch to nobody here";
      EXPECT_EQ(r.exit_code, kExitIoError) << r.output;
      EXPECT_THAT(r.output, HasSubstr(path("full")));
      EXPECT_THAT(r.output, HasSubstr(std::strerror(ENOSPC)));
      EXPECT_TRUE(still_device("full", 1, 7));
      EXPECT_EQ(names(), before);
    }
  }
}

TEST_F(OutputsTest, ANullDeviceTakesEveryOutputAtOnceAndStaysADevice) {
  if (!make_device("null", 1, 3)) GTEST_SKIP() << "cannot mknod here: " << std::strerror(errno);
  std::vector<std::string> args;
  for (const FlagCase& c : ba_solve_outputs())
    args.push_back("--" + std::string(c.flag) + "=" + path("null"));
  const ProcessResult r = solve(args);
  EXPECT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_TRUE(still_device("null", 1, 3));
}

TEST_F(OutputsTest, ASymlinkToAFileStaysALinkAndItsTargetIsReplaced) {
  fs::create_directories(dir_ / "real");
  fs::permissions(dir_ / "real", fs::perms::all);
  for (int uid : test_uids()) {
    for (const FlagCase& c : ba_solve_outputs()) {
      const std::string name = std::string(c.flag) + (uid >= 0 ? ".nobody" : "");
      SCOPED_TRACE(name);
      const std::string target = "real/" + name + ".out";
      testing::write_bytes(path(target), "old");
      const std::string link = name + ".link";
      fs::create_symlink(target, path(link));
      ProcessOptions options;
      options.uid = uid;
      const ProcessResult r = solve({"--" + std::string(c.flag) + "=" + path(link)}, options);
      if (r.exit_code == kChildUidFailed) GTEST_SKIP() << "cannot switch to nobody here";
      EXPECT_EQ(r.exit_code, kExitOk) << r.output;
      EXPECT_TRUE(fs::is_symlink(path(link)));
      EXPECT_EQ(fs::read_symlink(path(link)), target);
      EXPECT_TRUE(c.looks_complete(read_bytes(path(target))));
    }
  }
  for (const std::string& name : testing::list_dir(dir_ / "real")) {
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
  }
}

TEST_F(OutputsTest, DashIsStandardOutputAndTheLogGoesToStandardError) {
  for (const FlagCase& c : ba_solve_outputs()) {
    SCOPED_TRACE(c.flag);
    ProcessOptions options;
    options.stdout_path = path("stdout");
    const ProcessResult r = solve({"--" + std::string(c.flag) + "=-", "--progress=true"}, options);
    EXPECT_EQ(r.exit_code, kExitOk) << r.output;
    const std::string out = read_bytes(path("stdout"));
    EXPECT_TRUE(c.looks_complete(out)) << out.substr(0, 300);
    EXPECT_THAT(r.output, HasSubstr("ba_solve: " + path("in.txt")));  // the log, on stderr
    EXPECT_EQ(out.find("ba_solve:"), std::string::npos) << "the log mixed into the output";
  }
  // /dev/stdout is the same stream, spelled as a path.
  ProcessOptions options;
  options.stdout_path = path("stdout");
  const ProcessResult r = solve({"--report=/dev/stdout"}, options);
  EXPECT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_TRUE(is_json(read_bytes(path("stdout"))));
  EXPECT_FALSE(fs::exists(path("-")));
}

TEST_F(OutputsTest, DashInputReadsStandardInput) {
  ProcessOptions options;
  options.stdin_path = path("in.txt");
  const ProcessResult r = run(
      SE3BA_BA_SOLVE, {"--input=-", "--progress=false", "--output=" + path("solved.txt")}, options);
  EXPECT_EQ(r.exit_code, kExitOk) << r.output;
  const ProcessResult from_file = solve({"--output=" + path("solved_from_file.txt")});
  ASSERT_EQ(from_file.exit_code, kExitOk) << from_file.output;
  EXPECT_EQ(read_bytes(path("solved.txt")), read_bytes(path("solved_from_file.txt")));
  // A malformed stream is named as standard input.
  testing::write_bytes(path("bad.txt"), "4 40 160\n0 0 1.5\n");
  options.stdin_path = path("bad.txt");
  const ProcessResult bad = run(SE3BA_BA_SOLVE, {"--input=-", "--progress=false"}, options);
  EXPECT_EQ(bad.exit_code, kExitBadInput) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("standard input:"));
}

TEST_F(OutputsTest, TwoOutputsOnStandardOutputOrOnOneFileAreRefused) {
  fs::create_symlink("a.json", path("link.json"));
  const std::vector<std::vector<std::string>> refused = {
      {"--report=-", "--trace=-"},
      {"--report=-", "--output=/dev/stdout"},
      {"--report=/dev/fd/1", "--final_ply=-"},
      {"--report=" + path("a.json"), "--trace=" + path("a.json")},
      {"--report=" + path("a.json"), "--covariance=" + path("link.json")},
      {"--output=" + path("x.txt"), "--final_ply=" + (dir_ / "." / "x.txt").string()},
  };
  const std::vector<std::string> before = names();
  for (const std::vector<std::string>& args : refused) {
    SCOPED_TRACE(args[0] + " " + args[1]);
    const ProcessResult r = solve(args);
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
    EXPECT_THAT(r.output, HasSubstr(args[0].substr(0, args[0].find('='))));
    EXPECT_THAT(r.output, HasSubstr(args[1].substr(0, args[1].find('='))));
    EXPECT_EQ(names(), before);
  }
}

TEST_F(OutputsTest, BalToolOutputsGoToStandardOutputAndThroughFifos) {
  ProcessOptions options;
  options.stdout_path = path("stdout");
  const ProcessResult convert =
      run(SE3BA_BAL_TOOL, {"convert", "--input=" + path("in.txt"), "--output=-"}, options);
  EXPECT_EQ(convert.exit_code, kExitOk) << convert.output;
  EXPECT_EQ(read_bytes(path("stdout")), read_bytes(path("in.txt")));
  const ProcessResult stats =
      run(SE3BA_BAL_TOOL, {"stats", "--input=" + path("in.txt"), "--json=-"}, options);
  EXPECT_EQ(stats.exit_code, kExitOk) << stats.output;
  EXPECT_TRUE(is_json(read_bytes(path("stdout"))));
  // generate and perturb through a FIFO; perturb from standard input.
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0666), 0);
  auto reader = std::async(std::launch::async, [&] { return read_bytes(path("fifo")); });
  const ProcessResult generate =
      run(SE3BA_BAL_TOOL,
          {"generate", "--num_cameras=3", "--num_points=20", "--output=" + path("fifo")});
  EXPECT_EQ(generate.exit_code, kExitOk) << generate.output;
  release_fifo_reader("fifo");
  EXPECT_TRUE(reader.get().rfind("3 20 ", 0) == 0);
  EXPECT_TRUE(still_fifo("fifo"));
  ProcessOptions from_stdin;
  from_stdin.stdin_path = path("in.txt");
  const ProcessResult perturb =
      run(SE3BA_BAL_TOOL,
          {"perturb", "--input=-", "--point_sigma=0.1", "--output=" + path("perturbed.txt")},
          from_stdin);
  EXPECT_EQ(perturb.exit_code, kExitOk) << perturb.output;
  EXPECT_EQ(read_bal(path("perturbed.txt")).num_observations(), 160);
}

TEST_F(OutputsTest, FolderOutputsRefuseDashAndBaCompareFilesKeepTheirSymlinks) {
  for (const auto& [tool, args] : std::vector<std::pair<const char*, std::vector<std::string>>>{
           {SE3BA_BA_COMPARE, {"--input=" + path("in.txt"), "--out_dir=-"}},
           {SE3BA_BAL_TOOL, {"generate", "--format=colmap", "--output=-"}}}) {
    const ProcessResult r = run(tool, args);
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
    EXPECT_THAT(r.output, HasSubstr("standard output"));
    EXPECT_FALSE(fs::exists(path("-")));
  }
  // A report.json in the --out_dir that is a symlink: the link stays, its target is replaced.
  fs::create_directories(dir_ / "cmp");
  testing::write_bytes(path("kept.json"), "old");
  fs::create_symlink("../kept.json", dir_ / "cmp" / "report.json");
  testing::write_bytes(path("kept.svg"), "old");
  fs::create_symlink("../kept.svg", dir_ / "cmp" / "cost_vs_iteration.svg");
  const ProcessResult r = run(
      SE3BA_BA_COMPARE,
      {"--input=" + path("in.txt"), "--out_dir=" + path("cmp"), "--parameterizations=se3,quat"});
  EXPECT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_TRUE(fs::is_symlink(dir_ / "cmp" / "report.json"));
  EXPECT_TRUE(is_json(read_bytes(path("kept.json"))));
  EXPECT_TRUE(fs::is_symlink(dir_ / "cmp" / "cost_vs_iteration.svg"));
  if (!find_executable("gnuplot").empty()) {  // the plots need gnuplot
    EXPECT_THAT(read_bytes(path("kept.svg")), HasSubstr("<svg"));
  }
}

// Two ba_solve processes writing one --output at once, many times: the file is always one of the
// two solutions, whole (they differ: different inputs).
TEST_F(OutputsTest, ConcurrentSolvesWritingOneOutputLeaveOneCompleteFile) {
  write_bal(path("other.txt"), testing::perturbed(testing::ring_scene(4, 40, 6), 1.0, 0.1, 0.1));
  ASSERT_EQ(solve({"--output=" + path("expected_a.txt")}).exit_code, kExitOk);
  ASSERT_EQ(run(SE3BA_BA_SOLVE, {"--input=" + path("other.txt"), "--progress=false",
                                 "--output=" + path("expected_b.txt")})
                .exit_code,
            kExitOk);
  const std::string a = read_bytes(path("expected_a.txt")), b = read_bytes(path("expected_b.txt"));
  ASSERT_NE(a, b);
  for (int round = 0; round < 15; ++round) {
    auto first =
        std::async(std::launch::async, [&] { return solve({"--output=" + path("out.txt")}); });
    auto second = std::async(std::launch::async, [&] {
      return run(SE3BA_BA_SOLVE, {"--input=" + path("other.txt"), "--progress=false",
                                  "--output=" + path("out.txt")});
    });
    ASSERT_EQ(first.get().exit_code, kExitOk);
    ASSERT_EQ(second.get().exit_code, kExitOk);
    const std::string got = read_bytes(path("out.txt"));
    ASSERT_TRUE(got == a || got == b)
        << "round " << round << ": a mix of two outputs (" << got.size() << " bytes)";
  }
  for (const std::string& name : names()) EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
}

}  // namespace
}  // namespace se3ba
