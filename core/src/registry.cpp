#include "vehicles/core/registry.h"

#include <fmt/format.h>

#include <cmath>

#include "controller_spec.h"
#include "vehicles/core/condition.h"
#include "vehicles/core/document_plugins.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/script.h"

namespace vehicles {

// --- Params ---------------------------------------------------------------------------------

Params::Params(const TypeInfo& type, Json values, JsonPointer where, std::string node_name)
    : type_(&type),
      values_(std::move(values)),
      where_(std::move(where)),
      node_name_(std::move(node_name)) {}

const Json& Params::get(std::string_view name) const {
  if (!type_->param(name)) {
    throw std::logic_error(
        fmt::format("type \"{}\" declares no parameter \"{}\"", type_->name, name));
  }
  auto it = values_.find(std::string(name));
  if (it == values_.end()) {
    throw std::logic_error(
        fmt::format("optional parameter \"{}\" of \"{}\" is absent; check "
                    "has() first",
                    name, type_->name));
  }
  return *it;
}

bool Params::has(std::string_view name) const { return values_.contains(std::string(name)); }
double Params::number(std::string_view name) const { return get(name).get<double>(); }
long long Params::integer(std::string_view name) const { return get(name).get<long long>(); }
bool Params::boolean(std::string_view name) const { return get(name).get<bool>(); }
std::string Params::string(std::string_view name) const { return get(name).get<std::string>(); }
std::vector<double> Params::numbers(std::string_view name) const {
  return get(name).get<std::vector<double>>();
}
std::vector<std::vector<double>> Params::matrix(std::string_view name) const {
  return get(name).get<std::vector<std::vector<double>>>();
}
const Json& Params::json(std::string_view name) const { return get(name); }
JsonPointer Params::at(std::string_view name) const { return where_ / std::string(name); }

// --- TypeInfo and Registry ------------------------------------------------------------------

const ParamSpec* TypeInfo::param(std::string_view name) const {
  for (const auto& p : params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

void Registry::add(TypeInfo type) {
  if (type.name.empty()) throw std::logic_error("a registered type needs a name");
  if (types_.count(type.name)) {
    throw std::logic_error("type \"" + type.name + "\" is already registered");
  }
  if (type.kind == NodeKind::Behavior ? !type.make_behavior : !type.make_arbiter) {
    throw std::logic_error("type \"" + type.name + "\" has no factory for its kind");
  }
  for (const auto& p : type.params) {
    // ("plugins" anywhere in a document is a list of plug-ins: document_plugins.h)
    if (p.name == kTypeKey || p.name == kDocKey || p.name == kPluginsKey) {
      throw std::logic_error("type \"" + type.name + "\" declares the reserved key \"" + p.name +
                             "\"");
    }
  }
  std::string name = type.name;
  types_.emplace(std::move(name), std::move(type));
}

void Registry::redeclare(std::string_view name, std::vector<ParamSpec> params) {
  auto it = types_.find(name);
  if (it == types_.end()) {
    throw std::logic_error("type \"" + std::string(name) + "\" is not registered");
  }
  it->second.params = std::move(params);
}

const TypeInfo* Registry::find(std::string_view name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

Params Registry::validate(const Json& node, const JsonPointer& where,
                          const std::string& node_name) const {
  std::vector<std::string> known;
  for (const auto& [name, unused] : types_) known.push_back(name);
  requireObject(node, where, "a behaviour or arbiter object with a \"type\"");
  auto type_it = node.find(kTypeKey);
  if (type_it == node.end()) {
    throw ConfigError("", (where / std::string(kTypeKey)).to_string(),
                      "a \"type\", one of: " + joinNames(known), "no \"type\" key");
  }
  if (!type_it->is_string()) {
    throw ConfigError("", (where / std::string(kTypeKey)).to_string(),
                      "a type name, one of: " + joinNames(known), describe(*type_it));
  }
  const std::string type_name = type_it->get<std::string>();
  const TypeInfo* type = find(type_name);
  if (!type) {
    throw ConfigError(
        "", (where / std::string(kTypeKey)).to_string(),
        "one of the known types: " + joinNames(known),
        "the unknown type \"" + type_name + "\"" + didYouMeanOrPlugin(type_name, known));
  }

  return validateParams(*type, node, where, node_name);
}

Params validateParams(const TypeInfo& type, const Json& node, const JsonPointer& where,
                      const std::string& node_name) {
  ErrorList errors;
  checkFields(type.params, "\"" + type.name + "\"", node, where, errors,
              {std::string(kTypeKey), std::string(kDocKey)});
  if (node.contains(kDocKey)) {
    checkValue(param::string("doc", nullptr, "free-text note"), node[std::string(kDocKey)],
               where / std::string(kDocKey), errors);
  }
  errors.throwIfAny();
  Json values = Json::object();
  for (const auto& spec : type.params) {
    auto it = node.find(spec.name);
    if (it != node.end()) {
      values[spec.name] = withDefaults(spec, *it);
    } else if (!spec.default_value.is_null()) {
      values[spec.name] = spec.default_value;
    }
  }
  return Params(type, std::move(values), where, node_name);
}

Json Registry::schema() const {
  Json definitions = Json::object();
  Json node_refs = Json::array();
  for (const auto& [name, type] : types_) {
    Json properties = {{"type", {{"const", name}}},
                       {"doc", {{"type", "string"}, {"description", "free-text note"}}}};
    Json required = Json::array({"type"});
    for (const auto& p : type.params) {
      properties[p.name] = paramSchema(p);
      if (p.required()) required.push_back(p.name);
    }
    const std::string def = "type_" + name;
    definitions[def] = {{"type", "object"},
                        {"description", type.doc},
                        {"properties", properties},
                        {"required", required},
                        {"additionalProperties", false}};
    node_refs.push_back({{"$ref", "#/definitions/" + def}});
  }
  Json type_names = Json::array();
  for (const auto& [name, unused] : types_) type_names.push_back(name);
  // A node must name a known type; the type-specific definition then checks the rest.
  definitions["node"] = {{"type", "object"},
                         {"required", {"type"}},
                         {"properties", {{"type", {{"enum", type_names}}}}},
                         {"anyOf", node_refs}};
  definitions["entry"] = paramSchema(detail::entrySpec());
  definitions["condition"] = conditionSchema();
  definitions["controller"] = paramSchema(detail::controllerSpec());
  definitions["percept_script"] = perceptScriptSchema();
  definitions["vehicle"] = paramSchema(detail::vehicleSpec());
  return {{"$schema", "http://json-schema.org/draft-07/schema#"},
          {"title", "vehicles configuration"},
          {"description",
           "a vehicle, a bare controller or a percept script for the vehicles "
           "framework"},
          {"anyOf",
           {{{"$ref", "#/definitions/vehicle"}},
            {{"$ref", "#/definitions/controller"}},
            {{"$ref", "#/definitions/percept_script"}}}},
          {"definitions", definitions}};
}

}  // namespace vehicles
