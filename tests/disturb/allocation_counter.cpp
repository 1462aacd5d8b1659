#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

namespace pma::test {
std::size_t allocation_count() { return g_allocations.load(); }
}  // namespace pma::test

// Forwarding to malloc/free is harmless for every other test of the executable; the array and aligned forms
// keep their defaults, which call these (array) or are left untouched on both sides (aligned).
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
