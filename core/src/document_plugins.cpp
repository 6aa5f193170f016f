#include "vehicles/core/document_plugins.h"

#include <mutex>

#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"

namespace vehicles {

namespace {

std::mutex& loaderMutex() {
  static std::mutex m;
  return m;
}

nlohmann::json& records() {
  static nlohmann::json list = nlohmann::json::array();
  return list;
}

PluginLoader& installedLoader() {
  static PluginLoader loader;
  return loader;
}

}  // namespace

PluginRefusal::PluginRefusal(std::string library, std::string reason, std::string fix)
    : std::runtime_error("plug-in " + library + ": " + reason + "\n  fix: " + fix),
      library_(std::move(library)),
      reason_(std::move(reason)),
      fix_(std::move(fix)) {}

void recordLoadedPlugin(nlohmann::json record) { records().push_back(std::move(record)); }

nlohmann::json loadedPluginRecords() { return records(); }

void setPluginLoader(PluginLoader loader) {
  const std::lock_guard lock(loaderMutex());
  installedLoader() = std::move(loader);
}

namespace {

void loadList(const nlohmann::json& plugins, const std::string& document, const std::string& at) {
  const std::string what = "an array of plug-in library paths (relative to this file's folder)";
  if (!plugins.is_array()) throw ConfigError(document, at, what, describe(plugins));
  for (std::size_t i = 0; i < plugins.size(); ++i) {
    const std::string here = at + "/" + std::to_string(i);
    if (!plugins[i].is_string() || plugins[i].get<std::string>().empty()) {
      throw ConfigError(document, here, "a plug-in library path", describe(plugins[i]));
    }
    const std::string library = resolvePath(document, plugins[i].get<std::string>());
    if (!installedLoader()) {
      throw ConfigError(document, here, "no plug-ins in a program that cannot load them",
                        "the plug-in " + library +
                            " (load it with the vehicles command, or install a loader with "
                            "vehicles::plugins::installDocumentLoader)");
    }
    try {
      installedLoader()(library);
    } catch (const PluginRefusal& e) {
      throw ConfigError(document, here, "a vehicles plug-in that this vehicles can load",
                        "the plug-in " + library + ", which " + e.reason() + "; fix: " + e.fix());
    }
  }
}

// Every object's "plugins", depth first, in document order.
void walk(const nlohmann::json& value, const std::string& document,
          const nlohmann::json::json_pointer& where) {
  if (value.is_object()) {
    for (const auto& item : value.items()) {
      if (item.key() == kPluginsKey) {
        loadList(item.value(), document, (where / item.key()).to_string());
      } else {
        walk(item.value(), document, where / item.key());
      }
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) walk(value[i], document, where / i);
  }
}

}  // namespace

void loadDocumentPlugins(const nlohmann::json& document_value, const std::string& document) {
  // Documents are read by one thread at a time while plug-ins load (a loaded library is not
  // loaded again, so later readings of the same document change nothing).
  const std::lock_guard lock(loaderMutex());
  walk(document_value, document, nlohmann::json::json_pointer());
}

}  // namespace vehicles
