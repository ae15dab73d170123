// bal_tool end to end: generate → stats → perturb → convert (txt ↔ bz2 ↔ ply) round trips,
// stats on the shipped scenes, and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/app_common.h"
#include "apps/process.h"
#include "common/bal_camera.h"
#include "common/files.h"
#include "common/json.h"
#include "se3ba/io/bal_io.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_json;

class BalToolTest : public testing::ScratchDirTest {
 protected:
  BalToolTest() : ScratchDirTest("se3ba_bal_tool_") {}

  static ProcessResult tool(std::vector<std::string> args) {
    args.insert(args.begin(), SE3BA_BAL_TOOL);
    return run_process(args);
  }
};

bool same_scene(const BalScene& a, const BalScene& b) {
  if (a.num_cameras() != b.num_cameras() || a.num_points() != b.num_points() ||
      a.num_observations() != b.num_observations()) {
    return false;
  }
  for (int i = 0; i < a.num_cameras(); ++i) {
    const BalCamera &x = a.cameras[i], &y = b.cameras[i];
    if (x.angle_axis != y.angle_axis || x.t != y.t || x.f != y.f || x.k1 != y.k1 || x.k2 != y.k2)
      return false;
  }
  for (int j = 0; j < a.num_points(); ++j) {
    if (a.points[j] != b.points[j]) return false;
  }
  for (int k = 0; k < a.num_observations(); ++k) {
    const BalObservation &x = a.observations[k], &y = b.observations[k];
    if (x.camera != y.camera || x.point != y.point || x.uv != y.uv) return false;
  }
  return true;
}

TEST_F(BalToolTest, GenerateStatsPerturbConvertRoundTrip) {
  for (const std::string layout : {"ring", "trajectory", "nadir"}) {
    SCOPED_TRACE(layout);
    ProcessResult r = tool({"generate", "--layout=" + layout, "--num_cameras=6", "--num_points=60",
                            "--seed=3", "--output=" + path("g.txt")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const BalScene generated = read_bal(path("g.txt"));
    EXPECT_EQ(generated.num_cameras(), 6);
    EXPECT_EQ(generated.num_points(), 60);

    r = tool({"stats", "--input=" + path("g.txt"), "--json=" + path("s.json")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    EXPECT_THAT(r.output, HasSubstr("observations"));
    const nlohmann::json stats = read_json(path("s.json"));
    EXPECT_EQ(stats["num_cameras"], 6);
    EXPECT_EQ(stats["num_points"], 60);
    EXPECT_EQ(stats["num_observations"], generated.num_observations());
    EXPECT_GE(stats["obs_per_point"]["min"].get<double>(), 2.0);

    r = tool({"perturb", "--input=" + path("g.txt"), "--output=" + path("p.txt"),
              "--rotation_sigma=1", "--point_sigma=0.1", "--random_seed=5"});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const BalScene perturbed = read_bal(path("p.txt"));
    EXPECT_FALSE(same_scene(generated, perturbed));
    EXPECT_EQ(perturbed.num_observations(), generated.num_observations());

    r = tool({"convert", "--input=" + path("p.txt"), "--output=" + path("p.txt.bz2")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    r = tool({"convert", "--input=" + path("p.txt.bz2"), "--output=" + path("back.txt")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    EXPECT_TRUE(same_scene(read_bal(path("back.txt")), perturbed));
    r = tool({"convert", "--input=" + path("p.txt.bz2"), "--output=" + path("p.ply")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    std::ifstream ply(path("p.ply"));
    std::string magic;
    ply >> magic;
    EXPECT_EQ(magic, "ply");
  }
}

TEST_F(BalToolTest, GenerateIsDeterministicAndSeedDependent) {
  ASSERT_EQ(tool({"generate", "--seed=4", "--output=" + path("a.txt")}).exit_code, kExitOk);
  ASSERT_EQ(tool({"generate", "--seed=4", "--output=" + path("b.txt")}).exit_code, kExitOk);
  ASSERT_EQ(tool({"generate", "--seed=5", "--output=" + path("c.txt")}).exit_code, kExitOk);
  EXPECT_TRUE(same_scene(read_bal(path("a.txt")), read_bal(path("b.txt"))));
  EXPECT_FALSE(same_scene(read_bal(path("a.txt")), read_bal(path("c.txt"))));
}

// --max_depth keeps only the projections at most that deep (BAL cameras look down −z), so the
// tracks get shorter than with the default 3 × scale.
TEST_F(BalToolTest, GenerateMaxDepthShortensTheTracks) {
  ASSERT_EQ(tool({"generate", "--num_cameras=12", "--num_points=300", "--max_depth=10.5",
                  "--output=" + path("near.txt")})
                .exit_code,
            kExitOk);
  ASSERT_EQ(
      tool({"generate", "--num_cameras=12", "--num_points=300", "--output=" + path("all.txt")})
          .exit_code,
      kExitOk);
  const BalScene near = read_bal(path("near.txt")), all = read_bal(path("all.txt"));
  EXPECT_EQ(near.num_points(), 300);
  EXPECT_LT(near.num_observations(), all.num_observations());
  double deepest = 0;
  for (const BalObservation& o : near.observations) {
    const PoseMat T = testing::bal_world_to_camera_matrix(near.cameras[o.camera]);
    deepest = std::max(deepest, -(T.leftCols<3>() * near.points[o.point] + T.col(3)).z());
  }
  EXPECT_LE(deepest, 10.5);
  EXPECT_GT(deepest, 9.0);
}

TEST_F(BalToolTest, StatsOfEveryShippedScene) {
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(SE3BA_DATA_DIR)) {
    if (entry.path().extension() != ".txt") continue;
    ++scenes;
    SCOPED_TRACE(entry.path());
    const ProcessResult r =
        tool({"stats", "--input=" + entry.path().string(), "--json=" + path("s.json")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const BalScene scene = read_bal(entry.path().string());
    const nlohmann::json stats = read_json(path("s.json"));
    EXPECT_EQ(stats["num_observations"], scene.num_observations());
    EXPECT_GE(stats["obs_per_camera"]["min"].get<double>(), 1.0) << "a camera sees nothing";
    EXPECT_EQ(stats["num_behind_camera"], 0);
    // Shipped scenes stay small.
    EXPECT_LT(fs::file_size(entry.path()), 400u * 1024u);
  }
  EXPECT_GE(scenes, 2);
}

TEST_F(BalToolTest, BadInputGivesItsExitCodeAndNamesTheProblem) {
  {
    std::ofstream bad(path("bad.txt"));
    bad << "1 1 1\n0 0 1 2\n1 2 3\n";
  }
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{}, kExitBadInput, "no command"},
      {{"frobnicate"}, kExitBadInput, "frobnicate"},
      {{"stats"}, kExitBadInput, "--input"},
      {{"generate"}, kExitBadInput, "--output"},
      {{"stats", "--input=" + path("missing.txt")}, kExitIoError, "missing.txt"},
      {{"stats", "--input=" + path("bad.txt")}, kExitBadInput, "bad.txt"},
      {{"stats", "--input=" + path("bad.txt"), "--num_cameras=3"}, kExitBadInput, "--num_cameras"},
      {{"generate", "--layout=spiral", "--output=" + path("x.txt")}, kExitBadInput, "spiral"},
      {{"generate", "--num_points=lots", "--output=" + path("x.txt")}, kExitBadInput, "num_points"},
      {{"perturb", "--input=" + path("bad.txt"), "--output=" + path("bad.txt")},
       kExitBadInput,
       "overwrite"},
      {{"perturb", "--input=" + path("bad.txt"), "--output=" + path("o.txt"),
        "--rotation_sigma=-1"},
       kExitBadInput,
       "rotation_sigma"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args.empty() ? std::string("(none)") : c.args.back());
    const ProcessResult r = tool(c.args);
    EXPECT_EQ(r.exit_code, c.code) << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message));
  }
  EXPECT_FALSE(fs::exists(path("x.txt")));
  EXPECT_FALSE(fs::exists(path("o.txt")));
}

}  // namespace
}  // namespace se3ba
