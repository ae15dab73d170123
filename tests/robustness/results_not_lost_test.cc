// Results are never lost: a SIGINT, SIGTERM or SIGHUP mid-solve stops ba_solve with its distinct
// exit code (5) and leaves only complete outputs (the last accepted iterate, no temporaries);
// --output and every other output flag refuse to overwrite the input, however it is spelled; an
// output that cannot be written is refused before the (possibly long) solve, not after it; the
// report never shows Ceres' "not computed" sentinels (−1) as figures.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <string>
#include <vector>

#include "common/scenes.h"
#include "robustness_util.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/stats.h"

#ifdef SE3BA_BA_SOLVE
#include "apps/app_common.h"
#include "common/json.h"
#endif

namespace se3ba {
namespace {

namespace fs = robustness::fs;
using robustness::ChildOptions;
using robustness::ChildResult;
using ::testing::HasSubstr;

#ifdef SE3BA_BA_SOLVE
using testing::read_json;

class ResultsNotLostTest : public robustness::ScratchDirTest {
 protected:
  // A perturbed ring scene big enough that a solve with zero tolerances runs for many
  // iterations.
  std::string scene(int num_cameras, int num_points, const std::string& name = "in.txt") {
    write_bal(path(name),
              testing::perturbed(testing::ring_scene(num_cameras, num_points, 5), 2.0, 0.2, 0.2));
    return path(name);
  }

  std::vector<std::string> solve_args(const std::string& input, std::vector<std::string> extra) {
    std::vector<std::string> args = {SE3BA_BA_SOLVE, "--input=" + input};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  void stop_mid_solve(int signal_number, const std::string& signal_name);
};

std::vector<std::string> endless_solve_flags() {
  return {"--progress=true",        "--num_iterations=100000", "--function_tolerance=0",
          "--gradient_tolerance=0", "--parameter_tolerance=0", "--max_solver_time=60"};
}

// SIGINT, SIGTERM and SIGHUP mid-solve: exit 5, only complete outputs holding the last accepted
// iterate, the signal named in the log and the report.
void ResultsNotLostTest::stop_mid_solve(int signal_number, const std::string& signal_name) {
  if (!robustness::have_pty())
    GTEST_SKIP() << "no pseudo-terminal: progress lines would be buffered";
  const std::string input = scene(12, 1500);
  fs::create_directories(dir_ / "out");
  std::vector<std::string> flags = endless_solve_flags();
  for (const std::string f : {"output=out/solved.txt", "report=out/report.json",
                              "trace=out/trace.csv", "final_ply=out/final.ply"}) {
    flags.push_back("--" + f.substr(0, f.find('=') + 1) + path(f.substr(f.find('=') + 1)));
  }
  ChildOptions options;
  options.interrupt_after = "tr_ratio";
  options.interrupt_signal = signal_number;  // Ceres' progress header: the solve is running
  options.timeout_s = 120;
  const ChildResult r = robustness::run_program(solve_args(input, flags), options);
  ASSERT_EQ(r.interrupts_sent, 1) << "the solve ended before it could be interrupted: "
                                  << robustness::describe(r);
  ASSERT_FALSE(r.timed_out) << robustness::describe(r);
  EXPECT_EQ(r.exit_code, kExitInterrupted) << robustness::describe(r);
  EXPECT_THAT(r.output, HasSubstr("interrupted by " + signal_name));
  EXPECT_TRUE(robustness::no_temporaries(dir_ / "out"));
  // The outputs hold the last accepted iterate, complete, and it is no worse than the start.
  ASSERT_TRUE(robustness::complete_bal_file(path("out/solved.txt")));
  // (The Ctrl-C may land before the first step: then it is the start, up to the round-off of
  // the BAL → pose-block → BAL conversion.)
  const double start_cost = compute_stats(read_bal(input)).initial_cost;
  EXPECT_LE(compute_stats(read_bal(path("out/solved.txt"))).initial_cost,
            start_cost * (1.0 + 1e-9));
  const nlohmann::json report = read_json(path("out/report.json"));
  EXPECT_TRUE(report["termination"]["interrupted"].get<bool>());
  EXPECT_EQ(report["termination"]["stop_signal"], signal_name);
  EXPECT_EQ(report["exit_code"], kExitInterrupted);
  const std::string trace = robustness::read_bytes(path("out/trace.csv"));
  ASSERT_FALSE(trace.empty());
  EXPECT_EQ(trace.back(), '\n') << "trace.csv ends mid-line";
  EXPECT_FALSE(robustness::has_non_finite_token(trace));
}

TEST_F(ResultsNotLostTest, SigintMidSolveExitsFiveAndLeavesOnlyCompleteOutputs) {
  stop_mid_solve(SIGINT, "SIGINT");
}

TEST_F(ResultsNotLostTest, SigtermMidSolveExitsFiveAndLeavesOnlyCompleteOutputs) {
  stop_mid_solve(SIGTERM, "SIGTERM");
}

TEST_F(ResultsNotLostTest, SighupMidSolveExitsFiveAndLeavesOnlyCompleteOutputs) {
  stop_mid_solve(SIGHUP, "SIGHUP");
}

// A Ctrl-C while a big input is being read: nothing is solved or written (or, if the read won
// the race, the solve stops at once); the exit code is 5 either way.
TEST_F(ResultsNotLostTest, SigintWhileReadingExitsFiveAndWritesNothingPartial) {
  if (!robustness::have_pty())
    GTEST_SKIP() << "no pseudo-terminal: progress lines would be buffered";
  const std::string input = scene(10, 20000);  // > 4 MB: ba_solve prints read progress
  ASSERT_GE(fs::file_size(input), std::uintmax_t{4} << 20);
  fs::create_directories(dir_ / "out");
  ChildOptions options;
  options.interrupt_after = "reading ";
  options.timeout_s = 120;
  const ChildResult r = robustness::run_program(
      solve_args(input, {"--progress=true", "--output=" + path("out/solved.txt"),
                         "--report=" + path("out/report.json")}),
      options);
  ASSERT_EQ(r.interrupts_sent, 1) << robustness::describe(r).substr(0, 2000);
  EXPECT_EQ(r.exit_code, kExitInterrupted) << robustness::describe(r).substr(0, 2000);
  EXPECT_TRUE(robustness::no_temporaries(dir_ / "out"));
  if (r.output.find("before solving") != std::string::npos) {
    EXPECT_TRUE(robustness::list_dir(dir_ / "out").empty())
        << robustness::join(robustness::list_dir(dir_ / "out"));
  } else if (fs::exists(path("out/solved.txt"))) {
    EXPECT_TRUE(robustness::complete_bal_file(path("out/solved.txt")));
  }
}

// Every output flag, and every spelling of the input's name, is refused before anything is read
// or written: exit 2, the flag named, the input byte for byte unchanged, no other file created.
TEST_F(ResultsNotLostTest, NoOutputFlagOverwritesTheInputHoweverItIsSpelled) {
  const std::string input = scene(4, 40);
  const std::string original = robustness::read_bytes(input);
  fs::create_directories(dir_ / "sub");
  fs::create_symlink(input, path("link.txt"));
  fs::create_hard_link(input, path("hard.txt"));
  const std::vector<std::string> spellings = {input, (dir_ / "." / "in.txt").string(),
                                              (dir_ / "sub" / ".." / "in.txt").string(),
                                              path("link.txt"), path("hard.txt")};
  const std::vector<std::string> before = robustness::list_dir(dir_);
  for (const std::string flag :
       {"output", "report", "trace", "initial_ply", "final_ply", "covariance"}) {
    for (const std::string& target : spellings) {
      const ChildResult r = robustness::run_program(
          solve_args(input, {"--progress=false", "--" + flag + "=" + target}));
      EXPECT_EQ(r.exit_code, kExitBadInput)
          << "--" << flag << "=" << target << ": " << robustness::describe(r);
      EXPECT_THAT(r.output, HasSubstr("--" + flag)) << "--" << flag << "=" << target;
      EXPECT_THAT(r.output, HasSubstr("overwrite")) << "--" << flag << "=" << target;
      ASSERT_EQ(robustness::read_bytes(input), original) << "--" << flag << "=" << target;
      ASSERT_EQ(robustness::list_dir(dir_), before) << "--" << flag << "=" << target;
    }
  }
}

// The same file given as input through a compressed copy is NOT the input: writing it is fine.
TEST_F(ResultsNotLostTest, OutputNextToTheInputIsWritten) {
  const std::string input = scene(4, 40);
  const ChildResult r = robustness::run_program(
      solve_args(input, {"--progress=false", "--output=" + input + ".solved.txt.bz2"}));
  EXPECT_EQ(r.exit_code, kExitOk) << robustness::describe(r);
  EXPECT_TRUE(robustness::complete_bal_file(input + ".solved.txt.bz2"));
  EXPECT_TRUE(robustness::no_temporaries(dir_));
}

// An output whose directory does not exist cannot be written: ba_solve must say so before it
// reads and solves (a long solve would otherwise be thrown away at the end).
TEST_F(ResultsNotLostTest, UnwritableOutputIsRefusedBeforeTheSolveStarts) {
  const std::string input = scene(4, 40);
  for (const std::string flag : {"output", "report", "trace", "final_ply"}) {
    const std::string target = path("missing_dir/result.out");
    const ChildResult r = robustness::run_program(
        solve_args(input, {"--progress=false", "--" + flag + "=" + target}));
    EXPECT_EQ(r.exit_code, kExitIoError) << "--" << flag << ": " << robustness::describe(r);
    EXPECT_THAT(r.output, HasSubstr(target)) << "--" << flag;
    EXPECT_THAT(r.output, ::testing::Not(HasSubstr("termination:")))
        << "--" << flag << ": the solve ran although its result could not be written: " << r.output;
    EXPECT_TRUE(robustness::no_temporaries(dir_));
  }
}

// Ceres leaves Summary fields it did not compute at −1 (no free parameters: no iterations and no
// evaluation times; a failed first evaluation: no cost). The report must not print them as
// figures (a cost of −1, −2 iterations, −1 s).
TEST_F(ResultsNotLostTest, ReportHasNoNegativeSentinelsWhenNothingIsSolved) {
  robustness::write_bytes(path("empty.txt"), "0 0 0\n");
  const ChildResult r = robustness::run_program(
      solve_args(path("empty.txt"), {"--progress=false", "--report=" + path("report.json")}));
  ASSERT_EQ(r.exit_code, kExitOk) << robustness::describe(r);
  const nlohmann::json report = read_json(path("report.json"));
  for (const char* key : {"successful", "unsuccessful", "total"}) {
    EXPECT_GE(report["iterations"][key].get<int>(), 0) << key << ": " << report["iterations"];
  }
  for (const auto& [key, value] : report["time_seconds"].items()) {
    EXPECT_TRUE(value.is_null() || value.get<double>() >= 0.0) << key << ": " << value;
  }
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("-1 successful")));
}

TEST_F(ResultsNotLostTest, ReportHasNoNegativeCostWhenTheFirstEvaluationFails) {
  BalScene s = testing::ring_scene(4, 30);
  s.observations[0].uv = Vec2(1e300, 1e300);  // finite, but its squared residual overflows
  write_bal(path("overflow.txt"), s);
  const ChildResult r = robustness::run_program(
      solve_args(path("overflow.txt"), {"--progress=false", "--report=" + path("report.json")}));
  ASSERT_EQ(r.exit_code, kExitSolverFailure) << robustness::describe(r);
  const nlohmann::json report = read_json(path("report.json"));
  for (const char* key : {"initial_cost", "final_cost"}) {
    EXPECT_TRUE(report[key].is_null() || report[key].get<double>() >= 0.0)
        << key << " = " << report[key] << " (a cost is a half sum of squares)";
  }
}

#else

TEST(ResultsNotLost, NeedsBaSolve) { GTEST_SKIP() << "ba_solve is not built"; }

#endif

}  // namespace
}  // namespace se3ba
