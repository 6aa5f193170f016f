// The built-in condition and action kinds (condition_kinds.cpp), built once: what
// conditionKinds() and actionKinds() list before the kinds plug-ins add, and what
// parseCondition takes the built-in kinds' keys from without building them again.
#pragma once

#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles {

const std::vector<TypeInfo>& builtinConditionKinds();
const std::vector<TypeInfo>& builtinActionKinds();

}  // namespace vehicles
