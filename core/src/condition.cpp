#include "vehicles/core/condition.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"

namespace vehicles {

namespace {

const std::vector<std::string> kDiscriminators = {"received", "sent", "sensor", "in_state_for_s",
                                                  "flag",     "all",  "any",    "not"};
const std::vector<std::string> kStatistics = {"max_above",   "max_below",  "mean_above",
                                              "mean_below",  "left_above", "left_below",
                                              "right_above", "right_below"};

class Received : public Condition {
 public:
  Received(Symbol payload, int channel) : payload_(payload), channel_(channel) {}
  bool holds(const ConditionContext& c) const override {
    return std::any_of(c.percept.inbox.begin(), c.percept.inbox.end(), [&](const Message& m) {
      return m.payload == payload_ && (channel_ < 0 || m.channel == channel_);
    });
  }

 private:
  Symbol payload_;
  int channel_;  // -1: any channel
};

class Sent : public Condition {
 public:
  explicit Sent(Symbol payload) : payload_(payload) {}
  bool holds(const ConditionContext& c) const override { return c.memory.sent.contains(payload_); }

 private:
  Symbol payload_;
};

class FlagSet : public Condition {
 public:
  explicit FlagSet(Symbol flag) : flag_(flag) {}
  bool holds(const ConditionContext& c) const override { return c.memory.flags.contains(flag_); }

 private:
  Symbol flag_;
};

class InStateFor : public Condition {
 public:
  explicit InStateFor(double seconds) : seconds_(seconds) {}
  bool holds(const ConditionContext& c) const override { return c.time_in_state_s >= seconds_; }

 private:
  double seconds_;
};

class SensorThreshold : public Condition {
 public:
  enum class Stat { Max, Mean, Left, Right };
  SensorThreshold(const std::string& group, Stat stat, bool above, double level)
      : group_(group), stat_(stat), above_(above), level_(level) {}

  bool holds(const ConditionContext& c) const override {
    const SensorGroup& g = c.percept.group(group_);
    double v = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i < g.value.size(); ++i) {
      const double y = i < g.y_m.size() ? g.y_m[i] : 0.0;
      if ((stat_ == Stat::Left && !(y > 0)) || (stat_ == Stat::Right && !(y < 0))) continue;
      v = stat_ == Stat::Mean ? v + g.value[i] : std::max(v, g.value[i]);
      ++count;
    }
    if (stat_ == Stat::Mean && count) v /= static_cast<double>(count);
    return above_ ? v > level_ : v < level_;
  }
  void collectGroups(std::vector<std::string>& out) const override { out.push_back(group_.text()); }

 private:
  Symbol group_;
  Stat stat_;
  bool above_;
  double level_;
};

class Combination : public Condition {
 public:
  enum class Kind { All, Any, Not };
  Combination(Kind kind, std::vector<std::unique_ptr<Condition>> parts)
      : kind_(kind), parts_(std::move(parts)) {}
  bool holds(const ConditionContext& c) const override {
    auto holds = [&](const auto& p) { return p->holds(c); };
    switch (kind_) {
      case Kind::All:
        return std::all_of(parts_.begin(), parts_.end(), holds);
      case Kind::Any:
        return std::any_of(parts_.begin(), parts_.end(), holds);
      case Kind::Not:
        return !parts_.front()->holds(c);
    }
    return false;
  }
  void collectGroups(std::vector<std::string>& out) const override {
    for (const auto& p : parts_) p->collectGroups(out);
  }

 private:
  Kind kind_;
  std::vector<std::unique_ptr<Condition>> parts_;
};

std::string nonEmptyString(const Json& v, const JsonPointer& where, const std::string& what) {
  std::string s = readString(v, where, what);
  if (s.empty()) throw ConfigError("", where.to_string(), what, "an empty string");
  return s;
}

int readChannel(const Json& v, const JsonPointer& where) {
  try {
    return static_cast<int>(readInteger(v, where, -1, 1000000));
  } catch (const ConfigError&) {
    throw ConfigError("", where.to_string(), "a channel number (an integer >= -1; -1 is any)",
                      describe(v));
  }
}

std::vector<Symbol> readNames(const Json& v, const JsonPointer& where) {
  const std::string what = "a flag name or an array of flag names";
  std::vector<Symbol> out;
  if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      out.emplace_back(nonEmptyString(v[i], where / i, what));
    }
  } else {
    out.emplace_back(nonEmptyString(v, where, what));
  }
  return out;
}

OutgoingMessage readMessage(const Json& v, const JsonPointer& where) {
  if (v.is_string()) return {1, Symbol(nonEmptyString(v, where, "a non-empty payload"))};
  requireObject(v, where, "a payload string or {\"payload\": ..., \"channel\": n}");
  rejectUnknownKeys(v, where, {"payload", "channel"}, "a message");
  if (!v.contains("payload")) {
    throw ConfigError("", (where / "payload").to_string(), "a payload string", "no such key");
  }
  OutgoingMessage m{1,
                    Symbol(nonEmptyString(v["payload"], where / "payload", "a non-empty payload"))};
  if (v.contains("channel")) {
    m.channel = readChannel(v["channel"], where / "channel");
    if (m.channel < 0) {
      throw ConfigError("", (where / "channel").to_string(), "a channel to send on (>= 0)",
                        describe(v["channel"]));
    }
  }
  return m;
}

}  // namespace

std::unique_ptr<Condition> parseCondition(const Json& value, const JsonPointer& where) {
  const std::string what =
      "a condition: an object with one of the keys " + joinNames(kDiscriminators);
  requireObject(value, where, what);
  std::string kind;
  for (const auto& key : kDiscriminators) {
    if (!value.contains(key)) continue;
    if (!kind.empty()) {
      throw ConfigError("", (where / key).to_string(),
                        "one condition per object (combine with \"all\" or \"any\")",
                        "both \"" + kind + "\" and \"" + key + "\"");
    }
    kind = key;
  }
  if (kind.empty()) {
    if (value.empty()) throw ConfigError("", where.to_string(), what, describe(value));
    rejectUnknownKeys(value, where, kDiscriminators, "a condition");
  }
  const JsonPointer at = where / kind;
  const Json& arg = value[kind];

  if (kind == "received") {
    rejectUnknownKeys(value, where, {"received", "channel"}, "a \"received\" condition");
    const int channel =
        value.contains("channel") ? readChannel(value["channel"], where / "channel") : -1;
    return std::make_unique<Received>(Symbol(nonEmptyString(arg, at, "a payload string")), channel);
  }
  if (kind == "sent") {
    rejectUnknownKeys(value, where, {"sent"}, "a \"sent\" condition");
    return std::make_unique<Sent>(Symbol(nonEmptyString(arg, at, "a payload string")));
  }
  if (kind == "flag") {
    rejectUnknownKeys(value, where, {"flag"}, "a \"flag\" condition");
    return std::make_unique<FlagSet>(Symbol(nonEmptyString(arg, at, "a flag name")));
  }
  if (kind == "in_state_for_s") {
    rejectUnknownKeys(value, where, {"in_state_for_s"}, "an \"in_state_for_s\" condition");
    return std::make_unique<InStateFor>(
        readNumber(arg, at, 0.0, std::numeric_limits<double>::infinity()));
  }
  if (kind == "sensor") {
    std::vector<std::string> allowed = kStatistics;
    allowed.insert(allowed.begin(), "sensor");
    rejectUnknownKeys(value, where, allowed, "a \"sensor\" condition");
    const std::string group = nonEmptyString(arg, at, "a sensor group name");
    std::string stat;
    for (const auto& key : kStatistics) {
      if (!value.contains(key)) continue;
      if (!stat.empty()) {
        throw ConfigError("", (where / key).to_string(), "one statistic per sensor condition",
                          "both \"" + stat + "\" and \"" + key + "\"");
      }
      stat = key;
    }
    if (stat.empty()) {
      throw ConfigError("", where.to_string(), "one of the keys " + joinNames(kStatistics),
                        "none of them");
    }
    const double level = readNumber(value[stat], where / stat, 0.0, 1.0);
    const auto prefix = stat.substr(0, stat.find('_'));
    const auto s = prefix == "max"    ? SensorThreshold::Stat::Max
                   : prefix == "mean" ? SensorThreshold::Stat::Mean
                   : prefix == "left" ? SensorThreshold::Stat::Left
                                      : SensorThreshold::Stat::Right;
    return std::make_unique<SensorThreshold>(group, s, stat.ends_with("_above"), level);
  }
  // all / any / not
  rejectUnknownKeys(value, where, {kind}, "an \"" + kind + "\" condition");
  std::vector<std::unique_ptr<Condition>> parts;
  if (kind == "not") {
    parts.push_back(parseCondition(arg, at));
    return std::make_unique<Combination>(Combination::Kind::Not, std::move(parts));
  }
  if (!arg.is_array() || arg.empty()) {
    throw ConfigError("", at.to_string(), "a non-empty array of conditions", describe(arg));
  }
  for (std::size_t i = 0; i < arg.size(); ++i) parts.push_back(parseCondition(arg[i], at / i));
  return std::make_unique<Combination>(
      kind == "all" ? Combination::Kind::All : Combination::Kind::Any, std::move(parts));
}

void Actions::run(TickContext& context) const {
  for (const auto& m : send) {
    context.send(m);
    context.memory().sent.insert(m.payload);
  }
  for (Symbol f : set) context.memory().flags.insert(f);
  for (Symbol f : clear) context.memory().flags.erase(f);
}

Actions parseActions(const Json& object, const JsonPointer& where) {
  Actions a;
  if (auto it = object.find("send"); it != object.end()) {
    if (it->is_array()) {
      for (std::size_t i = 0; i < it->size(); ++i) {
        a.send.push_back(readMessage((*it)[i], where / "send" / i));
      }
    } else {
      a.send.push_back(readMessage(*it, where / "send"));
    }
  }
  if (auto it = object.find("set"); it != object.end()) a.set = readNames(*it, where / "set");
  if (auto it = object.find("clear"); it != object.end()) a.clear = readNames(*it, where / "clear");
  return a;
}

namespace {

// The parameter without its default: required, or (optional) one that may be left out.
ParamSpec withoutDefault(ParamSpec p, bool optional) {
  p.default_value = nullptr;
  p.optional = optional;
  return p;
}

}  // namespace

std::vector<TypeInfo> conditionKinds() {
  const auto kind = [](std::string name, std::string doc, std::vector<ParamSpec> params) {
    return TypeInfo{.name = std::move(name), .doc = std::move(doc), .params = std::move(params)};
  };
  std::vector<ParamSpec> sensor = {param::string("sensor", Json(), "the sensor group read")};
  for (const auto& stat : kStatistics) {
    sensor.push_back(withoutDefault(
        param::number(stat, 0.0, 0.0, 1.0, "threshold of the statistic, strict (give exactly one)"),
        true));
  }
  ParamSpec channel = param::integer("channel", -1, -1, 1000000, "only this channel; -1 any");
  return {
      kind("received", "a message with this payload is in this tick's inbox",
           {param::string("received", Json(), "the payload"), channel}),
      kind("sent", "this robot has sent the payload before (in an earlier action)",
           {param::string("sent", Json(), "the payload")}),
      kind("sensor",
           "a statistic of the group's normalised values is above / below a level: max, mean, "
           "left (max over y > 0 sensors), right (max over y < 0)",
           sensor),
      kind("in_state_for_s", "the state machine has been in its state for at least this long",
           {withoutDefault(
               param::number("in_state_for_s", 0.0, 0.0, std::numeric_limits<double>::infinity(),
                             "time in the current state, s"),
               false)}),
      kind("flag", "the flag is set", {param::string("flag", Json(), "the flag's name")}),
      kind("all", "every condition of the array holds",
           {param::json("all", Json(), Json::object(), "a non-empty array of conditions")}),
      kind("any", "some condition of the array holds",
           {param::json("any", Json(), Json::object(), "a non-empty array of conditions")}),
      kind("not", "the condition does not hold",
           {param::json("not", Json(), Json::object(), "a condition")}),
  };
}

std::vector<TypeInfo> actionKinds() {
  const auto kind = [](std::string name, std::string doc, ParamSpec param) {
    return TypeInfo{.name = std::move(name), .doc = std::move(doc), .params = {std::move(param)}};
  };
  // (in this order on a transition or a "while" rule: send, set, clear)
  return {kind("send", "sends messages (first of the three actions)",
               param::json("send", Json(), Json::object(),
                           "a payload, {\"payload\": p, \"channel\": n} (channel 1 by "
                           "default), or an array of them")),
          kind("set", "sets flags (after send)",
               param::json("set", Json(), Json::object(), "a flag name or an array of them")),
          kind("clear", "clears flags (after set)",
               param::json("clear", Json(), Json::object(), "a flag name or an array of them"))};
}

Json conditionSchema() {
  const Json ref = {{"$ref", "#/definitions/condition"}};
  const Json name = {{"type", "string"}, {"minLength", 1}};
  auto only = [](Json properties, std::vector<std::string> required) {
    return Json{{"type", "object"},
                {"properties", std::move(properties)},
                {"required", std::move(required)},
                {"additionalProperties", false}};
  };
  Json sensor_props = {{"sensor", name}};
  Json stat_choices = Json::array();
  for (const auto& stat : kStatistics) {
    sensor_props[stat] = {{"type", "number"}, {"minimum", 0}, {"maximum", 1}};
    stat_choices.push_back({{"required", {stat}}});
  }
  Json sensor = only(sensor_props, {"sensor"});
  sensor["oneOf"] = stat_choices;
  return {{"description", "a condition (see docs/architecture.md#conditions-and-actions)"},
          {"oneOf",
           {only({{"received", name}, {"channel", {{"type", "integer"}, {"minimum", -1}}}},
                 {"received"}),
            only({{"sent", name}}, {"sent"}), only({{"flag", name}}, {"flag"}),
            only({{"in_state_for_s", {{"type", "number"}, {"minimum", 0}}}}, {"in_state_for_s"}),
            sensor, only({{"all", {{"type", "array"}, {"minItems", 1}, {"items", ref}}}}, {"all"}),
            only({{"any", {{"type", "array"}, {"minItems", 1}, {"items", ref}}}}, {"any"}),
            only({{"not", ref}}, {"not"})}}};
}

Json actionProperties() {
  const Json name = {{"type", "string"}, {"minLength", 1}};
  const Json message = {
      {"anyOf",
       {name,
        {{"type", "object"},
         {"required", {"payload"}},
         {"additionalProperties", false},
         {"properties",
          {{"payload", name}, {"channel", {{"type", "integer"}, {"minimum", 0}}}}}}}}};
  const Json names = {{"anyOf", {name, {{"type", "array"}, {"items", name}}}}};
  return {{"send", {{"anyOf", {message, {{"type", "array"}, {"items", message}}}}}},
          {"set", names},
          {"clear", names}};
}

}  // namespace vehicles
