// Manifold Plus, PlusJacobian and RightMultiplyByPlusJacobian of se3ba's SE(3) manifolds against
// Ceres' ProductManifold<EuclideanManifold<3>, QuaternionManifold> (the usual way Ceres users
// parameterize a pose), ns per call; fails a benchmark that allocates. "camera_matrix" and
// "camera_quat" are the joint camera blocks of BaProblem (make_camera_manifold: Ceres'
// ProductManifold of the SE(3) manifold and EuclideanManifold<3>): their Plus must not allocate;
// Ceres' ProductManifold::PlusJacobian does (a FixedArray scratch buffer larger than its inline
// 32 doubles, and the default RightMultiplyByPlusJacobian), which is reported as "allocs", once
// per camera per Jacobian evaluation in a solve.
#include <benchmark/benchmark.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_common.h"
#include "se3ba/ceres/manifolds.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/problems/builder.h"

namespace se3ba::bench {
namespace {

constexpr int kPoses = 256;

struct Case {
  std::unique_ptr<ceres::Manifold> manifold;
  std::vector<double> x;                         // kPoses ambient points
  std::vector<double> delta;                     // kPoses tangent increments
  bool allocation_allowed_in_jacobians = false;  // Ceres' ProductManifold (see the top)
};

std::vector<PoseMat> random_poses() {
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<PoseMat> poses;
  for (int i = 0; i < kPoses; ++i) {
    Vec6 v;
    for (int k = 0; k < 6; ++k) v[k] = n(rng);
    poses.push_back(se3_exp(v));
  }
  return poses;
}

Case make_case(const std::string& which) {
  Case c;
  const auto poses = random_poses();
  const bool camera = which.rfind("camera_", 0) == 0;
  if (which == "ceres_product_quat") {
    c.manifold = std::make_unique<
        ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::QuaternionManifold>>();
  } else if (camera) {
    c.manifold = make_camera_manifold(
        which == "camera_matrix" ? Parameterization::kSE3 : Parameterization::kSE3Quat,
        UpdateSide::kLeft, CameraModel::kBal, false);
    c.allocation_allowed_in_jacobians = true;
  } else {
    c.manifold = make_se3_manifold(which, UpdateSide::kLeft);
  }
  const int n = c.manifold->AmbientSize() - (camera ? 3 : 0);
  const double intrinsics[3] = {500.0, -0.1, 0.01};
  for (const auto& T : poses) {
    if (n == 12) {
      const Vec12 v = vec(T);
      c.x.insert(c.x.end(), v.data(), v.data() + 12);
    } else {
      const PoseQuat p = to_quat(T);  // [x y z qr qx qy qz]
      if (which == "eigen_quat") {
        const double e[7] = {p[0], p[1], p[2], p[4], p[5], p[6], p[3]};
        c.x.insert(c.x.end(), e, e + 7);
      } else {
        c.x.insert(c.x.end(), p.data(), p.data() + 7);
      }
    }
    if (camera) c.x.insert(c.x.end(), intrinsics, intrinsics + 3);
  }
  std::mt19937 rng(7);
  std::normal_distribution<double> d(0.0, 1e-2);
  for (int i = 0; i < kPoses * c.manifold->TangentSize(); ++i) c.delta.push_back(d(rng));
  return c;
}

// Times call(i) over every pose and sets ns_per_call and allocs_per_call; allocating where it is
// not allowed marks the benchmark as an error with `message` (a literal: the library keeps the
// pointer).
template <typename Call>
void time_per_pose(benchmark::State& state, bool allocation_allowed, const char* message,
                   Call call) {
  long allocations = 0;
  for (auto _ : state) {
    AllocationCounter counter;
    for (int i = 0; i < kPoses; ++i) call(i);
    allocations += counter.count();
  }
  const double calls = static_cast<double>(state.iterations() * kPoses);
  state.counters["ns_per_call"] =
      benchmark::Counter(calls, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["allocs_per_call"] = static_cast<double>(allocations) / calls;
  if (allocations != 0 && !allocation_allowed) state.SkipWithError(message);
}

void BM_Plus(benchmark::State& state, std::string which) {
  const Case c = make_case(which);
  const int n = c.manifold->AmbientSize(), m = c.manifold->TangentSize();
  std::vector<double> out(n);
  time_per_pose(state, false, "Plus allocated memory", [&](int i) {
    c.manifold->Plus(&c.x[i * n], &c.delta[i * m], out.data());
    benchmark::DoNotOptimize(out.data());
  });
}

void BM_PlusJacobian(benchmark::State& state, std::string which) {
  const Case c = make_case(which);
  const int n = c.manifold->AmbientSize();
  std::vector<double> J(n * c.manifold->TangentSize());
  time_per_pose(state, c.allocation_allowed_in_jacobians, "PlusJacobian allocated memory",
                [&](int i) {
                  c.manifold->PlusJacobian(&c.x[i * n], J.data());
                  benchmark::DoNotOptimize(J.data());
                });
}

// Two residual rows (one reprojection residual block), as Ceres' evaluator calls it.
void BM_RightMultiplyByPlusJacobian(benchmark::State& state, std::string which) {
  const Case c = make_case(which);
  const int n = c.manifold->AmbientSize();
  std::vector<double> ambient(2 * n), tangent(2 * c.manifold->TangentSize());
  std::mt19937 rng(3);
  std::normal_distribution<double> d(0.0, 1.0);
  for (double& a : ambient) a = d(rng);
  time_per_pose(state, c.allocation_allowed_in_jacobians,
                "RightMultiplyByPlusJacobian allocated memory", [&](int i) {
                  c.manifold->RightMultiplyByPlusJacobian(&c.x[i * n], 2, ambient.data(),
                                                          tangent.data());
                  benchmark::DoNotOptimize(tangent.data());
                });
}

}  // namespace
}  // namespace se3ba::bench

int main(int argc, char** argv) {
  for (const char* which : {"matrix", "quat", "eigen_quat", "decoupled", "ceres_product_quat",
                            "camera_matrix", "camera_quat"}) {
    benchmark::RegisterBenchmark((std::string("BM_Plus/") + which).c_str(), se3ba::bench::BM_Plus,
                                 std::string(which));
    benchmark::RegisterBenchmark((std::string("BM_PlusJacobian/") + which).c_str(),
                                 se3ba::bench::BM_PlusJacobian, std::string(which));
    benchmark::RegisterBenchmark((std::string("BM_RightMultiplyByPlusJacobian/") + which).c_str(),
                                 se3ba::bench::BM_RightMultiplyByPlusJacobian, std::string(which));
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
