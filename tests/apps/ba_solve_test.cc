// ba_solve end to end: the shipped scenes, every parameterization, the report, trace and
// outputs, and each bad-input case with its exit code and message.
#include <ceres/rotation.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/app_common.h"
#include "apps/process.h"
#include "apps/solver_flags.h"
#include "common/files.h"
#include "common/json.h"
#include "common/scenes.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/io/ply.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/parameterization.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::read_bytes;
using testing::read_json;

class BaSolveTest : public testing::ScratchDirTest {
 protected:
  BaSolveTest() : ScratchDirTest("se3ba_ba_solve_") {}

  static ProcessResult solve(std::vector<std::string> args) {
    args.insert(args.begin(), SE3BA_BA_SOLVE);
    args.push_back("--progress=false");
    return run_process(args);
  }

  // A small perturbed ring scene written to the temp dir.
  std::string small_scene() const {
    const std::string file = path("small.txt");
    write_bal(file, testing::perturbed(testing::ring_scene(5, 80, 7), 1.0, 0.05, 0.05));
    return file;
  }
};

std::vector<std::string> shipped_scenes() {
  std::vector<std::string> scenes;
  for (const auto& entry : fs::directory_iterator(SE3BA_DATA_DIR)) {
    const std::string name = entry.path().string();
    const bool bz2 = name.size() > 8 && name.compare(name.size() - 8, 8, ".txt.bz2") == 0;
    if (entry.path().extension() == ".txt" || bz2) {
      scenes.push_back(name);
    }
  }
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

// A "nan" or "inf" token (any case, any sign) in a text output; JSON's null is fine.
bool has_non_finite_token(const std::string& text) {
  std::string token;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : ' ';
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+') {
      token += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      continue;
    }
    while (!token.empty() && (token[0] == '-' || token[0] == '+')) token.erase(0, 1);
    if (token == "nan" || token == "inf" || token == "infinity") return true;
    token.clear();
  }
  return false;
}

// The kernel's transparent-huge-page mode, read here as use_huge_pages_for_the_heap reads it.
std::string thp_mode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  const auto open = line.find('['), close = line.find(']');
  return open == std::string::npos || close == std::string::npos
             ? ""
             : line.substr(open + 1, close - open - 1);
}

// Under THP "madvise" the tool re-executes itself with glibc.malloc.hugetlb=1 and a 32 MiB
// mmap_threshold (and says so in the report); SE3BA_HUGE_PAGES=0 keeps it from doing so; either way
// the solve is the same.
TEST_F(BaSolveTest, UsesHugePagesForTheHeapUnlessToldNotTo) {
  const std::string scene = small_scene();
  const char* saved_tunables = std::getenv("GLIBC_TUNABLES");
  const std::string saved = saved_tunables != nullptr ? saved_tunables : "";
  ::unsetenv("GLIBC_TUNABLES");
  std::vector<nlohmann::json> reports;
  for (const char* setting : {"1", "0"}) {
    ::setenv("SE3BA_HUGE_PAGES", setting, 1);
    const ProcessResult r = solve({"--input=" + scene, "--report=" + path("report.json")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    reports.push_back(read_json(path("report.json")));
  }
  ::unsetenv("SE3BA_HUGE_PAGES");
  if (saved_tunables != nullptr) ::setenv("GLIBC_TUNABLES", saved.c_str(), 1);
  const std::string mode = thp_mode();
  EXPECT_EQ(reports[0]["machine"]["transparent_huge_pages"], mode);
  EXPECT_EQ(reports[0]["machine"]["malloc_huge_pages"], mode == "madvise") << mode;
  EXPECT_EQ(reports[1]["machine"]["malloc_huge_pages"], false);
  const std::string tunables = reports[0]["machine"]["glibc_tunables"];
  EXPECT_EQ(tunables.find("glibc.malloc.mmap_threshold=33554432") != std::string::npos,
            mode == "madvise")
      << tunables;
  EXPECT_EQ(reports[1]["machine"]["glibc_tunables"], "");
  EXPECT_EQ(reports[0]["final_cost"], reports[1]["final_cost"]);
  EXPECT_EQ(reports[0]["iterations"], reports[1]["iterations"]);
}

TEST_F(BaSolveTest, ShipsAtLeastANadirAndARingScene) {
  const std::vector<std::string> scenes = shipped_scenes();
  const auto has = [&](const std::string& word) {
    return std::any_of(scenes.begin(), scenes.end(), [&](const std::string& s) {
      return fs::path(s).filename().string().find(word) != std::string::npos;
    });
  };
  EXPECT_TRUE(has("nadir"));
  EXPECT_TRUE(has("ring"));
}

TEST_F(BaSolveTest, SolvesEveryShippedSceneAndLowersTheCost) {
  for (const std::string& scene : shipped_scenes()) {
    SCOPED_TRACE(scene);
    const ProcessResult r =
        solve({"--input=" + scene, "--report=" + path("report.json"),
               "--trace=" + path("trace.csv"), "--output=" + path("solved.txt"),
               "--initial_ply=" + path("initial.ply"), "--final_ply=" + path("final.ply")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const nlohmann::json report = read_json(path("report.json"));
    EXPECT_LT(report["final_cost"].get<double>(), report["initial_cost"].get<double>());
    EXPECT_LT(report["final_rms_px"].get<double>(), report["initial_rms_px"].get<double>());
    EXPECT_EQ(report["exit_code"], 0);
    EXPECT_EQ(report["parameterization"], "se3_chart");  // the default
    EXPECT_EQ(report["model"]["update"], "left");
    EXPECT_FALSE(report["machine"]["cpu_model"].get<std::string>().empty());
    EXPECT_GE(report["machine"]["num_cores"].get<int>(), 1);
    EXPECT_FALSE(report["machine"]["se3ba_version"].get<std::string>().empty());
    EXPECT_TRUE(report["machine"].contains("se3ba_commit"));
    for (const char* key :
         {"residual_evaluation", "jacobian_evaluation", "linear_solver", "total"}) {
      EXPECT_GE(report["time_seconds"][key].get<double>(), 0.0) << key;
    }
    EXPECT_GE(report["iterations"]["successful"].get<int>(), 1);
    EXPECT_TRUE(report["iterations"].contains("unsuccessful"));
    EXPECT_TRUE(report["termination"]["usable"].get<bool>());
    // --linear_solver=auto: the shipped scenes have at most 100 cameras.
    EXPECT_EQ(report["solver_options"]["linear_solver"], "DENSE_SCHUR");

    const BalScene input = read_bal(scene);
    EXPECT_EQ(report["input"]["num_observations"], input.num_observations());
    const BalScene solved = read_bal(path("solved.txt"));
    EXPECT_EQ(solved.num_cameras(), input.num_cameras());
    EXPECT_EQ(solved.num_points(), input.num_points());

    const std::string trace = read_bytes(path("trace.csv"));
    std::istringstream lines(trace);
    std::string header, line;
    std::getline(lines, header);
    EXPECT_EQ(header,
              "iteration,cost,cost_change,gradient_max_norm,step_norm,trust_region_radius,"
              "linear_solver_iterations,cumulative_time_s,step_is_successful");
    int rows = 0;
    while (std::getline(lines, line)) {
      ++rows;
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), 8) << line;
    }
    EXPECT_EQ(rows, report["iterations"]["total"].get<int>());  // Ceres counts iteration 0
    for (const char* file : {"report.json", "trace.csv", "solved.txt", "final.ply"}) {
      EXPECT_FALSE(has_non_finite_token(read_bytes(path(file)))) << file;
    }
    EXPECT_TRUE(fs::exists(path("initial.ply")));
    // The human summary and Ceres' per-iteration line are on stdout.
    EXPECT_THAT(r.output, HasSubstr("termination:"));
  }
}

TEST_F(BaSolveTest, EveryParameterizationAndConventionLowersTheCost) {
  const std::string scene = small_scene();
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      SCOPED_TRACE(to_string(p) + " " + to_string(c));
      const ProcessResult r =
          solve({"--input=" + scene, "--parameterization=" + to_string(p),
                 "--convention=" + to_string(c), "--report=" + path("report.json")});
      ASSERT_EQ(r.exit_code, kExitOk) << r.output;
      const nlohmann::json report = read_json(path("report.json"));
      EXPECT_LT(report["final_cost"].get<double>(), report["initial_cost"].get<double>());
      EXPECT_EQ(report["parameterization"], to_string(p));
      EXPECT_EQ(report["model"]["convention"], to_string(c));
    }
  }
}

// se3_chart (the default) is the left update and uses a Ceres EvaluationCallback: --update=right
// and --inner_iterations are refused with a message naming the flag, nothing is written.
TEST_F(BaSolveTest, ChartRefusesTheRightUpdateAndInnerIterations) {
  const std::string scene = small_scene();
  for (const std::string& flag :
       {std::string("--update=right"), std::string("--inner_iterations")}) {
    const ProcessResult r = solve({"--input=" + scene, flag, "--output=" + path("solved.txt")});
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
    EXPECT_THAT(r.output, HasSubstr(flag.substr(0, flag.find('=')))) << r.output;
    EXPECT_THAT(r.output, HasSubstr("se3_chart")) << r.output;
    EXPECT_FALSE(fs::exists(path("solved.txt")));
  }
  const ProcessResult se3 = solve({"--input=" + scene, "--parameterization=se3",
                                   "--inner_iterations", "--output=" + path("solved.txt")});
  EXPECT_EQ(se3.exit_code, kExitOk) << se3.output;
}

TEST_F(BaSolveTest, RightUpdateLossAndDenseSolverRun) {
  const std::string scene = small_scene();
  const ProcessResult r =
      solve({"--input=" + scene, "--parameterization=se3", "--update=right", "--loss=huber",
             "--loss_scale=2", "--linear_solver=dense_schur", "--trust_region_strategy=dogleg",
             "--fix_intrinsics", "--report=" + path("report.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  const nlohmann::json report = read_json(path("report.json"));
  EXPECT_EQ(report["model"]["update"], "right");
  EXPECT_EQ(report["model"]["loss"], "huber");
  EXPECT_EQ(report["solver_options"]["linear_solver"], "DENSE_SCHUR");
  EXPECT_EQ(report["solver_options"]["trust_region_strategy"], "DOGLEG");
}

TEST_F(BaSolveTest, DenseLibraryAndJacobiScalingReachCeres) {
  const std::string scene = small_scene();
  for (const bool lapack : {false, true}) {
    const std::vector<std::string> flags = {
        "--input=" + scene, "--report=" + path("report.json"),
        lapack ? "--dense_linear_algebra_library=lapack" : "--dense_linear_algebra_library=eigen",
        lapack ? "--jacobi_scaling=false" : "--jacobi_scaling=true"};
    const ProcessResult r = solve(flags);
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const nlohmann::json options = read_json(path("report.json"))["solver_options"];
    EXPECT_EQ(options["dense_linear_algebra_library"], lapack ? "LAPACK" : "EIGEN");
    EXPECT_EQ(options["jacobi_scaling"], !lapack);
    EXPECT_EQ(options["linear_solver"], "DENSE_SCHUR");  // auto, for a few cameras
  }
}

// Above 100 cameras auto is sparse_schur; a trajectory's reduced camera system is banded, so its
// library is eigen_sparse, and SuiteSparse reaches the same cost.
TEST_F(BaSolveTest, SparseLibraryIsChosenFromTheReducedCameraSystem) {
  GeneratorOptions g;
  g.layout = "trajectory";
  g.num_cameras = kDenseSchurMaxCameras + 20;
  g.num_points = 12000;  // 100 per camera
  g.max_depth = 6;
  const std::string scene = path("trajectory.txt");
  write_bal(scene, testing::perturbed(generate_scene(g), 0.5, 0.02, 0.02));
  std::map<std::string, double> final_cost;
  for (const std::string library : {"auto", "suite_sparse"}) {
    const ProcessResult r =
        solve({"--input=" + scene, "--report=" + path("report.json"), "--num_iterations=5",
               "--sparse_linear_algebra_library=" + library});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const nlohmann::json report = read_json(path("report.json"));
    EXPECT_EQ(report["solver_options"]["linear_solver"], "SPARSE_SCHUR");
    EXPECT_EQ(report["solver_options"]["sparse_linear_algebra_library"],
              library == "auto" ? "EIGEN_SPARSE" : "SUITE_SPARSE");
    final_cost[library] = report["final_cost"].get<double>();
    EXPECT_LT(final_cost[library], report["initial_cost"].get<double>());
  }
  EXPECT_NEAR(final_cost["auto"], final_cost["suite_sparse"], 1e-8 * final_cost["suite_sparse"]);
}

TEST_F(BaSolveTest, InitialTrustRegionRadiusReachesCeres) {
  const std::string scene = small_scene();
  ASSERT_EQ(solve({"--input=" + scene, "--initial_trust_region_radius=123", "--num_iterations=2",
                   "--trace=" + path("trace.csv"), "--report=" + path("report.json")})
                .exit_code,
            kExitOk);
  EXPECT_EQ(read_json(path("report.json"))["solver_options"]["initial_trust_region_radius"], 123.0);
  // Ceres reports the radius in the iteration-0 row of the trace.
  const std::string trace = read_bytes(path("trace.csv"));
  EXPECT_THAT(trace, HasSubstr("\n0,")) << trace;
  EXPECT_THAT(trace, HasSubstr(",123,")) << trace;
}

// --eta reaches Ceres: the report names it, and iterative_schur's first step takes more
// conjugate-gradient iterations when the forcing sequence asks for a smaller linear residual.
TEST_F(BaSolveTest, EtaReachesTheIterativeLinearSolver) {
  const std::string scene = small_scene();
  std::map<std::string, int> first_step_cg_iterations;
  for (const std::string eta : {"0.5", "1e-6"}) {
    SCOPED_TRACE(eta);
    ASSERT_EQ(solve({"--input=" + scene, "--linear_solver=iterative_schur",
                     "--preconditioner=schur_jacobi", "--eta=" + eta, "--num_iterations=1",
                     "--trace=" + path("trace.csv"), "--report=" + path("report.json")})
                  .exit_code,
              kExitOk);
    EXPECT_EQ(read_json(path("report.json"))["solver_options"]["eta"], std::stod(eta));
    // The trace's rows: iteration,cost,…,linear_solver_iterations (the 7th column),…
    std::istringstream trace(read_bytes(path("trace.csv")));
    std::string header, row0, row1;
    ASSERT_TRUE(std::getline(trace, header) && std::getline(trace, row0) &&
                std::getline(trace, row1));
    std::istringstream fields(row1);
    std::string field;
    for (int column = 0; column < 7; ++column) ASSERT_TRUE(std::getline(fields, field, ','));
    first_step_cg_iterations[eta] = std::stoi(field);
  }
  EXPECT_GT(first_step_cg_iterations["1e-6"], first_step_cg_iterations["0.5"]);
  EXPECT_GE(first_step_cg_iterations["0.5"], 1);
}

// Both camera-block layouts solve the same problem: the same cost after the same iterations
// (up to the rounding of a different Schur elimination order), and the report names the layout.
TEST_F(BaSolveTest, JointAndSplitCameraBlocksReachTheSameCost) {
  const std::string scene = small_scene();
  for (const std::string layout : {"joint", "split"}) {
    ASSERT_EQ(solve({"--input=" + scene, "--camera_block=" + layout, "--num_iterations=5",
                     "--report=" + path(layout + ".json")})
                  .exit_code,
              kExitOk);
    EXPECT_EQ(read_json(path(layout + ".json"))["model"]["camera_block"], layout);
  }
  const double joint = read_json(path("joint.json"))["final_cost"].get<double>();
  const double split = read_json(path("split.json"))["final_cost"].get<double>();
  EXPECT_NEAR(joint, split, 1e-6 * split);
  EXPECT_LT(joint, read_json(path("joint.json"))["initial_cost"].get<double>());
}

TEST_F(BaSolveTest, PerturbationFlagsPerturbTheStart) {
  const std::string scene = shipped_scenes().front();
  ASSERT_EQ(
      solve({"--input=" + scene, "--num_iterations=0", "--report=" + path("a.json")}).exit_code,
      kExitOk);
  ASSERT_EQ(solve({"--input=" + scene, "--num_iterations=0", "--rotation_sigma=2",
                   "--random_seed=3", "--report=" + path("b.json")})
                .exit_code,
            kExitOk);
  EXPECT_GT(read_json(path("b.json"))["initial_cost"].get<double>(),
            read_json(path("a.json"))["initial_cost"].get<double>());
  EXPECT_EQ(read_json(path("b.json"))["perturbation"]["rotation_sigma_deg"], 2.0);
}

TEST_F(BaSolveTest, IterationLimitWithUsableSolutionExitsZero) {
  const ProcessResult r =
      solve({"--input=" + small_scene(), "--num_iterations=1", "--report=" + path("r.json")});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_EQ(read_json(path("r.json"))["termination"]["type"], "NO_CONVERGENCE");
  EXPECT_THAT(r.output, HasSubstr("not converged: over its last iteration the cost fell by "));
  // (initial − final) / final over the one iteration.
  const nlohmann::json report = read_json(path("r.json"));
  const double initial = report["initial_cost"], final_cost = report["final_cost"];
  EXPECT_NEAR(report["termination"]["recent_relative_decrease"].get<double>(),
              (initial - final_cost) / final_cost, 1e-12 * initial / final_cost);
}

TEST_F(BaSolveTest, WarnsOfNoObservationsAndOfPointsBehindTheirCamera) {
  BalScene empty = testing::ring_scene(3, 10, 2);
  empty.points.clear();
  empty.observations.clear();
  write_bal(path("empty.txt"), empty);
  const ProcessResult none =
      solve({"--input=" + path("empty.txt"), "--output=" + path("empty_out.txt")});
  EXPECT_EQ(none.exit_code, 0) << none.output;
  EXPECT_THAT(none.output, HasSubstr("no observations: nothing to solve"));
  EXPECT_EQ(read_bal(path("empty_out.txt")).num_cameras(), 3);

  BalScene behind = testing::ring_scene(4, 40, 3);
  // Point 0 moved to −P in its first camera's frame (P = R·X + t): behind that camera.
  const BalObservation& o = behind.observations[0];
  ASSERT_EQ(o.point, 0);
  const BalCamera& camera = behind.cameras[static_cast<std::size_t>(o.camera)];
  Vec3 p_cam;
  ceres::AngleAxisRotatePoint(camera.angle_axis.data(), behind.points[0].data(), p_cam.data());
  p_cam += camera.t;
  const Vec3 target = -p_cam - camera.t;
  const Vec3 minus_angle_axis = -camera.angle_axis;
  ceres::AngleAxisRotatePoint(minus_angle_axis.data(), target.data(), behind.points[0].data());
  write_bal(path("behind.txt"), behind);
  const ProcessResult r = solve({"--input=" + path("behind.txt"), "--num_iterations=1"});
  EXPECT_THAT(r.output, HasSubstr("1 of " + std::to_string(behind.num_observations()) +
                                  " observations are behind their camera"));
  const ProcessResult front = solve({"--input=" + small_scene(), "--num_iterations=1"});
  EXPECT_THAT(front.output, ::testing::Not(HasSubstr("behind their camera")));
  EXPECT_THAT(front.output, ::testing::Not(HasSubstr("no observations")));
}

TEST_F(BaSolveTest, CompressedOutputReadsBack) {
  const std::string scene = small_scene();
  ASSERT_EQ(solve({"--input=" + scene, "--output=" + path("out.txt.bz2")}).exit_code, kExitOk);
  const BalScene solved = read_bal(path("out.txt.bz2"));
  EXPECT_EQ(solved.num_points(), read_bal(scene).num_points());
}

TEST_F(BaSolveTest, CovarianceJsonStatesGaugeFrameAndOrder) {
  const std::string scene = small_scene();
  for (const std::string gauge : {"fix_first_camera", "null_space"}) {
    SCOPED_TRACE(gauge);
    const ProcessResult r =
        solve({"--input=" + scene, "--fix_intrinsics", "--covariance=" + path("cov.json"),
               "--covariance_gauge=" + gauge, "--report=" + path("report.json")});
    ASSERT_EQ(r.exit_code, kExitOk) << r.output;
    const nlohmann::json cov = read_json(path("cov.json"));
    EXPECT_EQ(cov["gauge"]["type"], gauge);
    EXPECT_FALSE(cov["gauge"]["description"].get<std::string>().empty());
    EXPECT_THAT(cov["conventions"]["se3"].get<std::string>(), HasSubstr("[t; w]"));
    EXPECT_THAT(cov["conventions"]["ypr"].get<std::string>(), HasSubstr("yaw pitch roll"));
    EXPECT_THAT(cov["conventions"]["quat"].get<std::string>(), HasSubstr("qr qx qy qz"));
    ASSERT_EQ(cov["cameras"].size(), 5u);
    for (const auto& cam : cov["cameras"]) {
      EXPECT_EQ(cam["ypr"]["covariance"].size(), 6u);
      EXPECT_EQ(cam["ypr"]["covariance"][0].size(), 6u);
      EXPECT_EQ(cam["quat"]["covariance"].size(), 7u);
      EXPECT_EQ(cam["se3"]["covariance"].size(), 6u);
      EXPECT_EQ(cam["tangent"]["covariance"].size(), 6u);
      const bool zero = cam["held_by_gauge"].get<bool>();
      EXPECT_EQ(zero, gauge == "fix_first_camera" && cam["camera"] == 0);
      EXPECT_EQ(cam["se3"]["covariance"][0][0].get<double>() > 0, !zero);
    }
    EXPECT_TRUE(read_json(path("report.json"))["covariance"]["ok"].get<bool>());
  }
}

// A failed estimate (free intrinsics of a camera that sees one point: rank deficient) is exit 3
// and, as it is made before any output is written, leaves nothing but the trace and the report.
TEST_F(BaSolveTest, FailedCovarianceExitsThreeAndWritesNothingElse) {
  const BalScene scene = testing::with_one_observation_of(testing::ring_scene(5, 80, 7), 4);
  write_bal(path("one_point.txt"), scene);
  const ProcessResult r =
      solve({"--input=" + path("one_point.txt"), "--covariance=" + path("cov.json"),
             "--output=" + path("out.txt"), "--final_ply=" + path("final.ply"),
             "--trace=" + path("trace.csv"), "--report=" + path("report.json")});
  ASSERT_EQ(r.exit_code, kExitSolverFailure) << r.output;
  EXPECT_THAT(r.output, HasSubstr("rank deficient"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("the solver failed")));
  for (const char* name : {"cov.json", "out.txt", "final.ply"}) {
    EXPECT_FALSE(std::filesystem::exists(path(name))) << name;
  }
  EXPECT_TRUE(std::filesystem::exists(path("trace.csv")));
  const nlohmann::json report = read_json(path("report.json"));
  EXPECT_FALSE(report["covariance"]["ok"].get<bool>());
  EXPECT_EQ(report["exit_code"], kExitSolverFailure);
  EXPECT_FALSE(report["outputs"].contains("output"));
}

TEST_F(BaSolveTest, CovarianceRestrictsToASubsetAndSaysSo) {
  const ProcessResult r = solve({"--input=" + small_scene(), "--covariance=" + path("cov.json"),
                                 "--covariance_cameras=1,2,4", "--covariance_max_cameras=2"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.output;
  EXPECT_THAT(r.output, HasSubstr("restricted"));
  const nlohmann::json cov = read_json(path("cov.json"));
  EXPECT_TRUE(cov["restricted"].get<bool>());
  ASSERT_EQ(cov["cameras"].size(), 2u);
  EXPECT_EQ(cov["cameras"][0]["camera"], 1);
  EXPECT_EQ(cov["cameras"][1]["camera"], 2);
}

TEST_F(BaSolveTest, CovarianceRefusesNullSpaceOnATooLargeProblem) {
  const ProcessResult r =
      solve({"--input=" + small_scene(), "--covariance=" + path("cov.json"),
             "--covariance_gauge=null_space", "--covariance_max_dense_parameters=50"});
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
  EXPECT_THAT(r.output, HasSubstr("null_space"));
  EXPECT_FALSE(fs::exists(path("cov.json")));
}

TEST_F(BaSolveTest, SigintStopsTheSolveWritesOutputsAndExitsFive) {
  const ProcessResult r =
      solve({"--input=" + small_scene(), "--debug_raise_sigint_at_iteration=1",
             "--report=" + path("report.json"), "--output=" + path("out.txt"),
             "--function_tolerance=0", "--gradient_tolerance=0", "--parameter_tolerance=0"});
  EXPECT_EQ(r.exit_code, kExitInterrupted) << r.output;
  const nlohmann::json report = read_json(path("report.json"));
  EXPECT_TRUE(report["termination"]["interrupted"].get<bool>());
  EXPECT_EQ(report["iterations"]["total"], 2);  // iterations 0 and 1
  EXPECT_EQ(report["exit_code"], kExitInterrupted);
  EXPECT_TRUE(fs::exists(path("out.txt")));
}

TEST_F(BaSolveTest, SolverFailureExitsThreeAndWritesNoSolution) {
  // A point exactly at the centre of an identity camera has P = 0: its residual is 0/0.
  BalScene scene = testing::ring_scene(4, 30);
  const BalObservation& o = scene.observations[0];
  scene.cameras[o.camera].angle_axis.setZero();
  scene.cameras[o.camera].t.setZero();
  scene.points[o.point].setZero();
  write_bal(path("bad.txt"), scene);
  const ProcessResult r = solve({"--input=" + path("bad.txt"), "--output=" + path("out.txt"),
                                 "--report=" + path("report.json")});
  EXPECT_EQ(r.exit_code, kExitSolverFailure) << r.output;
  EXPECT_FALSE(fs::exists(path("out.txt")));
  const nlohmann::json report = read_json(path("report.json"));
  EXPECT_EQ(report["termination"]["type"], "FAILURE");
  EXPECT_FALSE(has_non_finite_token(read_bytes(path("report.json"))));
}

TEST_F(BaSolveTest, MissingInputFileIsAnIoError) {
  const ProcessResult r = solve({"--input=" + path("nope.txt")});
  EXPECT_EQ(r.exit_code, kExitIoError);
  EXPECT_THAT(r.output, HasSubstr("nope.txt"));
}

TEST_F(BaSolveTest, MalformedFileIsBadInputNamingFileAndLine) {
  {
    std::ofstream out(path("broken.txt"));
    out << "1 1 1\n0 0 1.0 abc\n";
    for (int i = 0; i < 12; ++i) out << "1.0\n";
  }
  const ProcessResult r = solve({"--input=" + path("broken.txt")});
  EXPECT_EQ(r.exit_code, kExitBadInput);
  EXPECT_THAT(r.output, ::testing::ContainsRegex("broken\\.txt:2"));  // file:line
  EXPECT_THAT(r.output, HasSubstr("abc"));
}

TEST_F(BaSolveTest, UnknownFlagValuesAreBadInputNamingTheFlag) {
  const std::string scene = small_scene();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--linear_solver=fancy", "linear_solver"},
      {"--preconditioner=magic", "preconditioner"},
      {"--trust_region_strategy=teleport", "trust_region_strategy"},
      {"--parameterization=euler", "parameterization"},
      {"--convention=sideways", "convention"},
      {"--update=middle", "update"},
      {"--loss=l7", "loss"},
      {"--camera_model=fisheye", "camera_model"},
      {"--camera_block=merged", "camera_block"},
      {"--dense_linear_algebra_library=mkl", "dense_linear_algebra_library"},
      {"--initial_trust_region_radius=0", "initial_trust_region_radius"},
      {"--eta=0", "eta"},
      {"--eta=1.5", "eta"},
      {"--covariance_gauge=free", "covariance_gauge"},
      {"--num_threads=0", "num_threads"},
      {"--num_iterations=many", "num_iterations"},
      {"--no_such_flag=1", "no_such_flag"}};
  for (const auto& [flag, name] : cases) {
    SCOPED_TRACE(flag);
    const ProcessResult r = solve({"--input=" + scene, flag, "--covariance=" + path("c.json")});
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.output;
    EXPECT_THAT(r.output, HasSubstr(name));
  }
}

TEST_F(BaSolveTest, MissingInputFlagIsBadInput) {
  const ProcessResult r = solve({});
  EXPECT_EQ(r.exit_code, kExitBadInput);
  EXPECT_THAT(r.output, HasSubstr("--input"));
}

TEST_F(BaSolveTest, RefusesToOverwriteItsInput) {
  const std::string scene = small_scene();
  const std::string before = read_bytes(scene);
  const ProcessResult r = solve({"--input=" + scene, "--output=" + scene});
  EXPECT_EQ(r.exit_code, kExitBadInput);
  EXPECT_THAT(r.output, HasSubstr("overwrite"));
  EXPECT_EQ(read_bytes(scene), before);
}

TEST_F(BaSolveTest, UnwritableOutputIsAnIoError) {
  const ProcessResult r =
      solve({"--input=" + small_scene(), "--report=" + path("no/such/dir/report.json")});
  EXPECT_EQ(r.exit_code, kExitIoError) << r.output;
  EXPECT_THAT(r.output, HasSubstr("report.json"));
}

TEST_F(BaSolveTest, HelpExitsZero) {
  const ProcessResult r = run_process({SE3BA_BA_SOLVE, "--helpshort"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--parameterization"));
}

// --help: the tool's flags and the shared ones it takes, not glog's and gflags' (--helpfull).
TEST_F(BaSolveTest, HelpListsTheToolsFlagsAndHelpfullEveryFlag) {
  const ProcessResult help = run_process({SE3BA_BA_SOLVE, "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.output, HasSubstr("solves a BAL bundle-adjustment problem"));
  for (const char* flag : {"-input (", "-parameterization (", "-refine_focal_length (",
                           "-rotation_sigma (", "-covariance ("}) {
    EXPECT_THAT(help.output, HasSubstr(flag));
  }
  EXPECT_THAT(help.output, Not(HasSubstr("-alsologtoemail (")));
  EXPECT_THAT(help.output, Not(HasSubstr("-flagfile (")));
  const ProcessResult full = run_process({SE3BA_BA_SOLVE, "--helpfull"});
  EXPECT_EQ(full.exit_code, 0);
  EXPECT_THAT(full.output, HasSubstr("-parameterization ("));
  EXPECT_THAT(full.output, HasSubstr("-alsologtoemail ("));
}

}  // namespace
}  // namespace se3ba
