// A counting global operator new for the benchmarks: counts while g_count_allocations is set.
#include <cstdlib>
#include <new>

#include "bench_common.h"

namespace se3ba::bench {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_count_allocations{false};
}  // namespace se3ba::bench

void* operator new(std::size_t size) {
  if (se3ba::bench::g_count_allocations.load(std::memory_order_relaxed)) {
    se3ba::bench::g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
