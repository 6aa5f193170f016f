#include "vehicles/sim/robot_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "json_read.h"

namespace vehicles::sim {

using detail::kInf;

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
  rejectUnknownKeys(
      v, at, {"kind", "doc", "elevation_rad", "occlusion", "noise", "lookup_table", "sensors"},
      "a sensor group");
  SensorGroupModel g;
  g.name = name;
  if (!v.contains("kind")) {
    throw ConfigError("", (at / "kind").to_string(), "the kind: proximity or light", "no such key");
  }
  const std::string kind = readString(v["kind"], at / "kind", "proximity or light");
  if (kind != "proximity" && kind != "light") {
    throw ConfigError("", (at / "kind").to_string(), "proximity or light", describe(v["kind"]));
  }
  g.kind = kind == "proximity" ? SensorKind::Proximity : SensorKind::Light;
  if (v.contains("doc")) readString(v["doc"], at / "doc", "a string");
  g.elevation_rad = detail::number(v, at, "elevation_rad", 0.0, -std::numbers::pi / 2 + 1e-6,
                                   std::numbers::pi / 2 - 1e-6);
  g.occlusion = detail::boolean(v, at, "occlusion", true);
  g.noise = detail::boolean(v, at, "noise", true);
  if (!v.contains("lookup_table")) {
    throw ConfigError("", (at / "lookup_table").to_string(), "the sensor's lookup table",
                      "no such key");
  }
  g.table = readTable(v["lookup_table"], at / "lookup_table");
  if (g.kind == SensorKind::Proximity && !(g.table.input().front() >= 0.0)) {
    throw ConfigError("", (at / "lookup_table" / 0 / 0).to_string(),
                      "distances >= 0 for a proximity sensor", describe(v["lookup_table"][0][0]));
  }
  // Proximity: nothing at the ray's end, full at the nearest distance; light the other way.
  const bool proximity = g.kind == SensorKind::Proximity;
  g.raw_none = proximity ? g.table.value().back() : g.table.value().front();
  g.raw_full = proximity ? g.table.value().front() : g.table.value().back();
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

RobotModel robotModelFromJson(const Json& document, const std::string& file) {
  try {
    const JsonPointer root;
    requireObject(document, root, "a robot model object");
    rejectUnknownKeys(
        document, root,
        {"$schema", "name", "description", "sources", "body_radius_m", "height_m", "wheel_radius_m",
         "axle_length_m", "max_wheel_speed_rad_s", "sensors", "radio"},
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
    return m;
  } catch (const ConfigError& e) {
    throw e.inFile(file);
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
  const Json group = {{"type", "object"},
                      {"required", {"kind", "lookup_table", "sensors"}},
                      {"additionalProperties", false},
                      {"properties",
                       {{"kind", {{"enum", {"proximity", "light"}}}},
                        {"doc", {{"type", "string"}}},
                        {"elevation_rad", number},
                        {"occlusion", {{"type", "boolean"}, {"default", true}}},
                        {"noise", {{"type", "boolean"}, {"default", true}}},
                        {"lookup_table", {{"type", "array"}, {"minItems", 2}, {"items", row}}},
                        {"sensors", {{"type", "array"}, {"minItems", 1}, {"items", pose}}}}}};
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
        {"radio", radio}}}};
}

}  // namespace vehicles::sim
