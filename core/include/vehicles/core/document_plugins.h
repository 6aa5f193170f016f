// A document's "plugins" list: the plug-in libraries (vehicles/plugin.h) its types come from,
// paths relative to the document's folder. loadJsonFile loads them, through the loader a program
// installs (the `vehicles` command installs vehicles::plugins' loader), before the document is
// read, so that its types are known when it is checked. Without an installed loader a document
// with plug-ins is refused.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace vehicles {

// A plug-in the loader refuses: why, and what to do about it.
class PluginRefusal : public std::runtime_error {
 public:
  PluginRefusal(std::string library, std::string reason, std::string fix);
  const std::string& library() const { return library_; }
  const std::string& reason() const { return reason_; }
  const std::string& fix() const { return fix_; }

 private:
  std::string library_, reason_, fix_;
};

// Loads one plug-in library (an absolute path); idempotent per library. Throws PluginRefusal.
using PluginLoader = std::function<void(const std::string& library)>;

// Installs the loader documents' "plugins" lists go through (an empty one: none).
void setPluginLoader(PluginLoader loader);

// Loads the "plugins" lists of a document read from the file `document`: at its top level and in
// any object inside it (an inline vehicle, robot model or scenario), each an array of paths
// relative to the file's folder, through the installed loader. Throws ConfigError at
// .../plugins/i in document for a value that is not such a list, a refused library, or when no
// loader is installed.
void loadDocumentPlugins(const nlohmann::json& document_value, const std::string& document);

// The records of the plug-ins loaded in this process, in load order ({"name", "version", "path",
// "sha256"} each): what a sweep's manifest and journal say produced its results. The loader
// appends to them.
void recordLoadedPlugin(nlohmann::json record);
nlohmann::json loadedPluginRecords();

// The key.
inline constexpr const char* kPluginsKey = "plugins";

}  // namespace vehicles
