#include "vehicles/sim/robot_model.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "json_read.h"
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

LookupTable readTable(const Json& v, const JsonPointer& at) {
  const std::string expected =
      "a lookup table: an array of at least 2 rows [input, value, noise] with increasing inputs";
  if (!v.is_array() || v.size() < 2) throw ConfigError("", at.to_string(), expected, describe(v));
  std::vector<double> input, value, noise;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Json& row = v[i];
    if (!row.is_array() || row.size() != 3) {
      throw ConfigError("", (at / i).to_string(), "a row [input, value, noise]", describe(row));
    }
    input.push_back(readNumber(row[0], at / i / 0, -kInf, kInf));
    value.push_back(readNumber(row[1], at / i / 1, -kInf, kInf));
    noise.push_back(readNumber(row[2], at / i / 2, 0.0, 10.0));
    if (i > 0 && !(input[i] > input[i - 1])) {
      throw ConfigError("", (at / i / 0).to_string(),
                        "an input greater than the previous row's " + Json(input[i - 1]).dump(),
                        describe(row[0]));
    }
  }
  return LookupTable(std::move(input), std::move(value), std::move(noise));
}

SensorGroupModel readGroup(const std::string& name, const Json& v, const JsonPointer& at) {
  requireObject(v, at, "a sensor group object");
  const SensorTypes& types = sensorTypes();
  const std::string kinds = joinNames(types.names());
  if (!v.contains("kind")) {
    throw ConfigError("", (at / "kind").to_string(), "the kind: one of " + kinds, "no such key");
  }
  const std::string kind = readString(v["kind"], at / "kind", "a sensor kind: one of " + kinds);
  const SensorType* type = types.find(kind);
  if (!type) {
    const std::string near = closestMatch(kind, types.names());
    throw ConfigError("", (at / "kind").to_string(),
                      "a sensor kind: one of " + kinds +
                          (near.empty() ? std::string() : " (did you mean \"" + near + "\"?)"),
                      describe(v["kind"]));
  }
  std::vector<std::string> allowed = commonGroupKeys();
  for (const ParamSpec& p : type->params) allowed.push_back(p.name);
  rejectUnknownKeys(v, at, allowed, "a \"" + kind + "\" sensor group");
  SensorGroupModel g;
  g.name = name;
  g.type = type;
  // The type's parameters, validated as a behaviour's are.
  Json own = Json::object();
  for (const ParamSpec& p : type->params) {
    if (v.contains(p.name)) own[p.name] = v[p.name];
  }
  const TypeInfo info{.name = kind, .doc = type->doc, .params = type->params};
  const Params params = validateParams(info, own, at, name);
  for (const ParamSpec& p : type->params) {
    if (params.has(p.name)) g.params[p.name] = params.json(p.name);
  }
  if (v.contains("doc")) readString(v["doc"], at / "doc", "a string");
  g.noise = detail::boolean(v, at, "noise", true);
  if (!v.contains("lookup_table")) {
    throw ConfigError("", (at / "lookup_table").to_string(), "the sensor's lookup table",
                      "no such key");
  }
  g.table = readTable(v["lookup_table"], at / "lookup_table");
  const bool rest_last = type->rest == SensorType::Rest::LastRow;
  g.raw_none = rest_last ? g.table.value().back() : g.table.value().front();
  g.raw_full = rest_last ? g.table.value().front() : g.table.value().back();
  if (g.raw_none == g.raw_full) {
    throw ConfigError("", (at / "lookup_table").to_string(),
                      "a table whose end values differ (they define normalisation)",
                      "equal values at both ends");
  }
  const JsonPointer sat = at / "sensors";
  if (!v.contains("sensors") || !v["sensors"].is_array() || v["sensors"].empty()) {
    throw ConfigError("", sat.to_string(), "a non-empty array of sensor poses",
                      v.contains("sensors") ? describe(v["sensors"]) : "no such key");
  }
  for (std::size_t i = 0; i < v["sensors"].size(); ++i) {
    const Json& s = v["sensors"][i];
    const JsonPointer pat = sat / i;
    requireObject(s, pat, "a sensor pose {x_m, y_m, z_m, yaw_rad}");
    rejectUnknownKeys(s, pat, {"name", "x_m", "y_m", "z_m", "yaw_rad"}, "a sensor pose");
    if (s.contains("name")) readString(s["name"], pat / "name", "a string");
    g.sensors.push_back(
        {detail::requiredNumber(s, pat, "x_m", -10, 10),
         detail::requiredNumber(s, pat, "y_m", -10, 10), detail::number(s, pat, "z_m", 0.0, 0, 10),
         detail::requiredNumber(s, pat, "yaw_rad", -2 * std::numbers::pi, 2 * std::numbers::pi)});
  }
  if (type->check) type->check(g, at);
  return g;
}

RadioModel readRadio(const Json& v, const JsonPointer& at) {
  requireObject(v, at, "a radio object");
  rejectUnknownKeys(v, at,
                    {"enabled", "channel", "range_m", "aperture_rad", "loss_probability",
                     "blocked_by_boxes", "buffer_size", "doc"},
                    "a radio");
  RadioModel r;
  r.enabled = detail::boolean(v, at, "enabled", true);
  r.channel = static_cast<int>(detail::integer(v, at, "channel", 1, -1, 1000000));
  r.range_m = detail::number(v, at, "range_m", -1.0, -1.0, kInf);
  if (r.range_m < 0 && r.range_m != -1.0) {
    throw ConfigError("", (at / "range_m").to_string(), "-1 (infinite) or a range >= 0",
                      describe(v["range_m"]));
  }
  r.aperture_rad = detail::number(v, at, "aperture_rad", -1.0, -1.0, 2 * std::numbers::pi);
  if (r.aperture_rad < 0 && r.aperture_rad != -1.0) {
    throw ConfigError("", (at / "aperture_rad").to_string(),
                      "-1 (omnidirectional) or a cone angle in [0, 2 pi]",
                      describe(v["aperture_rad"]));
  }
  r.loss_probability = detail::number(v, at, "loss_probability", 0.0, 0.0, 1.0);
  r.blocked_by_boxes = detail::boolean(v, at, "blocked_by_boxes", false);
  r.buffer_size = static_cast<int>(detail::integer(v, at, "buffer_size", -1, -1, 1000000));
  if (r.buffer_size == 0) {
    throw ConfigError("", (at / "buffer_size").to_string(), "-1 (unlimited) or a size >= 1", "0");
  }
  return r;
}

}  // namespace

LampModel readLamp(const Json& v, const JsonPointer& at) {
  requireObject(v, at, "a lamp object {x_m, y_m, z_m, intensity, attenuation, ambient}");
  rejectUnknownKeys(v, at, {"x_m", "y_m", "z_m", "intensity", "attenuation", "ambient", "doc"},
                    "a lamp");
  LampModel l;
  l.x_m = detail::number(v, at, "x_m", 0.0, -10, 10);
  l.y_m = detail::number(v, at, "y_m", 0.0, -10, 10);
  l.z_m = detail::number(v, at, "z_m", l.z_m, 0.0, 100);
  l.intensity = detail::number(v, at, "intensity", 1.0, 0.0, kInf);
  l.ambient = detail::number(v, at, "ambient", 0.0, 0.0, kInf);
  if (v.contains("attenuation")) {
    const Json& a = v["attenuation"];
    const JsonPointer aat = at / "attenuation";
    if (!a.is_array() || a.size() != 3) {
      throw ConfigError("", aat.to_string(), "[a0, a1, a2]: 1 / (a0 + a1 d + a2 d^2)", describe(a));
    }
    for (std::size_t k = 0; k < 3; ++k) l.attenuation[k] = readNumber(a[k], aat / k, 0.0, kInf);
    if (l.attenuation[0] == 0 && l.attenuation[1] == 0 && l.attenuation[2] == 0) {
      throw ConfigError("", aat.to_string(), "an attenuation with a coefficient above 0",
                        "[0, 0, 0]");
    }
  }
  if (v.contains("doc")) readString(v["doc"], at / "doc", "a string");
  return l;
}

Json lampSchema() {
  const Json number = {{"type", "number"}};
  const Json nonneg = {{"type", "number"}, {"minimum", 0}};
  return {
      {"type", "object"},
      {"description", "a lamp the robot carries: a point light that moves with it"},
      {"additionalProperties", false},
      {"properties",
       {{"x_m", number},
        {"y_m", number},
        {"z_m", nonneg},
        {"intensity", nonneg},
        {"attenuation", {{"type", "array"}, {"minItems", 3}, {"maxItems", 3}, {"items", nonneg}}},
        {"ambient", nonneg},
        {"doc", {{"type", "string"}}}}}};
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
      throw ConfigError(file, "/base", "a robot model file to start from (" + e.expected() + ")",
                        path + ": " + e.found());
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

RobotModel robotModelFromJson(const Json& given, const std::string& file) {
  std::map<std::string, std::string> origin;
  Json document;
  try {
    document = withBase(given, file, 0, origin);
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(file) : e;
  }
  try {
    const JsonPointer root;
    requireObject(document, root, "a robot model object");
    rejectUnknownKeys(
        document, root,
        {"$schema", "name", "description", "sources", "body_radius_m", "height_m", "wheel_radius_m",
         "axle_length_m", "max_wheel_speed_rad_s", "sensors", "radio", "lamp", "base"},
        "a robot model");
    RobotModel m;
    m.name = detail::string(document, root, "name", "robot");
    detail::string(document, root, "description", "");
    if (document.contains("sources") && !document["sources"].is_string() &&
        !document["sources"].is_array()) {
      throw ConfigError("", "/sources", "a string or an array of strings",
                        describe(document["sources"]));
    }
    // Geometry and wheels are required: no robot's numbers are built in.
    m.body_radius_m = detail::requiredNumber(document, root, "body_radius_m", 1e-4, 10);
    m.height_m = detail::requiredNumber(document, root, "height_m", 0.0, 10);
    m.wheel_radius_m = detail::requiredNumber(document, root, "wheel_radius_m", 1e-4, 10);
    m.axle_length_m = detail::requiredNumber(document, root, "axle_length_m", 1e-4, 10);
    m.max_wheel_speed_rad_s =
        detail::requiredNumber(document, root, "max_wheel_speed_rad_s", 0.0, 1e4);
    if (document.contains("sensors")) {
      requireObject(document["sensors"], JsonPointer("/sensors"), "an object of sensor groups");
      for (const auto& item : document["sensors"].items()) {
        m.groups.push_back(
            readGroup(item.key(), item.value(), JsonPointer("/sensors") / item.key()));
      }
    }
    if (document.contains("radio")) m.radio = readRadio(document["radio"], JsonPointer("/radio"));
    if (document.contains("lamp")) m.lamp = readLamp(document["lamp"], JsonPointer("/lamp"));
    return m;
  } catch (const ConfigError& e) {
    // A mistake in a key (or sensor group) that came from a base is that file's.
    const JsonPointer at(e.pointer());
    std::vector<std::string> tokens;
    for (JsonPointer p = at; !p.empty(); p = p.parent_pointer())
      tokens.insert(tokens.begin(), p.back());
    std::string from = file;
    if (!tokens.empty()) {
      const auto group = tokens.size() > 1 && tokens[0] == "sensors"
                             ? origin.find("sensors/" + tokens[1])
                             : origin.end();
      const auto key = origin.find(tokens[0]);
      if (group != origin.end()) {
        from = group->second;
      } else if (key != origin.end()) {
        from = key->second;
      }
    }
    throw e.inFile(from);
  }
}

Json robotModelSchema() {
  const Json number = {{"type", "number"}};
  const Json pose = {{"type", "object"},
                     {"required", {"x_m", "y_m", "yaw_rad"}},
                     {"additionalProperties", false},
                     {"properties",
                      {{"name", {{"type", "string"}}},
                       {"x_m", number},
                       {"y_m", number},
                       {"z_m", {{"type", "number"}, {"minimum", 0}}},
                       {"yaw_rad", number}}}};
  const Json row = {{"type", "array"}, {"minItems", 3}, {"maxItems", 3}, {"items", number}};
  // One group object per sensor type: the common keys and the type's own parameters.
  Json groups = Json::array();
  for (const auto& [name, type] : sensorTypes().types()) {
    Json properties = {{"kind", {{"const", name}, {"description", type.doc}}},
                       {"doc", {{"type", "string"}}},
                       {"noise", {{"type", "boolean"}, {"default", true}}},
                       {"lookup_table", {{"type", "array"}, {"minItems", 2}, {"items", row}}},
                       {"sensors", {{"type", "array"}, {"minItems", 1}, {"items", pose}}}};
    for (const ParamSpec& p : type.params) properties[p.name] = paramSchema(p);
    groups.push_back({{"type", "object"},
                      {"required", {"kind", "lookup_table", "sensors"}},
                      {"additionalProperties", false},
                      {"properties", properties}});
  }
  const Json group = {{"oneOf", groups}};
  const Json radio = {{"type", "object"},
                      {"additionalProperties", false},
                      {"properties",
                       {{"enabled", {{"type", "boolean"}}},
                        {"channel", {{"type", "integer"}, {"minimum", -1}}},
                        {"range_m", {{"type", "number"}, {"minimum", -1}}},
                        {"aperture_rad", {{"type", "number"}, {"minimum", -1}}},
                        {"loss_probability", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}},
                        {"blocked_by_boxes", {{"type", "boolean"}}},
                        {"buffer_size", {{"type", "integer"}, {"minimum", -1}}},
                        {"doc", {{"type", "string"}}}}}};
  const Json positive = {{"type", "number"}, {"exclusiveMinimum", 0}};
  return {
      {"type", "object"},
      {"description", "a robot model: geometry, wheels, sensor groups, radio"},
      {"required", {"sensors"}},
      {"additionalProperties", false},
      {"properties",
       {{"$schema", {{"type", "string"}}},
        {"base",
         {{"type", "string"},
          {"description",
           "a robot model file (relative to this one) whose keys this one's replace, sensor "
           "groups by name"}}},
        {"name", {{"type", "string"}}},
        {"description", {{"type", "string"}}},
        {"sources",
         {{"anyOf", {{{"type", "string"}}, {{"type", "array"}, {"items", {{"type", "string"}}}}}}}},
        {"body_radius_m", positive},
        {"height_m", {{"type", "number"}, {"minimum", 0}}},
        {"wheel_radius_m", positive},
        {"axle_length_m", positive},
        {"max_wheel_speed_rad_s", {{"type", "number"}, {"minimum", 0}}},
        {"sensors", {{"type", "object"}, {"additionalProperties", group}}},
        {"radio", radio},
        {"lamp", lampSchema()}}}};
}

}  // namespace vehicles::sim
