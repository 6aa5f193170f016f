// Phase 4, kinematics: each robot's wheel command integrated as differential drive, an exact
// arc per sub-step, the sub-steps short enough that nothing tunnels through a wall or box.
#include <algorithm>
#include <cmath>

#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

void World::Impl::integrateAll() {
  // Each robot's integration reads and writes only its own state (and the static boxes), so
  // the robots may be integrated on any threads in any order. In a small world the threads'
  // hand-over costs more than the work.
  const auto range = [this](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      previous[i] = robots[i].pose;
      integrate(i);
    }
  };
  if (robots.size() >= kParallelKinematicsMinRobots) {
    pool->run(robots.size(), range);
  } else {
    range(0, robots.size());
  }
}

void World::Impl::integrate(std::size_t i) {
  RobotState& r = robots[i];
  const RobotModel& m = *r.model;
  const double wl = std::clamp(r.command.left, -1.0, 1.0) * m.max_wheel_speed_rad_s;
  const double wr = std::clamp(r.command.right, -1.0, 1.0) * m.max_wheel_speed_rad_s;
  const double v = 0.5 * m.wheel_radius_m * (wl + wr);              // m/s
  const double w = m.wheel_radius_m * (wr - wl) / m.axle_length_m;  // rad/s
  // Sub-steps keep each move below a quarter of the body radius, so nothing tunnels.
  const int steps =
      std::max(1, static_cast<int>(std::ceil(std::abs(v) * def.dt_s / (0.25 * m.body_radius_m))));
  const double h = def.dt_s / steps;
  for (int k = 0; k < steps; ++k) {
    Pose& p = r.pose;
    double c0, s0;
    trigOf(i, p.yaw_rad, c0, s0);
    if (std::abs(w) < 1e-12) {
      p.x_m += v * h * c0;
      p.y_m += v * h * s0;
    } else {
      // Exact arc of radius v / w.
      const double yaw1 = p.yaw_rad + w * h;
      double c1, s1;
      trigOf(i, yaw1, c1, s1);
      p.x_m += v / w * (s1 - s0);
      p.y_m -= v / w * (c1 - c0);
      p.yaw_rad = yaw1;
    }
    if (steps > 1 && k + 1 < steps) resolveStatic(r);
  }
  r.pose.yaw_rad = wrapAngle(r.pose.yaw_rad);
}

}  // namespace vehicles::sim
