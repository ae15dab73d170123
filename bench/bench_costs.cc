// Per-residual-block cost of Evaluate for every parameterization, convention and camera-block
// layout, against the autodiff baseline (angle_axis_autodiff in Ceres' bundle_adjuster layout,
// one 9-parameter camera block), over the Ladybug observations. Prints ns per block
// and the ratio to the baseline measured in the same run; fails a benchmark that allocates.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include "bench_common.h"
#include "se3ba/problems/builder.h"
#include "se3ba/problems/costs.h"

namespace se3ba::bench {
namespace {

struct CostSet {
  std::unique_ptr<BaProblem> problem;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::array<const double*, 3>> blocks;
};

const CostSet& cost_set(Parameterization p, Convention c, CameraBlock b) {
  static std::map<std::tuple<int, int, int>, CostSet> cache;
  auto& set = cache[{static_cast<int>(p), static_cast<int>(c), static_cast<int>(b)}];
  if (!set.problem) {
    const BalScene& scene = ladybug_scene();
    BuildOptions options;
    options.parameterization = p;
    options.convention = c;
    options.camera_block = b;
    set.problem = std::make_unique<BaProblem>(scene, options);
    const ChartCache* chart = set.problem->chart_cache();
    for (const auto& obs : scene.observations) {
      // se3_chart as in a solve: around the problem's anchors, reading its current chart points.
      set.costs.push_back(chart != nullptr
                              ? make_chart_reprojection_cost(c, CameraModel::kBal, obs.uv, b,
                                                             &chart->anchor(obs.camera),
                                                             &chart->point(obs.camera))
                              : make_reprojection_cost(p, c, CameraModel::kBal, obs.uv, b));
      const double* point = set.problem->point_block(obs.point);
      if (b == CameraBlock::kJoint) {
        set.blocks.push_back({set.problem->pose_block(obs.camera), point, nullptr});
      } else {
        set.blocks.push_back({set.problem->pose_block(obs.camera),
                              set.problem->intrinsics_block(obs.camera), point});
      }
    }
  }
  return set;
}

void BM_Evaluate(benchmark::State& state, Parameterization p, Convention c, CameraBlock b,
                 bool jacobians) {
  const CostSet& set = cost_set(p, c, b);
  double residuals[2];
  alignas(64) double J_pose[2 * 16], J_intrinsics[2 * 4], J_point[2 * 3];
  double* J_split[3] = {J_pose, J_intrinsics, J_point};
  double* J_joint[2] = {J_pose, J_point};
  double** J = b == CameraBlock::kJoint ? J_joint : J_split;
  const size_t n = set.costs.size();
  long allocations = 0;
  for (auto _ : state) {
    AllocationCounter counter;
    for (size_t i = 0; i < n; ++i) {
      set.costs[i]->Evaluate(set.blocks[i].data(), residuals, jacobians ? J : nullptr);
      benchmark::DoNotOptimize(residuals);
      benchmark::DoNotOptimize(J_pose);
    }
    allocations += counter.count();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
  state.counters["ns_per_block"] =
      benchmark::Counter(static_cast<double>(state.iterations() * n),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["allocs"] = static_cast<double>(allocations);
  if (allocations != 0) state.SkipWithError("Evaluate allocated memory");
}

// Console reporter that adds, per (convention, jacobians) group, the ratio to the autodiff run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      auto it = r.counters.find("ns_per_block");
      if (it != r.counters.end()) ns_[r.benchmark_name()] = it->second.value * 1e9;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-58s %10s %8s\n", "benchmark", "ns/block", "ratio");
    for (const auto& [name, ns] : ns_) {
      // name: BM_Evaluate/<param>/<conv>/<layout>/<jac>; the baseline is Ceres' example:
      // angle_axis_autodiff with the joint 9-parameter camera block.
      const auto first = name.find('/');
      const auto second = name.find('/', first + 1);
      const auto third = name.find('/', second + 1);
      const auto fourth = name.find('/', third + 1);
      const std::string baseline = name.substr(0, first) + "/angle_axis_autodiff" +
                                   name.substr(second, third - second) + "/joint" +
                                   name.substr(fourth);
      auto b = ns_.find(baseline);
      std::printf("%-58s %10.1f %8.3f\n", name.c_str(), ns, b == ns_.end() ? 0.0 : ns / b->second);
    }
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace
}  // namespace se3ba::bench

int main(int argc, char** argv) {
  using namespace se3ba;
  std::string scene_name;
  bench::ladybug_scene(&scene_name);
  std::printf("scene: %s\n", scene_name.c_str());
  for (Parameterization p : kAllParameterizations) {
    for (Convention c : kAllConventions) {
      for (CameraBlock b : {CameraBlock::kJoint, CameraBlock::kSplit}) {
        for (bool jac : {true, false}) {
          const std::string name = "BM_Evaluate/" + to_string(p) + "/" + to_string(c) + "/" +
                                   to_string(b) + "/" + (jac ? "jacobians" : "residuals");
          benchmark::RegisterBenchmark(name.c_str(), bench::BM_Evaluate, p, c, b, jac)
              ->Unit(benchmark::kMillisecond);
        }
      }
    }
  }
  benchmark::Initialize(&argc, argv);
  bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
