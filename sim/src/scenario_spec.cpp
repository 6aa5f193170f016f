// What a scenario may hold, declared once (core/params.h): scenarioFromJson checks a document
// against it and reads the values with their defaults, and scenarioSchema generates the JSON
// Schema from it. Defaults come from the structs they fill (Box, Light, GeneratorDef).
#include <numbers>

#include "document_specs.h"
#include "floor_json.h"
#include "numbers.h"
#include "vehicles/sim/robot_model.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::sim::detail {

namespace {

constexpr double kTurns_rad = 4 * std::numbers::pi;

ParamSpec boxSpec(std::string name, bool centre) {
  const Box def;
  std::vector<ParamSpec> fields;
  if (centre) {
    fields.push_back(
        param::number("x_m", 0, 0, kInf, "centre x, m (inside the arena)").requiredKey());
    fields.push_back(
        param::number("y_m", 0, 0, kInf, "centre y, m (inside the arena)").requiredKey());
  }
  fields.push_back(param::number("yaw_rad", def.yaw_rad, -kTurns_rad, kTurns_rad, "heading, rad"));
  fields.push_back(param::number("size_x_m", def.size_x_m, 1e-4, kInf, "length along its x, m"));
  fields.push_back(param::number("size_y_m", def.size_y_m, 1e-4, kInf, "length along its y, m"));
  fields.push_back(param::number("height_m", def.height_m, 0, kInf, "height, m"));
  return param::object(std::move(name), "a box", std::move(fields),
                       centre ? "a box: an obstacle the IR sensors see and robots bump into"
                              : "what generated boxes are like (their position is drawn)");
}

ParamSpec lightSpec(std::string name, bool position) {
  const Light def;
  std::vector<ParamSpec> fields;
  if (position) {
    fields.push_back(param::number("x_m", 0, -kInf, kInf, "x, m").requiredKey());
    fields.push_back(param::number("y_m", 0, -kInf, kInf, "y, m").requiredKey());
  }
  fields.push_back(param::number("z_m", def.z_m, -kInf, kInf, "height above the floor, m"));
  fields.push_back(param::number("intensity", def.intensity, 0, kInf, "intensity"));
  fields.push_back(attenuationSpec(def.attenuation));
  fields.push_back(
      param::number("ambient", def.ambient, 0, kInf, "added even when occluded or behind"));
  return param::object(
      std::move(name), "a light", std::move(fields),
      position ? "a point light" : "what generated lights are like (their position is drawn)");
}

ParamSpec vehicleRef() {
  return param::anyOf(
      "vehicle",
      {param::string("", nullptr, "a vehicle file, relative to this one")
           .called("a vehicle file name"),
       param::json(
           "", nullptr,
           {{"anyOf",
             {{{"$ref", "#/definitions/vehicle"}}, {{"$ref", "#/definitions/controller"}}}}},
           "an inline vehicle or controller")
           .called("an inline vehicle object")},
      "the vehicle: a file name or an inline vehicle");
}

ParamSpec modelRef() {
  return param::anyOf(
      "robot",
      {param::string("", nullptr, "a robot model file, relative to this one")
           .called("a robot model file name"),
       param::json("", nullptr, {{"$ref", "#/definitions/robot_model"}}, "an inline robot model")
           .called("an inline robot model")},
      "the robot model: a file name or an inline model");
}

ParamSpec robotSpec() {
  return param::object("", "a robot",
                       {param::number("x_m", 0, -kInf, kInf, "x, m").requiredKey(),
                        param::number("y_m", 0, -kInf, kInf, "y, m").requiredKey(),
                        param::number("yaw_rad", 0, -kTurns_rad, kTurns_rad, "heading, rad"),
                        modelRef(), vehicleRef(), lampSpec("lamp")},
                       "a robot placed by hand");
}

ParamSpec generatorSpec() {
  const GeneratorDef def;
  return param::object(
      "generate", "a generator",
      {param::integer("robots", def.robots, 0, 1'000'000, "robots placed at random"),
       param::integer("boxes", def.boxes, 0, 1'000'000, "boxes placed at random"),
       param::integer("lights", def.lights, 0, 100'000, "lights placed at random"),
       param::number("clearance_m", def.clearance_m, 0, kInf, "between any two placed objects, m"),
       param::number("wall_clearance_m", def.wall_clearance_m, 0, kInf, "from the walls, m"),
       boxSpec("box", false),
       param::boolean("random_box_yaw", def.random_box_yaw, "boxes at random headings"),
       lightSpec("light", false),
       param::number("robot_radius_m", 0.037, 1e-4, kInf,
                     "the radius a placed robot keeps clear, m")},
      "objects placed at random (from the world seed)");
}

}  // namespace

ParamSpec attenuationSpec(const std::array<double, 3>& def) {
  return param::array("attenuation", param::number("", 0, 0, kInf, ""),
                      "[a0, a1, a2]: intensity / (a0 + a1 d + a2 d^2), d in m")
      .sized(3, 3)
      .called("[a0, a1, a2]")
      .withDefault(Json(def));
}

std::array<double, 3> readAttenuation(const Json& light, const JsonPointer& at) {
  const auto a = light["attenuation"].get<std::array<double, 3>>();
  if (a[0] == 0 && a[1] == 0 && a[2] == 0) {
    throw ConfigError("", (at / "attenuation").to_string(),
                      "an attenuation with a coefficient above 0", "[0, 0, 0]");
  }
  return a;
}

ParamSpec lampSpec(std::string name) {
  const LampModel def;
  return param::object(
      std::move(name), "a lamp",
      {param::number("x_m", def.x_m, -10, 10, "x in the robot's frame, m"),
       param::number("y_m", def.y_m, -10, 10, "y in the robot's frame, m"),
       param::number("z_m", def.z_m, 0, 100, "height above the floor, m"),
       param::number("intensity", def.intensity, 0, kInf, "intensity"),
       attenuationSpec(def.attenuation),
       param::number("ambient", def.ambient, 0, kInf, "added even when occluded or behind")},
      "a lamp the robot carries: a point light that moves with it");
}

const ParamSpec& scenarioSpec() {
  static const ParamSpec spec = param::object(
      "", "a scenario",
      {param::string("$schema", nullptr, "the schema this file follows").mayBeAbsent(),
       param::plugins(),
       param::string("description", nullptr, "what the scenario is").mayBeAbsent(),
       param::object("arena", "an arena",
                     {param::number("width_m", 1.0, 1e-3, 1e6, "along x, m"),
                      param::number("height_m", 1.0, 1e-3, 1e6, "along y, m"),
                      param::number("wall_height_m", 0.1, 0, kInf, "the walls' height, m")},
                     "the walled rectangle the world is in")
           .requiredKey(),
       param::number("ambient_irradiance", 0, 0, kInf, "light everywhere, added to every sensor"),
       param::number("dt_s", 0.032, 1e-6, 10, "the step, s")
           .typically(1e-4, 0.1,
                      "a longer step makes motion and sensing coarse; is it in milliseconds?"),
       param::number("duration_s", 60, 0, kMaxDuration_s, "how long a run lasts, s"),
       param::integer("seed", 0, 0, static_cast<double>(kMaxSeed), "the run's seed (noise)"),
       param::integer("world_seed", 0, 0, static_cast<double>(kMaxSeed),
                      "the seed of what is generated (default: seed)")
           .mayBeAbsent(),
       param::integer("threads", 1, 1, kMaxThreads, "threads stepping the world"),
       param::integer("memory_budget_mb", static_cast<long long>(kDefaultMemoryBudget_MB), 1,
                      1'000'000'000, "the memory the world may take, MB"),
       modelRef(), vehicleRef(),
       param::array("boxes", boxSpec("", true), "boxes placed by hand").called("an array of boxes"),
       param::array("lights", lightSpec("", true), "lights placed by hand")
           .called("an array of lights"),
       floorSpec(),
       param::array("robots", robotSpec(), "robots placed by hand").called("an array of robots"),
       generatorSpec()},
      "a scenario: arena, obstacles, lights, floor and robots");
  return spec;
}

}  // namespace vehicles::sim::detail
