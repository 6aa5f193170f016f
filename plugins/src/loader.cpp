#include "vehicles/plugins/loader.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cstring>
#include <filesystem>
#include <map>

#include "elf_needed.h"
#include "vehicles/arbiters/arbiters.h"
#include "vehicles/core/condition.h"
#include "vehicles/core/document_plugins.h"
#include "vehicles/experiment/metric.h"
#include "vehicles/plugin.h"
#include "vehicles/sim/sensor_type.h"

namespace vehicles::plugins {

namespace {

namespace fs = std::filesystem;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

std::vector<LoadedPlugin>& loaded() {
  static std::vector<LoadedPlugin> plugins;
  return plugins;
}

// (kind, type name) -> index into loaded()
std::map<std::pair<std::string, std::string>, std::size_t, std::less<>>& origins() {
  static std::map<std::pair<std::string, std::string>, std::size_t, std::less<>> map;
  return map;
}

std::string dlerrorText() {
  const char* e = dlerror();
  return e ? e : "unknown error";
}

// The names a plug-in's scratch registries hold, each with its kind, and those of them already
// taken in the process.
struct Names {
  std::vector<std::pair<std::string, std::string>> all;  // (kind, name)
  std::vector<std::string> taken;
};

template <class Types, class Taken>
void collect(Names& out, const char* kind, const Types& scratch, Taken taken) {
  for (const auto& [name, type] : scratch.types()) {
    out.all.emplace_back(kind, name);
    if (taken(name)) out.taken.push_back(fmt::format("{} \"{}\"", kind, name));
  }
}

bool hasKind(const std::vector<TypeInfo>& kinds, const std::string& name) {
  for (const TypeInfo& k : kinds) {
    if (k.name == name) return true;
  }
  return false;
}

}  // namespace

const LoadedPlugin& loadPlugin(const std::string& given, Registry& registry) {
  const auto refuse = [&](std::string reason, std::string fix) {
    return PluginRefusal(given, std::move(reason), std::move(fix));
  };
  std::error_code ec;
  if (!fs::is_regular_file(given, ec)) {
    throw refuse(fs::exists(given, ec) ? "is not a regular file" : "does not exist",
                 "give the path of the plug-in's .so file (built with vehicles_add_plugin)");
  }
  const std::string path = fs::weakly_canonical(fs::absolute(given)).string();
  for (const LoadedPlugin& p : loaded()) {
    if (p.path == path) return p;
  }
  // A sanitizer's runtime started by dlopen ends the process ("runtime does not come first"):
  // said here instead, unless this vehicles runs the sanitizers itself.
  if (!kSanitized) {
    for (const std::string& lib : neededLibraries(path)) {
      if (lib.starts_with("libasan") || lib.starts_with("libubsan") ||
          lib.starts_with("libclang_rt.asan") || lib.starts_with("libclang_rt.ubsan")) {
        throw refuse("was built with sanitizers (it needs " + lib + "), and this vehicles without",
                     "load it with the sanitizer build of vehicles, or rebuild it without them");
      }
    }
  }
  // RTLD_NOW: an undefined symbol (another framework version, or a `vehicles` without the
  // framework's symbols exported) fails here rather than in the middle of a run. RTLD_LOCAL:
  // plug-ins do not see each other's symbols.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const std::string why = dlerrorText();
    if (why.find("__asan") != std::string::npos || why.find("__ubsan") != std::string::npos) {
      throw refuse("cannot be loaded: " + why +
                       " (it was built with sanitizers, this vehicles without them)",
                   "load it with the sanitizer build of vehicles, or rebuild it without them");
    }
    if (why.find("invalid ELF header") != std::string::npos ||
        why.find("file too short") != std::string::npos) {
      throw refuse("is not a shared library (" + why + ")",
                   "give the plug-in's .so file, built with vehicles_add_plugin");
    }
    throw refuse("cannot be loaded: " + why,
                 "rebuild it against this vehicles (" VEHICLES_VERSION_STRING
                 ") with vehicles_add_plugin");
  }
  // A refusal from here on unloads the library again (nothing of it is registered).
  struct Closer {
    void* handle;
    ~Closer() {
      if (handle) dlclose(handle);
    }
  } closer{handle};

  dlerror();
  const auto* info =
      static_cast<const vehicles_plugin_info_v1*>(dlsym(handle, "vehicles_plugin_info"));
  if (!info) {
    throw refuse("is not a vehicles plug-in (it defines no vehicles_plugin_info)",
                 "define VEHICLES_PLUGIN(name, version, function) in one of its source files "
                 "(vehicles/plugin.h)");
  }
  if (info->abi != kPluginAbi) {
    throw refuse(fmt::format("is built for plug-in ABI {}, and this vehicles has ABI {}", info->abi,
                             kPluginAbi),
                 "rebuild it against this vehicles (" VEHICLES_VERSION_STRING ")");
  }
  if (std::strcmp(info->build_id, VEHICLES_PLUGIN_BUILD_ID) != 0) {
    throw refuse(fmt::format("was built by another build (\"{}\"; this vehicles is \"{}\")",
                             info->build_id, VEHICLES_PLUGIN_BUILD_ID),
                 "rebuild it with the same compiler against this vehicles");
  }
  // A plug-in that linked the framework's static libraries has its own symbol table (and its
  // own registries): its names would get other numbers and it would read the wrong groups.
  // dlsym on the handle searches the library and its own dependencies only.
  if (const void* theirs = dlsym(handle, "vehicles_symbol_table_marker");
      theirs && theirs != &vehicles_symbol_table_marker) {
    throw refuse("contains its own copy of the vehicles libraries",
                 "do not link vehicles::vehicles (or any vehicles library) into a plug-in: build "
                 "it with vehicles_add_plugin");
  }

  // Registration into scratch registries: a throw, or a name the plug-in registers twice,
  // leaves the process's untouched.
  Registry types;
  ConditionTypes conditions;
  ActionTypes actions;
  sim::SensorTypes sensors;
  experiment::MetricRegistry metrics;
  PluginHost host{types, conditions, actions, sensors, metrics};
  try {
    info->register_types(host);
  } catch (const std::exception& e) {
    throw refuse(std::string("failed while registering its types: ") + e.what(),
                 "fix the plug-in's registration function");
  }
  Names names;
  for (const auto& [name, type] : types.types()) {
    const char* kind = type.kind == NodeKind::Arbiter ? "arbiter" : "behaviour";
    names.all.emplace_back(kind, name);
    if (registry.find(name)) names.taken.push_back(fmt::format("{} \"{}\"", kind, name));
  }
  collect(names, "condition", conditions,
          [](const std::string& n) { return hasKind(conditionKinds(), n); });
  // (a transition's own keys are refused by ActionTypes::add, during the registration)
  collect(names, "action", actions, [](const std::string& n) { return hasKind(actionKinds(), n); });
  collect(names, "sensor", sensors,
          [](const std::string& n) { return sim::sensorTypes().find(n) != nullptr; });
  collect(names, "metric", metrics,
          [](const std::string& n) { return experiment::metricTypes().find(n) != nullptr; });
  if (!names.taken.empty()) {
    std::string list;
    for (const auto& t : names.taken) list.append(list.empty() ? "" : ", ").append(t);
    throw refuse("registers names already taken (by a built-in or an earlier plug-in): " + list,
                 "rename its types, e.g. with the plug-in's name as a prefix");
  }
  if (names.all.empty()) {
    throw refuse("registers no type",
                 "add its types to the PluginHost in its registration function");
  }

  // (before anything is merged: a file that cannot be hashed registers nothing either)
  std::string sha256;
  try {
    sha256 = fileSha256(path);
  } catch (const std::exception& e) {
    throw refuse(std::string("cannot be hashed for the manifests: ") + e.what(),
                 "make the file readable");
  }

  for (const auto& [name, type] : types.types()) registry.add(type);
  for (const auto& [name, type] : conditions.types()) conditionTypes().add(type);
  for (const auto& [name, type] : actions.types()) actionTypes().add(type);
  for (const auto& [name, type] : sensors.types()) sim::sensorTypes().add(type);
  for (const auto& [name, type] : metrics.types()) experiment::metricTypes().add(type);
  if (!actions.types().empty() && registry.find("state_machine")) {
    arbiters::redeclareStateMachine(registry);
  }
  closer.handle = nullptr;  // loaded for the rest of the process: the registries hold its code

  LoadedPlugin record{
      .path = path, .name = info->name, .version = info->version, .sha256 = sha256, .types = {}};
  for (const auto& [kind, name] : names.all) {
    record.types.push_back(kind + " " + name);
    origins()[{kind, name}] = loaded().size();
  }
  recordLoadedPlugin({{"name", record.name},
                      {"version", record.version},
                      {"path", record.path},
                      {"sha256", record.sha256}});
  loaded().push_back(std::move(record));
  return loaded().back();
}

const std::vector<LoadedPlugin>& loadedPlugins() { return loaded(); }

const LoadedPlugin* pluginOf(std::string_view kind, std::string_view name) {
  const auto it = origins().find(std::pair<std::string, std::string>(kind, name));
  return it == origins().end() ? nullptr : &loaded()[it->second];
}

void installDocumentLoader(Registry& registry) {
  setPluginLoader([&registry](const std::string& library) { loadPlugin(library, registry); });
}

nlohmann::json pluginRecords() {
  nlohmann::json out = nlohmann::json::array();
  for (const LoadedPlugin& p : loaded()) {
    out.push_back(
        {{"name", p.name}, {"version", p.version}, {"path", p.path}, {"sha256", p.sha256}});
  }
  return out;
}

std::vector<std::string> takePluginOptions(int& argc, char** argv) {
  std::vector<std::string> paths;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--") {  // the rest are not options
      while (i < argc) argv[out++] = argv[i++];
      break;
    }
    if (a == "--plugin") {
      if (i + 1 >= argc) {
        throw PluginRefusal("(none)", "--plugin needs a path", "write --plugin PATH/libNAME.so");
      }
      paths.emplace_back(argv[++i]);
    } else if (a.starts_with("--plugin=")) {
      paths.emplace_back(a.substr(9));
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  argv[argc] = nullptr;
  return paths;
}

}  // namespace vehicles::plugins
