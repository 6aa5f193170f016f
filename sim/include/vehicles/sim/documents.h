// Every kind of JSON document the tool reads, recognised by its keys: vehicles and bare
// controllers, percept scripts, robot models and scenarios.
#pragma once

#include <string>
#include <vector>

#include "vehicles/core/registry.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::sim {

enum class DocumentKind { Vehicle, Controller, PerceptScript, RobotModel, Scenario };

// The kind of a document by its keys; ConfigError when none fits.
DocumentKind documentKind(const Json& document, const std::string& file);

// Loads and fully checks a file of any kind (a scenario is built, with its robot models and
// vehicles); returns a one-line summary. Throws ConfigError. A vehicle is checked against a robot
// model too (every sensor group it reads): robot_model when given, else the vehicle's own
// "robot" file.
std::string validateFile(const std::string& path, const Registry& registry,
                         const std::string& robot_model = "",
                         std::vector<ConfigWarning>* warnings = nullptr);

// What is allowed but unusual in a scenario: numbers outside their typical range in it
// (Scenario::typical_warnings) and in its vehicles (inline, or each vehicle file once, named by its
// file), and a scenario that places no robots.
std::vector<ConfigWarning> scenarioWarnings(const Scenario& scenario, const Registry& registry);

// The JSON Schema (draft-07) of every document kind.
Json fullSchema(const Registry& registry);

}  // namespace vehicles::sim
