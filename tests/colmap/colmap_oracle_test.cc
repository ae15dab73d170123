// COLMAP itself as the oracle (label colmap): Debian's `colmap` 3.8, the bundle adjuster COLMAP
// users run today, on the real model of ../shared/data/colmap/statue40 (when present), on
// generated models of every camera model se3ba supports, and on one with two shared cameras and
// unused ones.
//   - se3ba's initial cost equals the iteration-0 cost COLMAP prints (COLMAP prints 7 significant
//     digits, so to 1e-6 relative), and equals, to 1e-9 relative, Ceres autodiff of COLMAP's
//     BundleAdjustmentCostFunction written out below (unit-quaternion rotation, the model's
//     CamToImg) on the same model;
//   - after a solve with COLMAP's defaults (refine focal length and extra parameters, not the
//     principal point; trivial loss; COLMAP's gauge), se3ba's final cost is at most COLMAP's final
//     cost × (1 + 1e-6);
//   - a model se3ba writes is read by `colmap model_analyzer` with the same counts and converted
//     by `colmap model_converter` without complaint.
#include <gtest/gtest.h>

// GCC 12 reports false array-bounds and maybe-uninitialized warnings inside Ceres' Jet arithmetic
// for the autodiff oracle below.
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/colmap_test_util.h"
#include "apps/process.h"
#include "common/colmap_command.h"
#include "common/colmap_formulas.h"
#include "common/files.h"
#include "se3ba/io/colmap.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/colmap_generator.h"
#include "se3ba/problems/colmap_scene.h"

namespace se3ba {
namespace {

namespace fs = std::filesystem;

const std::string kStatue = SE3BA_SOURCE_DIR "/../shared/data/colmap/statue40";

// COLMAP's BundleAdjustmentCostFunction: P = R(q)·X + t with q = (qw, qx, qy, qz).
struct ColmapReprojectionError {
  int model_id;
  double x, y;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* X, const T* k, T* r) const {
    T P[3];
    ceres::UnitQuaternionRotatePoint(q, X, P);
    for (int i = 0; i < 3; ++i) P[i] += t[i];
    T uv[2] = {T(0), T(0)};
    testing::colmap_cam_to_img(model_id, k, P, uv);
    r[0] = uv[0] - T(x);
    r[1] = uv[1] - T(y);
    return true;
  }
};

// ½·Σ|r|² of the model by Ceres autodiff of the functor above (the cost COLMAP minimizes).
double autodiff_colmap_cost(ColmapModel model) {
  ceres::Problem problem;
  for (ColmapImage& image : model.images) {
    image.qvec.normalize();
    const ColmapCamera& camera =
        model.cameras[static_cast<std::size_t>(model.camera_index(image.camera_id))];
    for (const ColmapPoint2D& p : image.points2D) {
      if (!p.has_point3D()) continue;
      ColmapPoint3D& X =
          model.points3D[static_cast<std::size_t>(model.point3D_index(p.point3D_id))];
      const ColmapReprojectionError error{camera.model_id, p.xy.x(), p.xy.y()};
      ceres::CostFunction* f = nullptr;
      switch (camera.params.size()) {
        case 3:
          f = new ceres::AutoDiffCostFunction<ColmapReprojectionError, 2, 4, 3, 3, 3>(
              new ColmapReprojectionError(error));
          break;
        case 4:
          f = new ceres::AutoDiffCostFunction<ColmapReprojectionError, 2, 4, 3, 3, 4>(
              new ColmapReprojectionError(error));
          break;
        case 5:
          f = new ceres::AutoDiffCostFunction<ColmapReprojectionError, 2, 4, 3, 3, 5>(
              new ColmapReprojectionError(error));
          break;
        case 8:
          f = new ceres::AutoDiffCostFunction<ColmapReprojectionError, 2, 4, 3, 3, 8>(
              new ColmapReprojectionError(error));
          break;
        case 12:
          f = new ceres::AutoDiffCostFunction<ColmapReprojectionError, 2, 4, 3, 3, 12>(
              new ColmapReprojectionError(error));
          break;
        default:
          ADD_FAILURE() << "unexpected parameter count " << camera.params.size();
          return NAN;
      }
      problem.AddResidualBlock(f, nullptr, image.qvec.data(), image.tvec.data(), X.xyz.data(),
                               const_cast<double*>(camera.params.data()));
    }
  }
  double cost = 0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return cost;
}

ProcessOptions with_timeout(double seconds) {
  ProcessOptions options;
  options.timeout_s = seconds;
  return options;
}

// The costs COLMAP's bundle adjuster prints: the iteration lines after "Global bundle adjustment".
struct ColmapRun {
  bool ok = false;
  double initial_cost = NAN, final_cost = NAN;
  // The report's "Residuals" and "Final cost [px]", √(final cost / residuals) at 6 digits.
  double num_residuals = NAN, reported_final_px = NAN;
  std::vector<double> costs;  // the current iterate's cost after each iteration line
  std::string log;
};

// The first iteration whose cost is within `tolerance` (relative) of `best`; -1 if none.
int iterations_to(const std::vector<double>& costs, double best, double tolerance) {
  for (std::size_t i = 0; i < costs.size(); ++i) {
    if (costs[i] <= best * (1 + tolerance)) return static_cast<int>(i);
  }
  return -1;
}

// The current iterate's cost after each row of a ba_solve --trace file. A rejected step's row
// holds the cost of the candidate it rejected (Ceres' IterationSummary::cost), so the current
// cost moves only on iteration 0 and on rows whose step_is_successful (the last column) is 1.
std::vector<double> trace_costs(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: iteration,cost,...,step_is_successful
  std::vector<double> costs;
  while (std::getline(in, line)) {
    const std::size_t comma = line.find(',');
    const double cost = std::stod(line.substr(comma + 1, line.find(',', comma + 1) - comma - 1));
    const bool accepted = std::stoi(line.substr(0, comma)) == 0 || line.back() == '1';
    costs.push_back(accepted || costs.empty() ? cost : costs.back());
  }
  return costs;
}

// max_iterations 0: COLMAP's 100.
ColmapRun run_colmap_bundle_adjuster(const std::string& input, const std::string& output,
                                     int max_iterations = 0) {
  fs::create_directories(output);
  std::vector<std::string> args = {"bundle_adjuster", "--input_path", input, "--output_path",
                                   output};
  if (max_iterations > 0) {
    args.insert(args.end(),
                {"--BundleAdjustment.max_num_iterations", std::to_string(max_iterations)});
  }
  const ProcessResult r =
      run_process(testing::colmap_command(output + "_log", args), with_timeout(600));
  ColmapRun run;
  run.log = r.output;
  if (r.exit_code != 0) return run;
  // Ceres' iteration lines: "<iteration> <cost> <cost_change> <|gradient|> <|step|> <tr_ratio>
  // ...". A rejected step's line holds the cost of the candidate it rejected; Ceres accepts a
  // step when tr_ratio (its relative decrease) exceeds min_relative_decrease, 1e-3 (COLMAP keeps
  // Ceres' default), so the current cost moves only on iteration 0 and on such lines.
  constexpr double kMinRelativeDecrease = 1e-3;
  const auto is_number = [](const std::string& field) {
    return !field.empty() && field.find_first_not_of("-+0123456789.eE") == std::string::npos;
  };
  std::istringstream in(r.output);
  std::string text;
  while (std::getline(in, text)) {
    const auto report_value = [&text](const char* label, double* value) {
      const std::size_t at = text.find(label);
      const std::size_t colon = text.find(':', at);
      if (at != std::string::npos && colon != std::string::npos)
        *value = std::stod(text.substr(colon + 1));
    };
    report_value("Residuals :", &run.num_residuals);
    report_value("Final cost :", &run.reported_final_px);
    std::istringstream fields(text);
    std::string iteration, cost, cost_change, gradient, step, tr_ratio;
    if (!(fields >> iteration >> cost >> cost_change >> gradient >> step >> tr_ratio)) continue;
    if (iteration.find_first_not_of("0123456789") != std::string::npos) continue;
    if (!is_number(cost) || !is_number(cost_change) || !is_number(tr_ratio)) continue;
    const double value = std::stod(cost);
    const bool first = std::stoi(iteration) == 0;
    if (first) run.initial_cost = value;
    if (first || (std::stod(tr_ratio) > kMinRelativeDecrease && std::isfinite(value)) ||
        run.costs.empty()) {
      run.final_cost = value;
    }
    run.costs.push_back(run.final_cost);
  }
  run.ok = std::isfinite(run.initial_cost);
  return run;
}

// model_analyzer's counts and its "Mean reprojection error" (px).
std::map<std::string, double> analyzer_figures(const std::string& dir) {
  const ProcessResult r = run_process(
      testing::colmap_command(dir + "_log", {"model_analyzer", "--path", dir}), with_timeout(120));
  std::map<std::string, double> figures;
  std::istringstream in(r.output);
  std::string text;
  while (std::getline(in, text)) {
    for (const char* key : {"Cameras", "Images", "Registered images", "Points", "Observations",
                            "Mean reprojection error"}) {
      const std::string label = std::string(key) + ": ";
      const std::size_t at = text.find(label);
      if (at == std::string::npos || (at > 0 && std::isalpha(text[at - 1]))) continue;
      figures[key] = std::stod(text.substr(at + label.size()));
    }
  }
  return figures;
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class ColmapOracleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (find_executable("colmap").empty()) GTEST_SKIP() << "colmap is not installed";
    // Kept when the test fails, so not a ScratchDir.
    dir_ = ::testing::TempDir() + "se3ba_colmap_oracle_" +
           testing::path_component(::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }

  // Checks the three oracle properties on the model in `input` (a COLMAP folder): se3ba's final
  // cost may exceed COLMAP's by `final_cost_tolerance` relative. With `to_convergence`, both run
  // with COLMAP's solver options (every tolerance zero) and up to 1000 iterations instead of
  // their defaults, and only the final costs compare, not the iterations taken.
  void check_against_colmap(const std::string& input, double final_cost_tolerance = 1e-6,
                            bool to_convergence = false) {
    const ColmapModel model = read_colmap_model(input);
    // se3ba's initial cost, built as ba_solve builds it for COLMAP input.
    const BaScene scene = ba_scene_from_colmap(model);
    BuildOptions build;
    build.parameterization = Parameterization::kSE3Chart;
    BaProblem problem(scene, build);
    const double initial = problem.cost();
    const double oracle = autodiff_colmap_cost(model);
    EXPECT_NEAR(initial, oracle, 1e-9 * oracle) << input;

    constexpr int kConvergenceIterations = 1000;
    const ColmapRun colmap = run_colmap_bundle_adjuster(
        input, dir_ + "/colmap_out", to_convergence ? kConvergenceIterations : 0);
    ASSERT_TRUE(colmap.ok) << colmap.log;
    EXPECT_NEAR(initial, colmap.initial_cost, 1e-6 * colmap.initial_cost)
        << "COLMAP's iteration-0 cost (7 significant digits) vs se3ba's " << initial;
    // The final cost read from the iteration lines is the one COLMAP's report prints (6
    // significant digits, or 6 decimals).
    EXPECT_NEAR(std::sqrt(colmap.final_cost / colmap.num_residuals), colmap.reported_final_px,
                5e-6 * colmap.reported_final_px + 5e-7)
        << colmap.log;

    const std::string out = dir_ + "/se3ba_out";
    std::vector<std::string> command = {SE3BA_BA_SOLVE,
                                        "--input=" + input,
                                        "--output=" + out,
                                        "--report=" + dir_ + "/report.json",
                                        "--trace=" + dir_ + "/trace.csv",
                                        "--progress=false"};
    if (to_convergence) {
      command.insert(command.end(), {"--num_iterations=" + std::to_string(kConvergenceIterations),
                                     "--function_tolerance=0", "--parameter_tolerance=0",
                                     "--gradient_tolerance=0"});
    }
    const ProcessResult solve = run_process(command, with_timeout(600));
    ASSERT_EQ(solve.exit_code, 0) << solve.output;
    const nlohmann::json report = read_json_file(dir_ + "/report.json");
    const double final_cost = report.at("final_cost").get<double>();
    EXPECT_NEAR(report.at("initial_cost").get<double>(), initial, 1e-12 * initial);
    EXPECT_LE(final_cost, colmap.final_cost * (1 + final_cost_tolerance))
        << "se3ba " << final_cost << " vs COLMAP " << colmap.final_cost;
    // The default (se3_chart about the world origin, COLMAP's own update) takes no more
    // iterations than COLMAP to come within 1e-5 of the better final cost (COLMAP prints 7
    // significant digits). Run to convergence, the paths of hundreds of iterations part by
    // rounding, and only the final costs compare.
    const std::vector<double> se3ba_costs = trace_costs(dir_ + "/trace.csv");
    const double best = std::min(final_cost, colmap.final_cost);
    const int se3ba_iterations = iterations_to(se3ba_costs, best, 1e-5);
    const int colmap_iterations = iterations_to(colmap.costs, best, 1e-5);
    EXPECT_GE(se3ba_iterations, 0);
    if (!to_convergence) {
      EXPECT_LE(se3ba_iterations, colmap_iterations) << "iterations to 1e-5 of " << best;
    }

    const std::map<std::string, double> figures = analyzer_figures(out);
    EXPECT_EQ(figures.at("Cameras"), static_cast<double>(model.cameras.size()));
    EXPECT_EQ(figures.at("Images"), static_cast<double>(model.images.size()));
    EXPECT_EQ(figures.at("Points"), static_cast<double>(model.points3D.size()));
    EXPECT_EQ(figures.at("Observations"), static_cast<double>(model.num_observations()));
    // model_analyzer prints %f: 6 decimals.
    EXPECT_NEAR(figures.at("Mean reprojection error"),
                report.at("colmap").at("mean_point_error_px").at("final").get<double>(), 1e-6)
        << "the report's mean point error vs model_analyzer on the written model";
    for (const char* type : {"TXT", "BIN"}) {
      const std::string converted = dir_ + "/converted_" + type;
      fs::create_directories(converted);
      const ProcessResult c =
          run_process(testing::colmap_command(converted + "_log",
                                              {"model_converter", "--input_path", out,
                                               "--output_path", converted, "--output_type", type}),
                      with_timeout(120));
      ASSERT_EQ(c.exit_code, 0) << c.output;
      const ColmapModel back = read_colmap_model(converted);
      EXPECT_EQ(back.images.size(), model.images.size());
      EXPECT_EQ(back.num_observations(), model.num_observations());
    }
  }

  std::string dir_;
};

TEST_F(ColmapOracleTest, Statue40) {
  if (!fs::exists(kStatue + "/images.bin")) GTEST_SKIP() << kStatue << " is absent";
  check_against_colmap(kStatue);
}

// The generated models of these tests: a ring of 8 images around 300 points.
GeneratorOptions small_ring(std::uint32_t seed) {
  GeneratorOptions options;
  options.layout = "ring";
  options.num_cameras = 8;
  options.num_points = 300;
  options.seed = seed;
  return options;
}

class ColmapOracleModelTest : public ColmapOracleTest,
                              public ::testing::WithParamInterface<std::tuple<CameraModel, bool>> {
};

TEST_P(ColmapOracleModelTest, GeneratedModel) {
  const auto [camera_model, shared] = GetParam();
  const GeneratorOptions options = small_ring(7);
  const ColmapModel model = generate_colmap_model(options, camera_model, shared);
  const std::string input = dir_ + "/input";
  write_colmap_model(input, model, ColmapFormat::kBinary);
  // FULL_OPENCV's eight free distortion terms on 300 points are a valley neither solver leaves in
  // 100 iterations (its rational factor's numerator and denominator nearly cancel): the two
  // 100th iterates lie wherever each path has got to along it (per image, se3ba's 451.386 against
  // COLMAP's 451.169 at 6beb1db; shared, either side ahead). Run to convergence, both reach the
  // same minimum (per image 447.9115 after about 650 and 700 iterations).
  check_against_colmap(input, 1e-6, camera_model == CameraModel::kFullOpenCV);
}

// ½·Σ|r|² of a FOV model with FOV's closed form F = atan(2r·tan(ω/2)) / (r·ω) at every ω.
double fov_closed_form_cost(const ColmapModel& model) {
  double cost = 0.0;
  for (const ColmapImage& image : model.images) {
    const std::vector<double>& k =
        model.cameras[static_cast<std::size_t>(model.camera_index(image.camera_id))].params;
    const Eigen::Vector4d q = image.qvec.normalized();
    for (const ColmapPoint2D& p : image.points2D) {
      if (!p.has_point3D()) continue;
      const Eigen::Vector3d& X =
          model.points3D[static_cast<std::size_t>(model.point3D_index(p.point3D_id))].xyz;
      double P[3];
      ceres::UnitQuaternionRotatePoint(q.data(), X.data(), P);
      for (int i = 0; i < 3; ++i) P[i] += image.tvec[i];
      const double u = P[0] / P[2], v = P[1] / P[2], r = std::hypot(u, v);
      const double F = std::atan(2.0 * r * std::tan(k[4] / 2.0)) / (r * k[4]);
      cost += 0.5 * (std::pow(k[0] * u * F + k[2] - p.xy.x(), 2) +
                     std::pow(k[1] * v * F + k[3] - p.xy.y(), 2));
    }
  }
  return cost;
}

// Below ω² = 1e-4 COLMAP 3.8's FOV is its series 1 − ω²/12 + ω²·r²/3, not the closed form's: at
// ω = 0.005 se3ba's initial cost is COLMAP's iteration-0 cost, and the closed form's is not.
TEST_F(ColmapOracleTest, FovBelowTheSeriesThresholdIsColmapsSeries) {
  const GeneratorOptions options = small_ring(7);
  ColmapModel model = generate_colmap_model(options, CameraModel::kFov, true);
  model.cameras[0].params[4] = 0.005;
  const std::string input = dir_ + "/input";
  write_colmap_model(input, model, ColmapFormat::kBinary);
  const BaProblem problem(ba_scene_from_colmap(read_colmap_model(input)), BuildOptions{});
  const double initial = problem.cost();
  const ColmapRun colmap = run_colmap_bundle_adjuster(input, dir_ + "/colmap_out");
  ASSERT_TRUE(colmap.ok) << colmap.log;
  EXPECT_NEAR(initial, colmap.initial_cost, 1e-6 * colmap.initial_cost);
  const double closed_form = fov_closed_form_cost(read_colmap_model(input));
  EXPECT_GT(std::abs(closed_form - colmap.initial_cost), 1e-4 * colmap.initial_cost)
      << "closed form " << closed_form << ", COLMAP " << colmap.initial_cost;
}

// Two cameras shared by four images each and eight that no image uses (six SIMPLE_RADIAL, one
// OPENCV, one THIN_PRISM_FISHEYE): se3ba solves it as COLMAP does, and writes the unused cameras
// back unchanged.
TEST_F(ColmapOracleTest, TwoSharedCamerasAndUnusedOnes) {
  const GeneratorOptions options = small_ring(9);
  ColmapModel model = generate_colmap_model(options, CameraModel::kSimpleRadial, false);
  ASSERT_EQ(model.images.size(), 8u);
  ASSERT_EQ(model.cameras.size(), 8u);
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    model.images[i].camera_id = model.images[i < 4 ? 0 : 4].camera_id;
  }
  ColmapCamera opencv = model.cameras.back();
  opencv.camera_id = 100;
  opencv.model_id = 4;  // OPENCV fx, fy, cx, cy, k1, k2, p1, p2
  opencv.params = {500, 510, 130, 120, 0.01, -0.02, 0.001, 0.002};
  model.cameras.push_back(opencv);
  ColmapCamera fisheye = opencv;  // used by no image
  fisheye.camera_id = 101;
  fisheye.model_id = find_colmap_camera_model("THIN_PRISM_FISHEYE")->id;
  fisheye.params = {480, 490, 128, 121, 0.05, -0.01, 0.002, 0.0003, 0.001, 0, 0, 0};
  model.cameras.push_back(fisheye);
  const std::string input = dir_ + "/input";
  write_colmap_model(input, model, ColmapFormat::kBinary);
  check_against_colmap(input);

  const ColmapModel out = read_colmap_model(dir_ + "/se3ba_out");
  ASSERT_EQ(out.cameras.size(), model.cameras.size());
  int changed = 0;
  for (const ColmapCamera& before : model.cameras) {
    const ColmapCamera& after = out.cameras[out.camera_index(before.camera_id)];
    EXPECT_EQ(after.model_id, before.model_id);
    const bool used = before.camera_id == model.images[0].camera_id ||
                      before.camera_id == model.images[4].camera_id;
    if (used) {
      changed += after.params != before.params;
    } else {
      EXPECT_EQ(after.params, before.params) << "unused camera " << before.camera_id;
    }
  }
  EXPECT_EQ(changed, 2) << "both shared cameras are refined";
}

INSTANTIATE_TEST_SUITE_P(EveryCameraModel, ColmapOracleModelTest,
                         ::testing::Combine(::testing::ValuesIn(testing::colmap38_test_models()),
                                            ::testing::Bool()),
                         [](const auto& info) {
                           return std::string(camera_model_info(std::get<0>(info.param)).name) +
                                  (std::get<1>(info.param) ? "_shared" : "_per_image");
                         });

}  // namespace
}  // namespace se3ba
