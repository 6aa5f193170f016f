#include "vehicles/core/script.h"

#include <limits>

#include "vehicles/core/errors.h"

namespace vehicles {

namespace {

PerSensor readValues(const Json& v, const JsonPointer& at, std::size_t size, double min,
                     double max) {
  if (!v.is_array() || (size && v.size() != size)) {
    throw ConfigError("", at.to_string(),
                      size ? "an array of " + std::to_string(size) + " numbers"
                           : std::string("an array of numbers"),
                      describe(v));
  }
  PerSensor out;
  for (std::size_t i = 0; i < v.size(); ++i) out.push_back(readNumber(v[i], at / i, min, max));
  return out;
}

Message readInboxMessage(const Json& v, const JsonPointer& at) {
  if (v.is_string()) return {1, Symbol(v.get<std::string>()), -1, 0.0};
  requireObject(v, at,
                "a payload string or {\"payload\", \"sender\", \"distance_m\", \"channel\"}");
  rejectUnknownKeys(v, at, {"payload", "sender", "distance_m", "channel"}, "a message");
  if (!v.contains("payload")) {
    throw ConfigError("", (at / "payload").to_string(), "a payload string", "no such key");
  }
  Message m{1, Symbol(readString(v["payload"], at / "payload", "a payload string")), -1, 0.0};
  if (v.contains("sender"))
    m.sender = static_cast<int>(readNumber(v["sender"], at / "sender", -1, 1e9));
  if (v.contains("distance_m")) {
    m.distance_m = readNumber(v["distance_m"], at / "distance_m", 0, 1e9);
  }
  if (v.contains("channel")) {
    m.channel = static_cast<int>(readNumber(v["channel"], at / "channel", 0, 1e9));
  }
  return m;
}

}  // namespace

std::vector<Percept> perceptsFromScript(const Json& script, const std::string& file) {
  try {
    requireObject(script, JsonPointer(), "a percept script object with \"groups\" and \"ticks\"");
    rejectUnknownKeys(script, JsonPointer(),
                      {"$schema", "description", "dt_s", "robot_id", "seed", "groups", "ticks"},
                      "a percept script");
    const double dt_s = script.contains("dt_s")
                            ? readNumber(script["dt_s"], JsonPointer("/dt_s"), 1e-6, 1e6)
                            : 0.032;
    Percept base;
    if (script.contains("robot_id")) {
      base.robot_id =
          static_cast<int>(readNumber(script["robot_id"], JsonPointer("/robot_id"), 0, 1e9));
    }
    if (script.contains("seed")) {
      base.seed =
          static_cast<std::uint64_t>(readNumber(script["seed"], JsonPointer("/seed"), 0, 9e15));
    }
    const Json empty = Json::object();
    const Json& groups = script.contains("groups") ? script["groups"] : empty;
    requireObject(groups, JsonPointer("/groups"), "an object of sensor groups with their poses");
    for (const auto& item : groups.items()) {
      const JsonPointer at = JsonPointer("/groups") / item.key();
      requireObject(item.value(), at, "{\"yaw_rad\": [...], \"y_m\": [...], \"x_m\": [...]}");
      rejectUnknownKeys(item.value(), at, {"yaw_rad", "y_m", "x_m"}, "a sensor group");
      if (!item.value().contains("yaw_rad")) {
        throw ConfigError("", (at / "yaw_rad").to_string(), "the sensors' yaw angles, rad",
                          "no such key");
      }
      SensorGroup g;
      const double big = std::numeric_limits<double>::max();
      g.yaw_rad = readValues(item.value()["yaw_rad"], at / "yaw_rad", 0, -10, 10);
      const std::size_t n = g.yaw_rad.size();
      g.y_m = item.value().contains("y_m")
                  ? readValues(item.value()["y_m"], at / "y_m", n, -big, big)
                  : PerSensor(n, 0.0);
      g.x_m = item.value().contains("x_m")
                  ? readValues(item.value()["x_m"], at / "x_m", n, -big, big)
                  : PerSensor(n, 0.0);
      g.value.assign(n, 0.0);
      g.raw.assign(n, 0.0);
      base.groups[Symbol(item.key())] = std::move(g);
    }
    if (!script.contains("ticks") || !script["ticks"].is_array()) {
      throw ConfigError("", "/ticks", "an array of ticks",
                        script.contains("ticks") ? describe(script["ticks"]) : "no such key");
    }
    std::vector<Percept> out;
    const Json& ticks = script["ticks"];
    for (std::size_t i = 0; i < ticks.size(); ++i) {
      const JsonPointer at = JsonPointer("/ticks") / i;
      const Json& t = ticks[i];
      requireObject(t, at, "a tick object");
      std::size_t repeat = 1;
      base.inbox.clear();
      for (const auto& item : t.items()) {
        const std::string& key = item.key();
        if (key == "repeat") {
          repeat = static_cast<std::size_t>(readNumber(item.value(), at / key, 1, 1e6));
        } else if (key == "inbox") {
          if (!item.value().is_array()) {
            throw ConfigError("", (at / key).to_string(), "an array of messages",
                              describe(item.value()));
          }
          for (std::size_t k = 0; k < item.value().size(); ++k) {
            base.inbox.push_back(readInboxMessage(item.value()[k], at / key / k));
          }
        } else if (key == "raw") {
          requireObject(item.value(), at / key, "an object of raw values per group");
          for (const auto& raw : item.value().items()) {
            auto g = base.groups.find(Symbol(raw.key()));
            if (g == base.groups.end()) {
              throw ConfigError("", (at / key / raw.key()).to_string(),
                                "a group declared under \"groups\"", "\"" + raw.key() + "\"");
            }
            g->second.raw =
                readValues(raw.value(), at / key / raw.key(), g->second.size(),
                           -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
          }
        } else {
          auto g = base.groups.find(Symbol(key));
          if (g == base.groups.end()) {
            std::vector<std::string> allowed = {"repeat", "inbox", "raw"};
            for (const auto& [name, unused] : base.groups) allowed.push_back(name.text());
            rejectUnknownKeys(Json{{key, nullptr}}, at, allowed, "a tick");
          }
          g->second.value = readValues(item.value(), at / key, g->second.size(), 0.0, 1.0);
          if (!t.contains("raw") || !t["raw"].contains(key)) g->second.raw = g->second.value;
        }
      }
      for (std::size_t r = 0; r < repeat; ++r) {
        base.tick = out.size();
        base.time_s = static_cast<double>(base.tick) * dt_s;
        out.push_back(base);
      }
    }
    return out;
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
}

Json perceptScriptSchema() {
  const Json numbers = {{"type", "array"}, {"items", {{"type", "number"}}}};
  const Json unit_numbers = {{"type", "array"},
                             {"items", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}}};
  const Json message = {{"anyOf",
                         {{{"type", "string"}},
                          {{"type", "object"},
                           {"required", {"payload"}},
                           {"additionalProperties", false},
                           {"properties",
                            {{"payload", {{"type", "string"}}},
                             {"sender", {{"type", "integer"}, {"minimum", -1}}},
                             {"distance_m", {{"type", "number"}, {"minimum", 0}}},
                             {"channel", {{"type", "integer"}, {"minimum", 0}}}}}}}}};
  return {{"type", "object"},
          {"description", "a scripted percept sequence for `vehicles decide`"},
          {"required", {"ticks"}},
          {"additionalProperties", false},
          {"properties",
           {{"$schema", {{"type", "string"}}},
            {"description", {{"type", "string"}}},
            {"dt_s", {{"type", "number"}, {"exclusiveMinimum", 0}, {"default", 0.032}}},
            {"robot_id", {{"type", "integer"}, {"minimum", 0}}},
            {"seed", {{"type", "integer"}, {"minimum", 0}}},
            {"groups",
             {{"type", "object"},
              {"additionalProperties",
               {{"type", "object"},
                {"required", {"yaw_rad"}},
                {"additionalProperties", false},
                {"properties", {{"yaw_rad", numbers}, {"y_m", numbers}, {"x_m", numbers}}}}}}},
            {"ticks",
             {{"type", "array"},
              {"items",
               {{"type", "object"},
                {"properties",
                 {{"repeat", {{"type", "integer"}, {"minimum", 1}}},
                  {"inbox", {{"type", "array"}, {"items", message}}},
                  {"raw", {{"type", "object"}, {"additionalProperties", numbers}}}}},
                {"additionalProperties", unit_numbers}}}}}}}};
}

}  // namespace vehicles
