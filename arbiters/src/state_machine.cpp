// The state machine arbiter: states, each with its own arbiter and "while" rules, and
// transitions on conditions with actions; built from the node's checked "states" and
// "transitions" (state_machine_spec.cpp).
#include "state_machine.h"

#include <algorithm>
#include <limits>

#include "vehicles/core/condition.h"
#include "vehicles/core/errors.h"

namespace vehicles::arbiters::detail {

namespace {

// "send, set or clear" and any added action kinds.
std::string actionNames() {
  std::vector<std::string> names;
  for (const TypeInfo& kind : actionKinds()) names.push_back(kind.name);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out.append(i == 0 ? "" : i + 1 == names.size() ? " or " : ", ").append(names[i]);
  }
  return out;
}

bool isActive(const Arbitration& r, const Input& in) {
  return r.proposal.activation > in.threshold;
}

struct Rule {
  std::unique_ptr<Condition> when;  // null: always
  Actions actions;
};

struct Transition {
  std::vector<std::size_t> from;
  std::size_t to = 0;
  std::unique_ptr<Condition> when;
  Actions actions;
};

struct State {
  std::string name;
  Input input;
  std::vector<Rule> rules;  // "while"
};

class StateMachine : public Arbiter {
 public:
  StateMachine(std::vector<State> states, std::vector<Transition> transitions, std::size_t initial)
      : states_(std::move(states)),
        transitions_(std::move(transitions)),
        initial_(initial),
        current_(initial) {}

  // In a tick at most one transition fires, then the (new) state's "while" rules run.
  std::size_t messagesPerTick() const override {
    const auto whileSends = [&](std::size_t s) {
      std::size_t n = 0;
      for (const Rule& r : states_[s].rules) n += r.actions.messagesPerRun();
      return n;
    };
    std::size_t most = 0;
    for (std::size_t s = 0; s < states_.size(); ++s) most = std::max(most, whileSends(s));
    for (const Transition& t : transitions_) {
      most = std::max(most, t.actions.messagesPerRun() + whileSends(t.to));
    }
    return most;
  }

  void arbitrate(TickContext& ctx, Arbitration& out) override {
    const Percept& p = ctx.percept();
    if (!entered_) {
      entered_s_ = p.time_s;
      entered_ = true;
    }
    // 1. The first transition out of the current state whose condition holds fires.
    for (const auto& t : transitions_) {
      if (std::find(t.from.begin(), t.from.end(), current_) == t.from.end()) continue;
      if (!t.when->holds({p, ctx.memory(), p.time_s - entered_s_})) continue;
      t.actions.run(ctx);
      ctx.stateChanged({kNoNode, current_, t.to, p.time_s});
      current_ = t.to;
      entered_s_ = p.time_s;
      break;
    }
    // 2. The (new) state's "while" rules run their actions when their conditions hold.
    const State& state = states_[current_];
    for (const auto& rule : state.rules) {
      if (!rule.when || rule.when->holds({p, ctx.memory(), p.time_s - entered_s_})) {
        rule.actions.run(ctx);
      }
    }
    // 3. The state's arbiter decides.
    out.assign(ctx.evaluate(state.input.node));
    if (!isActive(out, state.input)) {
      out.proposal = {};
      for (auto& c : out.contributions) c.weight = 0.0;
    }
  }

  void reset() override {
    current_ = initial_;
    entered_ = false;
  }
  std::string state() const override { return states_[current_].name; }
  std::vector<std::string> stateNames() const override {
    std::vector<std::string> names;
    for (const State& s : states_) names.push_back(s.name);
    return names;
  }
  std::vector<std::string> sensorGroups() const override {
    std::vector<std::string> groups;
    for (const auto& t : transitions_) t.when->collectGroups(groups);
    for (const auto& s : states_) {
      for (const auto& r : s.rules) {
        if (r.when) r.when->collectGroups(groups);
      }
    }
    return groups;
  }

 private:
  std::vector<State> states_;
  std::vector<Transition> transitions_;
  std::size_t initial_;
  std::size_t current_;
  bool entered_ = false;
  double entered_s_ = 0.0;  // time the current state was entered, s
};

std::size_t stateIndex(const std::vector<State>& states, const Json& name, const JsonPointer& at) {
  std::vector<std::string> names;
  for (const auto& s : states) names.push_back(s.name);
  const std::string expected = "the name of a state (one of: " + joinNames(names) + ")";
  if (!name.is_string()) throw ConfigError("", at.to_string(), expected, describe(name));
  const std::string s = name.get<std::string>();
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (states[i].name == s) return i;
  }
  throw ConfigError("", at.to_string(), expected,
                    "the undefined state \"" + s + "\"" + didYouMean(s, names));
}

}  // namespace

std::unique_ptr<Arbiter> makeStateMachine(const Params& p, BuildContext& ctx) {
  // States.
  const Json& states_json = p.json("states");
  const JsonPointer states_at = p.at("states");
  if (states_json.empty()) {
    throw ConfigError("", states_at.to_string(), "an object of named states (at least one)",
                      describe(states_json));
  }
  std::vector<State> states;
  for (const auto& item : states_json.items()) {
    const JsonPointer at = states_at / item.key();
    const Json& s = item.value();  // (checked against statesSpec)
    State state{item.key(), ctx.input(s["arbiter"], at / "arbiter"), {}};
    if (s.contains("while")) {
      const Json& rules = s["while"];
      for (std::size_t i = 0; i < rules.size(); ++i) {
        const JsonPointer rat = at / "while" / i;
        Rule rule;
        if (rules[i].contains("when")) rule.when = parseCondition(rules[i]["when"], rat / "when");
        rule.actions = parseActions(rules[i], rat);
        if (rule.actions.empty()) {
          throw ConfigError("", rat.to_string(), "a rule with an action (" + actionNames() + ")",
                            "none");
        }
        state.rules.push_back(std::move(rule));
      }
    }
    states.push_back(std::move(state));
  }
  const std::size_t initial = stateIndex(states, p.json("initial"), p.at("initial"));

  // Transitions.
  std::vector<Transition> transitions;
  const Json& list = p.json("transitions");
  const JsonPointer list_at = p.at("transitions");
  for (std::size_t i = 0; i < list.size(); ++i) {  // (checked against transitionsSpec)
    const JsonPointer at = list_at / i;
    const Json& t = list[i];
    Transition tr;
    if (t["from"].is_array()) {
      if (t["from"].empty()) {
        throw ConfigError("", (at / "from").to_string(),
                          "a state name or a non-empty array of them", "an empty array");
      }
      for (std::size_t k = 0; k < t["from"].size(); ++k) {
        tr.from.push_back(stateIndex(states, t["from"][k], at / "from" / k));
      }
    } else {
      tr.from.push_back(stateIndex(states, t["from"], at / "from"));
    }
    tr.to = stateIndex(states, t["to"], at / "to");
    tr.when = parseCondition(t["when"], at / "when");
    tr.actions = parseActions(t, at);
    transitions.push_back(std::move(tr));
  }

  // Every state must be reachable from the initial one.
  std::vector<char> reached(states.size(), 0);
  std::vector<std::size_t> frontier = {initial};
  reached[initial] = 1;
  while (!frontier.empty()) {
    const std::size_t s = frontier.back();
    frontier.pop_back();
    for (const auto& t : transitions) {
      if (std::find(t.from.begin(), t.from.end(), s) != t.from.end() && !reached[t.to]) {
        reached[t.to] = 1;
        frontier.push_back(t.to);
      }
    }
  }
  for (std::size_t s = 0; s < states.size(); ++s) {
    if (!reached[s]) {
      throw ConfigError("", (states_at / states[s].name).to_string(),
                        "a state reachable from the initial state \"" + states[initial].name +
                            "\" through the transitions",
                        "no path of transitions to \"" + states[s].name + "\"");
    }
  }
  return std::make_unique<StateMachine>(std::move(states), std::move(transitions), initial);
}

}  // namespace vehicles::arbiters::detail
