// What a state machine's "states" and "transitions" may hold, declared once (core/params.h):
// the node's parameters are checked against them (every mistake at once) and the schema is
// generated from them; makeStateMachine reads the checked values and the conditions and actions
// in them (parseCondition, parseActions).
#include "state_machine.h"
#include "vehicles/core/condition.h"
#include "vehicles/core/registry.h"

namespace vehicles::arbiters::detail {

namespace {

// send, set and clear, as actionKinds declares them, each optional.
std::vector<ParamSpec> actionFields() {
  std::vector<ParamSpec> out;
  for (const TypeInfo& kind : actionKinds()) {
    ParamSpec p = kind.params.front();
    out.push_back(std::move(p).mayBeAbsent());
  }
  return out;
}

// A rule needs one of the action keys.
Json anyActionRequired() {
  Json out = Json::array();
  for (const TypeInfo& kind : actionKinds()) out.push_back({{"required", {kind.name}}});
  return out;
}

ParamSpec condition(std::string name, std::string doc) {
  return param::json(std::move(name), nullptr, {{"$ref", "#/definitions/condition"}},
                     std::move(doc));
}

}  // namespace

ParamSpec statesSpec() {
  std::vector<ParamSpec> rule_fields = {
      condition("when", "the condition (default: always)").mayBeAbsent()};
  for (ParamSpec& a : actionFields()) rule_fields.push_back(std::move(a));
  const ParamSpec rule =
      param::object("", "a rule", std::move(rule_fields),
                    "actions taken every tick the state is active and the condition holds")
          .alsoInSchema({{"anyOf", anyActionRequired()}});
  const ParamSpec state =
      param::object("", "a state",
                    {param::json("arbiter", nullptr, {{"$ref", "#/definitions/entry"}},
                                 "the state's arbiter: an arbiter object or a behaviour name"),
                     param::array("while", rule, "rules applied while the state is active")},
                    "a state: its arbiter and its rules");
  return param::map("states", state, "named states: {\"arbiter\": entry, \"while\": [rules]}")
      .alsoInSchema({{"minProperties", 1}})
      .requiredKey();
}

ParamSpec transitionsSpec() {
  const ParamSpec name = param::string("", nullptr, "").called("a state name");
  std::vector<ParamSpec> fields = {
      param::anyOf("from",
                   {name, param::array("", name, "").sized(1).called("an array of state names")},
                   "the state (or states) it leaves")
          .requiredKey(),
      param::string("to", nullptr, "the state it enters"),
      condition("when", "the condition on which it fires")};
  for (ParamSpec& a : actionFields()) fields.push_back(std::move(a));
  return param::array("transitions",
                      param::object("", "a transition", std::move(fields),
                                    "a transition {from, to, when, send/set/clear}"),
                      "transitions, checked in order; at most one fires per tick")
      .withDefault(Json::array());
}

}  // namespace vehicles::arbiters::detail
