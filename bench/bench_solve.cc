// End-to-end runner: solves one BAL scene with every parameterization and with the autodiff
// baseline, interleaving the runs (A B C … A B C …) so drift on a noisy machine hits all alike,
// at each requested thread count, and prints medians and ratios to the baseline of: time per
// iteration, Jacobian-evaluation time, linear-solver time, time and iterations to reach within
// 1e-4 and 1e-6 (relative) of the best known cost, final cost, peak RSS.
//
//   bench_solve --bench_input=../shared/data/bal/problem-49-7776-pre.txt --bench_reps=5
//
// The candidates use ba_solve's default solver options (apps/solver_flags.cc) unless solver flags
// and build flags (e.g. --camera_block=split) are given; the baseline is Ceres' bundle_adjuster:
// its 9-parameter camera block, autodiff, its problem built as its BuildProblem builds it
// (ExampleProblem below), and its options (sparse_schur, jacobi, LM).
#include <ceres/rotation.h>
#include <ceres/types.h>
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/compare.h"
#include "apps/solve_run.h"
#include "apps/solver_flags.h"
#include "core_latency.h"
#include "se3ba/io/bal_io.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/costs.h"
#include "se3ba/problems/generator.h"
#include "se3ba/problems/reduced_camera_system.h"

DEFINE_string(bench_input, "", "BAL scene; empty: generate one with --bench_generate_*");
DEFINE_int32(bench_reps, 5, "Runs per candidate (interleaved)");
DEFINE_string(bench_threads, "1,2", "Thread counts to measure");
DEFINE_string(bench_parameterizations,
              "se3_chart,se3,se3_quat,se3_decoupled,quat,quat_manifold,ypr",
              "Candidates (ba_solve defaults); the baseline angle_axis_autodiff is always run. "
              "NAME@PIVOT runs se3_chart with that --chart_pivot; a suffix "
              "/linear_solver=NAME or /preconditioner=NAME (Ceres' names) or /eta=X (the iterative "
              "solvers' forcing sequence) replaces ba_solve's, /use_postordering sets "
              "Solver::Options::use_postordering, "
              "/point_threads=N lays the points out for N threads instead of the run's");
DEFINE_bool(bench_baseline, true,
            "Run the baseline (false: candidates only, ratios nan; one candidate per process "
            "gives its own peak RSS)");
DEFINE_double(bench_best_cost, 0,
              "Best known cost; 0: found by 500-iteration solves; < 0: not needed (scaling runs: "
              "no time-to-tolerance figures)");
DEFINE_int32(bench_iterations, 0,
             "If > 0, every run (baseline too) stops after this many iterations (scaling runs)");
DEFINE_double(bench_function_tolerance, -1,
              "If >= 0, every run (baseline too) uses this Solver::Options::function_tolerance; "
              "0 runs each solve to the iteration limit (with --bench_iterations=100: the 1e-6 "
              "figures, which no solve reaches before Ceres' default tolerance stops it)");
DEFINE_string(bench_generate_layout, "ring", "Generated scene layout (no --bench_input)");
DEFINE_int32(bench_generate_cameras, 50, "Generated scene cameras");
DEFINE_int32(bench_generate_points, 5000, "Generated scene points");
DEFINE_double(bench_generate_max_depth, 0,
              "Generated scene: farthest visible depth, world units (0: 3 x the scene scale of "
              "10); shorter makes shorter tracks");
DEFINE_double(bench_generate_k1, 0, "Generated scene radial distortion k1");
DEFINE_bool(bench_normalize, false,
            "Before every run, move the world frame as Ceres' bundle_adjuster does (BALProblem::"
            "Normalize): origin at the per-axis median point, scale so the median L1 distance of "
            "the points to it is 100. Reprojection costs are unchanged");

namespace se3ba {
namespace {

struct RunFigures {
  double seconds_per_iteration, jacobian_s, linear_solver_s, total_s, final_cost;
  double time_1e4 = NAN, time_1e6 = NAN;
  int iterations_1e4 = -1, iterations_1e6 = -1, iterations = 0;
  int jacobian_evaluations = 0;  // successful steps + 1, not iterations + 1
};

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The element at n/2 of the sorted values, as BALProblem::Normalize takes it (median() above
// averages the middle two and drops non-finite values: a different centre for even n).
double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// A similarity change of the world frame, X' = s·(X − c): camera centres C' = s·(C − c), rotations
// unchanged, t' = −R·C'. Projections, hence every residual and the cost, are unchanged.
void normalize_world_frame(BalScene* scene) {
  if (scene->points.empty()) return;
  Vec3 c;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> x;
    for (const Vec3& p : scene->points) x.push_back(p[axis]);
    c[axis] = median_of(x);
  }
  std::vector<double> l1;
  for (const Vec3& p : scene->points) l1.push_back((p - c).lpNorm<1>());
  const double s = 100.0 / median_of(l1);
  for (Vec3& p : scene->points) p = s * (p - c);
  for (BalCamera& camera : scene->cameras) {
    Mat3 R;
    ceres::AngleAxisToRotationMatrix(camera.angle_axis.data(), R.data());
    const Vec3 centre = -R.transpose() * camera.t;
    camera.t = -R * (s * (centre - c));
  }
}

ceres::Solver::Options baseline_options(int threads) {
  ceres::Solver::Options o;  // Ceres' examples/bundle_adjuster.cc choices
  o.linear_solver_type = ceres::SPARSE_SCHUR;
  o.preconditioner_type = ceres::JACOBI;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.max_num_iterations = FLAGS_bench_iterations > 0 ? FLAGS_bench_iterations : 50;
  if (FLAGS_bench_function_tolerance >= 0) o.function_tolerance = FLAGS_bench_function_tolerance;
  o.num_threads = threads;
  return o;
}

// The baseline's problem, built as Ceres' examples/bundle_adjuster.cc builds it (BALProblem and
// BuildProblem): one parameter array [cameras (9 each) | points (3 each)], one residual block per
// observation in file order, each parameter block added by its first residual block (so Ceres'
// blocks and the costs lie interleaved in memory, as in the example), and the example's default
// user ordering (points, then cameras). The cost is BalAngleAxisError, the example's
// SnavelyReprojectionError as an AutoDiffCostFunction<…, 2, 9, 3>.
class ExampleProblem {
 public:
  explicit ExampleProblem(const BalScene& scene)
      : num_cameras_(scene.num_cameras()),
        num_points_(scene.num_points()),
        parameters_(9 * scene.num_cameras() + 3 * scene.num_points()) {
    for (int i = 0; i < scene.num_cameras(); ++i) {
      const BalCamera& c = scene.cameras[i];
      double* camera = camera_block(i);
      for (int k = 0; k < 3; ++k) camera[k] = c.angle_axis[k], camera[3 + k] = c.t[k];
      camera[6] = c.f, camera[7] = c.k1, camera[8] = c.k2;
    }
    for (int j = 0; j < scene.num_points(); ++j) {
      for (int k = 0; k < 3; ++k) point_block(j)[k] = scene.points[j][k];
    }
    for (const BalObservation& o : scene.observations) {
      problem_.AddResidualBlock(
          BalAngleAxisError<Convention::kWorldToCamera, CameraBlock::kJoint>::create(o.uv)
              .release(),
          nullptr, camera_block(o.camera), point_block(o.point));
    }
  }

  SolveResult solve(ceres::Solver::Options options) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (int j = 0; j < num_points_; ++j) {
      if (problem_.HasParameterBlock(point_block(j)))
        ordering->AddElementToGroup(point_block(j), 0);
    }
    for (int i = 0; i < num_cameras_; ++i) {
      if (problem_.HasParameterBlock(camera_block(i)))
        ordering->AddElementToGroup(camera_block(i), 1);
    }
    options.linear_solver_ordering = ordering;
    TraceCallback trace;
    options.callbacks.push_back(&trace);
    SolveResult result;
    ceres::Solve(options, &problem_, &result.summary);
    result.trace = trace.rows();
    return result;
  }

 private:
  double* camera_block(int i) { return &parameters_[9 * i]; }
  double* point_block(int j) { return &parameters_[9 * num_cameras_ + 3 * j]; }

  int num_cameras_, num_points_;
  std::vector<double> parameters_;
  ceres::Problem problem_;
};

RunFigures figures_of(const SolveResult& r, double best_cost) {
  RunFigures f;
  const auto& s = r.summary;
  f.iterations = static_cast<int>(s.iterations.size()) - 1;
  f.total_s = s.total_time_in_seconds;
  f.seconds_per_iteration = s.minimizer_time_in_seconds / std::max(1, f.iterations);
  f.jacobian_s = s.jacobian_evaluation_time_in_seconds;
  f.jacobian_evaluations = s.num_jacobian_evaluations;
  f.linear_solver_s = s.linear_solver_time_in_seconds;
  f.final_cost = s.final_cost;
  // A rejected step's row holds its candidate's cost: reach is judged on the current iterate's.
  const Reach reach_1e4 = first_reach(r.trace, best_cost, 1e-4);
  const Reach reach_1e6 = first_reach(r.trace, best_cost, 1e-6);
  if (reach_1e4.reached) {
    f.iterations_1e4 = reach_1e4.iteration;
    f.time_1e4 = reach_1e4.time_s;
  }
  if (reach_1e6.reached) {
    f.iterations_1e6 = reach_1e6.iteration;
    f.time_1e6 = reach_1e6.time_s;
  }
  return f;
}

ceres::Solver::Options quiet(ceres::Solver::Options options) {
  options.minimizer_progress_to_stdout = false;
  options.logging_type = ceres::SILENT;
  return options;
}

// A candidate: PARAMETERIZATION[@PIVOT][/linear_solver=NAME][/preconditioner=NAME]
// [/sparse_linear_algebra_library=NAME][/eta=X][/use_postordering][/point_threads=N], ba_solve's
// defaults with the chart pivot, Ceres' linear solver, its preconditioner, its sparse library,
// its forcing sequence, its postordering or the thread count the points are laid out for
// (BuildOptions::num_threads; default: the run's) replaced.
struct Candidate {
  BuildOptions build;
  // Ceres' names, any case; empty: ba_solve's
  std::string linear_solver, preconditioner, sparse_library;
  double eta = 0;                 // 0: ba_solve's Solver::Options::eta
  bool use_postordering = false;  // Solver::Options::use_postordering
  int point_threads = 0;          // 0: the run's thread count
};

Candidate parse_candidate(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, '/');) parts.push_back(part);
  const std::string& head = parts.at(0);
  const size_t at = head.find('@');
  Candidate c;
  c.build = build_options_from_flags(parse_parameterization(head.substr(0, at)));
  if (at != std::string::npos) c.build.chart_pivot = parse_chart_pivot(head.substr(at + 1));
  for (size_t k = 1; k < parts.size(); ++k) {
    const size_t eq = parts[k].find('=');
    const std::string key = parts[k].substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : parts[k].substr(eq + 1);
    if (key == "linear_solver") {
      c.linear_solver = value;
    } else if (key == "preconditioner") {
      c.preconditioner = value;
    } else if (key == "sparse_linear_algebra_library") {
      c.sparse_library = value;
    } else if (key == "eta") {
      c.eta = std::stod(value);
      if (!(c.eta > 0 && c.eta <= 1)) {  // ba_solve's --eta range
        throw std::invalid_argument("candidate " + text + ": eta outside (0, 1]");
      }
    } else if (key == "use_postordering") {
      c.use_postordering = true;
    } else if (key == "point_threads") {
      c.point_threads = std::stoi(value);
      if (c.point_threads < 1) {
        throw std::invalid_argument("candidate " + text + ": point_threads < 1");
      }
    } else {
      throw std::invalid_argument("candidate " + text + ": unknown setting '" + key + "'");
    }
  }
  return c;
}

ceres::Solver::Options candidate_solver_options(const Candidate& c,
                                                ceres::Solver::Options options) {
  // Ceres' StringTo* functions take any case.
  if (!c.linear_solver.empty() &&
      !ceres::StringToLinearSolverType(c.linear_solver, &options.linear_solver_type)) {
    throw std::invalid_argument("unknown linear solver " + c.linear_solver);
  }
  if (!c.preconditioner.empty() &&
      !ceres::StringToPreconditionerType(c.preconditioner, &options.preconditioner_type)) {
    throw std::invalid_argument("unknown preconditioner " + c.preconditioner);
  }
  if (!c.sparse_library.empty() &&
      !ceres::StringToSparseLinearAlgebraLibraryType(c.sparse_library,
                                                     &options.sparse_linear_algebra_library_type)) {
    throw std::invalid_argument("unknown sparse linear algebra library " + c.sparse_library);
  }
  if (c.eta > 0) options.eta = c.eta;
  if (c.use_postordering) options.use_postordering = true;
  return options;
}

// A candidate's run: a BaProblem built as ba_solve builds it, solved as ba_solve solves it.
RunFigures run_once(const BalScene& scene, const BuildOptions& build,
                    const ceres::Solver::Options& options, double best_cost) {
  BaProblem problem(scene, build);
  return figures_of(solve_problem(&problem, quiet(options)), best_cost);
}

RunFigures run_baseline(const BalScene& scene, const ceres::Solver::Options& options,
                        double best_cost) {
  ExampleProblem problem(scene);
  return figures_of(problem.solve(quiet(options)), best_cost);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

int run() {
  BalScene scene;
  std::string scene_name = FLAGS_bench_input;
  if (!FLAGS_bench_input.empty()) {
    scene = read_bal(FLAGS_bench_input);
  } else {
    GeneratorOptions g;
    g.layout = FLAGS_bench_generate_layout;
    g.num_cameras = FLAGS_bench_generate_cameras;
    g.num_points = FLAGS_bench_generate_points;
    g.max_depth = FLAGS_bench_generate_max_depth;
    g.k1 = FLAGS_bench_generate_k1;
    scene = generate_scene(g);
    PerturbOptions perturb;
    perturb.rotation_sigma = 1.0;
    perturb.translation_sigma = 0.1;
    perturb.point_sigma = 0.1;
    perturb_scene(&scene, perturb);
    scene_name = "generated " + g.layout + " " + std::to_string(g.num_cameras) + "x" +
                 std::to_string(g.num_points);
  }
  if (FLAGS_bench_normalize) {
    normalize_world_frame(&scene);
    scene_name += " (world frame normalized as Ceres' bundle_adjuster does)";
  }
  std::printf("scene: %s (%d cameras, %d points, %d observations)\n", scene_name.c_str(),
              scene.num_cameras(), scene.num_points(), scene.num_observations());
  {
    const auto t0 = std::chrono::steady_clock::now();
    const ReducedCameraSystemShape rcs =
        reduced_camera_system_shape(scene.num_cameras(), scene.observations);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "reduced camera system: S %lld blocks, L %lld blocks, %.4g block flops (%.3g per point; "
        "sparse_schur library %s), %.1f ms\n",
        static_cast<long long>(rcs.s_blocks), static_cast<long long>(rcs.l_blocks),
        rcs.l_block_flops, rcs.l_block_flops / std::max(1, rcs.num_points),
        ceres::SparseLinearAlgebraLibraryTypeToString(choose_sparse_library_for_schur(rcs)), ms);
  }

  // ba_solve's solver options for this scene (auto needs its shape), once.
  const ceres::Solver::Options scene_options =
      solver_options_from_flags(scene.num_cameras(), &scene.observations);
  double best_cost = FLAGS_bench_best_cost;
  if (best_cost == 0) {
    ceres::Solver::Options o = scene_options;
    o.max_num_iterations = 500;
    o.function_tolerance = 1e-12;
    o.parameter_tolerance = 1e-14;
    o.gradient_tolerance = 1e-14;
    best_cost = run_once(scene, build_options_from_flags(Parameterization::kSE3), o, 0).final_cost;
    const double baseline_best = run_baseline(
                                     scene,
                                     [&] {
                                       auto b = baseline_options(1);
                                       b.max_num_iterations = 500;
                                       b.function_tolerance = 1e-12;
                                       b.parameter_tolerance = 1e-14;
                                       b.gradient_tolerance = 1e-14;
                                       return b;
                                     }(),
                                     0)
                                     .final_cost;
    best_cost = std::min(best_cost, baseline_best);
  }
  std::printf("best known cost: %.7e\n", best_cost);

  std::vector<std::string> candidates = split(FLAGS_bench_parameterizations);
  std::map<std::string, Candidate> parsed;  // once, before any solve: a typo fails at once
  for (const std::string& c : candidates) parsed.emplace(c, parse_candidate(c));
  const std::string kBaseline = "angle_axis_autodiff (Ceres example options)";
  for (const std::string& threads_str : split(FLAGS_bench_threads)) {
    const int threads = std::stoi(threads_str);
    // Beside a multi-thread section, the core-to-core round trip and the parallel compute
    // fraction before and after it (core_latency.h): on a shared VM they decide what the extra
    // threads are worth.
    const auto [cpu_a, cpu_b] = bench::first_two_cpus();
    const double round_trip_before =
        threads > 1 ? bench::core_to_core_round_trip_ns(cpu_a, cpu_b) : 0.0;
    const double compute_before =
        threads > 1 ? bench::parallel_compute_fraction(cpu_a, cpu_b) : 0.0;
    std::map<std::string, std::vector<RunFigures>> runs;
    for (int rep = 0; rep < FLAGS_bench_reps; ++rep) {
      if (FLAGS_bench_baseline) {
        runs[kBaseline].push_back(run_baseline(scene, baseline_options(threads), best_cost));
      }
      for (const std::string& c : candidates) {
        ceres::Solver::Options o = scene_options;
        o.num_threads = threads;
        if (FLAGS_bench_iterations > 0) o.max_num_iterations = FLAGS_bench_iterations;
        if (FLAGS_bench_function_tolerance >= 0) {
          o.function_tolerance = FLAGS_bench_function_tolerance;
        }
        const Candidate& candidate = parsed.at(c);
        BuildOptions build = candidate.build;
        build.num_threads = candidate.point_threads > 0 ? candidate.point_threads : threads;
        runs[c].push_back(
            run_once(scene, build, candidate_solver_options(candidate, o), best_cost));
      }
    }
    auto med = [&](const std::string& name, auto field) {
      std::vector<double> v;
      for (const RunFigures& f : runs[name]) v.push_back(field(f));
      return median(v);
    };
    const auto per_iter = [](const RunFigures& f) { return f.seconds_per_iteration; };
    const auto jac_per_iter = [](const RunFigures& f) {
      return f.jacobian_s / std::max(1, f.jacobian_evaluations);
    };
    const auto ls_per_iter = [](const RunFigures& f) {
      return f.linear_solver_s / std::max(1, f.iterations);
    };
    const auto t4 = [](const RunFigures& f) { return f.time_1e4; };
    const auto t6 = [](const RunFigures& f) { return f.time_1e6; };
    const auto i4 = [](const RunFigures& f) { return double(f.iterations_1e4); };
    const auto i6 = [](const RunFigures& f) { return double(f.iterations_1e6); };
    const auto fc = [](const RunFigures& f) { return f.final_cost; };
    std::printf(
        "\n### %d thread(s), medians of %d interleaved runs (ratio = candidate / baseline)\n\n",
        threads, FLAGS_bench_reps);
    if (threads > 1) {
      std::printf(
          "core-to-core round trip: %.1f ns before, %.1f ns after; parallel compute %.2f before, "
          "%.2f after (nan: one CPU)\n\n",
          round_trip_before, bench::core_to_core_round_trip_ns(cpu_a, cpu_b), compute_before,
          bench::parallel_compute_fraction(cpu_a, cpu_b));
    }
    std::printf(
        "| run | ms/iter | ratio | Jacobian ms/eval | ratio | linear solver ms/iter | "
        "ratio | s to 1e-4 | ratio | iters to 1e-4 | s to 1e-6 | ratio | iters to 1e-6 "
        "| final cost |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<std::string> rows = {kBaseline};
    rows.insert(rows.end(), candidates.begin(), candidates.end());
    for (const std::string& name : rows) {
      auto ratio = [&](auto field) { return med(name, field) / med(kBaseline, field); };
      std::printf(
          "| %s | %.2f | %.3f | %.2f | %.3f | %.2f | %.3f | %.3f | %.3f | %.0f | %.3f | "
          "%.3f | %.0f | %.7e |\n",
          name.c_str(), 1e3 * med(name, per_iter), ratio(per_iter), 1e3 * med(name, jac_per_iter),
          ratio(jac_per_iter), 1e3 * med(name, ls_per_iter), ratio(ls_per_iter), med(name, t4),
          ratio(t4), med(name, i4), med(name, t6), ratio(t6), med(name, i6), med(name, fc));
    }
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("\npeak RSS of this runner: %.1f MiB\n", usage.ru_maxrss / 1024.0);
  return 0;
}

}  // namespace
}  // namespace se3ba

int main(int argc, char** argv) {
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return se3ba::run();
}
