#include "vehicles/experiment/documents.h"

#include <string>

#include "vehicles/core/controller.h"
#include "vehicles/experiment/experiment.h"
#include "vehicles/sim/documents.h"

namespace vehicles::experiment {

bool isExperiment(const Json& document) {
  // (a scenario has an arena; an experiment names its base scenario)
  return document.is_object() && document.contains("scenario") && !document.contains("arena");
}

std::string validateAnyFile(const std::string& path, const Registry& registry,
                            const MetricRegistry& metrics, const std::string& robot_model,
                            std::vector<ConfigWarning>* warnings) {
  const Json document = loadJsonFile(path);
  if (!isExperiment(document) || !robot_model.empty()) {
    return sim::validateFile(path, registry, robot_model, warnings);
  }
  const Experiment e = experimentFromJson(document, path, registry, metrics);
  if (warnings) {
    // The base scenario's, and the levels' own nodes (e.g. an arbiter a level puts in place).
    *warnings = sim::scenarioWarnings(sim::loadScenario(e.scenario_file), registry);
    for (ConfigWarning& w : typicalRangeWarnings(document, registry, path)) {
      warnings->push_back(std::move(w));
    }
  }
  std::string factors;
  for (const Factor& f : e.factors) {
    factors.append(factors.empty() ? "" : " x ")
        .append(f.name)
        .append(" (")
        .append(std::to_string(f.levels.size()))
        .append(")");
  }
  return "experiment, " + std::to_string(e.runCount()) + " runs: " + std::to_string(e.worlds) +
         " worlds x " + std::to_string(e.replicates) + " replicates x " +
         (factors.empty() ? std::string("1 cell") : factors);
}

Json fullSchema(const Registry& registry, const MetricRegistry& metrics) {
  Json schema = sim::fullSchema(registry);
  schema["definitions"]["experiment"] = experimentSchema(metrics);
  schema["anyOf"].push_back({{"$ref", "#/definitions/experiment"}});
  schema["description"] =
      "a vehicle, a bare controller, a percept script, a robot model, a scenario or an "
      "experiment for the vehicles framework";
  return schema;
}

}  // namespace vehicles::experiment
