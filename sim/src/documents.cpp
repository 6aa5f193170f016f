#include "vehicles/sim/documents.h"

#include <fmt/format.h>

#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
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

std::string validateFile(const std::string& path, const Registry& registry) {
  const Json document = loadJsonFile(path);
  switch (documentKind(document, path)) {
    case DocumentKind::Vehicle:
    case DocumentKind::Controller: {
      const Controller c = controllerFromDocument(document, registry, path);
      const std::size_t nodes = c.nodeNames().size();
      const auto groups = c.sensorGroups();
      return fmt::format("vehicle, {} node{}; sensor groups: {}", nodes, nodes == 1 ? "" : "s",
                         groups.empty() ? std::string("none") : joinNames(groups));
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
