// The specs of the simulator's documents (core/params.h): what a scenario, and the parts a
// robot model shares with it, may hold.
#pragma once

#include <array>
#include <string>

#include "vehicles/core/params.h"

namespace vehicles::sim::detail {

// The whole scenario document.
const ParamSpec& scenarioSpec();
// The whole robot model document (with its base merged in).
// (built on each call: its sensor groups are the sensor kinds registered by then, which a
// document's plug-ins may have added)
ParamSpec robotModelSpec();
// A lamp a robot carries (in a robot model, or on one robot of a scenario).
ParamSpec lampSpec(std::string name);
// A light's [a0, a1, a2].
ParamSpec attenuationSpec(const std::array<double, 3>& def);
// The "attenuation" of a checked light or lamp object at `at`; ConfigError when it is all 0.
std::array<double, 3> readAttenuation(const Json& light, const JsonPointer& at);

}  // namespace vehicles::sim::detail
