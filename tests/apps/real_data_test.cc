// ba_solve on real BAL data (label apps_real): with its defaults it reaches a final cost within
// 0.1% of the angle_axis_autodiff baseline (Ceres' own bundle_adjuster formulation) with the
// same options. Skips when ../shared/data/bal is absent.
#include <gtest/gtest.h>

#include <filesystem>

#include "apps/app_common.h"
#include "apps/process.h"
#include "common/files.h"
#include "common/json.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;

TEST(RealDataTest, DefaultsMatchTheAngleAxisBaselineOnLadybug49) {
  const std::string input = std::string(SE3BA_SHARED_BAL_DIR) + "/problem-49-7776-pre.txt";
  if (!fs::exists(input)) GTEST_SKIP() << input << " not present";
  const testing::ScratchDir dir("se3ba_real_");
  const auto solve = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args = {SE3BA_BA_SOLVE, "--input=" + input, "--progress=false",
                                     "--report=" + dir.path(name + ".json")};
    args.insert(args.end(), extra.begin(), extra.end());
    const ProcessResult r = run_process(args);
    EXPECT_EQ(r.exit_code, kExitOk) << r.output;
    return testing::read_json(dir.path(name + ".json"));
  };
  const nlohmann::json se3 = solve("se3", {});
  const nlohmann::json baseline = solve("baseline", {"--parameterization=angle_axis_autodiff"});
  const double a = se3["final_cost"].get<double>();
  const double b = baseline["final_cost"].get<double>();
  EXPECT_LT(a, se3["initial_cost"].get<double>());
  EXPECT_LE(std::abs(a - b), 1e-3 * b) << "se3 " << a << " vs angle_axis_autodiff " << b;
  EXPECT_EQ(se3["parameterization"], "se3_chart");  // ba_solve's default
  EXPECT_EQ(se3["solver_options"], baseline["solver_options"]);
}

}  // namespace
}  // namespace se3ba
