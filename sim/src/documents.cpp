#include "vehicles/sim/documents.h"

#include <fmt/format.h>

#include <set>

#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"
#include "vehicles/core/script.h"
#include "vehicles/sim/robot_model.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::sim {

DocumentKind documentKind(const Json& document, const std::string& file) {
  if (document.is_object()) {
    if (document.contains("arena")) return DocumentKind::Scenario;
    if (document.contains("controller")) return DocumentKind::Vehicle;
    if (document.contains("arbiter") || document.contains("behaviors")) {
      return DocumentKind::Controller;
    }
    if (document.contains("ticks")) return DocumentKind::PerceptScript;
    if (document.contains("sensors") || document.contains("base")) return DocumentKind::RobotModel;
  }
  throw ConfigError(
      file, "",
      "a vehicle (\"controller\"), a controller (\"arbiter\"), a percept script "
      "(\"ticks\"), a robot model (\"sensors\" or \"base\") or a scenario (\"arena\")",
      describe(document));
}

std::vector<ConfigWarning> scenarioWarnings(const Scenario& scenario, const Registry& registry) {
  std::vector<ConfigWarning> out = scenario.typical_warnings;
  if (scenario.robots.empty()) {
    out.push_back({scenario.file, "",
                   "the scenario places no robots (no \"robots\" and no robots to "
                   "\"generate\"): it runs, but nothing moves"});
  }
  std::set<std::string> seen;  // each vehicle once: a file, or an inline one by its pointer
  for (const RobotSpec& r : scenario.robots) {
    if (!seen.insert(r.vehicle.empty() ? "#" + r.vehicle_at : r.vehicle).second) continue;
    if (r.vehicle.empty()) {
      for (ConfigWarning w : typicalRangeWarnings(r.vehicle_json, registry, scenario.file)) {
        w.pointer = r.vehicle_at + w.pointer;
        out.push_back(std::move(w));
      }
    } else {
      for (ConfigWarning& w : typicalRangeWarnings(loadJsonFile(r.vehicle), registry, r.vehicle)) {
        out.push_back(std::move(w));
      }
    }
  }
  return out;
}

std::string validateFile(const std::string& path, const Registry& registry,
                         const std::string& robot_model, std::vector<ConfigWarning>* warnings) {
  const Json document = loadJsonFile(path);
  const DocumentKind kind = documentKind(document, path);
  if (!robot_model.empty() && kind != DocumentKind::Vehicle && kind != DocumentKind::Controller) {
    throw ConfigError(path, "", "a vehicle or controller (to check against --robot)",
                      "another kind of document");
  }
  switch (kind) {
    case DocumentKind::Vehicle:
    case DocumentKind::Controller: {
      const Controller c = controllerFromDocument(document, registry, path);
      if (warnings) *warnings = typicalRangeWarnings(document, registry, path);
      const std::size_t nodes = c.nodeNames().size();
      const auto groups = c.sensorGroups();
      std::string summary =
          fmt::format("vehicle, {} node{}; sensor groups: {}", nodes, nodes == 1 ? "" : "s",
                      groups.empty() ? std::string("none") : joinNames(groups));
      // The robot model it runs on: the one given, else its own.
      std::string model_file = robot_model;
      Json model_document;
      if (!model_file.empty()) {
        model_document = loadJsonFile(model_file);
      } else if (document.contains("robot") && document["robot"].is_string()) {
        model_file = resolvePath(path, document["robot"].get<std::string>());
        model_document = loadReferencedJson(model_file, path, "/robot", "a robot model file");
      }
      if (!model_file.empty()) {
        const RobotModel m = robotModelFromJson(model_document, model_file);
        checkSensorGroups(c, m, path);
        summary += fmt::format("; fits robot model \"{}\"", m.name);
      }
      return summary;
    }
    case DocumentKind::PerceptScript:
      return fmt::format("percept script, {} ticks", perceptsFromScript(document, path).size());
    case DocumentKind::RobotModel: {
      const RobotModel m = robotModelFromJson(document, path);
      std::vector<std::string> groups;
      for (const auto& g : m.groups)
        groups.push_back(g.name + "[" + std::to_string(g.sensors.size()) + "]");
      return fmt::format("robot model \"{}\", sensor groups: {}", m.name, joinNames(groups));
    }
    case DocumentKind::Scenario: {
      const Scenario s = scenarioFromJson(document, path);
      const World w = buildWorld(s, registry);
      if (warnings) *warnings = scenarioWarnings(s, registry);
      return fmt::format("scenario, {} robots, {} boxes, {} lights, {} s", w.robotCount(),
                         s.world.boxes.size(), s.world.lights.size(), s.duration_s);
    }
  }
  return "";
}

Json fullSchema(const Registry& registry) {
  Json schema = registry.schema();
  schema["definitions"]["robot_model"] = robotModelSchema();
  schema["definitions"]["scenario"] = scenarioSchema();
  schema["anyOf"].push_back({{"$ref", "#/definitions/robot_model"}});
  schema["anyOf"].push_back({{"$ref", "#/definitions/scenario"}});
  schema["description"] =
      "a vehicle, a bare controller, a percept script, a robot model or a scenario for the "
      "vehicles framework";
  return schema;
}

}  // namespace vehicles::sim
