// ba_compare end to end on the shipped nadir scene: every file is written and parses, the
// gimbal-lock claim of the README holds, and bad input gives its exit code and message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/app_common.h"
#include "apps/process.h"
#include "common/files.h"
#include "common/json.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_bytes;
using testing::read_json;

const std::string kNadir = std::string(SE3BA_DATA_DIR) + "/nadir-16-300.txt";
const char* kAll =
    "ypr,quat,quat_manifold,se3,se3_quat,se3_decoupled,se3_chart,angle_axis_autodiff";

// dir_ is not created: ba_compare creates its --out_dir.
class BaCompareTest : public testing::ScratchDirTest {
 protected:
  BaCompareTest() : ScratchDirTest("se3ba_ba_compare_", /*create=*/false) {}

  static ProcessResult compare(std::vector<std::string> args) {
    args.insert(args.begin(), SE3BA_BA_COMPARE);
    return run_process(args);
  }
};

// parameterization → rows of trace.csv.
std::map<std::string, int> trace_rows(const std::string& csv) {
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("parameterization,iteration,cost,", 0), 0u) << line;
  std::map<std::string, int> rows;
  while (std::getline(lines, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 9) << line;
    ++rows[line.substr(0, line.find(','))];
  }
  return rows;
}

TEST_F(BaCompareTest, WritesEveryFileForEveryParameterizationOnTheNadirScene) {
  const ProcessResult r = compare({"--input=" + kNadir, "--out_dir=" + dir_.string(),
                                   "--fix_intrinsics", std::string("--parameterizations=") + kAll});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const std::map<std::string, int> rows = trace_rows(read_bytes(path("trace.csv")));
  const std::string summary = read_bytes(path("summary.md"));
  EXPECT_THAT(summary, HasSubstr("| parameterization | final cost | RMS px | iterations |"));
  const nlohmann::json report = read_json(path("report.json"));
  ASSERT_EQ(report["runs"].size(), 8u);
  for (const std::string name : {"ypr", "quat", "quat_manifold", "se3", "se3_quat", "se3_decoupled",
                                 "se3_chart", "angle_axis_autodiff"}) {
    EXPECT_GE(rows.count(name) ? rows.at(name) : 0, 2) << name;
    EXPECT_THAT(summary, HasSubstr("| " + name + " |"));
  }
  for (const auto& run : report["runs"]) {
    EXPECT_LT(run["final_cost"].get<double>(), run["initial_cost"].get<double>());
  }
  for (const char* plot : {"cost_vs_iteration.svg", "cost_vs_time.svg"}) {
    const std::string svg = read_bytes(path(plot));
    EXPECT_THAT(svg, HasSubstr("<svg")) << plot;
    EXPECT_THAT(svg, HasSubstr("se3_decoupled")) << plot;
  }
  // Only the outputs: no temporary left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();
  }
  EXPECT_EQ(files, 5);
}

// Without --parameterizations every parameterization runs (so a new one cannot be forgotten);
// with --update=right the default leaves out se3_chart, which has no update side, and says so.
TEST_F(BaCompareTest, DefaultListRunsEveryParameterization) {
  for (const std::string update : {"left", "right"}) {
    const ProcessResult r = compare({"--input=" + kNadir, "--out_dir=" + dir_.string(),
                                     "--fix_intrinsics", "--gnuplot=", "--update=" + update});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const nlohmann::json report = read_json(path("report.json"));
    std::vector<std::string> ran, expected;
    for (const auto& run : report["runs"]) ran.push_back(run["parameterization"]);
    for (const Parameterization p : kAllParameterizations) {
      if (update == "left" || p != Parameterization::kSE3Chart) expected.push_back(to_string(p));
    }
    std::sort(ran.begin(), ran.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(ran, expected) << update;
    EXPECT_EQ(r.output.find("se3_chart (no update side) is left out") != std::string::npos,
              update == "right")
        << r.output;
  }
}

TEST_F(BaCompareTest, ExplicitSe3ChartWithRightUpdateIsRefused) {
  const ProcessResult r =
      compare({"--input=" + kNadir, "--out_dir=" + dir_.string(), "--gnuplot=", "--update=right",
               "--parameterizations=se3,se3_chart"});
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--update"));
  EXPECT_FALSE(fs::exists(path("report.json")));
}

// The README's claim ([Blanco10, §10.1]): at pitch −90° (the shipped nadir scene) YPR needs
// many more iterations than the on-manifold se3 and does not get within 1e-6 of the best cost.
TEST_F(BaCompareTest, YprStrugglesAtGimbalLockWhereTheManifoldDoesNot) {
  const ProcessResult r =
      compare({"--input=" + kNadir, "--out_dir=" + dir_.string(), "--fix_intrinsics",
               "--parameterizations=ypr,se3", "--gnuplot="});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const nlohmann::json report = read_json(path("report.json"));
  const auto& ypr = report["runs"][0];
  const auto& se3 = report["runs"][1];
  ASSERT_EQ(ypr["parameterization"], "ypr");
  const double best = report["best_final_cost"].get<double>();
  EXPECT_GT(ypr["iterations"]["total"].get<int>(), 3 * se3["iterations"]["total"].get<int>());
  EXPECT_GT(ypr["final_cost"].get<double>(), best * (1 + 1e-6));
  EXPECT_EQ(se3["termination"]["type"], "CONVERGENCE");
}

TEST_F(BaCompareTest, WithoutGnuplotSaysSoAndWritesCsvAndSummary) {
  const ProcessResult r = compare({"--input=" + kNadir, "--out_dir=" + dir_.string(),
                                   "--parameterizations=se3", "--gnuplot=/nonexistent/gnuplot"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_THAT(r.output, HasSubstr("gnuplot not found"));
  EXPECT_TRUE(fs::exists(path("trace.csv")));
  EXPECT_TRUE(fs::exists(path("summary.md")));
  EXPECT_FALSE(fs::exists(path("cost_vs_iteration.svg")));
}

TEST_F(BaCompareTest, BadInputGivesItsExitCodeAndNamesTheProblem) {
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--input=" + kNadir, "--out_dir=" + dir_.string(), "--parameterizations=se3,euler"},
       kExitBadInput,
       "euler"},
      {{"--input=" + kNadir}, kExitBadInput, "--out_dir"},
      {{"--out_dir=" + dir_.string()}, kExitBadInput, "--input"},
      {{"--input=" + kNadir, "--out_dir=" + dir_.string(), "--linear_solver=fancy"},
       kExitBadInput,
       "linear_solver"},
      {{"--input=/nonexistent/scene.txt", "--out_dir=" + dir_.string()},
       kExitIoError,
       "/nonexistent/scene.txt"},
      {{"--input=" + kNadir, "--out_dir=/proc/se3ba_cannot_create"},
       kExitIoError,
       "se3ba_cannot_create"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args.back());
    const ProcessResult r = compare(c.args);
    EXPECT_EQ(r.exit_code, c.code) << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message));
  }
}

}  // namespace
}  // namespace se3ba
