// Shared by the benchmarks: the benchmark scene (the real Ladybug problem when ../shared is
// beside the checkout, else a generated scene of the same size) and a counting allocator that
// shows hot paths allocate nothing.
#pragma once

#include <atomic>
#include <cstdio>
#include <fstream>
#include <string>

#include "se3ba/io/bal_io.h"
#include "se3ba/problems/generator.h"

namespace se3ba::bench {

// Allocations made by this process while counting is on (see bench_alloc.cc).
extern std::atomic<long> g_allocations;
extern std::atomic<bool> g_count_allocations;

struct AllocationCounter {
  AllocationCounter() {
    g_allocations = 0;
    g_count_allocations = true;
  }
  ~AllocationCounter() { g_count_allocations = false; }
  long count() const { return g_allocations.load(); }
};

// The Ladybug scene (49 cameras, 7776 points, 31843 observations) or a generated stand-in.
inline const BalScene& ladybug_scene(std::string* name = nullptr) {
  static std::string scene_name;
  static const BalScene scene = [] {
    const std::string path = std::string(SE3BA_SHARED_BAL_DIR) + "/problem-49-7776-pre.txt";
    if (std::ifstream(path).good()) {
      scene_name = "ladybug problem-49-7776-pre";
      return read_bal(path);
    }
    GeneratorOptions g;
    g.layout = "trajectory";
    g.num_cameras = 49;
    g.num_points = 7776;
    g.seed = 49;
    scene_name = "generated trajectory 49x7776 (../shared absent)";
    return generate_scene(g);
  }();
  if (name) *name = scene_name;
  return scene;
}

}  // namespace se3ba::bench
