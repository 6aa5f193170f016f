#include "vehicles/core/condition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "condition_builtins.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"

namespace vehicles {

namespace {

// A kind's keys, as it declares them (the first names it).
std::vector<std::string> keysOf(const TypeInfo& kind) {
  std::vector<std::string> names;
  for (const ParamSpec& p : kind.params) names.push_back(p.name);
  return names;
}

// The built-in kinds' keys, found once.
const std::vector<std::vector<std::string>>& builtinKeys() {
  static const std::vector<std::vector<std::string>> keys = [] {
    std::vector<std::vector<std::string>> out;
    for (const TypeInfo& kind : builtinConditionKinds()) out.push_back(keysOf(kind));
    return out;
  }();
  return keys;
}

std::vector<std::string> kindKeys(const std::string& kind) {
  for (const auto& keys : builtinKeys()) {
    if (keys.front() == kind) return keys;
  }
  if (const ConditionType* added = conditionTypes().find(kind)) return keysOf(added->info);
  throw std::logic_error("no condition kind \"" + kind + "\"");
}

// The key that names each kind: the built-in ones, then the added ones.
std::vector<std::string> discriminators() {
  std::vector<std::string> out;
  for (const auto& keys : builtinKeys()) out.push_back(keys.front());
  for (const auto& [name, type] : conditionTypes().types()) out.push_back(name);
  return out;
}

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
      "a condition: an object with one of the keys " + joinNames(discriminators());
  requireObject(value, where, what);
  std::string kind;
  for (const auto& key : discriminators()) {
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
    rejectUnknownKeys(value, where, discriminators(), "a condition");
  }
  const JsonPointer at = where / kind;
  const Json& arg = value[kind];
  // Only the kind's own keys, as conditionKinds declares them.
  const bool vowel = std::string_view("aeiou").find(kind.front()) != std::string_view::npos;
  rejectUnknownKeys(value, where, kindKeys(kind),
                    std::string(vowel ? "an" : "a") + " \"" + kind + "\" condition");

  if (const ConditionType* added = conditionTypes().find(kind)) {
    return added->make(validateParams(added->info, value, where, kind));
  }
  if (kind == "received") {
    const int channel =
        value.contains("channel") ? readChannel(value["channel"], where / "channel") : -1;
    return std::make_unique<Received>(Symbol(nonEmptyString(arg, at, "a payload string")), channel);
  }
  if (kind == "sent") {
    return std::make_unique<Sent>(Symbol(nonEmptyString(arg, at, "a payload string")));
  }
  if (kind == "flag") {
    return std::make_unique<FlagSet>(Symbol(nonEmptyString(arg, at, "a flag name")));
  }
  if (kind == "in_state_for_s") {
    return std::make_unique<InStateFor>(
        readNumber(arg, at, 0.0, std::numeric_limits<double>::infinity()));
  }
  if (kind == "sensor") {
    const std::vector<std::string> keys = kindKeys(kind);
    const std::vector<std::string> statistics(keys.begin() + 1, keys.end());
    const std::string group = nonEmptyString(arg, at, "a sensor group name");
    std::string stat;
    for (const auto& key : statistics) {
      if (!value.contains(key)) continue;
      if (!stat.empty()) {
        throw ConfigError("", (where / key).to_string(), "one statistic per sensor condition",
                          "both \"" + stat + "\" and \"" + key + "\"");
      }
      stat = key;
    }
    if (stat.empty()) {
      throw ConfigError("", where.to_string(), "one of the keys " + joinNames(statistics),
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
  for (const auto& action : added) action->run(context);
}

std::size_t Actions::messagesPerRun() const {
  std::size_t n = send.size();
  for (const auto& action : added) n += action->messagesPerRun();
  return n;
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
  for (const auto& [name, type] : actionTypes().types()) {
    if (auto it = object.find(name); it != object.end()) {
      a.added.push_back(type.make(validateParams(type.info, Json{{name, *it}}, where, name)));
    }
  }
  return a;
}

}  // namespace vehicles
