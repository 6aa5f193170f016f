// The limit's collisions (limit.h): push-out from walls and boxes, pair separation in the
// library's passes and order, the revert of robots left overlapping (sim/src/collisions.cpp and
// resolveStatic in world_state.h, operation for operation).
#include <algorithm>
#include <cmath>

#include "limit.h"
#include "limit_geometry.h"

namespace vehicles::bench {

using namespace limit;

void LimitWorld::rebuildRobotGrid() {
  Grid& g = robot_grid_;
  const std::size_t n = x_.size();
  std::fill(g.count.begin(), g.count.end(), 0);
  g.item_cell.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    g.item_cell[i] = static_cast<std::uint32_t>(g.cell(g.cx(x_[i]), g.cy(y_[i])));
    ++g.count[g.item_cell[i]];
  }
  g.start[0] = 0;
  for (std::size_t c = 0; c < g.count.size(); ++c) g.start[c + 1] = g.start[c] + g.count[c];
  g.items.resize(n);
  for (std::size_t i = n; i-- > 0;) {
    g.items[g.start[g.item_cell[i]] + --g.count[g.item_cell[i]]] = static_cast<std::uint32_t>(i);
  }
}

bool LimitWorld::resolveStatic(std::size_t i) {
  const double rad = radius_m_;
  const double x = std::clamp(x_[i], rad, width_m_ - rad);
  const double y = std::clamp(y_[i], rad, height_m_ - rad);
  bool touched = x != x_[i] || y != y_[i];
  x_[i] = x;
  y_[i] = y;
  forEach(box_grid_, x - rad, y - rad, x + rad, y + rad, [&](std::uint32_t k) {
    double px, py;
    if (discBoxPush(x_[i], y_[i], rad, boxes_[k], px, py)) {
      x_[i] += px;
      y_[i] += py;
      touched = true;
    }
  });
  return touched;
}

double LimitWorld::overlap(std::size_t i) const {
  const double rad = radius_m_, x = x_[i], y = y_[i];
  double worst = std::max({rad - x, x + rad - width_m_, rad - y, y + rad - height_m_, 0.0});
  forEach(box_grid_, x - rad, y - rad, x + rad, y + rad, [&](std::uint32_t k) {
    double px, py;
    if (discBoxPush(x, y, rad, boxes_[k], px, py)) {
      worst = std::max(worst, std::sqrt(px * px + py * py));
    }
  });
  const double reach = rad + radius_m_;
  forEach(robot_grid_, x - reach, y - reach, x + reach, y + reach, [&](std::uint32_t j) {
    if (j == i) return;
    const double dx = x_[j] - x, dy = y_[j] - y;
    worst = std::max(worst, rad + radius_m_ - std::sqrt(dx * dx + dy * dy));
  });
  return worst;
}

void LimitWorld::collide() {
  const std::size_t n = x_.size();
  std::fill(touching_.begin(), touching_.end(), 0);
  std::fill(pinned_.begin(), pinned_.end(), 0);
  std::fill(settled_.begin(), settled_.end(), 0);
  std::fill(marked_.begin(), marked_.end(), 1);
  std::fill(moved_.begin(), moved_.end(), 0);
  active_.clear();
  bool clear = false;
  const double near_m = padded(2 * radius_m_);
  const auto markAround = [&](std::size_t k) {
    marked_[k] = 1;
    forEach(robot_grid_, x_[k] - near_m, y_[k] - near_m, x_[k] + near_m, y_[k] + near_m,
            [&](std::uint32_t j) { marked_[j] = 1; });
  };
  const auto noteMoved = [&](std::size_t k) {
    if (!moved_[k]) {
      moved_[k] = 1;
      active_.push_back(static_cast<std::uint32_t>(k));
    }
  };
  for (int pass = 0; pass < 8 && !clear; ++pass) {
    bool pushed = false, moved = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (settled_[i]) continue;
      const double bx = x_[i], by = y_[i];
      if (resolveStatic(i)) touching_[i] = pinned_[i] = 1;
      settled_[i] = x_[i] == bx && y_[i] == by;
      if (!settled_[i]) {
        moved = true;
        noteMoved(i);
      }
    }
    rebuildRobotGrid();
    if (pass > 0) {
      std::fill(marked_.begin(), marked_.end(), 0);
      for (std::uint32_t k : active_) markAround(k);
    }
    for (std::uint32_t k : active_) moved_[k] = 0;
    active_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (!marked_[i]) continue;
      const double reach = radius_m_ + radius_m_;
      forEach(
          robot_grid_, x_[i] - reach, y_[i] - reach, x_[i] + reach, y_[i] + reach,
          [&](std::uint32_t j) {
            if (j <= i) return;
            double dx = x_[j] - x_[i], dy = y_[j] - y_[i];
            double d = std::sqrt(dx * dx + dy * dy);
            const double gap = radius_m_ + radius_m_ - d;
            if (gap <= 0) return;
            if (d == 0) {
              dx = 1;
              dy = 0;
              d = 1;
            }
            // A robot pushed out of a wall or box stays put, the other takes the push.
            const double full = gap + tolerance_m_;
            const double push_a = pinned_[i] == pinned_[j] ? 0.5 * full : pinned_[i] ? 0.0 : full;
            const double push_b = full - push_a;
            x_[i] -= dx / d * push_a;
            y_[i] -= dy / d * push_a;
            x_[j] += dx / d * push_b;
            y_[j] += dy / d * push_b;
            settled_[i] = settled_[j] = 0;
            noteMoved(i);
            noteMoved(j);
            markAround(j);
            touching_[i] = touching_[j] = 1;
            pushed = true;
          });
    }
    clear = !pushed && !moved;
  }
  if (!clear) {
    for (std::size_t i = 0; i < n; ++i) resolveStatic(i);
    rebuildRobotGrid();
  }
  for (bool reverted = !clear; reverted;) {
    reverted = false;
    for (std::size_t i = 0; i < n; ++i) {
      const bool same = x_[i] == px_[i] && y_[i] == py_[i] && yaw_[i] == pyaw_[i];
      if (same || overlap(i) <= tolerance_m_) continue;
      x_[i] = px_[i];
      y_[i] = py_[i];
      yaw_[i] = pyaw_[i];
      reverted = true;
    }
    if (reverted) rebuildRobotGrid();
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (touching_[i] && !in_contact_[i]) ++collision_events_;
    in_contact_[i] = touching_[i];
  }
}

}  // namespace vehicles::bench
