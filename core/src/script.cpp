// Reading a percept script: checked against its spec (script_spec.cpp), every mistake at once,
// then expanded into one percept per tick.
#include "vehicles/core/script.h"

#include "script_spec.h"
#include "vehicles/core/errors.h"

namespace vehicles {

namespace {

// The groups a script declares (those its ticks may set), as far as "groups" is an object.
std::vector<std::string> declaredGroups(const Json& script) {
  std::vector<std::string> names;
  if (!script.is_object()) return names;
  const auto groups = script.find("groups");
  if (groups == script.end() || !groups->is_object()) return names;
  for (const auto& item : groups->items()) names.push_back(item.key());
  return names;
}

// The values at `at`, which must be one per sensor of the group (checked against its spec).
PerSensor readValues(const Json& v, const JsonPointer& at, std::size_t size, ErrorList& errors) {
  if (v.size() != size) {
    errors.add(ConfigError("", at.to_string(),
                           "an array of " + std::to_string(size) +
                               " numbers (one "
                               "per sensor, as many as the group's yaw angles)",
                           describe(v)));
  }
  return v.get<PerSensor>();
}

Message readMessage(const Json& v) {
  if (v.is_string()) return {1, Symbol(v.get<std::string>()), -1, 0.0};
  return {v["channel"].get<int>(), Symbol(v["payload"].get<std::string>()), v["sender"].get<int>(),
          v["distance_m"].get<double>()};
}

}  // namespace

std::vector<Percept> perceptsFromScript(const Json& script, const std::string& file) {
  const Json d = readDocument(detail::perceptScriptSpec(declaredGroups(script)), script, file);
  // What the spec cannot say: the groups' arrays are one per sensor.
  ErrorList errors;
  const double dt_s = d["dt_s"].get<double>();
  Percept base;
  base.robot_id = d["robot_id"].get<int>();
  base.seed = d["seed"].get<std::uint64_t>();
  if (d.contains("groups")) {
    for (const auto& item : d["groups"].items()) {
      const JsonPointer at = JsonPointer("/groups") / item.key();
      const Json& poses = item.value();
      SensorGroup g;
      g.yaw_rad = poses["yaw_rad"].get<PerSensor>();
      const std::size_t n = g.yaw_rad.size();
      g.y_m = poses.contains("y_m") ? readValues(poses["y_m"], at / "y_m", n, errors)
                                    : PerSensor(n, 0.0);
      g.x_m = poses.contains("x_m") ? readValues(poses["x_m"], at / "x_m", n, errors)
                                    : PerSensor(n, 0.0);
      g.value.assign(n, 0.0);
      g.raw.assign(n, 0.0);
      base.groups[Symbol(item.key())] = std::move(g);
    }
  }
  std::vector<Percept> out;
  const Json& ticks = d["ticks"];
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const JsonPointer at = JsonPointer("/ticks") / i;
    const Json& t = ticks[i];
    base.inbox.clear();
    if (t.contains("inbox")) {
      for (const Json& m : t["inbox"]) base.inbox.push_back(readMessage(m));
    }
    const Json none = Json::object();
    const Json& raw = t.contains("raw") ? t["raw"] : none;
    for (auto& [name, g] : base.groups) {
      const std::string& key = name.text();
      if (t.contains(key)) {
        g.value = readValues(t[key], at / key, g.size(), errors);
        g.raw = g.value;
      }
      if (raw.contains(key)) g.raw = readValues(raw[key], at / "raw" / key, g.size(), errors);
    }
    const auto repeat = t["repeat"].get<std::size_t>();
    for (std::size_t r = 0; r < repeat; ++r) {
      base.tick = out.size();
      base.time_s = static_cast<double>(base.tick) * dt_s;
      out.push_back(base);
    }
  }
  try {
    errors.throwIfAny();
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
  return out;
}

Json perceptScriptSchema() {
  // A tick also sets the values of the groups the script declares, and its "raw" their raw
  // values: keys the schema cannot name.
  Json s = paramSchema(detail::perceptScriptSpec({}));
  Json& tick = s["properties"]["ticks"]["items"];
  tick["additionalProperties"] = paramSchema(detail::groupValuesSpec(""));
  tick["properties"]["raw"]["additionalProperties"] = paramSchema(detail::groupRawSpec(""));
  return s;
}

}  // namespace vehicles
