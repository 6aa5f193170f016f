// The plug-in's entry point: the exported description the `vehicles` command reads before it
// calls anything here (vehicles/plugin.h), and the function that registers the types into the
// host's scratch registries.
#include <vehicles/plugin.h>

#include "curious/curious.h"

namespace {

void registerCurious(vehicles::PluginHost& host) {
  curious::registerTypes(host.types, host.metrics);
}

}  // namespace

VEHICLES_PLUGIN("curious", "1.0.0", registerCurious)
