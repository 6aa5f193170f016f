// Phase 5, collisions: robots pushed out of walls and boxes and apart from each other until
// nothing overlaps beyond the tolerance (a robot that cannot be cleared goes back to its pose
// before the step); a "collision" event when a robot starts touching something.
#include <algorithm>
#include <cmath>

#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

double World::Impl::overlap(std::size_t i) const {
  const RobotState& r = robots[i];
  const double rad = r.model->body_radius_m;
  const Pose& p = r.pose;
  double worst = std::max(
      {rad - p.x_m, p.x_m + rad - def.width_m, rad - p.y_m, p.y_m + rad - def.height_m, 0.0});
  box_grid.query(p.x_m - rad, p.y_m - rad, p.x_m + rad, p.y_m + rad, [&](std::uint32_t k) {
    double px, py;
    if (discBoxPush(p.x_m, p.y_m, rad, frames[k], px, py)) {
      worst = std::max(worst, length(px, py));
    }
  });
  const double reach = rad + max_radius_m;
  queryRobots(p.x_m - reach, p.y_m - reach, p.x_m + reach, p.y_m + reach, [&](std::size_t j) {
    if (j == i) return;
    const RobotState& o = robots[j];
    const double d = length(o.pose.x_m - p.x_m, o.pose.y_m - p.y_m);
    worst = std::max(worst, rad + o.model->body_radius_m - d);
  });
  return worst;
}

void World::Impl::collide() {
  const std::size_t n = robots.size();
  touched.assign(n, kNothing);
  touching.assign(n, 0);
  pinned.assign(n, 0);
  // Passes of static push-out and pairwise separation; a pass that moves nobody proves the
  // state clear, so the check below can be skipped. Work that provably changes nothing is
  // skipped, so that the poses are those of doing every push-out and pair test each pass:
  // - A robot whose last static push-out left its pose unchanged, and which nothing has
  //   moved since, is settled: pushing it out again gives the same result.
  // - A pair whose two poses are unchanged since the previous pass's pair tests began was
  //   tested there with those poses and found apart (a push would have changed them), so it
  //   is apart now. After pass 0 only robots near a robot moved since then (`active`) are
  //   marked for their pair tests; a robot pushed during the tests marks itself and its
  //   neighbours at once, for the pairs still to come.
  // A pass that changes no pose is a fixed point: no pair overlaps and no push-out is larger
  // than rounding, so it is clear.
  settled.assign(n, 0);
  marked.assign(n, 1);
  moved_flag.assign(n, 0);
  active.clear();
  active.reserve(n);                  // each robot at most once
  events.reserve(events.size() + n);  // at most one collision event per robot
  bool clear = false;
  const double near_m = padded(2 * max_radius_m);
  auto markAround = [&](std::size_t k) {
    marked[k] = 1;
    const Pose& q = robots[k].pose;
    robot_grid.query(q.x_m - near_m, q.y_m - near_m, q.x_m + near_m, q.y_m + near_m,
                     [&](std::uint32_t j) { marked[j] = 1; });
  };
  auto noteMoved = [&](std::size_t k) {
    if (!moved_flag[k]) {
      moved_flag[k] = 1;
      active.push_back(static_cast<std::uint32_t>(k));
    }
  };
  collision_passes = 0;
  for (int pass = 0; pass < 8 && !clear; ++pass) {
    ++collision_passes;
    bool pushed = false, moved = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (settled[i]) continue;
      const Pose before = robots[i].pose;
      if (const int t = resolveStatic(robots[i])) {
        if (touched[i] == kNothing) touched[i] = t;
        touching[i] = 1;
        pinned[i] = 1;
      }
      settled[i] = robots[i].pose == before;
      if (!settled[i]) {
        moved = true;
        noteMoved(i);
      }
    }
    rebuildRobotGrid();
    if (pass > 0) {
      // active: moved since the previous pass's pair tests began (the grid is current).
      std::fill(marked.begin(), marked.end(), 0);
      for (std::uint32_t k : active) markAround(k);
    }
    for (std::uint32_t k : active) moved_flag[k] = 0;
    active.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (!marked[i]) continue;
      RobotState& a = robots[i];
      const double reach = a.model->body_radius_m + max_radius_m;
      robot_grid.query(
          a.pose.x_m - reach, a.pose.y_m - reach, a.pose.x_m + reach, a.pose.y_m + reach,
          [&](std::uint32_t j) {
            if (j <= i) return;
            RobotState& b = robots[j];
            double dx = b.pose.x_m - a.pose.x_m, dy = b.pose.y_m - a.pose.y_m;
            double d = length(dx, dy);
            const double gap = a.model->body_radius_m + b.model->body_radius_m - d;
            if (gap <= 0) return;
            if (d == 0) {
              dx = 1;
              dy = 0;
              d = 1;
            }
            // A robot a wall or box has pushed out this step stays put and the other
            // takes the whole push (a wall does not yield; pushing the held robot into
            // it would undo the push-out pass after pass). Otherwise each moves half.
            const double full = gap + def.tolerance_m;
            const double push_a = pinned[i] == pinned[j] ? 0.5 * full : pinned[i] ? 0.0 : full;
            const double push_b = full - push_a;
            a.pose.x_m -= dx / d * push_a;
            a.pose.y_m -= dy / d * push_a;
            b.pose.x_m += dx / d * push_b;
            b.pose.y_m += dy / d * push_b;
            settled[i] = settled[j] = 0;
            noteMoved(i);
            noteMoved(j);
            markAround(j);  // for the pairs (i', j), i < i' < j, and (j, k)
            if (touched[i] == kNothing) touched[i] = static_cast<int>(j);
            if (touched[j] == kNothing) touched[j] = static_cast<int>(i);
            touching[i] = touching[j] = 1;
            pushed = true;
          });
    }
    clear = !pushed && !moved;
  }
  if (!clear) {
    for (std::size_t i = 0; i < n; ++i) resolveStatic(robots[i]);
    rebuildRobotGrid();
  }
  // Whoever still overlaps beyond the tolerance goes back to its previous pose, which was
  // clear; repeat until nobody does (at worst everybody is back where the step began).
  for (bool reverted = !clear; reverted;) {
    reverted = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (robots[i].pose == previous[i] || overlap(i) <= def.tolerance_m) continue;
      robots[i].pose = previous[i];
      reverted = true;
    }
    if (reverted) rebuildRobotGrid();
  }
  for (std::size_t i = 0; i < n; ++i) {
    RobotState& r = robots[i];
    const bool now = touching[i];
    if (now && !r.in_contact) {
      appendEvent(events, Event::Kind::Collision, tick, time_s(), int(i), touched[i]);
    }
    r.in_contact = now;
  }
}

}  // namespace vehicles::sim
