// Core functions, ns per call: exp/log, conversions and compositions with their Jacobians.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "se3ba/core/compose.h"
#include "se3ba/core/conversions.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/manifold_jacobians.h"
#include "se3ba/core/matrix_ops.h"

namespace se3ba {
namespace {

constexpr int kN = 256;

std::vector<Vec6> tangents() {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Vec6> v(kN);
  for (auto& x : v)
    for (int k = 0; k < 6; ++k) x[k] = n(rng);
  return v;
}

template <typename F>
void run(benchmark::State& state, F&& f) {
  for (auto _ : state) {
    for (int i = 0; i < kN; ++i) f(i);
  }
  state.counters["ns_per_call"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kN),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_se3_exp(benchmark::State& state) {
  const auto v = tangents();
  run(state, [&](int i) { benchmark::DoNotOptimize(se3_exp(v[i])); });
}
void BM_se3_log(benchmark::State& state) {
  std::vector<PoseMat> T;
  for (const auto& x : tangents()) T.push_back(se3_exp(x));
  run(state, [&](int i) { benchmark::DoNotOptimize(se3_log(T[i])); });
}
void BM_to_quat_from_ypr_with_jacobian(benchmark::State& state) {
  const auto v = tangents();
  Mat<7, 6> J_q_ypr;
  run(state, [&](int i) {
    benchmark::DoNotOptimize(to_quat(PoseYPR(v[i]), &J_q_ypr));
    benchmark::DoNotOptimize(J_q_ypr);
  });
}
void BM_to_ypr_from_quat_with_jacobian(benchmark::State& state) {
  std::vector<PoseQuat> q;
  for (const auto& x : tangents()) q.push_back(to_quat(PoseYPR(x)));
  Mat<6, 7> J_ypr_q;
  run(state, [&](int i) {
    benchmark::DoNotOptimize(to_ypr(q[i], &J_ypr_q));
    benchmark::DoNotOptimize(J_ypr_q);
  });
}
void BM_compose_quat_with_jacobians(benchmark::State& state) {
  std::vector<PoseQuat> q;
  for (const auto& x : tangents()) q.push_back(to_quat(PoseYPR(x)));
  Mat7 J_p_p1, J_p_p2;
  run(state, [&](int i) {
    benchmark::DoNotOptimize(compose(q[i], q[(i + 1) % kN], &J_p_p1, &J_p_p2));
    benchmark::DoNotOptimize(J_p_p1);
  });
}
void BM_compose_point_quat_with_jacobians(benchmark::State& state) {
  std::vector<PoseQuat> q;
  for (const auto& x : tangents()) q.push_back(to_quat(PoseYPR(x)));
  Mat<3, 7> J_out_p;
  Mat3 J_out_a;
  const Vec3 a(0.3, -0.2, 4.0);
  run(state, [&](int i) {
    benchmark::DoNotOptimize(compose_point(q[i], a, &J_out_p, &J_out_a));
    benchmark::DoNotOptimize(J_out_p);
  });
}
void BM_d_exp_D_p_d_eps(benchmark::State& state) {
  std::vector<PoseMat> T;
  for (const auto& x : tangents()) T.push_back(se3_exp(x));
  const Vec3 p(0.3, -0.2, 4.0);
  run(state, [&](int i) { benchmark::DoNotOptimize(d_exp_D_p_d_eps(T[i], p)); });
}
void BM_d_p_minus_exp_D_d_eps(benchmark::State& state) {
  std::vector<PoseMat> T;
  for (const auto& x : tangents()) T.push_back(se3_exp(x));
  const Vec3 p(0.3, -0.2, 4.0);
  run(state, [&](int i) { benchmark::DoNotOptimize(d_p_minus_exp_D_d_eps(p, T[i])); });
}

BENCHMARK(BM_se3_exp);
BENCHMARK(BM_se3_log);
BENCHMARK(BM_to_quat_from_ypr_with_jacobian);
BENCHMARK(BM_to_ypr_from_quat_with_jacobian);
BENCHMARK(BM_compose_quat_with_jacobians);
BENCHMARK(BM_compose_point_quat_with_jacobians);
BENCHMARK(BM_d_exp_D_p_d_eps);
BENCHMARK(BM_d_p_minus_exp_D_d_eps);

}  // namespace
}  // namespace se3ba

BENCHMARK_MAIN();
