// The built-in types of every module, registered by one explicit call (static initialisers
// would be dropped from a static library).
#pragma once

#include "vehicles/core/registry.h"

namespace vehicles {

// Registers every built-in behaviour and arbiter.
void registerBuiltins(Registry& registry);

// A registry holding the built-ins.
Registry builtinRegistry();

}  // namespace vehicles
