// The uniform grid the simulator and the world generator use as their spatial index (private
// to vehicles::sim): item indices per cell in compressed rows, filled from bounds or points,
// queried by rectangle or walked along a segment.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace vehicles::sim::detail {

// A uniform grid over the arena holding item indices per cell (compressed rows).
struct Grid {
  double cell_m = 1.0;
  int nx = 1, ny = 1;
  std::vector<std::uint32_t> start;  // per cell, into items; size nx * ny + 1
  std::vector<std::uint32_t> items;
  std::vector<std::uint32_t> count;      // scratch
  std::vector<std::uint32_t> item_cell;  // scratch of fillPoints

  // cell_m_min: the smallest useful cell. At most about max_cells cells: in a large arena the
  // cells grow past cell_m_min, so that the grid's memory and the time to refill it follow what
  // it holds, not the arena's area (a 10^4 m arena asked for 2.5e9 cells of 0.2 m and failed).
  void setup(double width_m, double height_m, double cell_m_min, std::size_t max_cells) {
    // (the last term for long, thin arenas, where the area's square root alone leaves too many)
    const double most = static_cast<double>(max_cells);
    cell_m = std::max({cell_m_min, 1e-3, std::sqrt(width_m * height_m / most),
                       std::max(width_m, height_m) / most});
    nx = std::max(1, static_cast<int>(std::ceil(width_m / cell_m)));
    ny = std::max(1, static_cast<int>(std::ceil(height_m / cell_m)));
    start.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
    count.assign(static_cast<std::size_t>(nx) * ny, 0);
  }
  // The cell column / row of a coordinate, clamped to the grid. Truncation toward zero equals
  // floor here: the two differ only for negative quotients, which clamp to 0 either way.
  int cx(double x) const { return std::clamp(static_cast<int>(x / cell_m), 0, nx - 1); }
  int cy(double y) const { return std::clamp(static_cast<int>(y / cell_m), 0, ny - 1); }
  std::size_t cell(int x, int y) const { return static_cast<std::size_t>(y) * nx + x; }

  // Fills the grid from items given as AABBs (each item lands in every cell it overlaps).
  template <class Bounds>
  void fill(std::size_t n, Bounds bounds) {
    std::fill(count.begin(), count.end(), 0);
    auto each = [&](std::size_t i, auto&& f) {
      double x0, y0, x1, y1;
      bounds(i, x0, y0, x1, y1);
      for (int y = cy(y0); y <= cy(y1); ++y) {
        for (int x = cx(x0); x <= cx(x1); ++x) f(cell(x, y));
      }
    };
    for (std::size_t i = 0; i < n; ++i) each(i, [&](std::size_t c) { ++count[c]; });
    start[0] = 0;
    for (std::size_t c = 0; c < count.size(); ++c) start[c + 1] = start[c] + count[c];
    items.resize(start.back());
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      each(i, [&](std::size_t c) { items[start[c] + count[c]++] = static_cast<std::uint32_t>(i); });
    }
  }
  // fill() for points: one cell per item, computed once (a counting sort by cell).
  template <class Position>
  void fillPoints(std::size_t n, Position position) {
    std::fill(count.begin(), count.end(), 0);
    item_cell.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto [x, y] = position(i);
      item_cell[i] = static_cast<std::uint32_t>(cell(cx(x), cy(y)));
      ++count[item_cell[i]];
    }
    start[0] = 0;
    for (std::size_t c = 0; c < count.size(); ++c) start[c + 1] = start[c] + count[c];
    items.resize(n);
    for (std::size_t i = n; i-- > 0;)
      items[start[item_cell[i]] + --count[item_cell[i]]] = static_cast<std::uint32_t>(i);
  }
  // Calls f(k) for the positions k in items of the cells overlapping [x0, x1] x [y0, y1].
  template <class F>
  void queryIndex(double x0, double y0, double x1, double y1, F f) const {
    // A row's cells are consecutive, so their items are one range of items.
    const int xa = cx(x0), xb = cx(x1), ya = cy(y0), yb = cy(y1);
    for (int y = ya; y <= yb; ++y) {
      const std::uint32_t end = start[cell(xb, y) + 1];
      for (std::uint32_t k = start[cell(xa, y)]; k < end; ++k) f(k);
    }
  }
  // Calls f(item) for items of the cells overlapping [x0, x1] x [y0, y1] (items may repeat).
  template <class F>
  void query(double x0, double y0, double x1, double y1, F f) const {
    queryIndex(x0, y0, x1, y1, [&](std::uint32_t k) { f(items[k]); });
  }
};

// The most cells a grid of `items` items gets: 4 per item, at least 1024. It binds only in
// large, sparse arenas (0.2 m cells hold 4 per robot when there is a robot per 0.16 m^2).
inline std::size_t gridCells(std::size_t items) { return std::max<std::size_t>(1024, 4 * items); }

// Points added one at a time (the world generator's objects as it places them) in the cells of
// a Grid, each cell's points a linked list, so that a test against the objects placed so far
// visits only those near it. A point outside the arena counts in the nearest cell.
class PointGrid {
 public:
  // cell_m_min: the preferred cell size; expected: about how many points will be added.
  PointGrid(double width_m, double height_m, double cell_m_min, std::size_t expected)
      : width_m_(width_m), height_m_(height_m) {
    cells_.setup(width_m, height_m, cell_m_min, gridCells(expected));
    head_.assign(static_cast<std::size_t>(cells_.nx) * static_cast<std::size_t>(cells_.ny), kNone);
  }
  void add(double x, double y) {
    const std::size_t c = cells_.cell(column(x), row(y));
    next_.push_back(head_[c]);
    head_[c] = static_cast<std::uint32_t>(next_.size() - 1);
  }
  // Whether clear(k) holds for every point k (numbered from 0 in the order added) within the
  // square of half-width half_m around (x, y); it may be asked of points outside it, too.
  template <class Clear>
  bool allClear(double x, double y, double half_m, Clear clear) const {
    for (int j = row(y - half_m); j <= row(y + half_m); ++j) {
      for (int i = column(x - half_m); i <= column(x + half_m); ++i) {
        for (std::uint32_t k = head_[cells_.cell(i, j)]; k != kNone; k = next_[k]) {
          if (!clear(k)) return false;
        }
      }
    }
    return true;
  }

 private:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  // (clamped to the arena first: Grid's cell of a coordinate far outside it would overflow)
  int column(double x) const { return cells_.cx(std::clamp(x, 0.0, width_m_)); }
  int row(double y) const { return cells_.cy(std::clamp(y, 0.0, height_m_)); }
  Grid cells_;
  double width_m_, height_m_;
  std::vector<std::uint32_t> head_;  // per cell: the last point added to it, or kNone
  std::vector<std::uint32_t> next_;  // per point: the one added before it to its cell
};

// Visits the grid cells the segment crosses (Amanatides and Woo) until f returns true.
template <class F>
void walkCells(const Grid& g, double x0, double y0, double x1, double y1, F f) {
  const double dx = x1 - x0, dy = y1 - y0;
  int cx = g.cx(x0), cy = g.cy(y0);
  const int ex = g.cx(x1), ey = g.cy(y1);
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  double tx = dx != 0 ? ((cx + (sx > 0)) * g.cell_m - x0) / dx : inf;
  double ty = dy != 0 ? ((cy + (sy > 0)) * g.cell_m - y0) / dy : inf;
  const double stepx = dx != 0 ? g.cell_m / std::abs(dx) : inf;
  const double stepy = dy != 0 ? g.cell_m / std::abs(dy) : inf;
  for (int guard = 0; guard < g.nx + g.ny + 2; ++guard) {
    if (f(g.cell(cx, cy))) return;
    if (cx == ex && cy == ey) return;
    if (tx < ty) {
      cx += sx;
      tx += stepx;
    } else {
      cy += sy;
      ty += stepy;
    }
    if (cx < 0 || cy < 0 || cx >= g.nx || cy >= g.ny) return;
  }
}

}  // namespace vehicles::sim::detail
