// The kinds of condition and action a state machine's transitions and rules use, declared once
// (their keys, types, ranges and docs): `vehicles list`, the reference, the schema's "condition"
// and the actions' properties come from them, and parseCondition takes each kind's keys from
// them.
#include <limits>

#include "condition_builtins.h"
#include "vehicles/core/condition.h"
#include "vehicles/core/registry.h"

namespace vehicles {

namespace {

// The parameter without its default: required, or (optional) one that may be left out.
ParamSpec withoutDefault(ParamSpec p, bool optional) {
  p.default_value = nullptr;
  p.optional = optional;
  return p;
}

// The statistics a sensor condition may compare (its keys besides "sensor").
// (a function: other files' static objects read it while they are initialised)
const std::vector<std::string>& statistics() {
  static const std::vector<std::string> names = {"max_above",   "max_below",  "mean_above",
                                                 "mean_below",  "left_above", "left_below",
                                                 "right_above", "right_below"};
  return names;
}

// A condition's name or payload: a non-empty string.
ParamSpec name(std::string key, std::string doc) {
  return param::string(std::move(key), Json(), std::move(doc)).alsoInSchema({{"minLength", 1}});
}

Json conditionRef() { return {{"$ref", "#/definitions/condition"}}; }

std::vector<TypeInfo> makeBuiltinConditionKinds() {
  const auto kind = [](std::string name, std::string doc, std::vector<ParamSpec> params) {
    return TypeInfo{.name = std::move(name), .doc = std::move(doc), .params = std::move(params)};
  };
  std::vector<ParamSpec> sensor = {name("sensor", "the sensor group read")};
  for (const auto& stat : statistics()) {
    sensor.push_back(withoutDefault(
        param::number(stat, 0.0, 0.0, 1.0, "threshold of the statistic, strict (give exactly one)"),
        true));
  }
  ParamSpec channel = param::integer("channel", -1, -1, 1000000, "only this channel; -1 any");
  return {
      kind("received", "a message with this payload is in this tick's inbox",
           {name("received", "the payload"), channel}),
      kind("sent", "this robot has sent the payload before (in an earlier action)",
           {name("sent", "the payload")}),
      kind("sensor",
           "a statistic of the group's normalised values is above / below a level: max, mean, "
           "left (max over y > 0 sensors), right (max over y < 0)",
           sensor),
      kind("in_state_for_s", "the state machine has been in its state for at least this long",
           {withoutDefault(
               param::number("in_state_for_s", 0.0, 0.0, std::numeric_limits<double>::infinity(),
                             "time in the current state, s"),
               false)}),
      kind("flag", "the flag is set", {name("flag", "the flag's name")}),
      kind("all", "every condition of the array holds",
           {param::json("all", Json(),
                        {{"type", "array"}, {"minItems", 1}, {"items", conditionRef()}},
                        "a non-empty array of conditions")}),
      kind("any", "some condition of the array holds",
           {param::json("any", Json(),
                        {{"type", "array"}, {"minItems", 1}, {"items", conditionRef()}},
                        "a non-empty array of conditions")}),
      kind("not", "the condition does not hold",
           {param::json("not", Json(), conditionRef(), "a condition")}),
  };
}

std::vector<TypeInfo> makeBuiltinActionKinds() {
  const Json text = {{"type", "string"}, {"minLength", 1}};
  const Json message = {
      {"anyOf",
       {text,
        {{"type", "object"},
         {"required", {"payload"}},
         {"additionalProperties", false},
         {"properties",
          {{"payload", text}, {"channel", {{"type", "integer"}, {"minimum", 0}}}}}}}}};
  const Json names = {{"anyOf", {text, {{"type", "array"}, {"items", text}}}}};
  const auto kind = [](std::string name, std::string doc, ParamSpec param) {
    return TypeInfo{.name = std::move(name), .doc = std::move(doc), .params = {std::move(param)}};
  };
  // (in this order on a transition or a "while" rule: send, set, clear)
  return {kind("send", "sends messages (first of the three actions)",
               param::json("send", Json(),
                           {{"anyOf", {message, {{"type", "array"}, {"items", message}}}}},
                           "a payload, {\"payload\": p, \"channel\": n} (channel 1 by "
                           "default), or an array of them")),
          kind("set", "sets flags (after send)",
               param::json("set", Json(), names, "a flag name or an array of them")),
          kind("clear", "clears flags (after set)",
               param::json("clear", Json(), names, "a flag name or an array of them"))};
}

}  // namespace

const std::vector<TypeInfo>& builtinConditionKinds() {
  static const std::vector<TypeInfo> kinds = makeBuiltinConditionKinds();
  return kinds;
}

const std::vector<TypeInfo>& builtinActionKinds() {
  static const std::vector<TypeInfo> kinds = makeBuiltinActionKinds();
  return kinds;
}

std::vector<TypeInfo> conditionKinds() {
  std::vector<TypeInfo> out = builtinConditionKinds();
  for (const auto& [name, type] : conditionTypes().types()) out.push_back(type.info);
  return out;
}

std::vector<TypeInfo> actionKinds() {
  std::vector<TypeInfo> out = builtinActionKinds();
  for (const auto& [name, type] : actionTypes().types()) out.push_back(type.info);
  return out;
}

Json conditionSchema() {
  // One object per kind, of exactly its keys (a condition carries no "doc").
  Json kinds = Json::array();
  for (const TypeInfo& kind : conditionKinds()) {
    ParamSpec object{.type = ParamType::Object, .doc = kind.doc, .fields = kind.params};
    Json s = paramSchema(object);
    if (kind.name == "sensor") {  // exactly one statistic
      for (const auto& stat : statistics()) s["oneOf"].push_back({{"required", {stat}}});
    }
    kinds.push_back(std::move(s));
  }
  return {{"description", "a condition (see docs/architecture.md#conditions-and-actions)"},
          {"oneOf", std::move(kinds)}};
}

Json actionProperties() {
  Json out = Json::object();
  for (const TypeInfo& kind : actionKinds()) out[kind.name] = paramSchema(kind.params.front());
  return out;
}

}  // namespace vehicles
