// Changes to a world between steps (World::setPose, moveLight, addBox): a world changed before
// its first step steps exactly as one built changed, and refused changes change nothing.
#include <catch2/catch.hpp>

#include "sim_support.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::simtest {
namespace {

const std::string kWorld = kSource + "/configs/mobbing/world.json";

void checkSameRun(World& a, World& b, int steps) {
  for (int t = 0; t < steps; ++t) {
    a.step();
    b.step();
  }
  REQUIRE(a.robotCount() == b.robotCount());
  for (int i = 0; i < static_cast<int>(a.robotCount()); ++i) {
    CHECK(a.robot(i).pose == b.robot(i).pose);  // bit for bit
    CHECK(a.robot(i).controller.state() == b.robot(i).controller.state());
  }
}

// A pose near robot 0's where the world lets robot 0 stand: the first of a few tries.
Pose freePoseNear(World& world, const Pose& start) {
  for (double d : {0.05, -0.05, 0.1, -0.1, 0.15}) {
    const Pose p{start.x_m + d, start.y_m - d, start.yaw_rad + 1.0};
    try {
      world.setPose(0, p);
      return p;
    } catch (const std::invalid_argument&) {
    }
  }
  FAIL("no free pose near robot 0");
  return start;
}

TEST_CASE("world edits: changed before the first step, a world steps as one built changed",
          "[world_edits]") {
  const Scenario original = loadScenario(kWorld, 7, 10.0);
  REQUIRE(original.world.lights.size() == 1);
  World edited = buildWorld(original, registry());
  const Pose pose = freePoseNear(edited, edited.robot(0).pose);
  edited.moveLight(0, 0.2, 0.8, 0.05);
  // A box where no robot stands: the first free spot of a row.
  Box box{.x_m = 0, .y_m = 0.93, .yaw_rad = 0.3, .size_x_m = 0.08, .size_y_m = 0.04};
  bool placed = false;
  for (double x = 0.1; x < 0.95 && !placed; x += 0.1) {
    box.x_m = x;
    try {
      edited.addBox(box);
      placed = true;
    } catch (const std::invalid_argument&) {
    }
  }
  REQUIRE(placed);

  Scenario changed = original;
  changed.robots[0].pose = pose;
  changed.world.lights[0].x_m = 0.2;
  changed.world.lights[0].y_m = 0.8;
  changed.world.lights[0].z_m = 0.05;
  changed.world.boxes.push_back(box);
  World built = buildWorld(changed, registry());
  CHECK(edited.def().boxes == built.def().boxes);
  CHECK(edited.def().lights == built.def().lights);
  checkSameRun(edited, built, 400);

  // The changes matter: the unchanged world ends elsewhere.
  World plain = buildWorld(original, registry());
  for (int t = 0; t < 400; ++t) plain.step();
  bool differs = false;
  for (int i = 0; i < static_cast<int>(plain.robotCount()); ++i) {
    differs = differs || !(plain.robot(i).pose == built.robot(i).pose);
  }
  CHECK(differs);
}

TEST_CASE("world edits: the same changes in the middle of a run give the same run",
          "[world_edits]") {
  const Scenario scenario = loadScenario(kWorld, 3, 10.0);
  World a = buildWorld(scenario, registry());
  World b = buildWorld(scenario, registry());
  for (int t = 0; t < 150; ++t) {
    a.step();
    b.step();
  }
  const double before = a.robot(1).percept.group(Symbol("light")).value[0];
  a.moveLight(0, 0.5, 0.5, 0.0);
  b.moveLight(0, 0.5, 0.5, 0.0);
  a.step();
  b.step();
  CHECK(a.robot(1).percept.group(Symbol("light")).value[0] != before);
  checkSameRun(a, b, 200);
}

TEST_CASE("world edits: a refused change changes nothing", "[world_edits]") {
  const Scenario scenario = loadScenario(kWorld, 7, 10.0);
  World world = buildWorld(scenario, registry());
  const Pose zero = world.robot(0).pose, one = world.robot(1).pose;
  CHECK_THROWS_AS(world.setPose(0, one), std::invalid_argument);               // onto robot 1
  CHECK_THROWS_AS(world.setPose(0, {-1.0, 0.5, 0.0}), std::invalid_argument);  // outside
  CHECK_THROWS_AS(world.setPose(99, zero), std::invalid_argument);
  CHECK(world.robot(0).pose == zero);
  CHECK_THROWS_AS(world.addBox({.x_m = one.x_m, .y_m = one.y_m}), std::invalid_argument);
  CHECK_THROWS_AS(world.addBox({.x_m = 0.99, .y_m = 0.5, .size_x_m = 0.1}), std::invalid_argument);
  CHECK_THROWS_AS(world.moveLight(5, 0.1, 0.1, 0.0), std::invalid_argument);
  CHECK(world.def().boxes == scenario.world.boxes);
  CHECK(world.def().lights == scenario.world.lights);

  // And the world steps as if nothing had been tried.
  World untouched = buildWorld(scenario, registry());
  checkSameRun(world, untouched, 200);
}

}  // namespace
}  // namespace vehicles::simtest
