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

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t robot, std::uint64_t tick, std::uint64_t purpose);
  RandomStream(std::uint64_t seed, std::uint64_t robot, std::uint64_t tick,
               std::string_view purpose)
      : RandomStream(seed, robot, tick, purposeKey(purpose)) {}

  std::uint64_t nextU64();
  double uniform();                      // [0, 1), 53 random bits
  double uniform(double lo, double hi);  // [lo, hi)
  double normal();  // standard normal: Box-Muller, both values of each pair used in turn

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
  double spare_ = 0.0;  // the second normal of the last Box-Muller pair
  bool has_spare_ = false;
};

}  // namespace vehicles
