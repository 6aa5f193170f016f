// Geometry shared by the simulator's phases (private to vehicles::sim): ray tests against
// discs, oriented boxes and the arena's walls, box push-out, angle wrapping.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "numbers.h"
#include "vehicles/sim/branchless.h"
#include "vehicles/sim/world.h"

namespace vehicles::sim::detail {

// A distance widened by a margin for rounding (relative and absolute), for tests that must
// not miss anything at their bound.
inline double padded(double m) { return m * (1 + 1e-9) + 1e-9; }

// sqrt(x^2 + y^2) without std::hypot's overflow care (the values here are metres).
inline double length(double x, double y) { return std::sqrt(x * x + y * y); }

// Entry distance t >= 0 of the ray (ox, oy) + t (dx, dy) into the disc, or +inf. Written as
// selects rather than early returns: whether a ray meets a disc is data that no branch
// predictor guesses well.
inline double rayDisc(double ox, double oy, double dx, double dy, double cx, double cy, double r) {
  const double fx = ox - cx, fy = oy - cy;
  const double b = fx * dx + fy * dy;
  const double c = fx * fx + fy * fy - r * r;
  const double disc = b * b - c;
  namespace bl = branchless;
  const double t = -b - std::sqrt(bl::max(disc, 0.0));
  const double outside = bl::select(disc < 0.0 || b > 0.0, kInf, t);
  return bl::select(c <= 0.0, 0.0, outside);  // c <= 0: starts inside
}

// best, or t when a ray rising by `rise` per metre from height z hits at t, nearer than best and
// at or below the obstacle's top (a select, see branchless.h). The && here and the || in
// rayDisc are branches on purpose: this processor predicts them, and with & and | instead
// sensing took longer (docs/performance.md).
inline double nearerHit(double best, double t, double z, double rise, double top) {
  return branchless::select(t < best && z + t * rise <= top, t, best);
}

// A box with its orientation's cosine and sine precomputed.
struct BoxFrame {
  double x, y, c, s, hx, hy, top;
};

inline BoxFrame frameOf(const Box& b) {
  return {b.x_m,
          b.y_m,
          std::cos(b.yaw_rad),
          std::sin(b.yaw_rad),
          0.5 * b.size_x_m,
          0.5 * b.size_y_m,
          b.height_m};
}

// Entry distance t >= 0 of the ray into the oriented box, or +inf (slab method in box frame).
inline double rayBox(double ox, double oy, double dx, double dy, const BoxFrame& b) {
  const double c = b.c, s = b.s;
  const double px = c * (ox - b.x) + s * (oy - b.y);
  const double py = -s * (ox - b.x) + c * (oy - b.y);
  const double qx = c * dx + s * dy, qy = -s * dx + c * dy;
  const double hx = b.hx, hy = b.hy;
  double t0 = 0.0, t1 = kInf;
  // Each axis narrows [t0, t1] to its slab; a ray parallel to a slab is inside it everywhere
  // or nowhere. Selects, not branches (see rayDisc), except for the parallel case: it is rare
  // (a ray along the box's axis to the last bit), so that its branch is predicted, and the
  // selects it needed were many instructions (docs/performance.md).
  const auto slab = [&](double p, double q, double h) {
    namespace bl = branchless;
    double lo, hi;
    if (std::abs(q) < 1e-300) [[unlikely]] {
      const bool inside = !((p < -h) | (p > h));
      lo = inside ? -kInf : kInf;
      hi = inside ? kInf : -kInf;
    } else {
      const double inv_q = 1.0 / q;
      const double a = (-h - p) * inv_q, z = (h - p) * inv_q;
      lo = bl::min(a, z);
      hi = bl::max(a, z);
    }
    t0 = bl::max(t0, lo);
    t1 = bl::min(t1, hi);
  };
  slab(px, qx, hx);
  slab(py, qy, hy);
  return branchless::select(t0 > t1, kInf, t0);
}

// Squared distance from (x, y) to the box (0 inside it).
inline double boxDistance2(double x, double y, const BoxFrame& b) {
  const double lx = b.c * (x - b.x) + b.s * (y - b.y);
  const double ly = -b.s * (x - b.x) + b.c * (y - b.y);
  const double ex = std::max(std::abs(lx) - b.hx, 0.0), ey = std::max(std::abs(ly) - b.hy, 0.0);
  return ex * ex + ey * ey;
}

// Closest point of the box to (x, y): returns the push-out vector needed to keep a disc of
// radius r outside the box (zero when it already is).
inline bool discBoxPush(double x, double y, double r, const BoxFrame& b, double& push_x,
                        double& push_y) {
  const double c = b.c, s = b.s;
  const double lx = c * (x - b.x) + s * (y - b.y);
  const double ly = -s * (x - b.x) + c * (y - b.y);
  const double hx = b.hx, hy = b.hy;
  double nx, ny;  // push in the box frame
  if (std::abs(lx) < hx && std::abs(ly) < hy) {
    // Centre inside: leave through the nearest face.
    const double ex = hx - std::abs(lx), ey = hy - std::abs(ly);
    if (ex < ey) {
      nx = std::copysign(ex + r, lx == 0.0 ? 1.0 : lx);
      ny = 0.0;
    } else {
      nx = 0.0;
      ny = std::copysign(ey + r, ly == 0.0 ? 1.0 : ly);
    }
  } else {
    const double cx = std::clamp(lx, -hx, hx), cy = std::clamp(ly, -hy, hy);
    const double ex = lx - cx, ey = ly - cy;
    const double d = length(ex, ey);
    if (d >= r) return false;
    nx = ex / d * (r - d);
    ny = ey / d * (r - d);
  }
  push_x = c * nx - s * ny;
  push_y = s * nx + c * ny;
  return true;
}

inline double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

// The axis-aligned bounds of a box.
inline void boxBounds(const Box& b, double& x0, double& y0, double& x1, double& y1) {
  const double c = std::abs(std::cos(b.yaw_rad)), s = std::abs(std::sin(b.yaw_rad));
  const double ex = 0.5 * (c * b.size_x_m + s * b.size_y_m);
  const double ey = 0.5 * (s * b.size_x_m + c * b.size_y_m);
  x0 = b.x_m - ex;
  x1 = b.x_m + ex;
  y0 = b.y_m - ey;
  y1 = b.y_m + ey;
}

}  // namespace vehicles::sim::detail
