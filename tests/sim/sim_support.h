// Helpers shared by the sensor, radio and scenario tests: the built-in registry, controllers that
// read no sensors (one idle, one that sends every tick), inline robot models and small worlds.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/sim/robot_model.h"
#include "vehicles/sim/world.h"

namespace vehicles::simtest {

using namespace vehicles::sim;

// The repository, and the (not existing) file in configs/examples that scenarios given inline
// are attributed to, so that relative paths resolve as they would for a shipped example.
inline const std::string kSource = VEHICLES_SOURCE_DIR;
inline const std::string kInlineFile = kSource + "/configs/examples/inline_test.json";

// Distance from a point to an oriented box's surface (0 inside), computed independently of the
// library, as the oracle of collision and placement tests.
inline double pointBoxDistance(double x, double y, const Box& b) {
  const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
  const double lx = c * (x - b.x_m) + s * (y - b.y_m);
  const double ly = -s * (x - b.x_m) + c * (y - b.y_m);
  return std::hypot(std::max(std::abs(lx) - 0.5 * b.size_x_m, 0.0),
                    std::max(std::abs(ly) - 0.5 * b.size_y_m, 0.0));
}

// The registry of built-in types, built once.
inline const Registry& registry() {
  static const Registry r = builtinRegistry();
  return r;
}

// A controller that reads no sensors and stands still.
inline const char* const kIdleController =
    R"({"behaviors": {"c": {"type": "cruise", "speed": 0}}, "arbiter": "c"})";

inline Controller idleController() {
  return Controller::fromJson(Json::parse(kIdleController), registry());
}

// A controller that stands still and sends `payload` every tick (on channel 1, or `channel`).
inline Controller senderController(const std::string& payload = "hi", int channel = -1) {
  Json send = channel < 0 ? Json(payload) : Json{{"payload", payload}, {"channel", channel}};
  Json config = Json::parse(R"({"behaviors": {"c": {"type": "cruise", "speed": 0}},
      "arbiter": {"type": "state_machine", "initial": "a",
                  "states": {"a": {"arbiter": "c", "while": [{"send": null}]}}}})");
  config["arbiter"]["states"]["a"]["while"][0]["send"] = send;
  return Controller::fromJson(config, registry());
}

// The e-puck proximity lookup table (cyberbotics/webots, E-puckDistanceSensor.proto):
// slant distance (m) -> value, relative sigma.
inline Json epuckProximityTable() {
  return Json::parse(R"([[0.0, 4095, 0.002], [0.005, 2133.33, 0.003], [0.01, 1465.73, 0.007],
      [0.015, 601.46, 0.0406], [0.02, 383.84, 0.01472], [0.03, 234.93, 0.0241],
      [0.04, 158.03, 0.0287], [0.05, 120, 0.04225], [0.06, 104.09, 0.03065],
      [0.07, 67.19, 0.04897]])");
}

// A robot model with one group `name` holding one sensor at (x, 0, z) facing forward.
inline Json oneSensorModel(const std::string& name, const std::string& kind, const Json& table,
                           double sensor_x_m, double sensor_z_m, double body_radius_m) {
  Json sensor = {{"x_m", sensor_x_m}, {"y_m", 0.0}, {"z_m", sensor_z_m}, {"yaw_rad", 0.0}};
  Json group = {{"kind", kind}, {"noise", false}, {"lookup_table", table}};
  group["sensors"] = Json::array({sensor});
  Json model = {{"name", "probe"},        {"body_radius_m", body_radius_m},
                {"height_m", 0.045},      {"wheel_radius_m", 0.02},
                {"axle_length_m", 0.052}, {"max_wheel_speed_rad_s", 6.28}};
  model["sensors"] = Json::object();
  model["sensors"][name] = group;
  return model;
}

// A model with no sensors, e-puck body (radius 0.037 m, height 0.045 m), and the given radio
// settings (a JSON object, {} for the defaults).
inline Json radioModel(const Json& radio = Json::object()) {
  Json model = {{"name", "radio"},        {"body_radius_m", 0.037},
                {"height_m", 0.045},      {"wheel_radius_m", 0.02},
                {"axle_length_m", 0.052}, {"max_wheel_speed_rad_s", 6.28}};
  model["sensors"] = Json::object();
  model["radio"] = radio;
  return model;
}

inline std::shared_ptr<const RobotModel> makeModel(const Json& document) {
  return std::make_shared<const RobotModel>(robotModelFromJson(document, "<test>"));
}

// A world of the given size with the given boxes and lights.
inline WorldDef worldDef(double width_m = 1.0, double height_m = 1.0, std::vector<Box> boxes = {},
                         std::vector<Light> lights = {}) {
  WorldDef def;
  def.width_m = width_m;
  def.height_m = height_m;
  def.boxes = std::move(boxes);
  def.lights = std::move(lights);
  return def;
}

}  // namespace vehicles::simtest
