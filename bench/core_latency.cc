// core_latency: prints the core-to-core round trip of a cache line between the first two CPUs
// this process may run on, and how fast they compute together (core_latency.h), for the
// benchmark scripts to record beside every multi-thread figure.
//   core_latency  →  core-to-core round trip (CPUs 0 and 1): 98.4 ns; parallel compute 0.99
#include "core_latency.h"

#include <cmath>
#include <cstdio>

int main() {
  const auto [cpu_a, cpu_b] = se3ba::bench::first_two_cpus();
  if (cpu_a < 0) {
    std::printf("core-to-core round trip: n/a (this process may run on one CPU only)\n");
    return 0;
  }
  const double ns = se3ba::bench::core_to_core_round_trip_ns(cpu_a, cpu_b);
  if (std::isnan(ns)) {
    std::printf(
        "core-to-core round trip: n/a (the threads could not be pinned to CPUs %d and %d)\n", cpu_a,
        cpu_b);
    return 0;
  }
  std::printf("core-to-core round trip (CPUs %d and %d): %.1f ns; parallel compute %.2f\n", cpu_a,
              cpu_b, ns, se3ba::bench::parallel_compute_fraction(cpu_a, cpu_b));
  return 0;
}
