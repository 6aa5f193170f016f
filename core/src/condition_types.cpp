// The registries of condition and action kinds that plug-ins add (the built-in kinds are parsed
// by parseCondition and parseActions themselves).
#include <algorithm>
#include <stdexcept>

#include "condition_builtins.h"
#include "vehicles/core/condition.h"
#include "vehicles/core/document_plugins.h"

namespace vehicles {

namespace {

// A built-in kind's name, or one this registry holds (the process's, or a plug-in's scratch
// registry).
template <class Types>
bool taken(const std::vector<TypeInfo>& builtin, const Types& self, const std::string& name) {
  return self.find(name) || std::any_of(builtin.begin(), builtin.end(),
                                        [&](const TypeInfo& k) { return k.name == name; });
}

}  // namespace

void ConditionTypes::add(ConditionType type) {
  const std::string& name = type.info.name;
  if (name.empty()) throw std::logic_error("a condition kind needs a name");
  if (taken(builtinConditionKinds(), *this, name)) {
    throw std::logic_error("condition kind \"" + name + "\" is already registered");
  }
  if (!type.make) throw std::logic_error("condition kind \"" + name + "\" has no factory");
  for (const ParamSpec& p : type.info.params) {
    if (p.name == kPluginsKey) {
      throw std::logic_error("condition kind \"" + name + "\" declares the reserved key \"" +
                             p.name + "\"");
    }
  }
  if (type.info.params.empty() || type.info.params.front().name != name) {
    throw std::logic_error("condition kind \"" + name + "\": its first parameter must be named \"" +
                           name + "\" (the key that names the kind)");
  }
  types_.emplace(name, std::move(type));
}

const ConditionType* ConditionTypes::find(std::string_view name) const {
  const auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

void ActionTypes::add(ActionType type) {
  const std::string& name = type.info.name;
  if (name.empty()) throw std::logic_error("an action kind needs a name");
  // The other keys of a transition, a rule and a state.
  static const std::vector<std::string> reserved = {"from",    "to",    "when",   "doc",
                                                    "arbiter", "while", "plugins"};
  if (taken(builtinActionKinds(), *this, name) ||
      std::find(reserved.begin(), reserved.end(), name) != reserved.end()) {
    throw std::logic_error("action kind \"" + name + "\" is already a key of a transition or rule");
  }
  if (!type.make) throw std::logic_error("action kind \"" + name + "\" has no factory");
  if (type.info.params.size() != 1 || type.info.params.front().name != name) {
    throw std::logic_error("action kind \"" + name + "\" needs exactly one parameter, named \"" +
                           name + "\" (its value)");
  }
  types_.emplace(name, std::move(type));
}

const ActionType* ActionTypes::find(std::string_view name) const {
  const auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

ConditionTypes& conditionTypes() {
  static ConditionTypes types;
  return types;
}

ActionTypes& actionTypes() {
  static ActionTypes types;
  return types;
}

}  // namespace vehicles
