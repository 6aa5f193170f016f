// The specs of a vehicle's and a controller's top level (private to vehicles::core).
#pragma once

#include "vehicles/core/params.h"

namespace vehicles::detail {

const ParamSpec& controllerSpec();
const ParamSpec& vehicleSpec();
// An arbiter's input: a name, an inline node, or {"use", "weight", "threshold"} (useEntrySpec).
const ParamSpec& entrySpec();
const ParamSpec& useEntrySpec();

}  // namespace vehicles::detail
