// What the camera block's layout costs Ceres' Schur solvers, apart from any cost function: a
// camera of 16 tangent columns (pose 6 + 10 free intrinsics, as FULL_OPENCV or
// THIN_PRISM_FISHEYE with a camera per image) as one block, which runs the dynamic-size
// SchurEliminator<2, 3, -1>, against the same columns split into blocks of a size Ceres 2.1
// compiles (two of 9 or three of 6, padded with columns no residual depends on).
//
// The residuals are synthetic, r = s + c·s³ with s = J_cam·x_cam + J_point·x_point + b and random
// fixed J and b, so only the problem's block structure matters. Each point is seen by
// --observations consecutive cameras from a random first one, as along a trajectory.
//   bench_schur_blocks [--cameras=50 --points=8000 --observations=14 --iterations=10 --reps=3
//                       --layouts=16,9+9,6+6+6 --linear_solver=dense_schur]
#include <ceres/ceres.h>
#include <gflags/gflags.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

DEFINE_int32(cameras, 50, "cameras");
DEFINE_int32(points, 8000, "points");
DEFINE_int32(observations, 14, "observations per point (consecutive cameras)");
DEFINE_int32(iterations, 10, "LM iterations per solve (tolerances 0)");
DEFINE_int32(reps, 3, "interleaved repetitions; the table gives medians");
DEFINE_string(layouts, "16,9+9,6+6+6",
              "comma-separated camera layouts: block sizes joined by '+', summing to >= 16");
DEFINE_string(linear_solver, "dense_schur", "Ceres' name of a Schur-type linear solver");
DEFINE_uint64(seed, 1, "random seed of the structure and the residuals");

namespace {

constexpr int kCameraColumns = 16;  // the columns the residuals depend on
constexpr double kCubic = 0.05;     // c of r = s + c·s³

class SyntheticResidual : public ceres::CostFunction {
 public:
  SyntheticResidual(const std::vector<int>& camera_blocks, std::mt19937_64* rng)
      : camera_blocks_(camera_blocks) {
    std::normal_distribution<double> normal;
    for (auto& row : J_s_x_) {
      for (double& v : row) v = normal(*rng);
    }
    for (double& v : b_) v = normal(*rng);
    for (int size : camera_blocks_) mutable_parameter_block_sizes()->push_back(size);
    mutable_parameter_block_sizes()->push_back(3);
    set_num_residuals(2);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int num_camera_blocks = static_cast<int>(camera_blocks_.size());
    std::array<double, 2> s = b_;
    for (int r = 0; r < 2; ++r) {
      int column = 0;
      for (int block = 0; block < num_camera_blocks; ++block) {
        for (int i = 0; i < camera_blocks_[block]; ++i, ++column) {
          if (column < kCameraColumns) s[r] += J_s_x_[r][column] * parameters[block][i];
        }
      }
      for (int i = 0; i < 3; ++i)
        s[r] += J_s_x_[r][kCameraColumns + i] * parameters[num_camera_blocks][i];
      residuals[r] = s[r] + kCubic * s[r] * s[r] * s[r];
    }
    if (jacobians == nullptr) return true;
    for (int r = 0; r < 2; ++r) {
      const double dr_ds = 1 + 3 * kCubic * s[r] * s[r];
      int column = 0;
      for (int block = 0; block < num_camera_blocks; ++block) {
        const int size = camera_blocks_[block];
        for (int i = 0; i < size; ++i, ++column) {
          if (jacobians[block] != nullptr) {
            jacobians[block][r * size + i] =
                column < kCameraColumns ? dr_ds * J_s_x_[r][column] : 0.0;
          }
        }
      }
      if (jacobians[num_camera_blocks] != nullptr) {
        for (int i = 0; i < 3; ++i) {
          jacobians[num_camera_blocks][r * 3 + i] = dr_ds * J_s_x_[r][kCameraColumns + i];
        }
      }
    }
    return true;
  }

 private:
  std::vector<int> camera_blocks_;
  std::array<std::array<double, kCameraColumns + 3>, 2> J_s_x_;
  std::array<double, 2> b_;
};

std::vector<int> parse_layout(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream in(text);
  int total = 0;
  for (std::string part; std::getline(in, part, '+');) {
    sizes.push_back(std::stoi(part));
    if (sizes.back() < 1) throw std::invalid_argument("layout " + text + ": a block size < 1");
    total += sizes.back();
  }
  if (total < kCameraColumns) {
    throw std::invalid_argument("layout " + text + ": fewer than 16 columns");
  }
  return sizes;
}

struct Figures {
  double linear_solver_ms_per_step, total_s, final_cost;
  std::string schur_structure;
};

Figures solve(const std::vector<int>& camera_blocks, ceres::LinearSolverType linear_solver) {
  std::mt19937_64 rng(FLAGS_seed);
  std::vector<std::vector<std::vector<double>>> cameras(FLAGS_cameras);
  for (auto& camera : cameras) {
    for (int size : camera_blocks) camera.emplace_back(size, 0.0);
  }
  std::vector<std::array<double, 3>> points(FLAGS_points, {0.0, 0.0, 0.0});
  ceres::Problem problem;
  const int first_cameras = std::max(1, FLAGS_cameras - FLAGS_observations + 1);
  for (auto& point : points) {
    const int first = static_cast<int>(rng() % first_cameras);
    for (int k = 0; k < FLAGS_observations && first + k < FLAGS_cameras; ++k) {
      std::vector<double*> blocks;
      for (auto& block : cameras[first + k]) blocks.push_back(block.data());
      blocks.push_back(point.data());
      problem.AddResidualBlock(new SyntheticResidual(camera_blocks, &rng), nullptr, blocks);
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = linear_solver;
  options.max_num_iterations = FLAGS_iterations;
  options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance = 0;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (auto& point : points) ordering->AddElementToGroup(point.data(), 0);
  for (auto& camera : cameras) {
    for (auto& block : camera) ordering->AddElementToGroup(block.data(), 1);
  }
  options.linear_solver_ordering = ordering;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const int steps = summary.num_successful_steps + summary.num_unsuccessful_steps;
  return {1e3 * summary.linear_solver_time_in_seconds / std::max(1, steps),
          summary.total_time_in_seconds, summary.final_cost, summary.schur_structure_used};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  ceres::LinearSolverType linear_solver;
  if (!ceres::StringToLinearSolverType(FLAGS_linear_solver, &linear_solver)) {
    std::fprintf(stderr, "bench_schur_blocks: unknown linear solver %s\n",
                 FLAGS_linear_solver.c_str());
    return 2;
  }
  std::vector<std::string> names;
  std::vector<std::vector<int>> layouts;
  try {
    std::stringstream in(FLAGS_layouts);
    for (std::string name; std::getline(in, name, ',');) {
      layouts.push_back(parse_layout(name));
      names.push_back(name);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_schur_blocks: %s\n", e.what());
    return 2;
  }
  std::vector<std::vector<Figures>> runs(layouts.size());
  for (int rep = 0; rep < FLAGS_reps; ++rep) {
    for (size_t l = 0; l < layouts.size(); ++l) runs[l].push_back(solve(layouts[l], linear_solver));
  }
  std::printf(
      "%d cameras, %d points, %d observations per point, %s, %d iterations, medians of %d\n\n",
      FLAGS_cameras, FLAGS_points, FLAGS_observations, FLAGS_linear_solver.c_str(),
      FLAGS_iterations, FLAGS_reps);
  std::printf(
      "| camera blocks | Schur structure | linear solver ms/step | ratio | solve s | final cost "
      "|\n");
  std::printf("|---|---|---:|---:|---:|---:|\n");
  double first_ms = 0;
  for (size_t l = 0; l < layouts.size(); ++l) {
    std::vector<double> ms, total;
    for (const Figures& f : runs[l]) {
      ms.push_back(f.linear_solver_ms_per_step);
      total.push_back(f.total_s);
    }
    const double linear_ms = median(ms);
    if (l == 0) first_ms = linear_ms;
    std::printf("| %s | %s | %.2f | %.3f | %.3f | %.8g |\n", names[l].c_str(),
                runs[l][0].schur_structure.c_str(), linear_ms, linear_ms / first_ms, median(total),
                runs[l][0].final_cost);
  }
  // Every layout is the same problem: the padded columns change nothing the residuals see.
  for (size_t l = 1; l < layouts.size(); ++l) {
    const double a = runs[0][0].final_cost, b = runs[l][0].final_cost;
    if (!(std::abs(a - b) <= 1e-9 * std::abs(a))) {
      std::fprintf(stderr, "bench_schur_blocks: layout %s ends at %.17g, layout %s at %.17g\n",
                   names[0].c_str(), a, names[l].c_str(), b);
      return 1;
    }
  }
  return 0;
}
