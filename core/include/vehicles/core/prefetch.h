// Cache prefetch hints: ask the processor to start loading memory that will be read (or
// written) soon, so that a loop over many scattered objects does not wait for each in turn.
// Hints only: they change no result, and on a compiler without the builtin they do nothing.
#pragma once

#include <cstddef>

namespace vehicles {

inline constexpr std::size_t kCacheLineBytes = 64;

// Every cache line of [p, p + bytes) (the line of p when bytes is 0).
inline void prefetchBytes(const void* p, std::size_t bytes) {
#if defined(__GNUC__)
  const char* const c = static_cast<const char*>(p);
  for (std::size_t k = 0; k == 0 || k < bytes; k += kCacheLineBytes) __builtin_prefetch(c + k);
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
