// Counting replacements of the global operator new and delete, for the allocation test
// (tests/sim/test_allocation.cpp) and the controller benchmark (bench_controller.cpp). Include it
// in exactly one source file of a program: it defines the replacements. Under AddressSanitizer,
// which supplies its own allocator, nothing is replaced and kCountAllocations is false.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define VEHICLES_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VEHICLES_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef VEHICLES_COUNT_ALLOCATIONS
#define VEHICLES_COUNT_ALLOCATIONS 1
#endif

namespace vehicles::bench {

inline constexpr bool kCountAllocations = VEHICLES_COUNT_ALLOCATIONS;
inline std::atomic<bool> g_counting{false};
inline std::atomic<std::size_t> g_allocations{0};

// Heap allocations made while f() runs (0 when they are not counted).
template <class F>
std::size_t allocationsDuring(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

}  // namespace vehicles::bench

#if VEHICLES_COUNT_ALLOCATIONS
// The array and nothrow forms forward to these by default. Not inlined, so that GCC does not pair
// the malloc / free inside with the new / delete of callers (-Wmismatched-new-delete).
__attribute__((noinline)) void* operator new(std::size_t size) {
  if (vehicles::bench::g_counting.load(std::memory_order_relaxed)) {
    vehicles::bench::g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif
