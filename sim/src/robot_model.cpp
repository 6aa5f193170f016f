#include "vehicles/sim/robot_model.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "document_specs.h"
#include "numbers.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/files.h"
#include "vehicles/sim/sensor_type.h"

namespace vehicles::sim {

using detail::kInf;

const std::string& SensorGroupModel::kind() const {
  static const std::string none;
  return type ? type->name : none;
}

const SensorGroupModel* RobotModel::group(const std::string& name) const {
  for (const auto& g : groups) {
    if (g.name == name) return &g;
  }
  return nullptr;
}

namespace {

// (the readers below take values checked against robotModelSpec, with their defaults)

LookupTable readTable(const Json& v, const JsonPointer& at) {
  std::vector<double> input, value, noise;
  for (std::size_t i = 0; i < v.size(); ++i) {
    input.push_back(v[i][0].get<double>());
    value.push_back(v[i][1].get<double>());
    noise.push_back(v[i][2].get<double>());
    if (i > 0 && !(input[i] > input[i - 1])) {
      throw ConfigError("", (at / i / 0).to_string(),
                        "an input greater than the previous row's " + Json(input[i - 1]).dump(),
                        describe(v[i][0]));
    }
  }
  return LookupTable(std::move(input), std::move(value), std::move(noise));
}

SensorGroupModel readGroup(const std::string& name, const Json& v, const JsonPointer& at) {
  const SensorType* type = sensorTypes().find(v["kind"].get<std::string>());
  SensorGroupModel g;
  g.name = name;
  g.type = type;
  for (const ParamSpec& p : type->params) {
    if (v.contains(p.name)) g.params[p.name] = v[p.name];
  }
  g.noise = v["noise"].get<bool>();
  g.table = readTable(v["lookup_table"], at / "lookup_table");
  const bool rest_last = type->rest == SensorType::Rest::LastRow;
  g.raw_none = rest_last ? g.table.value().back() : g.table.value().front();
  g.raw_full = rest_last ? g.table.value().front() : g.table.value().back();
  if (g.raw_none == g.raw_full) {
    throw ConfigError("", (at / "lookup_table").to_string(),
                      "a table whose end values differ (they define normalisation)",
                      "equal values at both ends");
  }
  for (const Json& pose : v["sensors"]) {
    g.sensors.push_back({pose["x_m"].get<double>(), pose["y_m"].get<double>(),
                         pose["z_m"].get<double>(), pose["yaw_rad"].get<double>()});
  }
  if (type->check) type->check(g, at);
  return g;
}

RadioModel readRadio(const Json& v, const JsonPointer& at) {
  RadioModel r;
  r.enabled = v["enabled"].get<bool>();
  r.channel = v["channel"].get<int>();
  r.range_m = v["range_m"].get<double>();
  if (r.range_m < 0 && r.range_m != -1.0) {
    throw ConfigError("", (at / "range_m").to_string(), "-1 (infinite) or a range >= 0",
                      describe(v["range_m"]));
  }
  r.aperture_rad = v["aperture_rad"].get<double>();
  if (r.aperture_rad < 0 && r.aperture_rad != -1.0) {
    throw ConfigError("", (at / "aperture_rad").to_string(),
                      "-1 (omnidirectional) or a cone angle in [0, 2 pi]",
                      describe(v["aperture_rad"]));
  }
  r.loss_probability = v["loss_probability"].get<double>();
  r.blocked_by_boxes = v["blocked_by_boxes"].get<bool>();
  r.buffer_size = v["buffer_size"].get<int>();
  if (r.buffer_size == 0) {
    throw ConfigError("", (at / "buffer_size").to_string(), "-1 (unlimited) or a size >= 1", "0");
  }
  return r;
}

}  // namespace

LampModel readLamp(const Json& v, const JsonPointer& at) {
  LampModel l;
  l.x_m = v["x_m"].get<double>();
  l.y_m = v["y_m"].get<double>();
  l.z_m = v["z_m"].get<double>();
  l.intensity = v["intensity"].get<double>();
  l.ambient = v["ambient"].get<double>();
  l.attenuation = detail::readAttenuation(v, at);
  return l;
}

namespace {

// A model document with its "base" (another model file, relative to it) merged in: the base's
// keys, with the document's replacing them, and its sensor groups by name (a group of the
// document replaces the base's group of that name, whole). Bases may have bases, up to 8.
// origin: the file each top-level key ("radio") and group ("sensors/ground") came from.
Json withBase(const Json& document, const std::string& file, int depth,
              std::map<std::string, std::string>& origin) {
  if (!document.is_object() || !document.contains("base")) return document;
  const std::string name =
      readString(document["base"], JsonPointer("/base"), "a robot model file to start from");
  if (depth >= 8) {
    throw ConfigError("", "/base", "at most 8 robot models based on one another",
                      "a deeper chain (is it a cycle?)");
  }
  const std::string path = resolvePath(file, name);
  Json base;
  try {
    base = loadJsonFile(path);
  } catch (const ConfigError& e) {
    if (e.pointer().empty() && e.file() == path) {
      // (a file that cannot be read is the mistake of the key that names it)
      throw ConfigError(file, "/base", "a robot model file to start from (" + path + ")",
                        e.found());
    }
    throw;
  }
  if (!base.is_object()) throw ConfigError(path, "", "a robot model object", describe(base));
  try {
    base = withBase(base, path, depth + 1, origin);
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(path) : e;
  }
  for (const auto& item : base.items()) {
    origin.try_emplace(item.key(), path);
    if (item.key() == "sensors" && item.value().is_object()) {
      for (const auto& group : item.value().items())
        origin.try_emplace("sensors/" + group.key(), path);
    }
  }
  for (const auto& item : document.items()) {
    if (item.key() == "base") continue;
    if (item.key() == "sensors" && item.value().is_object() && base.contains("sensors") &&
        base["sensors"].is_object()) {
      for (const auto& group : item.value().items()) {
        base["sensors"][group.key()] = group.value();
        origin["sensors/" + group.key()] = file;
      }
    } else {
      base[item.key()] = item.value();
      origin[item.key()] = file;
    }
  }
  return base;
}

}  // namespace

Json robotModelWithBase(const Json& document, const std::string& file) {
  std::map<std::string, std::string> origin;
  try {
    return withBase(document, file, 0, origin);
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(file) : e;
  }
}

RobotModel robotModelFromJson(const Json& given, const std::string& file) {
  std::map<std::string, std::string> origin;
  Json document;
  try {
    document = withBase(given, file, 0, origin);
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(file) : e;
  }
  try {
    const Json d = readDocument(detail::robotModelSpec(), document, "");
    RobotModel m;
    m.name = d["name"].get<std::string>();
    m.body_radius_m = d["body_radius_m"].get<double>();
    m.height_m = d["height_m"].get<double>();
    m.wheel_radius_m = d["wheel_radius_m"].get<double>();
    m.axle_length_m = d["axle_length_m"].get<double>();
    m.max_wheel_speed_rad_s = d["max_wheel_speed_rad_s"].get<double>();
    if (d.contains("sensors")) {
      for (const auto& item : d["sensors"].items()) {
        m.groups.push_back(
            readGroup(item.key(), item.value(), JsonPointer("/sensors") / item.key()));
      }
    }
    if (d.contains("radio")) m.radio = readRadio(d["radio"], JsonPointer("/radio"));
    if (d.contains("lamp")) m.lamp = readLamp(d["lamp"], JsonPointer("/lamp"));
    return m;
  } catch (const ConfigError& e) {
    // A mistake in a key (or sensor group) that came from a base is that file's, which this
    // one includes at /base.
    auto originOf = [&](const std::string& pointer) {
      std::vector<std::string> tokens;
      for (JsonPointer p(pointer); !p.empty(); p = p.parent_pointer())
        tokens.insert(tokens.begin(), p.back());
      if (tokens.empty()) return file;
      const auto group = tokens.size() > 1 && tokens[0] == "sensors"
                             ? origin.find("sensors/" + tokens[1])
                             : origin.end();
      const auto key = origin.find(tokens[0]);
      if (group != origin.end()) return group->second;
      if (key != origin.end()) return key->second;
      return file;
    };
    std::vector<ConfigError> each;
    each.push_back(e);
    for (const ConfigError& m : e.more()) each.push_back(m);
    for (ConfigError& one : each) {
      const std::string from = originOf(one.pointer());
      one = ConfigError(from, one.pointer(), one.expected(), one.found());
      if (from != file) one = one.includedFrom(file, "/base");
    }
    throw ConfigError::all(std::move(each), e.omitted());
  }
}

Json robotModelSchema() {
  // A model with a base needs none of the required keys itself: the base may give them.
  Json s = paramSchema(detail::robotModelSpec());
  Json required = s["required"];
  s.erase("required");
  s["if"] = {{"required", {"base"}}};
  s["else"] = {{"required", std::move(required)}};
  return s;
}

}  // namespace vehicles::sim
