#include "vehicles/core/random.h"

#include <cmath>
#include <numbers>

namespace vehicles {

detail::Ziggurat::Ziggurat() {
  const double fr = std::exp(-0.5 * r * r);
  // Each layer's area: the base rectangle plus the tail's integral.
  const double v = r * fr + std::sqrt(std::numbers::pi / 2) * std::erfc(r / std::numbers::sqrt2);
  x[0] = v / fr;
  f[0] = 0.0;
  x[1] = r;
  f[1] = fr;
  for (int i = 1; i < 255; ++i) {
    x[i + 1] = std::sqrt(-2.0 * std::log(v / x[i] + f[i]));
    f[i + 1] = std::exp(-0.5 * x[i + 1] * x[i + 1]);
  }
  x[256] = 0.0;
  f[256] = 1.0;
}

double RandomStream::normalBeyond(std::uint64_t u, double x) {
  const detail::Ziggurat& z = detail::ziggurat();
  constexpr double r = detail::Ziggurat::r;
  for (;;) {
    const unsigned i = static_cast<unsigned>(u & 0xff);
    const bool negative = (u & 0x100) != 0;
    if (x < z.x[i + 1]) return negative ? -x : x;
    if (i == 0) {
      // The tail beyond r: x = r + a with a exponential of rate r, accepted with probability
      // exp(-a^2 / 2).
      for (;;) {
        const double a = -std::log(1.0 - uniform()) / r;
        const double b = -std::log(1.0 - uniform());
        if (b + b >= a * a) return negative ? -(r + a) : r + a;
      }
    }
    // A wedge: accept the point (x, y) when it lies under the curve, else draw again.
    const double y = z.f[i] + uniform() * (z.f[i + 1] - z.f[i]);
    if (y < std::exp(-0.5 * x * x)) return negative ? -x : x;
    u = nextU64();
    x = static_cast<double>(u >> 11) * 0x1.0p-53 * z.x[u & 0xff];
  }
}

}  // namespace vehicles
