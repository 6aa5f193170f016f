// The registry maps a JSON "type" to a constructor and describes each type's parameters
// (name, type, default, allowed range, one-line doc). The same description drives parsing
// (with unknown-key and range checks), `vehicles list` and `vehicles schema`.
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "vehicles/core/arbiter.h"
#include "vehicles/core/behavior.h"
#include "vehicles/core/params.h"

namespace vehicles {

struct TypeInfo;

// The validated parameters of one node: every declared parameter is present (given or default)
// unless it is optional and absent. Getters throw std::logic_error for undeclared names.
class Params {
 public:
  Params(const TypeInfo& type, Json values, JsonPointer where, std::string node_name);

  bool has(std::string_view name) const;
  double number(std::string_view name) const;
  long long integer(std::string_view name) const;
  bool boolean(std::string_view name) const;
  std::string string(std::string_view name) const;
  std::vector<double> numbers(std::string_view name) const;
  std::vector<std::vector<double>> matrix(std::string_view name) const;
  const Json& json(std::string_view name) const;

  // JSON pointer of a parameter (for errors raised by factories) and of the node itself.
  JsonPointer at(std::string_view name) const;
  const JsonPointer& where() const { return where_; }
  // The node's name inside its controller (its key, or its JSON pointer when inline).
  const std::string& nodeName() const { return node_name_; }
  const TypeInfo& type() const { return *type_; }

 private:
  const Json& get(std::string_view name) const;
  const TypeInfo* type_;
  Json values_;
  JsonPointer where_;
  std::string node_name_;
};

// Services an arbiter's factory uses to wire its inputs.
class BuildContext {
 public:
  virtual ~BuildContext() = default;
  // An input entry: a node name (string), an inline node object ({"type": ...}), or
  // {"use": name-or-inline-node, "weight": w, "threshold": t}.
  virtual Input input(const Json& entry, const JsonPointer& where) = 0;
};

enum class NodeKind { Behavior, Arbiter };

using BehaviorFactory = std::function<std::unique_ptr<Behavior>(const Params&)>;
using ArbiterFactory = std::function<std::unique_ptr<Arbiter>(const Params&, BuildContext&)>;

struct TypeInfo {
  std::string name;
  NodeKind kind = NodeKind::Behavior;
  std::string doc;  // one line
  std::vector<ParamSpec> params;
  BehaviorFactory make_behavior;  // set for behaviours
  ArbiterFactory make_arbiter;    // set for arbiters

  const ParamSpec* param(std::string_view name) const;
};

class Registry {
 public:
  // Registers a type; throws std::logic_error on a duplicate name, a missing factory or a
  // parameter named like a reserved key ("type", "doc").
  void add(TypeInfo type);

  const TypeInfo* find(std::string_view name) const;
  // Replaces the parameters of a registered type (e.g. the state machine's, once a plug-in has
  // added action kinds); throws std::logic_error for an unknown type.
  void redeclare(std::string_view name, std::vector<ParamSpec> params);
  // Sorted by name.
  const std::map<std::string, TypeInfo, std::less<>>& types() const { return types_; }

  // Validates a node object (its "type", unknown keys, every parameter's type and range) and
  // fills in defaults. Throws ConfigError without a file name.
  Params validate(const Json& node, const JsonPointer& where, const std::string& node_name) const;

  // The JSON Schema (draft-07) of every document kind this registry can build.
  Json schema() const;

 private:
  std::map<std::string, TypeInfo, std::less<>> types_;
};

// Validates a node object of a known type: unknown keys (besides "type" and "doc"), every
// parameter's type and range; fills in defaults. What Registry::validate does once it has found
// the type; also used by registries of other kinds (the experiment's scenario metrics).
Params validateParams(const TypeInfo& type, const Json& node, const JsonPointer& where,
                      const std::string& node_name);

// Keys every node object may carry besides its parameters.
inline constexpr std::string_view kTypeKey = "type";
inline constexpr std::string_view kDocKey = "doc";

// Warnings for the parameters of every node object (an object whose "type" is a registered
// type) in document whose numbers lie outside their typical range.
std::vector<ConfigWarning> typicalRangeWarnings(const Json& document, const Registry& registry,
                                                const std::string& file);

}  // namespace vehicles
