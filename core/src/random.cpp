#include "vehicles/core/random.h"

#include <cmath>
#include <numbers>

namespace vehicles {

namespace {

// The ziggurat: 256 layers of equal area v under f(x) = exp(-x^2 / 2) for x >= 0. Layer i >= 1
// is the rectangle [0, x[i]] x [f(x[i]), f(x[i + 1])], with x[1] = r > x[2] > ... > x[256] = 0;
// layer 0 is [0, r] x [0, f(r)] plus the tail beyond r, drawn as a rectangle of width
// x[0] = v / f(r). r is the value for which the layers close at x = 0.
struct Ziggurat {
  static constexpr double r = 3.6541528853610088;
  double x[257];
  double f[257];

  Ziggurat() {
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
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}

}  // namespace

double RandomStream::normal() {
  const Ziggurat& z = ziggurat();
  for (;;) {
    // Bits 0-7 pick the layer, bit 8 the sign and bits 11-63 the abscissa.
    const std::uint64_t u = nextU64();
    const int i = static_cast<int>(u & 0xff);
    const bool negative = (u & 0x100) != 0;
    const double x = static_cast<double>(u >> 11) * 0x1.0p-53 * z.x[i];
    if (x < z.x[i + 1]) return negative ? -x : x;  // under the next layer: under the curve
    if (i == 0) {
      // The tail beyond r: x = r + a with a exponential of rate r, accepted with probability
      // exp(-a^2 / 2).
      for (;;) {
        const double a = -std::log(1.0 - uniform()) / Ziggurat::r;
        const double b = -std::log(1.0 - uniform());
        if (b + b >= a * a) return negative ? -(Ziggurat::r + a) : Ziggurat::r + a;
      }
    }
    // A wedge: accept the point (x, y) when it lies under the curve, else draw again.
    const double y = z.f[i] + uniform() * (z.f[i + 1] - z.f[i]);
    if (y < std::exp(-0.5 * x * x)) return negative ? -x : x;
  }
}

}  // namespace vehicles
