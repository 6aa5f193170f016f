// Cache prefetch hints: ask the processor to start loading memory that will be read (or
// written) soon, so that a loop over many scattered objects does not wait for each in turn.
// Hints only: they change no result, and on a compiler without the builtin they do nothing.
#pragma once

#include <cstddef>

namespace vehicles {

inline constexpr std::size_t kCacheLineBytes = 64;

namespace detail {
// Calls hint(a) for an address in every cache line of [p, p + bytes) (the line of p when bytes
// is 0): p, every 64 bytes on, and the last byte, so that no line is missed when the range
// does not start at a line's start; two hints for a range of up to a line, without a loop.
template <class Hint>
inline void eachLine(const void* p, std::size_t bytes, Hint hint) {
  const char* const c = static_cast<const char*>(p);
  hint(c);
  for (std::size_t k = kCacheLineBytes; k < bytes; k += kCacheLineBytes) hint(c + k);
  if (bytes > 1) hint(c + bytes - 1);
}
}  // namespace detail

// Every cache line of [p, p + bytes), to be read (the line of p when bytes is 0).
inline void prefetchBytes(const void* p, std::size_t bytes) {
#if defined(__GNUC__)
  detail::eachLine(p, bytes, [](const char* a) { __builtin_prefetch(a); });
#else
  (void)p;
  (void)bytes;
#endif
}

// Every cache line of [p, p + bytes), to be written.
inline void prefetchForWrite(void* p, std::size_t bytes = 0) {
#if defined(__GNUC__)
  detail::eachLine(p, bytes, [](const char* a) { __builtin_prefetch(a, 1); });
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace vehicles
