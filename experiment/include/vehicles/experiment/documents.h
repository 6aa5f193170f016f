// Every document kind the framework reads, experiments included: detection, validation and
// the JSON Schema that `vehicles schema` prints.
#pragma once

#include <string>

#include "vehicles/core/registry.h"
#include "vehicles/experiment/metric.h"

namespace vehicles::experiment {

// An experiment is an object with "scenario" and "metrics".
bool isExperiment(const Json& document);

// Checks any document (experiments: every level and cell builds); returns a one-line
// description. Throws ConfigError.
// robot_model: a robot model file to check a vehicle against (sim::validateFile).
std::string validateAnyFile(const std::string& path, const Registry& registry,
                            const MetricRegistry& metrics = metricTypes(),
                            const std::string& robot_model = "",
                            std::vector<ConfigWarning>* warnings = nullptr);

// sim::fullSchema with the experiment definition added.
Json fullSchema(const Registry& registry, const MetricRegistry& metrics = metricTypes());

}  // namespace vehicles::experiment
