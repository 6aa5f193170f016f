// The specs of a state machine's "states" and "transitions" parameters (private to
// vehicles::arbiters).
#pragma once

#include "vehicles/core/params.h"

namespace vehicles::arbiters::detail {

ParamSpec statesSpec();
ParamSpec transitionsSpec();

}  // namespace vehicles::arbiters::detail
