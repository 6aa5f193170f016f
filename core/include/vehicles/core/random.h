// Deterministic, counter-based random streams. A stream is keyed by (seed, robot, tick, purpose)
// and its n-th draw is a pure function of the key and n, so results never depend on the order in
// which robots or threads draw. No rand(), no std:: distributions (they differ between standard
// libraries).
#pragma once

#include <bit>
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

// The ziggurat of RandomStream::normal(): 256 layers of equal area v under f(x) = exp(-x^2 / 2)
// for x >= 0. Layer i >= 1 is the rectangle [0, x[i]] x [f(x[i]), f(x[i + 1])], with
// x[1] = r > x[2] > ... > x[256] = 0; layer 0 is [0, r] x [0, f(r)] plus the tail beyond r,
// drawn as a rectangle of width x[0] = v / f(r). r is the value for which the layers close at
// x = 0.
struct Ziggurat {
  static constexpr double r = 3.6541528853610088;
  double x[257];
  double f[257];
  Ziggurat();  // random.cpp
};
inline const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}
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
  double normal() {
    // Bits 0-7 pick the layer, bit 8 the sign and bits 11-63 the abscissa.
    const std::uint64_t u = nextU64();
    const detail::Ziggurat& z = detail::ziggurat();
    const unsigned i = static_cast<unsigned>(u & 0xff);
    const double x = static_cast<double>(u >> 11) * 0x1.0p-53 * z.x[i];
    // Under the next layer, so under the curve; the sign from bit 8, without a branch.
    if (x < z.x[i + 1]) {
      return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ ((u & 0x100) << 55));
    }
    return normalBeyond(u, x);
  }

 private:
  static constexpr std::uint64_t makeKey(std::uint64_t seed, std::uint64_t robot,
                                         std::uint64_t tick, std::uint64_t purpose) {
    // Chain the key parts through the mixer so that nearby keys give unrelated streams.
    std::uint64_t k = detail::mix64(seed + detail::kGolden);
    k = detail::mix64(k ^ (robot + 2 * detail::kGolden));
    k = detail::mix64(k ^ (tick + 3 * detail::kGolden));
    return detail::mix64(k ^ purpose);
  }

  // normal() for a first draw outside the layer's inner rectangle: the wedge or the tail, and
  // further draws while rejected.
  double normalBeyond(std::uint64_t u, double x);

  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace vehicles
