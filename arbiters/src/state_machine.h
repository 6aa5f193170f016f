// The state machine arbiter (private to vehicles::arbiters): its factory, and the specs of its
// "states" and "transitions" parameters.
#pragma once

#include <memory>

#include "vehicles/core/registry.h"

namespace vehicles::arbiters::detail {

ParamSpec statesSpec();
ParamSpec transitionsSpec();

// Builds a state machine from its checked parameters ("initial", "states", "transitions").
std::unique_ptr<Arbiter> makeStateMachine(const Params& p, BuildContext& ctx);

}  // namespace vehicles::arbiters::detail
