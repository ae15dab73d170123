// Two figures of the machine under a multi-thread benchmark. First, how long a cache line takes to
// travel between two cores and back: two threads, each pinned to one CPU, hand a flag to each other
// through one shared atomic. On a shared VM this is the figure that decides whether fine-grained
// sharing between threads is cheap: Ceres 2.1's ParallelFor gives neighbouring work items to
// different threads, and its Schur eliminator takes a mutex per cell, so a two-thread solve pays
// this latency many times per residual block. The pure-compute speed of each core does not show it
// (RESULTS.md, "Two threads and where the VM puts its two vCPUs"). Second, how fast the two CPUs
// compute at once.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <utility>
#include <vector>

namespace se3ba::bench {

// Pins the calling thread to `cpu`; false when the system refuses.
inline bool pin_this_thread(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0;
}

// The first two CPUs this process may run on, or {-1, -1} when it may run on only one.
inline std::pair<int, int> first_two_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return {-1, -1};
  std::vector<int> cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE && cpus.size() < 2; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  if (cpus.size() < 2) return {-1, -1};
  return {cpus[0], cpus[1]};
}

// Median over `batches` of the mean round trip in ns (A → B → A) of up to `round_trips`
// hand-offs, the threads pinned to cpu_a and cpu_b. A batch stops after `batch_seconds` (a busy
// CPU can hold the other thread off for a whole time slice) and counts the hand-offs it made.
// NaN when a thread cannot be pinned or no batch completed a round trip.
inline double core_to_core_round_trip_ns(int cpu_a, int cpu_b, long round_trips = 200000,
                                         int batches = 5, double batch_seconds = 1.0) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (cpu_a < 0 || cpu_b < 0 || round_trips < 1 || batches < 1) return nan;
  using Clock = std::chrono::steady_clock;
  std::vector<double> means;
  for (int b = 0; b < batches; ++b) {
    // turn: 2i for A's i-th hand-off, 2i + 1 for B's; −1 stops both threads.
    alignas(64) std::atomic<long> turn{0};
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(batch_seconds));
    // Waits until turn == value; false when it turned −1 or the batch ran out of time.
    auto wait_for = [&](long value) {
      long spins = 0;
      for (long now; (now = turn.load(std::memory_order_acquire)) != value;) {
        if (now < 0) return false;
        if ((++spins & 4095) == 0 && Clock::now() > deadline) return false;
      }
      return true;
    };
    std::atomic<bool> pinned{true};
    std::thread other([&] {
      if (!pin_this_thread(cpu_b)) {
        pinned = false;
        turn.store(-1, std::memory_order_release);
        return;
      }
      for (long i = 0; i < round_trips && wait_for(2 * i + 1); ++i) {
        turn.store(2 * i + 2, std::memory_order_release);
      }
    });
    long completed = 0;
    double seconds = 0.0;
    std::thread self([&] {
      if (!pin_this_thread(cpu_a)) {
        pinned = false;
        turn.store(-1, std::memory_order_release);
        return;
      }
      const auto start = Clock::now();
      for (long i = 0; i < round_trips && wait_for(2 * i); ++i) {
        turn.store(2 * i + 1, std::memory_order_release);
        if (!wait_for(2 * i + 2)) break;
        completed = i + 1;
      }
      seconds = std::chrono::duration<double>(Clock::now() - start).count();
      turn.store(-1, std::memory_order_release);
    });
    self.join();
    other.join();
    if (!pinned) return nan;
    if (completed > 0) means.push_back(1e9 * seconds / static_cast<double>(completed));
  }
  if (means.empty()) return nan;
  std::nth_element(means.begin(), means.begin() + means.size() / 2, means.end());
  return means[means.size() / 2];
}

// How fast each of two CPUs computes while the other computes too, as a fraction of one CPU's
// speed alone (1: two full cores; ≈ 0.5–0.7: SMT siblings of one core, or a host that gives the
// VM less than two cores). The work is a 48×48 matrix product repeated, in cache, as the Schur
// eliminator's dense block products are. NaN when a thread cannot be pinned.
inline double parallel_compute_fraction(int cpu_a, int cpu_b, int repetitions = 1000) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (cpu_a < 0 || cpu_b < 0) return nan;
  constexpr int n = 48;
  auto work = [&](int cpu, double* seconds) {
    if (!pin_this_thread(cpu)) return;
    std::vector<double> a(n * n, 1.0 / n), b(n * n, 0.5), c(n * n, 0.0);
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < repetitions; ++r) {
      for (int i = 0; i < n; ++i) {
        for (int k = 0; k < n; ++k) {
          const double aik = a[i * n + k];
          for (int j = 0; j < n; ++j) c[i * n + j] += aik * b[k * n + j];
        }
      }
      b.swap(c);
      std::fill(c.begin(), c.end(), 0.0);
    }
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    volatile double sink = b[0];
    (void)sink;
  };
  double alone = nan;
  std::thread(work, cpu_a, &alone).join();
  double together_a = nan, together_b = nan;
  std::thread ta(work, cpu_a, &together_a), tb(work, cpu_b, &together_b);
  ta.join();
  tb.join();
  if (std::isnan(alone) || std::isnan(together_a) || std::isnan(together_b)) return nan;
  return alone / std::max(together_a, together_b);
}

}  // namespace se3ba::bench
