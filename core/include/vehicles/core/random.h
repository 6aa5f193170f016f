// Deterministic, counter-based random streams. A stream is keyed by (seed, robot, tick, purpose)
// and its n-th draw is a pure function of the key and n, so results never depend on the order in
// which robots or threads draw. No rand(), no std:: distributions (they differ between standard
// libraries).
#pragma once

#include <cstdint>
#include <string_view>

namespace vehicles {

// 64-bit FNV-1a hash of a purpose name, usable at compile time.
constexpr std::uint64_t purposeKey(std::string_view purpose) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : purpose) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

namespace detail {
// The SplitMix64 finaliser (Steele, Lea and Flood, 2014): a bijective 64-bit mixer.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ull;
}  // namespace detail

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t robot, std::uint64_t tick, std::uint64_t purpose)
      : key_(makeKey(seed, robot, tick, purpose)) {}
  RandomStream(std::uint64_t seed, std::uint64_t robot, std::uint64_t tick,
               std::string_view purpose)
      : RandomStream(seed, robot, tick, purposeKey(purpose)) {}

  std::uint64_t nextU64() {
    // Counter-based: draw n is mix(key + n * golden), hashed twice for good avalanche.
    const std::uint64_t n = counter_++;
    return detail::mix64(detail::mix64(key_ + (n + 1) * detail::kGolden) ^ key_);
  }
  // [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(nextU64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal by the ziggurat method (Marsaglia and Tsang, 2000) with 256 layers: one
  // draw almost always (about 99%); a rejected point draws again, the tail beyond 3.65 by
  // Marsaglia's exponential method. Exact up to rounding.
  double normal();

 private:
  static constexpr std::uint64_t makeKey(std::uint64_t seed, std::uint64_t robot,
                                         std::uint64_t tick, std::uint64_t purpose) {
    // Chain the key parts through the mixer so that nearby keys give unrelated streams.
    std::uint64_t k = detail::mix64(seed + detail::kGolden);
    k = detail::mix64(k ^ (robot + 2 * detail::kGolden));
    k = detail::mix64(k ^ (tick + 3 * detail::kGolden));
    return detail::mix64(k ^ purpose);
  }

  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace vehicles
