// Tutorial 3: the same behaviours under two arbiters, on the same world with the same seed.
// Two controllers differ only in how they fuse love, obstacle avoidance and cruise
// (subsumption vs weighted fusion); both drive five e-pucks in the cluttered arena of
// configs/compare/cluttered.json for 30 s, and the program prints what differs. For many
// worlds with statistics, see `vehicles compare configs/compare/seeker_arbiters.json`.
#include <cmath>
#include <cstdio>
#include <string>

#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/sim/scenario.h"

namespace {

struct Outcome {
  double distance_m = 0.0;       // path length, mean over robots
  int collisions = 0;            // contacts that began
  double closest_light_m = 1e9;  // closest approach of any robot to the light
};

Outcome drive(const vehicles::Registry& registry, const vehicles::Json& arbiter) {
  const std::string file = std::string(VEHICLES_SOURCE_DIR) + "/configs/compare/cluttered.json";
  vehicles::Json scenario = vehicles::loadJsonFile(file);
  // The shipped seeker's behaviours, with the arbiter under test.
  vehicles::Json vehicle =
      vehicles::loadJsonFile(std::string(VEHICLES_SOURCE_DIR) + "/configs/compare/seeker.json");
  vehicle["controller"]["arbiter"] = arbiter;
  scenario["vehicle"] = vehicle;
  const vehicles::sim::Scenario s = vehicles::sim::scenarioFromJson(scenario, file, 42, 30.0);
  vehicles::sim::World world = vehicles::sim::buildWorld(s, registry);

  Outcome out;
  const auto& light = s.world.lights.at(0);
  const auto steps = static_cast<int>(std::lround(s.duration_s / s.world.dt_s));
  for (int k = 0; k < steps; ++k) {
    std::vector<vehicles::sim::Pose> before;
    for (std::size_t i = 0; i < world.robotCount(); ++i) before.push_back(world.robot(int(i)).pose);
    world.step();
    for (const auto& e : world.events())
      out.collisions += e.kind == vehicles::sim::Event::Kind::Collision;
    for (std::size_t i = 0; i < world.robotCount(); ++i) {
      const auto& p = world.robot(int(i)).pose;
      out.distance_m += std::hypot(p.x_m - before[i].x_m, p.y_m - before[i].y_m) /
                        static_cast<double>(world.robotCount());
      out.closest_light_m =
          std::min(out.closest_light_m, std::hypot(p.x_m - light.x_m, p.y_m - light.y_m));
    }
  }
  return out;
}

}  // namespace

int main() {
  const vehicles::Registry registry = vehicles::builtinRegistry();
  const Outcome a = drive(
      registry,
      vehicles::Json::parse(R"({"type": "subsumption", "layers": ["avoid", "love", "cruise"]})"));
  const Outcome b = drive(
      registry,
      vehicles::Json::parse(R"({"type": "weighted", "inputs": ["avoid", "love", "cruise"]})"));
  std::printf("%-26s %12s %12s %12s\n", "", "subsumption", "weighted", "difference");
  std::printf("%-26s %12.3f %12.3f %+12.3f\n", "distance per robot (m)", a.distance_m, b.distance_m,
              b.distance_m - a.distance_m);
  std::printf("%-26s %12d %12d %+12d\n", "collisions", a.collisions, b.collisions,
              b.collisions - a.collisions);
  std::printf("%-26s %12.3f %12.3f %+12.3f\n", "closest to the light (m)", a.closest_light_m,
              b.closest_light_m, b.closest_light_m - a.closest_light_m);
  return 0;
}
