#include "vehicles/core/registry.h"

#include <fmt/format.h>

#include <cmath>

#include "vehicles/core/condition.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/script.h"

namespace vehicles {

namespace param {
ParamSpec number(std::string name, double def, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Number,
          .default_value = def,
          .min = min,
          .max = max,
          .doc = std::move(doc)};
}
ParamSpec integer(std::string name, long long def, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Integer,
          .default_value = def,
          .min = min,
          .max = max,
          .doc = std::move(doc)};
}
ParamSpec boolean(std::string name, bool def, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Boolean,
          .default_value = def,
          .doc = std::move(doc)};
}
ParamSpec string(std::string name, Json def, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::String,
          .default_value = std::move(def),
          .doc = std::move(doc)};
}
ParamSpec choice(std::string name, std::string def, std::vector<std::string> choices,
                 std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Enum,
          .default_value = std::move(def),
          .choices = std::move(choices),
          .doc = std::move(doc)};
}
ParamSpec numbers(std::string name, Json def, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::NumberList,
          .default_value = std::move(def),
          .min = min,
          .max = max,
          .doc = std::move(doc)};
}
ParamSpec matrix(std::string name, std::size_t rows, double min, double max, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Matrix,
          .optional = true,
          .min = min,
          .max = max,
          .rows = rows,
          .doc = std::move(doc)};
}
ParamSpec json(std::string name, Json def, Json schema, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::Json,
          .default_value = std::move(def),
          .doc = std::move(doc),
          .schema = std::move(schema)};
}
}  // namespace param

namespace {

std::string rangeText(double min, double max) {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max) return fmt::format(" in [{}, {}]", min, max);
  if (has_min) return fmt::format(" >= {}", min);
  if (has_max) return fmt::format(" <= {}", max);
  return "";
}

// Whether a JSON number is an integer as JSON Schema counts one (draft 6 on): an integer
// literal, or a number with no fractional part (3.0), exactly representable.
bool integral(const Json& value) {
  if (value.is_number_integer()) return true;
  if (!value.is_number_float()) return false;
  const double v = value.get<double>();
  return std::isfinite(v) && std::floor(v) == v && std::abs(v) <= 9007199254740992.0;
}

// Checks one number: finite and in range. `what` is "a number" or "an integer".
void checkNumber(const Json& value, const JsonPointer& where, double min, double max,
                 bool integer) {
  const std::string what = integer ? "an integer" : "a finite number";
  const std::string expected = what + rangeText(min, max);
  if (integer ? !integral(value) : !value.is_number()) {
    throw ConfigError("", where.to_string(), expected, describe(value));
  }
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw ConfigError("", where.to_string(), expected, "a non-finite number");
  if (v < min || v > max) throw ConfigError("", where.to_string(), expected, describe(value));
}

void checkParam(const ParamSpec& spec, const Json& value, const JsonPointer& where) {
  switch (spec.type) {
    case ParamType::Number:
      checkNumber(value, where, spec.min, spec.max, false);
      break;
    case ParamType::Integer:
      checkNumber(value, where, spec.min, spec.max, true);
      break;
    case ParamType::Boolean:
      if (!value.is_boolean()) {
        throw ConfigError("", where.to_string(), "true or false", describe(value));
      }
      break;
    case ParamType::String:
      if (!value.is_string()) throw ConfigError("", where.to_string(), "a string", describe(value));
      break;
    case ParamType::Enum: {
      const std::string expected = "one of " + joinNames(spec.choices);
      if (!value.is_string()) throw ConfigError("", where.to_string(), expected, describe(value));
      const auto s = value.get<std::string>();
      if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
        const std::string close = closestMatch(s, spec.choices);
        throw ConfigError(
            "", where.to_string(), expected,
            describe(value) + (close.empty() ? "" : " (did you mean \"" + close + "\"?)"));
      }
      break;
    }
    case ParamType::NumberList:
      if (!value.is_array()) {
        throw ConfigError("", where.to_string(), "an array of numbers", describe(value));
      }
      for (std::size_t i = 0; i < value.size(); ++i) {
        checkNumber(value[i], where / i, spec.min, spec.max, false);
      }
      break;
    case ParamType::Matrix: {
      const std::string expected = spec.rows
                                       ? fmt::format("an array of {} rows of numbers", spec.rows)
                                       : std::string("an array of rows of numbers");
      if (!value.is_array() || (spec.rows && value.size() != spec.rows)) {
        throw ConfigError("", where.to_string(), expected, describe(value));
      }
      for (std::size_t r = 0; r < value.size(); ++r) {
        const Json& row = value[r];
        if (!row.is_array() || row.empty()) {
          throw ConfigError("", (where / r).to_string(), "a non-empty array of numbers",
                            describe(row));
        }
        if (row.size() != value[0].size()) {
          throw ConfigError("", (where / r).to_string(),
                            fmt::format("a row of {} numbers like row 0", value[0].size()),
                            describe(row));
        }
        for (std::size_t c = 0; c < row.size(); ++c) {
          checkNumber(row[c], where / r / c, spec.min, spec.max, false);
        }
      }
      break;
    }
    case ParamType::Json:
      break;  // checked by the factory
  }
}

}  // namespace

Json paramSchema(const ParamSpec& spec) {
  Json s;
  auto bounds = [&](Json& target) {
    if (std::isfinite(spec.min)) target["minimum"] = spec.min;
    if (std::isfinite(spec.max)) target["maximum"] = spec.max;
  };
  switch (spec.type) {
    case ParamType::Number:
      s["type"] = "number";
      bounds(s);
      break;
    case ParamType::Integer:
      s["type"] = "integer";
      bounds(s);
      break;
    case ParamType::Boolean:
      s["type"] = "boolean";
      break;
    case ParamType::String:
      s["type"] = "string";
      break;
    case ParamType::Enum:
      s["enum"] = spec.choices;
      break;
    case ParamType::NumberList: {
      Json item = {{"type", "number"}};
      bounds(item);
      s = {{"type", "array"}, {"items", item}};
      break;
    }
    case ParamType::Matrix: {
      Json item = {{"type", "number"}};
      bounds(item);
      s = {{"type", "array"}, {"items", {{"type", "array"}, {"minItems", 1}, {"items", item}}}};
      if (spec.rows) s["minItems"] = s["maxItems"] = spec.rows;
      break;
    }
    case ParamType::Json:
      s = spec.schema;
      break;
  }
  s["description"] = spec.doc;
  if (!spec.default_value.is_null()) s["default"] = spec.default_value;
  return s;
}

void rejectUnknownKeys(const Json& object, const JsonPointer& where,
                       const std::vector<std::string>& allowed, const std::string& what) {
  for (const auto& item : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) != allowed.end()) continue;
    const std::string close = closestMatch(item.key(), allowed);
    throw ConfigError("", (where / item.key()).to_string(),
                      "one of the keys of " + what + ": " + joinNames(allowed),
                      "the unknown key \"" + item.key() + "\"" +
                          (close.empty() ? "" : " (did you mean \"" + close + "\"?)"));
  }
}

void requireObject(const Json& value, const JsonPointer& where, const std::string& what) {
  if (!value.is_object()) throw ConfigError("", where.to_string(), what, describe(value));
}

double readNumber(const Json& value, const JsonPointer& where, double min, double max) {
  checkNumber(value, where, min, max, false);
  return value.get<double>();
}

long long readInteger(const Json& value, const JsonPointer& where, long long min, long long max) {
  const std::string expected =
      "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!integral(value)) throw ConfigError("", where.to_string(), expected, describe(value));
  // (exact for integer literals, which a double would round beyond 2^53)
  const bool below = value.is_number_unsigned()  ? false
                     : value.is_number_integer() ? value.get<long long>() < min
                                                 : value.get<double>() < static_cast<double>(min);
  const bool above = value.is_number_unsigned()
                         ? value.get<unsigned long long>() > static_cast<unsigned long long>(max)
                     : value.is_number_integer() ? value.get<long long>() > max
                                                 : value.get<double>() > static_cast<double>(max);
  if (below || above) throw ConfigError("", where.to_string(), expected, describe(value));
  return value.is_number_float() ? static_cast<long long>(value.get<double>())
                                 : value.get<long long>();
}

std::string readString(const Json& value, const JsonPointer& where, const std::string& what) {
  if (!value.is_string()) throw ConfigError("", where.to_string(), what, describe(value));
  return value.get<std::string>();
}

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
    if (p.name == kTypeKey || p.name == kDocKey) {
      throw std::logic_error("type \"" + type.name + "\" declares the reserved key \"" + p.name +
                             "\"");
    }
  }
  std::string name = type.name;
  types_.emplace(std::move(name), std::move(type));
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
    const std::string close = closestMatch(type_name, known);
    throw ConfigError("", (where / std::string(kTypeKey)).to_string(),
                      "one of the known types: " + joinNames(known),
                      "the unknown type \"" + type_name + "\"" +
                          (close.empty() ? "" : " (did you mean \"" + close + "\"?)"));
  }

  return validateParams(*type, node, where, node_name);
}

Params validateParams(const TypeInfo& type, const Json& node, const JsonPointer& where,
                      const std::string& node_name) {
  const std::string& type_name = type.name;
  std::vector<std::string> allowed = {std::string(kTypeKey), std::string(kDocKey)};
  for (const auto& p : type.params) allowed.push_back(p.name);
  rejectUnknownKeys(node, where, allowed, "\"" + type_name + "\"");
  if (node.contains(kDocKey)) {
    readString(node[std::string(kDocKey)], where / std::string(kDocKey), "a string");
  }

  Json values = Json::object();
  for (const auto& spec : type.params) {
    auto it = node.find(spec.name);
    if (it == node.end()) {
      if (spec.required()) {
        throw ConfigError("", (where / spec.name).to_string(),
                          "the required parameter \"" + spec.name + "\" of \"" + type_name +
                              "\" (" + spec.doc + ")",
                          "no such key");
      }
      if (!spec.default_value.is_null()) values[spec.name] = spec.default_value;
      continue;
    }
    checkParam(spec, *it, where / spec.name);
    values[spec.name] = *it;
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
  definitions["entry"] = {
      {"description",
       "an input of an arbiter: a node name, an inline node, or "
       "{\"use\": ..., \"weight\": w, \"threshold\": t}"},
      {"anyOf",
       {{{"type", "string"}},
        {{"$ref", "#/definitions/node"}},
        {{"type", "object"},
         {"required", {"use"}},
         {"additionalProperties", false},
         {"properties",
          {{"use", {{"anyOf", {{{"type", "string"}}, {{"$ref", "#/definitions/node"}}}}}},
           {"weight", {{"type", "number"}, {"minimum", 0}, {"default", 1}}},
           {"threshold",
            {{"type", "number"}, {"minimum", 0}, {"exclusiveMaximum", 1}, {"default", 0}}},
           {"doc", {{"type", "string"}}}}}}}}};
  definitions["condition"] = conditionSchema();
  definitions["controller"] = {
      {"type", "object"},
      {"description", "named behaviours (and named arbiters) and the root arbiter"},
      {"required", {"arbiter"}},
      {"additionalProperties", false},
      {"properties",
       {{"$schema", {{"type", "string"}}},
        {"doc", {{"type", "string"}}},
        {"behaviors",
         {{"type", "object"}, {"additionalProperties", {{"$ref", "#/definitions/node"}}}}},
        {"arbiter", {{"$ref", "#/definitions/entry"}}}}}};
  definitions["percept_script"] = perceptScriptSchema();
  definitions["vehicle"] = {
      {"type", "object"},
      {"description", "a vehicle: a controller, optionally with its robot model"},
      {"required", {"controller"}},
      {"additionalProperties", false},
      {"properties",
       {{"$schema", {{"type", "string"}}},
        {"name", {{"type", "string"}}},
        {"description", {{"type", "string"}}},
        {"robot", {{"type", "string"}, {"description", "robot model file, relative to this one"}}},
        {"controller", {{"$ref", "#/definitions/controller"}}}}}};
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
