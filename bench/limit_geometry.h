// The limit's geometry (limit.h): rays against walls, boxes and discs, box push-out, the light
// index's pseudo-angle, grid walks. Written again, not shared, so that the limit's step depends
// on no library code; each is the library's formula operation for operation (sim/src/geometry.h,
// light index in world_state.h, grid.h), so that the results are bit-identical.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "limit.h"
#include "vehicles/sim/branchless.h"  // (SSE min, max and select: pure helpers)

namespace vehicles::bench::limit {

namespace bl = sim::branchless;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr std::uint32_t kNoBox = std::numeric_limits<std::uint32_t>::max();
inline constexpr int kBins = 1024;  // the light index's angular bins

inline double padded(double m) { return m * (1 + 1e-9) + 1e-9; }

// A wheel command's clamp to [-1, 1] (NaN to 0), as core's `clamped`.
inline double unit(double v) { return std::isnan(v) ? 0.0 : std::clamp(v, -1.0, 1.0); }

// f(k) for the positions k in items of the cells overlapping [x0, x1] x [y0, y1], row by row.
template <class F>
void forEachIndex(const LimitWorld::Grid& g, double x0, double y0, double x1, double y1, F f) {
  const int xa = g.cx(x0), xb = g.cx(x1), ya = g.cy(y0), yb = g.cy(y1);
  for (int y = ya; y <= yb; ++y) {
    const std::uint32_t end = g.start[g.cell(xb, y) + 1];
    for (std::uint32_t k = g.start[g.cell(xa, y)]; k < end; ++k) f(k);
  }
}
template <class F>
void forEach(const LimitWorld::Grid& g, double x0, double y0, double x1, double y1, F f) {
  forEachIndex(g, x0, y0, x1, y1, [&](std::uint32_t k) { f(g.items[k]); });
}

inline double rayDisc(double ox, double oy, double dx, double dy, double cx, double cy, double r) {
  const double fx = ox - cx, fy = oy - cy;
  const double b = fx * dx + fy * dy;
  const double c = fx * fx + fy * fy - r * r;
  const double disc = b * b - c;
  const double t = -b - std::sqrt(bl::max(disc, 0.0));
  const double outside = bl::select(disc < 0.0 || b > 0.0, kInf, t);
  return bl::select(c <= 0.0, 0.0, outside);
}

inline double nearerHit(double best, double t, double z, double rise, double top) {
  return bl::select(t < best && z + t * rise <= top, t, best);
}

inline double rayBox(double ox, double oy, double dx, double dy, const LimitWorld::Frame& b) {
  const double c = b.c, s = b.s;
  const double px = c * (ox - b.x) + s * (oy - b.y);
  const double py = -s * (ox - b.x) + c * (oy - b.y);
  const double qx = c * dx + s * dy, qy = -s * dx + c * dy;
  double t0 = 0.0, t1 = kInf;
  const auto slab = [&](double p, double q, double h) {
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
  slab(px, qx, b.hx);
  slab(py, qy, b.hy);
  return bl::select(t0 > t1, kInf, t0);
}

inline double wallExit(double x, double y, double dx, double dy, double width, double height) {
  const double tx = (bl::select(dx > 0, width, 0.0) - x) / dx;
  const double ty = (bl::select(dy > 0, height, 0.0) - y) / dy;
  return bl::max(bl::min(bl::select(dx != 0, tx, kInf), bl::select(dy != 0, ty, kInf)), 0.0);
}

inline double boxDistance2(double x, double y, const LimitWorld::Frame& b) {
  const double lx = b.c * (x - b.x) + b.s * (y - b.y);
  const double ly = -b.s * (x - b.x) + b.c * (y - b.y);
  const double ex = std::max(std::abs(lx) - b.hx, 0.0), ey = std::max(std::abs(ly) - b.hy, 0.0);
  return ex * ex + ey * ey;
}

// The push that keeps a disc of radius r at (x, y) out of the box, if it overlaps it.
inline bool discBoxPush(double x, double y, double r, const LimitWorld::Frame& b, double& push_x,
                        double& push_y) {
  const double c = b.c, s = b.s;
  const double lx = c * (x - b.x) + s * (y - b.y);
  const double ly = -s * (x - b.x) + c * (y - b.y);
  const double hx = b.hx, hy = b.hy;
  double nx, ny;
  if (std::abs(lx) < hx && std::abs(ly) < hy) {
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
    const double d = std::sqrt(ex * ex + ey * ey);
    if (d >= r) return false;
    nx = ex / d * (r - d);
    ny = ey / d * (r - d);
  }
  push_x = c * nx - s * ny;
  push_y = s * nx + c * ny;
  return true;
}

// The horizontal unit vector from (x, y) to a light at (lx, ly) and the distance; false when
// the point is right below it.
inline bool toward(double lx, double ly, double x, double y, double& ux, double& uy, double& dh) {
  const double vx = lx - x, vy = ly - y;
  dh = std::sqrt(vx * vx + vy * vy);
  if (!(dh > 0)) return false;
  ux = vx / dh;
  uy = vy / dh;
  return true;
}

inline double pseudoAngle(double dx, double dy) {
  if (dx == 0.0 && dy == 0.0) return 0.0;
  if (dy >= 0.0) return dx >= 0.0 ? dy / (dx + dy) : 1.0 - dx / (dy - dx);
  return dx < 0.0 ? 2.0 - dy / (-dx - dy) : 3.0 + dx / (dx - dy);
}
inline int binOf(double pa) {
  return std::clamp(static_cast<int>(pa * (kBins / 4.0)), 0, kBins - 1);
}

inline double wrapAngle(double a) {
  constexpr double kPi = std::numbers::pi;
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

}  // namespace vehicles::bench::limit
