// Writing a plug-in: a shared library that adds behaviours, arbiters, conditions, actions,
// sensor types and scenario metrics to the `vehicles` command, without a `main` of its own.
//
//   #include <vehicles/plugin.h>
//   void registerMine(vehicles::PluginHost& host) {
//     host.types.add(...);    // behaviours and arbiters (vehicles/core/registry.h)
//     host.metrics.add(...);  // scenario metrics (vehicles/experiment/metric.h)
//   }
//   VEHICLES_PLUGIN("mine", "1.0.0", registerMine)
//
// Build it with vehicles_add_plugin(NAME SOURCES...) from find_package(vehicles): the library
// links none of the framework's libraries, whose code it uses from the `vehicles` command that
// loads it (a second copy would have its own symbol table, and read the wrong sensor groups).
// Load it with `vehicles --plugin PATH ...` or a document's "plugins": ["PATH"] list
// (docs/extending.md).
//
// The host reads the exported struct vehicles_plugin_info before it calls any of the plug-in's
// code: a plug-in of another ABI or another build (framework version, compiler, C++ library) is
// refused. register_types then fills SCRATCH registries, which the host merges into its own only
// when every name in them is free, so a refused plug-in leaves nothing registered.
#pragma once

#include <cstdint>

#include "vehicles/version.h"

namespace vehicles {

class Registry;
class ConditionTypes;
class ActionTypes;
namespace sim {
class SensorTypes;
}
namespace experiment {
class MetricRegistry;
}

// Bumped whenever anything a plug-in shares with the host changes layout or meaning
// (PluginHost, the registries, TypeInfo, Behavior, Arbiter, Percept, SensorType, Metric, ...).
inline constexpr std::uint32_t kPluginAbi = 1;

// What a plug-in registers into. Each member's header declares its add().
struct PluginHost {
  Registry& types;                      // behaviours and arbiters (vehicles/core/registry.h)
  ConditionTypes& conditions;           // condition kinds (vehicles/core/condition.h)
  ActionTypes& actions;                 // action kinds (vehicles/core/condition.h)
  sim::SensorTypes& sensors;            // sensor group kinds (vehicles/sim/sensor_type.h)
  experiment::MetricRegistry& metrics;  // scenario metrics (vehicles/experiment/metric.h)
};

}  // namespace vehicles

// The build a plug-in must match exactly. Everything it shares with the host is C++
// (std::string, std::function, vtables), so one built by another compiler, C++ library or
// framework version is refused by this text rather than crashing.
#define VEHICLES_PLUGIN_STR2(x) #x
#define VEHICLES_PLUGIN_STR(x) VEHICLES_PLUGIN_STR2(x)
#if defined(__clang__)
#define VEHICLES_PLUGIN_COMPILER "clang " __clang_version__
#else
#define VEHICLES_PLUGIN_COMPILER "gcc " __VERSION__
#endif
#if defined(_GLIBCXX_RELEASE)
#define VEHICLES_PLUGIN_STDLIB                                                         \
  "libstdc++ " VEHICLES_PLUGIN_STR(_GLIBCXX_RELEASE) " cxx11abi=" VEHICLES_PLUGIN_STR( \
      _GLIBCXX_USE_CXX11_ABI)
#else
#define VEHICLES_PLUGIN_STDLIB "another C++ library"
#endif
#define VEHICLES_PLUGIN_BUILD_ID \
  "vehicles " VEHICLES_VERSION_STRING "; " VEHICLES_PLUGIN_COMPILER "; " VEHICLES_PLUGIN_STDLIB

extern "C" {
// Defined once, next to the process's symbol table (core/src/symbol.cpp): a plug-in in which
// the loader finds its own definition carries its own copy of the framework's libraries.
extern const char vehicles_symbol_table_marker;

// The plug-in's exported description. The layout of field 0 (abi) is frozen for ever; the
// fields after it are read only when abi matches.
struct vehicles_plugin_info_v1 {
  std::uint32_t abi;
  const char* build_id;
  const char* name;     // the plug-in's own name, e.g. "curious"
  const char* version;  // the plug-in's own version, e.g. "1.2.0"
  // Registers the plug-in's types; may throw (the host reports it, and registers nothing).
  void (*register_types)(vehicles::PluginHost& host);
};
}

// Defines the exported description; use once per plug-in, at namespace scope.
#define VEHICLES_PLUGIN(NAME, VERSION, FUNCTION)          \
  extern "C" __attribute__((visibility("default"), used)) \
  const vehicles_plugin_info_v1 vehicles_plugin_info = {  \
      vehicles::kPluginAbi, VEHICLES_PLUGIN_BUILD_ID, NAME, VERSION, FUNCTION};
