// Loads plug-in libraries (vehicles/plugin.h) into the process's registries: behaviours and
// arbiters into a Registry, and the process's condition, action, sensor and metric types.
//
// A library is refused, with its reason and the fix, when it is missing, cannot be loaded (an
// undefined symbol: built against another framework, or with sanitizers this program lacks), is
// not a plug-in, is of another plug-in ABI or another build, carries its own copy of the
// framework's libraries, fails in its registration, or registers a name already taken. A refused
// library registers nothing. A loaded one stays loaded for the rest of the process.
//
// Not thread-safe with respect to readers of the registries: load plug-ins before runs start
// (documents are read, and their plug-ins loaded, before a sweep's workers start).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles::plugins {

struct LoadedPlugin {
  std::string path;  // absolute, normalised
  std::string name;  // the plug-in's own name and version
  std::string version;
  std::string sha256;  // of the library file, as sha256sum prints it
  // What it registered, as "behaviour curious", "arbiter hysteresis", "metric light_visits".
  std::vector<std::string> types;
};

// Loads the library at path (relative to the working directory) into registry and the process's
// other registries. Loading a library already loaded (the same file) returns it again. Throws
// PluginRefusal (vehicles/core/document_plugins.h).
const LoadedPlugin& loadPlugin(const std::string& path, Registry& registry);

// The plug-ins loaded so far, in load order.
const std::vector<LoadedPlugin>& loadedPlugins();

// The plug-in that registered a type ("behaviour", "arbiter", "condition", "action", "sensor",
// "metric") of this name, or null for a built-in.
const LoadedPlugin* pluginOf(std::string_view kind, std::string_view name);

// Makes the "plugins" lists of documents (loadJsonFile) load into registry, which must outlive
// every later document reading.
void installDocumentLoader(Registry& registry);

// Removes every "--plugin PATH" and "--plugin=PATH" from argv (before the command line is
// parsed: plug-ins must be loaded before their types are read) and returns the paths in order.
// Throws PluginRefusal for a --plugin without a path.
std::vector<std::string> takePluginOptions(int& argc, char** argv);

// The SHA-256 of a file's bytes in lower-case hex; throws std::runtime_error when unreadable.
std::string fileSha256(const std::string& path);

}  // namespace vehicles::plugins
