// Conditions (for state-machine transitions and `while` rules) and actions (send, set, clear),
// parsed from JSON. A condition is an object with one discriminating key:
//   {"received": "must mob"}            payload on the inbox this tick (optional "channel")
//   {"sent": "must mob"}                this robot has sent the payload in an earlier action
//   {"sensor": "light", "max_above": 0.6}  statistic of a group's normalised values:
//                                       max | mean | left | right (max over y > 0 / y < 0
//                                       sensors) with _above / _below (strict)
//   {"in_state_for_s": 5}               time since the state machine entered its state >= 5 s
//   {"flag": "seen"}                    the flag is set
//   {"all": [...]}, {"any": [...]}, {"not": {...}}
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "vehicles/core/arbiter.h"
#include "vehicles/core/registry.h"

namespace vehicles {

struct ConditionContext {
  const Percept& percept;
  const Memory& memory;
  double time_in_state_s = 0.0;
};

class Condition {
 public:
  virtual ~Condition() = default;
  virtual bool holds(const ConditionContext& context) const = 0;
  // Sensor groups the condition reads.
  virtual void collectGroups(std::vector<std::string>& out) const { (void)out; }
};

// Parses a condition; throws ConfigError (without file) naming the JSON pointer.
std::unique_ptr<Condition> parseCondition(const nlohmann::json& value,
                                          const nlohmann::json::json_pointer& where);

// An action of a kind a plug-in added (ActionTypes): runs after the built-in ones.
class Action {
 public:
  virtual ~Action() = default;
  virtual void run(TickContext& context) const = 0;
  // The most messages one run may send (for the world's memory estimate).
  virtual std::size_t messagesPerRun() const { return 0; }
};

// Actions that run on a transition or while a condition holds, in this order: send, set, clear,
// then those of added kinds in the order of their keys.
struct Actions {
  std::vector<OutgoingMessage> send;
  std::vector<Symbol> set;
  std::vector<Symbol> clear;
  std::vector<std::shared_ptr<const Action>> added;

  bool empty() const { return send.empty() && set.empty() && clear.empty() && added.empty(); }
  std::size_t messagesPerRun() const;
  void run(TickContext& context) const;
};

// Reads the action keys ("send", "set", "clear") of an object that may hold other keys too.
// "send" is a payload string, {"payload": ..., "channel": n}, or an array of those; "set" and
// "clear" are a flag name or an array of them.
Actions parseActions(const nlohmann::json& object, const nlohmann::json::json_pointer& where);

// Condition kinds added by plug-ins (vehicles/plugin.h). info.name is the key that names the
// kind, and info.params its keys: the first of them named info.name, e.g. {"battery_below": 0.2}
// with info.params = {battery_below}. parseCondition validates the object against them
// (validateParams) and calls make.
struct ConditionType {
  TypeInfo info;
  std::function<std::unique_ptr<Condition>(const Params&)> make;
};

// Action kinds added by plug-ins: info.name is the action's key, info.params exactly one
// parameter of that name (its value's type); parseActions validates {key: value} and calls make.
struct ActionType {
  TypeInfo info;
  std::function<std::unique_ptr<Action>(const Params&)> make;
};

class ConditionTypes {
 public:
  // Throws std::logic_error on a name taken (by a built-in kind too), no factory, or a first
  // parameter not named like the kind.
  void add(ConditionType type);
  const ConditionType* find(std::string_view name) const;
  const std::map<std::string, ConditionType, std::less<>>& types() const { return types_; }

 private:
  std::map<std::string, ConditionType, std::less<>> types_;
};

class ActionTypes {
 public:
  // Throws std::logic_error on a name taken (send, set, clear, or a state machine's own keys),
  // no factory, or parameters other than one named like the action.
  void add(ActionType type);
  const ActionType* find(std::string_view name) const;
  const std::map<std::string, ActionType, std::less<>>& types() const { return types_; }

 private:
  std::map<std::string, ActionType, std::less<>> types_;
};

// The process's added condition and action kinds (none built in). Add to them only before
// documents are read (they are not locked).
ConditionTypes& conditionTypes();
ActionTypes& actionTypes();

// The condition kinds and the actions described as types are (for `vehicles list`): each key
// a condition may hold or an action is, with its arguments as parameters; the built-in kinds,
// then the added ones.
std::vector<TypeInfo> conditionKinds();
std::vector<TypeInfo> actionKinds();

// JSON Schema (draft-07) fragments: the condition grammar and the action keys' properties.
nlohmann::json conditionSchema();
nlohmann::json actionProperties();

}  // namespace vehicles
