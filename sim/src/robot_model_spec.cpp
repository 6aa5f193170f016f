// What a robot model may hold, declared once (core/params.h): robotModelFromJson checks a model
// (with its base merged in) against it, and robotModelSchema generates the JSON Schema from it.
// A sensor group's keys depend on its "kind": each registered sensor type adds its own.
#include <numbers>

#include "document_specs.h"
#include "numbers.h"
#include "vehicles/sim/robot_model.h"
#include "vehicles/sim/sensor_type.h"

namespace vehicles::sim::detail {

namespace {

ParamSpec sensorGroupSpec() {
  const ParamSpec row = param::array("", param::number("", 0, -kInf, kInf, ""), "")
                            .sized(3, 3)
                            .called("a row [input, value, noise]");
  const ParamSpec pose =
      param::object("", "a sensor pose",
                    {param::string("name", nullptr, "the sensor's name").mayBeAbsent(),
                     param::number("x_m", 0, -10, 10, "x in the robot's frame, m").requiredKey(),
                     param::number("y_m", 0, -10, 10, "y in the robot's frame, m").requiredKey(),
                     param::number("z_m", 0, 0, 10, "height above the floor, m"),
                     param::number("yaw_rad", 0, -2 * std::numbers::pi, 2 * std::numbers::pi,
                                   "the direction it faces, rad")
                         .requiredKey()},
                    "where one sensor sits and where it faces");
  std::vector<ParamSpec> kinds;
  for (const auto& [name, type] : sensorTypes().types()) {
    std::vector<ParamSpec> fields = {
        param::boolean("noise", true, "the table's noise column applies"),
        param::array("lookup_table", row,
                     "rows [input, value, noise] with increasing inputs: what a sensor reads")
            .sized(2)
            .called("a lookup table: rows [input, value, noise] with increasing inputs")
            .requiredKey(),
        param::array("sensors", pose, "the group's sensors, in order")
            .sized(1)
            .called("an array of sensor poses")
            .requiredKey()};
    for (const ParamSpec& p : type.params) fields.push_back(p);
    kinds.push_back(
        param::object(name, "a \"" + name + "\" sensor group", std::move(fields), type.doc));
  }
  return param::variant("", "kind", std::move(kinds), "a group of sensors of one kind")
      .called("a sensor group");
}

ParamSpec radioSpec() {
  const RadioModel def;
  return param::object(
      "radio", "a radio",
      {param::boolean("enabled", def.enabled, "whether the robot has a radio"),
       param::integer("channel", def.channel, -1, 1'000'000,
                      "emitter and receiver channel; -1 listens to all"),
       param::number("range_m", def.range_m, -1, kInf, "-1: infinite; else the range, m"),
       param::number("aperture_rad", def.aperture_rad, -1, 2 * std::numbers::pi,
                     "-1: omnidirectional; else the full cone angle about +x, rad"),
       param::number("loss_probability", def.loss_probability, 0, 1,
                     "each received copy lost with this probability"),
       param::boolean("blocked_by_boxes", def.blocked_by_boxes,
                      "boxes between emitter and receiver block (infra-red)"),
       param::integer("buffer_size", def.buffer_size, -1, 1'000'000,
                      "-1: unlimited; else at most this many messages a tick")},
      "the radio: range, cone, losses");
}

}  // namespace

ParamSpec robotModelSpec() {
  return param::object(
      "", "a robot model",
      {param::string("$schema", nullptr, "the schema this file follows").mayBeAbsent(),
       param::plugins(),
       param::string("base", nullptr,
                     "a robot model file (relative to this one) whose keys this one's replace, "
                     "sensor groups by name")
           .mayBeAbsent(),
       param::string("name", "robot", "the model's name"),
       param::string("description", nullptr, "what the model is").mayBeAbsent(),
       param::anyOf(
           "sources",
           {param::string("", nullptr, "").called("a string"),
            param::array("", param::string("", nullptr, ""), "").called("an array of strings")},
           "where the model's figures come from"),
       param::number("body_radius_m", 0, 1e-4, 10, "the body's radius, m").requiredKey(),
       param::number("height_m", 0, 0, 10, "the body's height, m").requiredKey(),
       param::number("wheel_radius_m", 0, 1e-4, 10, "m").requiredKey(),
       param::number("axle_length_m", 0, 1e-4, 10, "between the wheels, m").requiredKey(),
       param::number("max_wheel_speed_rad_s", 0, 0, 1e4, "rad/s").requiredKey(),
       param::map("sensors", sensorGroupSpec(), "the sensor groups, by name")
           .called("an object of sensor groups by name"),
       radioSpec(), lampSpec("lamp")},
      "a robot model: geometry, wheels, sensor groups, radio, lamp");
}

}  // namespace vehicles::sim::detail
