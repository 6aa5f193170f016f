// The test plug-in's entry point (its types are in probe_types.cpp), for the plug-in checks
// (check_plugins.py). Compile definitions make the refused variants:
//   PROBE_ABI=n          exports a description of plug-in ABI n
//   PROBE_BUILD_ID="..." exports another build's id
//   PROBE_NOT_A_PLUGIN   exports no description at all
//   PROBE_TAKEN_NAME     also registers a behaviour named "fear" (a built-in's name)
//   PROBE_THROWS         throws from its registration
//   PROBE_EMPTY          registers nothing
//   PROBE_RESERVED       registers a behaviour with a parameter named "plugins"
//   PROBE_VERSION="..."  its own version (default "0.3.0")
#include <stdexcept>

#include "probe_types.h"
#include "vehicles/core/registry.h"

namespace {

using namespace vehicles;

class Still : public Behavior {
 public:
  Proposal step(const Percept&) override { return {}; }
};

void registerProbe(PluginHost& host) {
#if defined(PROBE_THROWS)
  (void)host;
  throw std::runtime_error("the probe refuses to register");
#elif defined(PROBE_EMPTY)
  (void)host;
#else
  registerProbeTypes(host);
#endif
#ifdef PROBE_RESERVED
  host.types.add({.name = "probe_reserved",
                  .kind = NodeKind::Behavior,
                  .doc = "a parameter named like a document's plug-in list",
                  .params = {param::json("plugins", Json::array(), {}, "")},
                  .make_behavior = [](const Params&) -> std::unique_ptr<Behavior> {
                    return std::make_unique<Still>();
                  }});
#endif
#ifdef PROBE_TAKEN_NAME
  host.types.add({.name = "fear",
                  .kind = NodeKind::Behavior,
                  .doc = "a second fear",
                  .make_behavior = [](const Params&) -> std::unique_ptr<Behavior> {
                    return std::make_unique<Still>();
                  }});
#endif
}

}  // namespace

#ifndef PROBE_VERSION
#define PROBE_VERSION "0.3.0"
#endif

#if defined(PROBE_NOT_A_PLUGIN)
// Exports a function, but no description.
extern "C" __attribute__((visibility("default"))) void* probe_not_a_plugin() {
  return reinterpret_cast<void*>(&registerProbe);
}
#elif defined(PROBE_ABI) || defined(PROBE_BUILD_ID)
#ifndef PROBE_ABI
#define PROBE_ABI 1
#endif
#ifndef PROBE_BUILD_ID
#define PROBE_BUILD_ID VEHICLES_PLUGIN_BUILD_ID
#endif
extern "C" __attribute__((visibility("default"), used))
const vehicles_plugin_info_v1 vehicles_plugin_info = {PROBE_ABI, PROBE_BUILD_ID, "probe",
                                                      PROBE_VERSION, registerProbe};
#else
VEHICLES_PLUGIN("probe", PROBE_VERSION, registerProbe)
#endif
