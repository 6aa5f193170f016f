// Braitenberg's vehicles behave as the book says, in the simulator, with the shipped scenarios
// (configs/examples) and vehicles (configs/vehicles).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "vehicles/builtins.h"
#include "vehicles/sim/scenario.h"

using namespace vehicles;
using namespace vehicles::sim;

namespace {

World load(const std::string& name) {
  static const Registry registry = builtinRegistry();
  const Scenario s = loadScenario(std::string(VEHICLES_SOURCE_DIR) + "/configs/examples/" + name);
  return buildWorld(s, registry);
}

double distanceToLight(const World& w, int robot = 0) {
  const Light& l = w.def().lights.at(0);
  const Pose& p = w.robot(robot).pose;
  return std::hypot(p.x_m - l.x_m, p.y_m - l.y_m);
}

// Angle between the robot's heading and the direction to the light, in [0, pi].
double bearingError(const World& w, int robot = 0) {
  const Light& l = w.def().lights.at(0);
  const Pose& p = w.robot(robot).pose;
  return std::abs(
      std::remainder(std::atan2(l.y_m - p.y_m, l.x_m - p.x_m) - p.yaw_rad, 2 * std::numbers::pi));
}

void run(World& w, double seconds) {
  const auto steps = static_cast<int>(std::lround(seconds / w.def().dt_s));
  for (int k = 0; k < steps; ++k) w.step();
}

}  // namespace

TEST_CASE("vehicle 2a started facing a light ends farther from it", "[vehicles]") {
  World w = load("braitenberg_2a.json");
  const double start = distanceToLight(w);
  REQUIRE(bearingError(w) < 0.1);  // the scenario starts it facing the light
  run(w, 30);
  CHECK(distanceToLight(w) > start + 0.1);
}

TEST_CASE("vehicle 2b reaches the light", "[vehicles]") {
  World w = load("braitenberg_2b.json");
  double closest = distanceToLight(w);
  for (int k = 0; k < 938; ++k) {
    w.step();
    closest = std::min(closest, distanceToLight(w));
  }
  CHECK(closest < 0.037);  // the light is under the robot's body
}

TEST_CASE("vehicle 3a comes to rest near the light, facing it", "[vehicles]") {
  World w = load("braitenberg_3a.json");
  run(w, 20);
  const Pose before = w.robot(0).pose;
  run(w, 5);
  const Pose after = w.robot(0).pose;
  CHECK(std::hypot(after.x_m - before.x_m, after.y_m - before.y_m) < 0.005);  // at rest
  CHECK(distanceToLight(w) < 0.2);
  CHECK(bearingError(w) < 0.1);
}

TEST_CASE("vehicle 3b visits the light and leaves it", "[vehicles]") {
  World w = load("braitenberg_3b.json");
  double closest = distanceToLight(w);
  for (int k = 0; k < 938; ++k) {
    w.step();
    closest = std::min(closest, distanceToLight(w));
  }
  CHECK(closest < 0.15);
  CHECK(distanceToLight(w) > closest + 0.1);
}

TEST_CASE("obstacle avoidance keeps 10 robots moving for 10 minutes without overlap",
          "[vehicles][avoidance]") {
  World w = load("avoidance_10.json");
  REQUIRE(w.robotCount() == 10);
  const double r = 0.037, tol = w.def().tolerance_m;
  // Every robot covers some ground in every 10 s window (it is neither stuck nor spinning in
  // place), and nothing overlaps at any step.
  const int window = static_cast<int>(std::lround(10.0 / w.def().dt_s));
  std::vector<double> path(10, 0.0);
  std::vector<Pose> last(10);
  for (int i = 0; i < 10; ++i) last[i] = w.robot(i).pose;
  for (int k = 1; k <= 60 * window; ++k) {
    w.step();
    for (int i = 0; i < 10; ++i) {
      const Pose& p = w.robot(i).pose;
      path[i] += std::hypot(p.x_m - last[i].x_m, p.y_m - last[i].y_m);
      last[i] = p;
      for (int j = i + 1; j < 10; ++j) {
        const Pose& q = w.robot(j).pose;
        REQUIRE(std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= 2 * r - tol);
      }
    }
    if (k % window == 0) {
      for (int i = 0; i < 10; ++i) {
        INFO("robot " << i << ", window ending at " << w.time_s() << " s");
        CHECK(path[i] > 0.05);
        path[i] = 0;
      }
    }
  }
}
