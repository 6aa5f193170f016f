// What a percept script may hold, declared once (core/params.h): perceptsFromScript checks a
// script against it and reads the values with their defaults, and perceptScriptSchema is
// generated from it. Defaults come from the structs they fill (Percept, Message).
#include "script_spec.h"

#include <limits>

#include "vehicles/core/types.h"

namespace vehicles::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The largest integer a JSON Schema validator (a double) holds exactly is 2^53; 9e15 is below.
constexpr double kMaxSeed = 9e15;

ParamSpec groupSpec() {
  return param::object(
      "", "a sensor group",
      {param::numbers("yaw_rad", nullptr, -10, 10, "the sensors' yaw angles, rad").requiredKey(),
       param::numbers("y_m", nullptr, -kInf, kInf, "the sensors' y, m, one per yaw (default 0)")
           .mayBeAbsent(),
       param::numbers("x_m", nullptr, -kInf, kInf, "the sensors' x, m, one per yaw (default 0)")
           .mayBeAbsent()},
      "a sensor group's poses: yaw angles and positions, one per sensor");
}

ParamSpec messageSpec() {
  const Message def;
  return param::anyOf(
      "",
      {param::string("", nullptr, "the payload (from no sender, on channel 1)")
           .called("a payload string"),
       param::object(
           "", "a message",
           {param::string("payload", nullptr, "what the message says").requiredKey(),
            param::integer("sender", def.sender, -1, 1e9, "the emitter's robot id (-1: none)"),
            param::number("distance_m", def.distance_m, 0, 1e9, "the emitter's distance, m"),
            param::integer("channel", def.channel, 0, 1e9, "the channel it came on")},
           "a message with its sender, distance and channel")},
      "a message delivered in this tick");
}

ParamSpec tickSpec(const std::vector<std::string>& groups) {
  std::vector<ParamSpec> raw;
  std::vector<ParamSpec> fields = {
      param::integer("repeat", 1, 1, 1e6, "how many ticks this one stands for"),
      param::array("inbox", messageSpec(), "the messages delivered in this tick (only)")};
  for (const std::string& g : groups) {
    raw.push_back(groupRawSpec(g).mayBeAbsent());
    fields.push_back(groupValuesSpec(g).mayBeAbsent());
  }
  fields.push_back(param::object("raw", "the raw values of a tick", std::move(raw),
                                 "raw values of the groups (default: the values)"));
  return param::object("", "a tick", std::move(fields),
                       "one control step: the values of the groups it names (the others keep "
                       "theirs), its inbox");
}

}  // namespace

ParamSpec groupValuesSpec(std::string name) {
  return param::numbers(std::move(name), nullptr, 0, 1, "the group's values, one per sensor");
}

ParamSpec groupRawSpec(std::string name) {
  return param::numbers(std::move(name), nullptr, -kInf, kInf,
                        "the group's raw values, one per sensor");
}

ParamSpec perceptScriptSpec(const std::vector<std::string>& groups) {
  const Percept def;
  return param::object(
      "", "a percept script",
      {param::string("$schema", nullptr, "the schema this file follows").mayBeAbsent(),
       param::plugins(),
       param::string("description", nullptr, "what the script tries").mayBeAbsent(),
       param::number("dt_s", 0.032, 1e-6, 1e6, "the time between ticks, s"),
       param::integer("robot_id", def.robot_id, 0, 1e9, "the robot's id"),
       param::integer("seed", static_cast<long long>(def.seed), 0, kMaxSeed, "the run's seed"),
       param::map("groups", groupSpec(), "the sensor groups, by name, with their poses"),
       param::array("ticks", tickSpec(groups), "the ticks, in order").requiredKey()},
      "a scripted percept sequence for `vehicles decide`");
}

}  // namespace vehicles::detail
