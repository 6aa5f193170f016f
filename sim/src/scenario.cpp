#include "vehicles/sim/scenario.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "document_specs.h"
#include "floor_json.h"
#include "numbers.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/files.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/core/random.h"

namespace vehicles::sim {

namespace fs = std::filesystem;
using detail::kInf;

namespace {

// (every reader below takes a value checked against scenarioSpec, with its defaults)

Box readBox(const Json& v, const Box& def) {
  Box b = def;
  b.x_m = v.value("x_m", def.x_m);
  b.y_m = v.value("y_m", def.y_m);
  b.yaw_rad = v["yaw_rad"].get<double>();
  b.size_x_m = v["size_x_m"].get<double>();
  b.size_y_m = v["size_y_m"].get<double>();
  b.height_m = v["height_m"].get<double>();
  return b;
}

Light readLight(const Json& v, const JsonPointer& at) {
  Light l;
  l.x_m = v.value("x_m", l.x_m);
  l.y_m = v.value("y_m", l.y_m);
  l.z_m = v["z_m"].get<double>();
  l.intensity = v["intensity"].get<double>();
  l.ambient = v["ambient"].get<double>();
  l.attenuation = detail::readAttenuation(v, at);
  return l;
}

// A "robot" entry: a model file name or an inline model object.
void readModelRef(const Json& v, const JsonPointer& at, const std::string& file, RobotSpec& spec) {
  spec.model_at = at.to_string();
  if (v.is_object()) {
    spec.model.clear();
    spec.model_json = v;
  } else {
    spec.model = resolvePath(file, v.get<std::string>());
    spec.model_json = nullptr;
  }
}

// A "vehicle" entry: a vehicle file name or an inline vehicle (or controller) object.
void readVehicleRef(const Json& v, const JsonPointer& at, const std::string& file,
                    RobotSpec& spec) {
  spec.vehicle_at = at.to_string();
  if (v.is_object()) {
    spec.vehicle.clear();
    spec.vehicle_json = v;
  } else {
    spec.vehicle = resolvePath(file, v.get<std::string>());
    spec.vehicle_json = nullptr;
  }
}

// The overrides take the ranges of the fields they replace, so that a world saved with them
// loads back (and a NaN or a duration of 1e300 s never reaches the step count).
void checkOverrides(std::optional<std::uint64_t> seed, std::optional<double> duration_s) {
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
}

// The document checked against scenarioSpec, with its defaults. When it has mistakes, the files
// it names that cannot be read are reported with them (at the keys naming them), so that one
// validate shows both kinds.
Json readScenarioDocument(const Json& document, const std::string& file) {
  ErrorList errors;
  checkValue(detail::scenarioSpec(), document, JsonPointer(), errors);
  if (errors.empty()) return withDefaults(detail::scenarioSpec(), document);
  auto checkFile = [&](const Json& object, const JsonPointer& at, const char* key,
                       const std::string& what) {
    const auto it = object.find(key);
    if (it == object.end() || !it->is_string()) return;
    const std::string path = resolvePath(file, it->get<std::string>());
    try {
      checkReferencedFile(path, "", (at / key).to_string(), what);
    } catch (const ConfigError& e) {
      errors.add(e);
    }
  };
  if (document.is_object()) {
    checkFile(document, JsonPointer(), "robot", "a robot model file");
    checkFile(document, JsonPointer(), "vehicle", "a vehicle file");
    const auto robots = document.find("robots");
    for (std::size_t i = 0; robots != document.end() && robots->is_array() && i < robots->size();
         ++i) {
      if (!(*robots)[i].is_object()) continue;
      checkFile((*robots)[i], JsonPointer("/robots") / i, "robot", "a robot model file");
      checkFile((*robots)[i], JsonPointer("/robots") / i, "vehicle", "a vehicle file");
    }
  }
  try {
    errors.throwIfAny();
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
  return document;  // (not reached)
}

}  // namespace

Scenario scenarioFromJson(const Json& document, const std::string& file,
                          std::optional<std::uint64_t> seed, std::optional<double> duration_s) {
  checkOverrides(seed, duration_s);
  const Json d = readScenarioDocument(document, file);
  try {
    Scenario s;
    s.file = file;
    typicalWarnings(detail::scenarioSpec(), d, JsonPointer(), file, s.typical_warnings);
    WorldDef& w = s.world;
    w.width_m = d["arena"]["width_m"].get<double>();
    w.height_m = d["arena"]["height_m"].get<double>();
    w.wall_height_m = d["arena"]["wall_height_m"].get<double>();
    w.dt_s = d["dt_s"].get<double>();
    w.ambient_irradiance = d["ambient_irradiance"].get<double>();
    s.duration_s = duration_s ? *duration_s : d["duration_s"].get<double>();
    w.seed = seed ? *seed : d["seed"].get<std::uint64_t>();
    s.world_seed = d.contains("world_seed") ? d["world_seed"].get<std::uint64_t>() : w.seed;
    w.threads = d["threads"].get<int>();
    s.memory_budget_mb = d["memory_budget_mb"].get<std::uint64_t>();
    RobotSpec base;
    if (d.contains("robot")) readModelRef(d["robot"], JsonPointer("/robot"), file, base);
    if (d.contains("vehicle")) readVehicleRef(d["vehicle"], JsonPointer("/vehicle"), file, base);
    if (d.contains("boxes")) {
      for (std::size_t i = 0; i < d["boxes"].size(); ++i) {
        const Box b = readBox(d["boxes"][i], Box{});
        const JsonPointer at = JsonPointer("/boxes") / i;
        // (a box centred outside touches nothing: most likely a slip of units)
        if (b.x_m > w.width_m) {
          throw ConfigError("", (at / "x_m").to_string(),
                            fmt::format("a centre inside the arena, in [0, {}]", w.width_m),
                            describe(d["boxes"][i]["x_m"]));
        }
        if (b.y_m > w.height_m) {
          throw ConfigError("", (at / "y_m").to_string(),
                            fmt::format("a centre inside the arena, in [0, {}]", w.height_m),
                            describe(d["boxes"][i]["y_m"]));
        }
        w.boxes.push_back(b);
      }
    }
    if (d.contains("lights")) {
      for (std::size_t i = 0; i < d["lights"].size(); ++i) {
        w.lights.push_back(readLight(d["lights"][i], JsonPointer("/lights") / i));
      }
    }
    if (d.contains("floor")) w.floor = detail::readFloor(d["floor"], JsonPointer("/floor"), w);
    if (d.contains("robots")) {
      for (std::size_t i = 0; i < d["robots"].size(); ++i) {
        const Json& r = d["robots"][i];
        const JsonPointer at = JsonPointer("/robots") / i;
        RobotSpec spec = base;
        spec.pose = {r["x_m"].get<double>(), r["y_m"].get<double>(), r["yaw_rad"].get<double>()};
        if (r.contains("robot")) readModelRef(r["robot"], at / "robot", file, spec);
        if (r.contains("lamp")) spec.lamp = readLamp(r["lamp"], at / "lamp");
        if (r.contains("vehicle")) readVehicleRef(r["vehicle"], at / "vehicle", file, spec);
        throwIfMemoryExhausted();
        s.robots.push_back(std::move(spec));
      }
    }
    if (d.contains("generate")) {
      const Json& g = d["generate"];
      const JsonPointer at("/generate");
      GeneratorDef gen;
      gen.robots = g["robots"].get<int>();
      gen.boxes = g["boxes"].get<int>();
      gen.lights = g["lights"].get<int>();
      gen.clearance_m = g["clearance_m"].get<double>();
      gen.wall_clearance_m = g["wall_clearance_m"].get<double>();
      gen.random_box_yaw = g["random_box_yaw"].get<bool>();
      if (g.contains("box")) gen.box = readBox(g["box"], Box{});
      if (g.contains("light")) gen.light = readLight(g["light"], at / "light");
      try {
        generate(gen, s.world_seed, w, s.robots, base, g["robot_radius_m"].get<double>());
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

Json scenarioSchema() { return paramSchema(detail::scenarioSpec()); }

}  // namespace vehicles::sim
