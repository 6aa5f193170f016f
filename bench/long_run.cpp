// A long run that checks the world's invariants every step: 10 robots of a shipped scenario for
// 24 simulated hours (2.7 million steps), every robot inside the arena, no two robots and no
// robot and box overlapping beyond the world's tolerance, every pose and command finite. Not a
// test (it takes about half a minute): run it by hand, its result is in docs/long-run.md.
//
//   build/release/bench/long_run [SCENARIO] [HOURS]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "vehicles/builtins.h"
#include "vehicles/sim/scenario.h"

using namespace vehicles;

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : std::string(VEHICLES_SOURCE_DIR) + "/configs/examples/avoidance_10.json";
  const double hours = argc > 2 ? std::stod(argv[2]) : 24.0;
  const Registry registry = builtinRegistry();
  sim::Scenario scenario = sim::loadScenario(path, std::nullopt, hours * 3600.0);
  sim::World world = sim::buildWorld(scenario, registry);
  const auto steps =
      static_cast<std::uint64_t>(std::llround(scenario.duration_s / scenario.world.dt_s));
  const sim::WorldDef& def = world.def();
  const double tol = def.tolerance_m + 1e-9;
  const std::size_t n = world.robotCount();
  std::uint64_t outside = 0, robot_overlaps = 0, box_overlaps = 0, not_finite = 0;
  double worst_robot_m = 0.0, worst_box_m = 0.0, worst_wall_m = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    world.step();
    for (std::size_t i = 0; i < n; ++i) {
      const sim::RobotState& a = world.robot(static_cast<int>(i));
      const double r = a.model->body_radius_m;
      const sim::Pose& p = a.pose;
      if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.yaw_rad) ||
          !std::isfinite(a.command.left) || !std::isfinite(a.command.right)) {
        ++not_finite;
        continue;
      }
      const double wall =
          std::max({r - p.x_m, p.x_m + r - def.width_m, r - p.y_m, p.y_m + r - def.height_m});
      worst_wall_m = std::max(worst_wall_m, wall);
      outside += wall > tol;
      for (const sim::Box& b : def.boxes) {
        const double depth = r - sim::distanceToBox(p.x_m, p.y_m, b);
        worst_box_m = std::max(worst_box_m, depth);
        box_overlaps += depth > tol;
      }
      for (std::size_t j = i + 1; j < n; ++j) {
        const sim::RobotState& b = world.robot(static_cast<int>(j));
        const double depth =
            r + b.model->body_radius_m - std::hypot(p.x_m - b.pose.x_m, p.y_m - b.pose.y_m);
        worst_robot_m = std::max(worst_robot_m, depth);
        robot_overlaps += depth > tol;
      }
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%s: %zu robots, %llu steps (%.1f simulated hours) in %.1f s\n", path.c_str(), n,
              static_cast<unsigned long long>(steps), world.time_s() / 3600.0, wall_s);
  std::printf(
      "outside the arena %llu, robot overlaps %llu, box overlaps %llu, not finite %llu "
      "(robot-steps checked: %llu)\n",
      static_cast<unsigned long long>(outside), static_cast<unsigned long long>(robot_overlaps),
      static_cast<unsigned long long>(box_overlaps), static_cast<unsigned long long>(not_finite),
      static_cast<unsigned long long>(steps * n));
  std::printf("deepest overlap, m: wall %.3g, box %.3g, robot pair %.3g (tolerance %.3g)\n",
              std::max(0.0, worst_wall_m), std::max(0.0, worst_box_m), std::max(0.0, worst_robot_m),
              def.tolerance_m);
  const bool ok = outside + robot_overlaps + box_overlaps + not_finite == 0;
  std::printf("%s\n", ok ? "every invariant held" : "INVARIANTS BROKEN");
  return ok ? 0 : 1;
}
