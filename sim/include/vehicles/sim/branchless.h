// Minimum, maximum and select of doubles without branches. Sensing tests rays against discs,
// boxes and walls and reads lookup tables; whether a ray hits is data no branch predictor
// guesses well, and GCC turns std::min, std::max and ?: on doubles into compares and jumps
// when it judges that cheaper. On x86-64 these are the SSE2 instructions, elsewhere the std
// forms.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vehicles::sim::branchless {

// a < b ? a : b (b when either is NaN).
inline double min(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(a), _mm_set_sd(b)));
#else
  return a < b ? a : b;
#endif
}

// a > b ? a : b (b when either is NaN).
inline double max(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b)));
#else
  return a > b ? a : b;
#endif
}

// lo <= x <= hi is min(max(x, lo), hi).
inline double clamp(double x, double lo, double hi) { return min(max(x, lo), hi); }

// condition ? a : b, by masking the bits. Combine conditions with & and |, not && and ||,
// whose short-circuit is a branch.
inline double select(bool condition, double a, double b) {
  const std::uint64_t mask = 0 - static_cast<std::uint64_t>(condition);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) |
                               (std::bit_cast<std::uint64_t>(b) & ~mask));
}

}  // namespace vehicles::sim::branchless
