#include "vehicles/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "floor_json.h"
#include "json_read.h"
#include "vehicles/core/files.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/core/random.h"

namespace vehicles::sim {

namespace fs = std::filesystem;
using detail::kInf;

namespace {

// A box; its centre is read when arena is given, and must lie in it (a box centred outside
// touches nothing: most likely a slip of units).
Box readBox(const Json& v, const JsonPointer& at, const Box& def, const WorldDef* arena) {
  requireObject(v, at, "a box object");
  rejectUnknownKeys(v, at, {"x_m", "y_m", "yaw_rad", "size_x_m", "size_y_m", "height_m", "doc"},
                    "a box");
  Box b = def;
  if (arena) {
    b.x_m = detail::requiredNumber(v, at, "x_m", 0.0, arena->width_m);
    b.y_m = detail::requiredNumber(v, at, "y_m", 0.0, arena->height_m);
  }
  b.yaw_rad =
      detail::number(v, at, "yaw_rad", def.yaw_rad, -4 * std::numbers::pi, 4 * std::numbers::pi);
  b.size_x_m = detail::number(v, at, "size_x_m", def.size_x_m, 1e-4, kInf);
  b.size_y_m = detail::number(v, at, "size_y_m", def.size_y_m, 1e-4, kInf);
  b.height_m = detail::number(v, at, "height_m", def.height_m, 0.0, kInf);
  return b;
}

Light readLight(const Json& v, const JsonPointer& at, const Light& def, bool position) {
  requireObject(v, at, "a light object");
  rejectUnknownKeys(v, at, {"x_m", "y_m", "z_m", "intensity", "attenuation", "ambient", "doc"},
                    "a light");
  Light l = def;
  if (position) {
    l.x_m = detail::requiredNumber(v, at, "x_m", -kInf, kInf);
    l.y_m = detail::requiredNumber(v, at, "y_m", -kInf, kInf);
  }
  l.z_m = detail::number(v, at, "z_m", def.z_m, -kInf, kInf);
  l.intensity = detail::number(v, at, "intensity", def.intensity, 0.0, kInf);
  l.ambient = detail::number(v, at, "ambient", def.ambient, 0.0, kInf);
  if (v.contains("attenuation")) {
    const Json& a = v["attenuation"];
    if (!a.is_array() || a.size() != 3) {
      throw ConfigError("", (at / "attenuation").to_string(), "[a0, a1, a2]", describe(a));
    }
    for (std::size_t k = 0; k < 3; ++k) {
      l.attenuation[k] = readNumber(a[k], at / "attenuation" / k, 0.0, kInf);
    }
    if (l.attenuation[0] == 0 && l.attenuation[1] == 0 && l.attenuation[2] == 0) {
      throw ConfigError("", (at / "attenuation").to_string(),
                        "attenuation with a positive coefficient", "[0, 0, 0]");
    }
  }
  return l;
}

// A "robot" entry: a model file name or an inline model object.
void readModelRef(const Json& v, const JsonPointer& at, const std::string& file, RobotSpec& spec) {
  if (v.is_object()) {
    spec.model.clear();
    spec.model_json = v;
    spec.model_at = at.to_string();
  } else if (v.is_string()) {
    spec.model = resolvePath(file, v.get<std::string>());
    spec.model_json = nullptr;
    spec.model_at = at.to_string();
  } else {
    throw ConfigError("", at.to_string(), "a robot model file name or an inline robot model",
                      describe(v));
  }
}

}  // namespace

Scenario scenarioFromJson(const Json& document, const std::string& file,
                          std::optional<std::uint64_t> seed, std::optional<double> duration_s) {
  try {
    const JsonPointer root;
    requireObject(document, root, "a scenario object");
    rejectUnknownKeys(document, root,
                      {"$schema", "description", "arena", "ambient_irradiance", "dt_s",
                       "duration_s", "seed", "world_seed", "threads", "memory_budget_mb", "robot",
                       "vehicle", "boxes", "lights", "floor", "robots", "generate"},
                      "a scenario");
    Scenario s;
    s.file = file;
    WorldDef& w = s.world;
    if (!document.contains("arena")) {
      throw ConfigError("", "/arena", "the scenario's arena {\"width_m\", \"height_m\"}",
                        "no such key");
    }
    {
      const Json& a = document["arena"];
      const JsonPointer at("/arena");
      requireObject(a, at, "an arena object {width_m, height_m}");
      rejectUnknownKeys(a, at, {"width_m", "height_m", "wall_height_m", "doc"}, "an arena");
      w.width_m = detail::number(a, at, "width_m", 1.0, 1e-3, 1e6);
      w.height_m = detail::number(a, at, "height_m", 1.0, 1e-3, 1e6);
      w.wall_height_m = detail::number(a, at, "wall_height_m", 0.1, 0.0, kInf);
    }
    w.dt_s = detail::number(document, root, "dt_s", 0.032, 1e-6, 10.0);
    w.ambient_irradiance = detail::number(document, root, "ambient_irradiance", 0.0, 0.0, kInf);
    // The overrides take the ranges of the fields they replace, so that a world saved with them
    // loads back (and a NaN or a duration of 1e300 s never reaches the step count).
    if (duration_s && !(*duration_s >= 0.0 && *duration_s <= kMaxDuration_s)) {
      std::ostringstream text;  // (1e+09, 1e+300, nan: not std::to_string's 301 digits)
      text << "the duration override must be a number of seconds in [0, " << kMaxDuration_s
           << "], not " << *duration_s;
      throw std::invalid_argument(text.str());
    }
    if (seed && *seed > kMaxSeed) {
      throw std::invalid_argument(std::string("the seed override must be an integer in [0, ")
                                      .append(std::to_string(kMaxSeed))
                                      .append("], not ")
                                      .append(std::to_string(*seed)));
    }
    s.duration_s = duration_s
                       ? *duration_s
                       : detail::number(document, root, "duration_s", 60.0, 0.0, kMaxDuration_s);
    w.seed = seed ? *seed
                  : static_cast<std::uint64_t>(detail::integer(document, root, "seed", 0, 0,
                                                               static_cast<long long>(kMaxSeed)));
    s.world_seed = document.contains("world_seed")
                       ? static_cast<std::uint64_t>(detail::integer(
                             document, root, "world_seed", 0, 0, static_cast<long long>(kMaxSeed)))
                       : w.seed;
    w.threads = static_cast<int>(detail::integer(document, root, "threads", 1, 1, kMaxThreads));
    s.memory_budget_mb = static_cast<std::uint64_t>(detail::integer(
        document, root, "memory_budget_mb", kDefaultMemoryBudget_MB, 1, 1'000'000'000));
    RobotSpec base;
    if (document.contains("robot"))
      readModelRef(document["robot"], JsonPointer("/robot"), file, base);
    if (document.contains("vehicle")) {
      const Json& v = document["vehicle"];
      if (v.is_string()) {
        base.vehicle = resolvePath(file, v.get<std::string>());
        base.vehicle_at = "/vehicle";
      } else if (v.is_object()) {
        base.vehicle_json = v;
        base.vehicle_at = "/vehicle";
      } else {
        throw ConfigError("", "/vehicle", "a vehicle file name or an inline vehicle object",
                          describe(v));
      }
    }
    for (const char* key : {"boxes", "lights", "robots"}) {
      if (document.contains(key) && !document[key].is_array()) {
        throw ConfigError("", std::string("/") + key, "an array", describe(document[key]));
      }
    }
    if (document.contains("boxes")) {
      for (std::size_t i = 0; i < document["boxes"].size(); ++i) {
        w.boxes.push_back(readBox(document["boxes"][i], JsonPointer("/boxes") / i, Box{}, &w));
      }
    }
    if (document.contains("lights")) {
      for (std::size_t i = 0; i < document["lights"].size(); ++i) {
        w.lights.push_back(
            readLight(document["lights"][i], JsonPointer("/lights") / i, Light{}, true));
      }
    }
    if (document.contains("floor"))
      w.floor = detail::readFloor(document["floor"], JsonPointer("/floor"), w);
    if (document.contains("robots")) {
      for (std::size_t i = 0; i < document["robots"].size(); ++i) {
        const Json& r = document["robots"][i];
        const JsonPointer at = JsonPointer("/robots") / i;
        requireObject(r, at, "a robot object {x_m, y_m, yaw_rad}");
        rejectUnknownKeys(r, at, {"x_m", "y_m", "yaw_rad", "robot", "vehicle", "lamp", "doc"},
                          "a robot");
        RobotSpec spec = base;
        spec.pose = {
            detail::requiredNumber(r, at, "x_m", -kInf, kInf),
            detail::requiredNumber(r, at, "y_m", -kInf, kInf),
            detail::number(r, at, "yaw_rad", 0.0, -4 * std::numbers::pi, 4 * std::numbers::pi)};
        if (r.contains("robot")) readModelRef(r["robot"], at / "robot", file, spec);
        if (r.contains("lamp")) spec.lamp = readLamp(r["lamp"], at / "lamp");
        if (r.contains("vehicle")) {
          if (r["vehicle"].is_object()) {
            spec.vehicle.clear();
            spec.vehicle_json = r["vehicle"];
            spec.vehicle_at = (at / "vehicle").to_string();
          } else {
            spec.vehicle =
                resolvePath(file, readString(r["vehicle"], at / "vehicle", "a vehicle file"));
            spec.vehicle_json = nullptr;
            spec.vehicle_at = (at / "vehicle").to_string();
          }
        }
        throwIfMemoryExhausted();
        s.robots.push_back(std::move(spec));
      }
    }
    if (document.contains("generate")) {
      const Json& g = document["generate"];
      const JsonPointer at("/generate");
      requireObject(g, at, "a generator object");
      rejectUnknownKeys(g, at,
                        {"robots", "boxes", "lights", "clearance_m", "wall_clearance_m", "box",
                         "random_box_yaw", "light", "robot_radius_m", "doc"},
                        "a generator");
      GeneratorDef gen;
      gen.robots = static_cast<int>(detail::integer(g, at, "robots", 0, 0, 1000000));
      gen.boxes = static_cast<int>(detail::integer(g, at, "boxes", 0, 0, 1000000));
      gen.lights = static_cast<int>(detail::integer(g, at, "lights", 0, 0, 100000));
      gen.clearance_m = detail::number(g, at, "clearance_m", 0.05, 0.0, kInf);
      gen.wall_clearance_m = detail::number(g, at, "wall_clearance_m", 0.05, 0.0, kInf);
      gen.random_box_yaw = detail::boolean(g, at, "random_box_yaw", true);
      if (g.contains("box")) gen.box = readBox(g["box"], at / "box", Box{}, nullptr);
      if (g.contains("light")) gen.light = readLight(g["light"], at / "light", Light{}, false);
      const double radius = detail::number(g, at, "robot_radius_m", 0.037, 1e-4, kInf);
      try {
        generate(gen, s.world_seed, w, s.robots, base, radius);
      } catch (const std::runtime_error& e) {
        throw ConfigError("", at.to_string(), "objects that fit in the arena", e.what());
      }
    }
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      if (s.robots[i].vehicle.empty() && s.robots[i].vehicle_json.is_null()) {
        throw ConfigError("", (JsonPointer("/robots") / i).to_string(),
                          "a vehicle for every robot (\"vehicle\" here or at the top)", "none");
      }
    }
    return s;
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(file) : e;
  }
}

Scenario loadScenario(const std::string& path, std::optional<std::uint64_t> seed,
                      std::optional<double> duration_s) {
  return scenarioFromJson(loadJsonFile(path), path, seed, duration_s);
}

Json scenarioToJson(const Scenario& s, const std::string& relative_to) {
  auto path = [&](const std::string& p) {
    return relative_to.empty() ? p : fs::relative(p, relative_to).string();
  };
  const WorldDef& w = s.world;
  Json boxes = Json::array(), lights = Json::array(), robots = Json::array();
  for (const Box& b : w.boxes) {
    boxes.push_back({{"x_m", b.x_m},
                     {"y_m", b.y_m},
                     {"yaw_rad", b.yaw_rad},
                     {"size_x_m", b.size_x_m},
                     {"size_y_m", b.size_y_m},
                     {"height_m", b.height_m}});
  }
  for (const Light& l : w.lights) {
    lights.push_back({{"x_m", l.x_m},
                      {"y_m", l.y_m},
                      {"z_m", l.z_m},
                      {"intensity", l.intensity},
                      {"attenuation", l.attenuation},
                      {"ambient", l.ambient}});
  }
  for (const RobotSpec& r : s.robots) {
    Json j = {{"x_m", r.pose.x_m}, {"y_m", r.pose.y_m}, {"yaw_rad", r.pose.yaw_rad}};
    if (!r.model.empty()) j["robot"] = path(r.model);
    if (!r.model_json.is_null()) j["robot"] = r.model_json;
    if (!r.vehicle.empty()) {
      j["vehicle"] = path(r.vehicle);
    } else {
      j["vehicle"] = r.vehicle_json;
    }
    if (r.lamp) {
      const LampModel& l = *r.lamp;
      j["lamp"] = {{"x_m", l.x_m},
                   {"y_m", l.y_m},
                   {"z_m", l.z_m},
                   {"intensity", l.intensity},
                   {"attenuation", l.attenuation},
                   {"ambient", l.ambient}};
    }
    robots.push_back(j);
  }
  return {{"arena",
           {{"width_m", w.width_m}, {"height_m", w.height_m}, {"wall_height_m", w.wall_height_m}}},
          {"ambient_irradiance", w.ambient_irradiance},
          {"dt_s", w.dt_s},
          {"duration_s", s.duration_s},
          {"seed", w.seed},
          {"world_seed", s.world_seed},
          {"threads", w.threads},
          {"memory_budget_mb", s.memory_budget_mb},
          {"boxes", boxes},
          {"lights", lights},
          {"floor", detail::floorToJson(w.floor)},
          {"robots", robots}};
}

Json scenarioSchema() {
  const Json number = {{"type", "number"}};
  const Json nonneg = {{"type", "number"}, {"minimum", 0}};
  const Json positive = {{"type", "number"}, {"exclusiveMinimum", 0}};
  const Json doc = {{"type", "string"}};
  const Json box_props = {
      {"x_m", number},        {"y_m", number},      {"yaw_rad", number}, {"size_x_m", positive},
      {"size_y_m", positive}, {"height_m", nonneg}, {"doc", doc}};
  const Json light_props = {
      {"x_m", number},
      {"y_m", number},
      {"z_m", number},
      {"intensity", nonneg},
      {"attenuation", {{"type", "array"}, {"minItems", 3}, {"maxItems", 3}, {"items", nonneg}}},
      {"ambient", nonneg},
      {"doc", doc}};
  auto object = [](Json props, Json required) {
    return Json{{"type", "object"},
                {"additionalProperties", false},
                {"properties", std::move(props)},
                {"required", std::move(required)}};
  };
  const Json vehicle = {{"anyOf",
                         {{{"type", "string"}},
                          {{"$ref", "#/definitions/vehicle"}},
                          {{"$ref", "#/definitions/controller"}}}}};
  const Json count = {{"type", "integer"}, {"minimum", 0}};
  const Json model = {{"anyOf", {{{"type", "string"}}, {{"$ref", "#/definitions/robot_model"}}}}};
  return object(
      {{"$schema", doc},
       {"description", doc},
       {"arena", object({{"width_m", positive},
                         {"height_m", positive},
                         {"wall_height_m", nonneg},
                         {"doc", doc}},
                        Json::array())},
       {"ambient_irradiance", nonneg},
       {"dt_s", positive},
       {"duration_s", nonneg},
       {"seed", count},
       {"threads", {{"type", "integer"}, {"minimum", 1}}},
       {"memory_budget_mb", {{"type", "integer"}, {"minimum", 1}, {"maximum", 1'000'000'000}}},
       {"world_seed", count},
       {"robot", model},
       {"vehicle", vehicle},
       {"boxes", {{"type", "array"}, {"items", object(box_props, {"x_m", "y_m"})}}},
       {"lights", {{"type", "array"}, {"items", object(light_props, {"x_m", "y_m"})}}},
       {"floor", detail::floorSchema()},
       {"robots",
        {{"type", "array"},
         {"items", object({{"x_m", number},
                           {"y_m", number},
                           {"yaw_rad", number},
                           {"robot", model},
                           {"vehicle", vehicle},
                           {"lamp", lampSchema()},
                           {"doc", doc}},
                          {"x_m", "y_m"})}}},
       {"generate", object({{"robots", count},
                            {"boxes", count},
                            {"lights", count},
                            {"clearance_m", nonneg},
                            {"wall_clearance_m", nonneg},
                            {"random_box_yaw", {{"type", "boolean"}}},
                            {"robot_radius_m", positive},
                            {"box", object(box_props, Json::array())},
                            {"light", object(light_props, Json::array())},
                            {"doc", doc}},
                           Json::array())}},
      Json::array({"arena"}));
}

}  // namespace vehicles::sim
