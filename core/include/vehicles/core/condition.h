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

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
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

// Actions that run on a transition or while a condition holds, in this order: send, set, clear.
struct Actions {
  std::vector<OutgoingMessage> send;
  std::vector<Symbol> set;
  std::vector<Symbol> clear;

  bool empty() const { return send.empty() && set.empty() && clear.empty(); }
  void run(TickContext& context) const;
};

// Reads the action keys ("send", "set", "clear") of an object that may hold other keys too.
// "send" is a payload string, {"payload": ..., "channel": n}, or an array of those; "set" and
// "clear" are a flag name or an array of them.
Actions parseActions(const nlohmann::json& object, const nlohmann::json::json_pointer& where);

// The condition kinds and the actions described as types are (for `vehicles list`): each key
// a condition may hold or an action is, with its arguments as parameters.
std::vector<TypeInfo> conditionKinds();
std::vector<TypeInfo> actionKinds();

// JSON Schema (draft-07) fragments: the condition grammar and the action keys' properties.
nlohmann::json conditionSchema();
nlohmann::json actionProperties();

}  // namespace vehicles
