// Sensor types are registered (sensor_type.h): an unknown kind is refused with the known ones
// listed, a type registered by a test is read like the built-ins, ground sensors read the floor
// patches under them, lamps carried by robots light the other robots' sensors, and a robot model
// may start from a base model.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim_support.h"
#include "vehicles/core/errors.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/sim/sensor_type.h"

using namespace vehicles;
using namespace vehicles::sim;
using namespace vehicles::simtest;
using Catch::Contains;
using Catch::Matchers::WithinAbs;
namespace fs = std::filesystem;

namespace {

// One group of `kind` with a two-row table and one sensor ahead of the centre.
Json modelWith(const Json& group) {
  Json m = Json::parse(R"({"name": "probe", "body_radius_m": 0.037, "height_m": 0.045,
    "wheel_radius_m": 0.02, "axle_length_m": 0.052, "max_wheel_speed_rad_s": 6.28})");
  m["sensors"]["probe"] = group;
  return m;
}

// A scenario with the given robot model and robots, an idle controller.
World worldOf(const Json& model, const Json& robots, const Json& extra = Json::object()) {
  Json doc = {{"arena", {{"width_m", 1.0}, {"height_m", 1.0}}},
              {"robot", model},
              {"vehicle", Json::parse(kIdleController)},
              {"robots", robots}};
  doc.update(extra);
  return buildWorld(scenarioFromJson(doc, kInlineFile), registry());
}

}  // namespace

TEST_CASE("sensor types: an unknown kind is refused at its pointer with the known kinds",
          "[sensor_types]") {
  const Json model = modelWith(Json::parse(
      R"({"kind": "lihgt", "lookup_table": [[0, 0, 0], [1, 1, 0]], "sensors": [{"x_m": 0, "y_m": 0, "yaw_rad": 0}]})"));
  try {
    robotModelFromJson(model, "m.json");
    FAIL("an unknown kind was accepted");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "m.json");
    CHECK(e.pointer() == "/sensors/probe/kind");
    CHECK_THAT(e.expected(), Contains("ground, light, proximity"));
    CHECK_THAT(e.found(), Contains("did you mean \"light\""));
  }
  // A type's own parameter is checked as a behaviour's is; another type's is unknown there.
  Json bad = modelWith(Json::parse(
      R"({"kind": "light", "occlusion": 3, "lookup_table": [[0, 0, 0], [1, 1, 0]], "sensors": [{"x_m": 0, "y_m": 0, "yaw_rad": 0}]})"));
  CHECK_THROWS_WITH(robotModelFromJson(bad, "m.json"), Contains("/sensors/probe/occlusion"));
  bad["sensors"]["probe"].erase("occlusion");
  bad["sensors"]["probe"]["elevation_rad"] = 0.1;
  CHECK_THROWS_WITH(robotModelFromJson(bad, "m.json"), Contains("elevation_rad"));
}

TEST_CASE("sensor types: a registered type is read like the built-ins", "[sensor_types]") {
  // The test's type reads the robot's heading, in [0, 2 pi), from a table that maps it to itself.
  if (!sensorTypes().find("test_heading")) {
    SensorType t;
    t.name = "test_heading";
    t.doc = "the robot's heading (rad)";
    t.params = {param::number("offset_rad", 0.0, -10, 10, "added to the heading (rad)")};
    t.stimulus = [](const SensingContext& c, const SensorGroupModel& g, double* out) {
      for (std::size_t n = 0; n < g.sensors.size(); ++n) {
        out[n] = c.pose().yaw_rad + g.number("offset_rad", 0.0);
      }
    };
    sensorTypes().add(t);
  }
  CHECK_THROWS_AS(sensorTypes().add(proximitySensorType()), std::logic_error);
  const Json model = modelWith(Json::parse(R"({"kind": "test_heading", "offset_rad": 0.5,
    "noise": false, "lookup_table": [[0, 0, 0], [7, 7, 0]],
    "sensors": [{"x_m": 0, "y_m": 0, "yaw_rad": 0}, {"x_m": 0.01, "y_m": 0, "yaw_rad": 0}]})"));
  World world = worldOf(model, Json::parse(R"([{"x_m": 0.5, "y_m": 0.5, "yaw_rad": 1.25}])"));
  world.sense();
  const SensorGroup& g = world.robot(0).percept.group("probe");
  REQUIRE(g.size() == 2);
  CHECK(g.raw[0] == 1.75);
  CHECK(g.raw[1] == 1.75);
  CHECK_THAT(g.value[0], WithinAbs(1.75 / 7, 1e-15));
}

TEST_CASE("sensor types: ground sensors read the floor patch under them", "[sensor_types]") {
  const Json model = modelWith(Json::parse(R"({"kind": "ground", "noise": false,
    "lookup_table": [[0, 1000, 0], [0.016, 300, 0]],
    "sensors": [{"x_m": 0.03, "y_m": 0.01, "z_m": 0.0033, "yaw_rad": 0},
                {"x_m": 0.03, "y_m": -0.01, "z_m": 0.0033, "yaw_rad": 0}]})"));
  // A black disc under the left sensor only, and a grey square over it with the right one in
  // it; a later patch covers an earlier one.
  const Json floor = Json::parse(R"({"floor": {"grey": 1.0, "patches": [
    {"x_m": 0.53, "y_m": 0.515, "radius_m": 0.008, "grey": 0.0},
    {"x_m": 0.53, "y_m": 0.48, "size_x_m": 0.02, "size_y_m": 0.02, "yaw_rad": 0.3, "grey": 0.5}]}})");
  World world = worldOf(model, Json::parse(R"([{"x_m": 0.5, "y_m": 0.5, "yaw_rad": 0}])"), floor);
  world.sense();
  const SensorGroup& g = world.robot(0).percept.group("probe");
  const auto expected = [](double grey) {
    const double d = 0.0033 / (0.2 + 0.8 * grey);  // effective distance
    return d >= 0.016 ? 300.0 : 1000.0 - 700.0 * d / 0.016;
  };
  CHECK_THAT(g.raw[0], WithinAbs(expected(0.0), 1e-9));  // black: as far as the table goes
  CHECK(g.raw[0] == 300.0);
  CHECK(g.value[0] == 0.0);  // black is "nothing"
  CHECK_THAT(g.raw[1], WithinAbs(expected(0.5), 1e-9));
  // Turned round, the sensors are off both patches: white.
  World turned =
      worldOf(model, Json::parse(R"([{"x_m": 0.5, "y_m": 0.5, "yaw_rad": 3.14159}])"), floor);
  turned.sense();
  const SensorGroup& w = turned.robot(0).percept.group("probe");
  CHECK_THAT(w.raw[0], WithinAbs(expected(1.0), 1e-9));
  CHECK_THAT(w.raw[0], WithinAbs(855.625, 1e-9));
  // A patch is a disc or a rectangle, not both; a ground sensor needs a height.
  Json both = floor;
  both["floor"]["patches"][0]["size_x_m"] = 0.1;
  CHECK_THROWS_WITH(worldOf(model, Json::array(), both), Contains("/floor/patches/0/size_x_m"));
  Json flat = model;
  flat["sensors"]["probe"]["sensors"][0]["z_m"] = 0;
  CHECK_THROWS_WITH(robotModelFromJson(flat, "m.json"), Contains("/sensors/probe/sensors/0/z_m"));
}

TEST_CASE("sensor types: a lamp lights the other robots' sensors, not its own", "[sensor_types]") {
  // One light sensor facing forward; robot 0 faces robot 1, which carries a lamp.
  const Json model = modelWith(Json::parse(R"({"kind": "light", "noise": false,
    "lookup_table": [[0, 0, 0], [10, 10, 0]],
    "sensors": [{"x_m": 0.03, "y_m": 0, "z_m": 0.03, "yaw_rad": 0}]})"));
  const Json robots = Json::parse(R"([
    {"x_m": 0.3, "y_m": 0.5, "yaw_rad": 0},
    {"x_m": 0.7, "y_m": 0.5, "yaw_rad": 3.14159, "lamp": {"z_m": 0.03, "intensity": 0.5, "attenuation": [0, 0, 1]}}])");
  World world = worldOf(model, robots, Json::parse(R"({"ambient_irradiance": 1.0})"));
  world.sense();
  const double own = world.robot(1).percept.group("probe").raw[0];
  const double lit = world.robot(0).percept.group("probe").raw[0];
  CHECK(own == 1.0);                  // its own lamp does not count: the ambient only
  const double d = 0.7 - 0.3 - 0.03;  // sensor to lamp, straight ahead, at the lamp's height
  CHECK_THAT(lit, WithinAbs(1.0 + 0.5 / (d * d), 1e-9));
  // A box between them blocks the lamp's direct term.
  World blocked = worldOf(
      model, robots, Json::parse(R"({"ambient_irradiance": 1.0, "boxes": [{"x_m": 0.5, "y_m": 0.5,
                "size_x_m": 0.05, "size_y_m": 0.3, "height_m": 0.1}]})"));
  blocked.sense();
  CHECK(blocked.robot(0).percept.group("probe").raw[0] == 1.0);
  // The lamp moves with its robot.
  world.setCommand(1, {1.0, 1.0});
  for (int k = 0; k < 5; ++k) world.act();
  world.sense();
  const double nearer = world.robot(0).percept.group("probe").raw[0];
  const double x1 = world.robot(1).pose.x_m;
  CHECK(x1 < 0.7);
  const double dn = x1 - 0.3 - 0.03;
  CHECK_THAT(nearer, WithinAbs(1.0 + 0.5 / (dn * dn), 1e-6));
}

TEST_CASE("sensor types: a robot model starts from a base, and a base's mistake names its file",
          "[sensor_types]") {
  const std::string ground = kSource + "/configs/robots/epuck_ground.json";
  const RobotModel m = robotModelFromJson(loadJsonFile(ground), ground);
  REQUIRE(m.group("ground"));
  REQUIRE(m.group("proximity"));
  REQUIRE(m.group("light"));
  CHECK(m.group("ground")->kind() == "ground");
  CHECK(m.body_radius_m == 0.037);
  CHECK(m.group("ground")->raw_none == 300);
  // A bad key in the derived file is its own; a missing base is named where it was asked for.
  Json derived = {{"base", "epuck.json"}, {"name", "x"}, {"body_radius_m", -1}};
  try {
    robotModelFromJson(derived, ground);
    FAIL("a negative radius was accepted");
  } catch (const ConfigError& e) {
    CHECK(e.file() == ground);
    CHECK(e.pointer() == "/body_radius_m");
  }
  derived = {{"base", "no_such_model.json"}};
  try {
    robotModelFromJson(derived, ground);
    FAIL("a missing base was accepted");
  } catch (const ConfigError& e) {
    CHECK(e.file() == ground);
    CHECK(e.pointer() == "/base");
    CHECK_THAT(e.expected(), Contains("no_such_model.json"));
  }
  // A mistake in a key that came from the base is reported in the base's file; one in the
  // derived file's own group, in that file.
  const fs::path dir = fs::temp_directory_path() / "vehicles_test_base_model";
  fs::create_directories(dir);
  Json base = loadJsonFile(kSource + "/configs/robots/epuck.json");
  base["radio"]["channel"] = "one";
  std::ofstream(dir / "base.json") << base.dump();
  const std::string derived_file = (dir / "derived.json").string();
  try {
    robotModelFromJson({{"base", "base.json"}, {"name", "derived"}}, derived_file);
    FAIL("a bad channel in the base was accepted");
  } catch (const ConfigError& e) {
    CHECK(e.file() == (dir / "base.json").string());
    CHECK(e.pointer() == "/radio/channel");
  }
  try {
    robotModelFromJson({{"base", "base.json"}, {"sensors", {{"light", {{"kind", "light"}}}}}},
                       derived_file);
    FAIL("a group without its table was accepted");
  } catch (const ConfigError& e) {
    CHECK(e.file() == derived_file);
    CHECK(e.pointer() == "/sensors/light/lookup_table");
  }
  fs::remove_all(dir);
}
