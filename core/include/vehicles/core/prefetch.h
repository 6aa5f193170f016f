// Cache prefetch hints: ask the processor to start loading memory that will be read (or
// written) soon, so that a loop over many scattered objects does not wait for each in turn.
// Hints only: they change no result, and on a compiler without the builtin they do nothing.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vehicles {

inline constexpr std::size_t kCacheLineBytes = 64;

// Every cache line of [p, p + bytes) (the line of p when bytes is 0), the first and last too
// when the range does not start at a line's start.
inline void prefetchBytes(const void* p, std::size_t bytes) {
#if defined(__GNUC__)
  const auto start = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t first = start & ~std::uintptr_t{kCacheLineBytes - 1};
  const std::uintptr_t last =
      (start + (bytes > 0 ? bytes - 1 : 0)) & ~std::uintptr_t{kCacheLineBytes - 1};
  for (std::uintptr_t line = first; line <= last; line += kCacheLineBytes) {
    __builtin_prefetch(reinterpret_cast<const void*>(line));
  }
#else
  (void)p;
  (void)bytes;
#endif
}

// The line of p, which will be written.
inline void prefetchForWrite(void* p) {
#if defined(__GNUC__)
  __builtin_prefetch(p, 1);
#else
  (void)p;
#endif
}

}  // namespace vehicles
