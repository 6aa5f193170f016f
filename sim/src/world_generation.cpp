// Seeded world generation (generate, in scenario.h): lights, boxes and robots drawn uniformly
// in the arena until each keeps its clearances, each draw tested against the objects placed
// near it (detail::PointGrid), so that the time grows with the objects placed, not with their
// square.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "grid.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/core/random.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::sim {

double distanceToBox(double x, double y, const Box& b) {
  const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
  const double lx = c * (x - b.x_m) + s * (y - b.y_m);
  const double ly = -s * (x - b.x_m) + c * (y - b.y_m);
  const double dx = std::max(std::abs(lx) - 0.5 * b.size_x_m, 0.0);
  const double dy = std::max(std::abs(ly) - 0.5 * b.size_y_m, 0.0);
  return std::hypot(dx, dy);
}

namespace {

bool inside(const WorldDef& w, double x, double y, double margin) {
  return x >= margin && y >= margin && x <= w.width_m - margin && y <= w.height_m - margin;
}

double boxRadius(const Box& b) { return 0.5 * std::hypot(b.size_x_m, b.size_y_m); }
// The half-width of a query square for a test that passes beyond distance d_m, widened for
// rounding in the coordinates and in the distance functions.
double reach(double d_m) { return d_m * 1.001 + 1e-6; }

}  // namespace

void generate(const GeneratorDef& gen, std::uint64_t seed, WorldDef& world,
              std::vector<RobotSpec>& robots, const RobotSpec& robot_template,
              double robot_radius_m) {
  RandomStream rng(seed, 0, 0, "world-generation");
  constexpr int kAttempts = 100000;
  auto fail = [](const std::string& what, int index) {
    throw std::runtime_error("cannot place " + what + " " + std::to_string(index) + " after " +
                             std::to_string(kAttempts) +
                             " attempts: the arena is too crowded for these clearances");
  };
  const double c = gen.clearance_m;
  const double rr = robot_radius_m;
  // Each draw is tested only against the objects in the cells near it (see PointGrid), so that
  // generation takes time in proportion to the objects placed rather than to their square.
  double box_radius_m = gen.boxes > 0 ? boxRadius(gen.box) : 0.0;  // the largest of any box
  for (const Box& b : world.boxes) box_radius_m = std::max(box_radius_m, boxRadius(b));
  const auto count = [](std::size_t placed, int generated) {
    return placed + static_cast<std::size_t>(generated);
  };
  auto grid = [&](double cell_m, std::size_t expected) {
    return detail::PointGrid(world.width_m, world.height_m, cell_m, expected);
  };
  detail::PointGrid placed_boxes = grid(2 * box_radius_m + c, count(world.boxes.size(), gen.boxes));
  for (const Box& b : world.boxes) placed_boxes.add(b.x_m, b.y_m);
  detail::PointGrid placed_lights = grid(box_radius_m + c, count(world.lights.size(), gen.lights));
  for (const Light& l : world.lights) placed_lights.add(l.x_m, l.y_m);
  detail::PointGrid placed_robots = grid(2 * rr + c, count(robots.size(), gen.robots));
  for (const RobotSpec& o : robots) placed_robots.add(o.pose.x_m, o.pose.y_m);

  // Lights: points on the floor, clear of the walls and of every box (a box whose centre is
  // farther than its radius plus the clearance is clear).
  for (int k = 0; k < gen.lights; ++k) {
    int attempt = 0;
    for (; attempt < kAttempts; ++attempt) {
      const double x = rng.uniform(0, world.width_m), y = rng.uniform(0, world.height_m);
      if (!inside(world, x, y, gen.wall_clearance_m)) continue;
      const bool clear = placed_boxes.allClear(x, y, reach(box_radius_m + c), [&](std::size_t b) {
        return distanceToBox(x, y, world.boxes[b]) > c;
      });
      if (!clear) continue;
      Light l = gen.light;
      l.x_m = x;
      l.y_m = y;
      world.lights.push_back(l);
      placed_lights.add(x, y);
      break;
    }
    if (attempt == kAttempts) fail("light", k);
  }
  // Boxes: their circumscribed circles keep clearance from walls and boxes; they keep clearance
  // from lights and from robots given explicitly, too.
  for (int k = 0; k < gen.boxes; ++k) {
    int attempt = 0;
    for (; attempt < kAttempts; ++attempt) {
      Box b = gen.box;
      b.x_m = rng.uniform(0, world.width_m);
      b.y_m = rng.uniform(0, world.height_m);
      b.yaw_rad = gen.random_box_yaw ? rng.uniform(-std::numbers::pi, std::numbers::pi) : 0.0;
      const double r = boxRadius(b);
      if (!inside(world, b.x_m, b.y_m, r + gen.wall_clearance_m)) continue;
      const bool clear =
          placed_boxes.allClear(b.x_m, b.y_m, reach(r + box_radius_m + c),
                                [&](std::size_t j) {
                                  const Box& o = world.boxes[j];
                                  return std::hypot(o.x_m - b.x_m, o.y_m - b.y_m) >
                                         r + boxRadius(o) + c;
                                }) &&
          placed_lights.allClear(b.x_m, b.y_m, reach(r + c),
                                 [&](std::size_t j) {
                                   const Light& l = world.lights[j];
                                   return distanceToBox(l.x_m, l.y_m, b) > c;
                                 }) &&
          // Robots given explicitly are already in place.
          placed_robots.allClear(b.x_m, b.y_m, reach(r + rr + c), [&](std::size_t j) {
            const Pose& o = robots[j].pose;
            return distanceToBox(o.x_m, o.y_m, b) > rr + c;
          });
      if (!clear) continue;
      world.boxes.push_back(b);
      placed_boxes.add(b.x_m, b.y_m);
      break;
    }
    if (attempt == kAttempts) fail("box", k);
  }
  // Robots: discs clear of walls, boxes and each other; uniform random headings.
  for (int k = 0; k < gen.robots; ++k) {
    int attempt = 0;
    for (; attempt < kAttempts; ++attempt) {
      Pose pose;
      pose.x_m = rng.uniform(0, world.width_m);
      pose.y_m = rng.uniform(0, world.height_m);
      pose.yaw_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double x = pose.x_m, y = pose.y_m;
      if (!inside(world, x, y, rr + gen.wall_clearance_m)) continue;
      const bool clear =
          placed_boxes.allClear(
              x, y, reach(rr + box_radius_m + c),
              [&](std::size_t b) { return distanceToBox(x, y, world.boxes[b]) > rr + c; }) &&
          placed_robots.allClear(x, y, reach(2 * rr + c), [&](std::size_t j) {
            const Pose& o = robots[j].pose;
            return std::hypot(o.x_m - x, o.y_m - y) > 2 * rr + c;
          });
      if (!clear) continue;
      throwIfMemoryExhausted();
      RobotSpec spec = robot_template;  // (copied once placed: it holds JSON documents)
      spec.pose = pose;
      robots.push_back(std::move(spec));
      placed_robots.add(x, y);
      break;
    }
    if (attempt == kAttempts) fail("robot", k);
  }
}

}  // namespace vehicles::sim
