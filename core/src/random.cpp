#include "vehicles/core/random.h"

#include <cmath>
#include <numbers>

namespace vehicles {

namespace {
// The SplitMix64 finaliser (Steele, Lea and Flood, 2014): a bijective 64-bit mixer.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ull;
}  // namespace

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t robot, std::uint64_t tick,
                           std::uint64_t purpose) {
  // Chain the key parts through the mixer so that nearby keys give unrelated streams.
  std::uint64_t k = mix64(seed + kGolden);
  k = mix64(k ^ (robot + 2 * kGolden));
  k = mix64(k ^ (tick + 3 * kGolden));
  key_ = mix64(k ^ purpose);
}

std::uint64_t RandomStream::nextU64() {
  // Counter-based: draw n is mix(key + n * golden), hashed twice for good avalanche.
  const std::uint64_t n = counter_++;
  return mix64(mix64(key_ + (n + 1) * kGolden) ^ key_);
}

double RandomStream::uniform() { return static_cast<double>(nextU64() >> 11) * 0x1.0p-53; }

double RandomStream::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double RandomStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box-Muller on (0, 1] x [0, 1): one pair of uniforms gives two independent normals.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

}  // namespace vehicles
