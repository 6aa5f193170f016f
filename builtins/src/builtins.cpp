#include "vehicles/builtins.h"

#include "vehicles/arbiters/arbiters.h"
#include "vehicles/behaviors/behaviors.h"

namespace vehicles {

void registerBuiltins(Registry& registry) {
  behaviors::registerBehaviors(registry);
  arbiters::registerArbiters(registry);
}

Registry builtinRegistry() {
  Registry registry;
  registerBuiltins(registry);
  return registry;
}

}  // namespace vehicles
