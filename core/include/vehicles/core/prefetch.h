// Cache prefetch hints: ask the processor to start loading memory that will be read (or
// written) soon, so that a loop over many scattered objects does not wait for each in turn.
// Hints only: they change no result, and on a compiler without the builtin they do nothing.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vehicles {

inline constexpr std::size_t kCacheLineBytes = 64;

namespace detail {
// Calls hint(line) for the start of every cache line of [p, p + bytes) (the line of p when
// bytes is 0), the first and last too when the range does not start at a line's start.
template <class Hint>
inline void eachLine(const void* p, std::size_t bytes, Hint hint) {
  const auto start = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t mask = ~std::uintptr_t{kCacheLineBytes - 1};
  const std::uintptr_t last = (start + (bytes > 0 ? bytes - 1 : 0)) & mask;
  for (std::uintptr_t line = start & mask; line <= last; line += kCacheLineBytes) {
    hint(reinterpret_cast<void*>(line));
  }
}
}  // namespace detail

// Every cache line of [p, p + bytes), to be read (the line of p when bytes is 0).
inline void prefetchBytes(const void* p, std::size_t bytes) {
#if defined(__GNUC__)
  detail::eachLine(p, bytes, [](void* line) { __builtin_prefetch(line); });
#else
  (void)p;
  (void)bytes;
#endif
}

// Every cache line of [p, p + bytes), to be written.
inline void prefetchForWrite(void* p, std::size_t bytes = 0) {
#if defined(__GNUC__)
  detail::eachLine(p, bytes, [](void* line) { __builtin_prefetch(line, 1); });
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace vehicles
