#include "vehicles/arbiters/arbiters.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "state_machine_spec.h"
#include "vehicles/core/condition.h"
#include "vehicles/core/errors.h"

namespace vehicles::arbiters {

namespace {

const Json kInputsSchema = {
    {"type", "array"}, {"minItems", 1}, {"items", {{"$ref", "#/definitions/entry"}}}};

bool isActive(const Arbitration& r, const Input& in) {
  return r.proposal.activation > in.threshold;
}

// Arbitration result with every input evaluated and nothing active (out arrives cleared).
void inactive(TickContext& ctx, const std::vector<Input>& inputs, Arbitration& out) {
  for (const auto& in : inputs) out.add(ctx.evaluate(in.node), 0.0);
}

std::vector<Input> readInputs(const Params& p, const std::string& key, BuildContext& ctx) {
  const Json& list = p.json(key);
  const JsonPointer at = p.at(key);
  if (!list.is_array() || list.empty()) {
    throw ConfigError("", at.to_string(),
                      "a non-empty array of inputs (behaviour names or "
                      "inline nodes)",
                      describe(list));
  }
  std::vector<Input> inputs;
  for (std::size_t i = 0; i < list.size(); ++i) inputs.push_back(ctx.input(list[i], at / i));
  return inputs;
}

// --- subsumption ----------------------------------------------------------------------------

class Subsumption : public Arbiter {
 public:
  explicit Subsumption(std::vector<Input> layers) : layers_(std::move(layers)) {}
  void arbitrate(TickContext& ctx, Arbitration& out) override {
    bool won = false;
    for (const auto& layer : layers_) {
      const Arbitration& r = ctx.evaluate(layer.node);
      const bool wins = !won && isActive(r, layer);
      if (wins) out.proposal = r.proposal;
      out.add(r, wins ? 1.0 : 0.0);
      won = won || wins;
    }
  }

 private:
  std::vector<Input> layers_;  // highest priority first
};

// --- weighted fusion ------------------------------------------------------------------------

class Weighted : public Arbiter {
 public:
  explicit Weighted(std::vector<Input> inputs) : inputs_(std::move(inputs)) {}
  void arbitrate(TickContext& ctx, Arbitration& out) override {
    double total = 0.0, activation = 0.0;
    for (const auto& in : inputs_) {
      const Arbitration& r = ctx.evaluate(in.node);
      if (!isActive(r, in)) continue;
      total += in.weight * r.proposal.activation;
      activation = std::max(activation, r.proposal.activation);
    }
    if (!(total > 0.0)) return inactive(ctx, inputs_, out);
    out.proposal.activation = activation;
    for (const auto& in : inputs_) {
      const Arbitration& r = ctx.evaluate(in.node);
      const double share = isActive(r, in) ? in.weight * r.proposal.activation / total : 0.0;
      out.proposal.command.left += share * r.proposal.command.left;
      out.proposal.command.right += share * r.proposal.command.right;
      out.add(r, share);
    }
    out.proposal.command = clamped(out.proposal.command);
  }

 private:
  std::vector<Input> inputs_;
};

// --- winner-take-all ------------------------------------------------------------------------

class WinnerTakeAll : public Arbiter {
 public:
  explicit WinnerTakeAll(std::vector<Input> inputs) : inputs_(std::move(inputs)) {}
  void arbitrate(TickContext& ctx, Arbitration& out) override {
    std::size_t best = inputs_.size();
    double best_score = 0.0;
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      const Arbitration& r = ctx.evaluate(inputs_[i].node);
      if (!isActive(r, inputs_[i])) continue;
      const double score = inputs_[i].weight * r.proposal.activation;
      if (score > best_score) {  // strict: ties go to the first listed
        best_score = score;
        best = i;
      }
    }
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      const Arbitration& r = ctx.evaluate(inputs_[i].node);
      if (i == best) out.proposal = r.proposal;
      out.add(r, i == best ? 1.0 : 0.0);
    }
  }

 private:
  std::vector<Input> inputs_;
};

// --- voting ---------------------------------------------------------------------------------

class Voting : public Arbiter {
 public:
  Voting(std::vector<Input> inputs, std::vector<Candidate> candidates, double spread)
      : inputs_(std::move(inputs)),
        candidates_(std::move(candidates)),
        spread_(spread),
        results_(inputs_.size(), nullptr),
        votes_(inputs_.size(), 0.0),
        best_votes_(inputs_.size(), 0.0) {}

  void arbitrate(TickContext& ctx, Arbitration& out) override {
    double activation = 0.0;
    bool voting = false;  // some active input has a positive weight
    // Votes are scaled by exp(min d^2 / (2 spread^2)), the same factor for every candidate and
    // input, so that narrow spreads cannot underflow every score to 0; ranks and shares are
    // unchanged by it.
    min_distance2_ = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      const Input& in = inputs_[i];
      const Arbitration& r = ctx.evaluate(in.node);
      results_[i] = &r;  // valid for this tick
      if (!isActive(r, in)) continue;
      activation = std::max(activation, r.proposal.activation);
      if (!(in.weight > 0.0)) continue;
      voting = true;
      for (const auto& c : candidates_) {
        min_distance2_ = std::min(min_distance2_, distance2(r.proposal, c));
      }
    }
    if (!voting) return inactive(ctx, inputs_, out);
    // Score every candidate; the first best wins. The best candidate's votes are kept for the
    // shares.
    std::size_t best = 0;
    double best_score = -1.0;
    for (std::size_t c = 0; c < candidates_.size(); ++c) {
      double score = 0.0;
      for (std::size_t i = 0; i < inputs_.size(); ++i) {
        votes_[i] = weightedVote(i, candidates_[c]);
        score += votes_[i];
      }
      if (score > best_score) {
        best_score = score;
        best = c;
        best_votes_.swap(votes_);
      }
    }
    const Candidate& winner = candidates_[best];
    out.proposal = {clamped({winner.speed - winner.turn, winner.speed + winner.turn}), activation};
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      // (best_score > 0 means some candidate beat -1, so best_votes_ holds the winner's votes)
      const double share = best_score > 0.0 ? best_votes_[i] / best_score : 0.0;
      out.add(*results_[i], share);
    }
  }

 private:
  // Input i's weighted vote for candidate c, this tick.
  double weightedVote(std::size_t i, const Candidate& c) const {
    const Input& in = inputs_[i];
    const Arbitration& r = *results_[i];
    if (!isActive(r, in)) return 0.0;
    const double excess = distance2(r.proposal, c) - min_distance2_;
    return in.weight * r.proposal.activation * std::exp(-excess / (2.0 * spread_ * spread_));
  }

  std::vector<Input> inputs_;
  std::vector<Candidate> candidates_;  // speeds outer, turns inner
  double spread_;
  // Per-tick scratch, sized at construction.
  double min_distance2_ = 0.0;               // smallest voter-candidate distance squared
  std::vector<const Arbitration*> results_;  // each input's result
  std::vector<double> votes_;                // each input's vote for the candidate scored
  std::vector<double> best_votes_;           // each input's vote for the best candidate so far
};

// --- state machine --------------------------------------------------------------------------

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
      for (const Rule& r : states_[s].rules) n += r.actions.send.size();
      return n;
    };
    std::size_t most = 0;
    for (std::size_t s = 0; s < states_.size(); ++s) most = std::max(most, whileSends(s));
    for (const Transition& t : transitions_) {
      most = std::max(most, t.actions.send.size() + whileSends(t.to));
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
  const std::string close = closestMatch(s, names);
  throw ConfigError("", at.to_string(), expected,
                    "the undefined state \"" + s + "\"" +
                        (close.empty() ? "" : " (did you mean \"" + close + "\"?)"));
}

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
          throw ConfigError("", rat.to_string(), "a rule with an action (send, set or clear)",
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

template <class T>
ArbiterFactory listArbiter(const char* key) {
  return [key](const Params& p, BuildContext& ctx) -> std::unique_ptr<Arbiter> {
    return std::make_unique<T>(readInputs(p, key, ctx));
  };
}

}  // namespace

double distance2(const Proposal& proposal, const Candidate& candidate) {
  const double speed = 0.5 * (proposal.command.left + proposal.command.right);
  const double turn = 0.5 * (proposal.command.right - proposal.command.left);
  const double ds = candidate.speed - speed, dt = candidate.turn - turn;
  return ds * ds + dt * dt;
}

double vote(const Proposal& proposal, const Candidate& candidate, double spread) {
  return std::exp(-distance2(proposal, candidate) / (2.0 * spread * spread));
}

void registerArbiters(Registry& registry) {
  registry.add(
      {.name = "subsumption",
       .kind = NodeKind::Arbiter,
       .doc = "ordered layers, highest first; the first active layer suppresses the rest",
       .params = {param::json("layers", nullptr, kInputsSchema, "inputs, highest priority first")},
       .make_arbiter = listArbiter<Subsumption>("layers")});
  registry.add(
      {.name = "weighted",
       .kind = NodeKind::Arbiter,
       .doc = "normalised sum of active proposals, each weighted by weight x activation",
       .params = {param::json("inputs", nullptr, kInputsSchema, "inputs with optional weights")},
       .make_arbiter = listArbiter<Weighted>("inputs")});
  registry.add(
      {.name = "winner_take_all",
       .kind = NodeKind::Arbiter,
       .doc = "the active input with the largest weight x activation wins (first on ties)",
       .params = {param::json("inputs", nullptr, kInputsSchema, "inputs with optional weights")},
       .make_arbiter = listArbiter<WinnerTakeAll>("inputs")});
  registry.add(
      {.name = "voting",
       .kind = NodeKind::Arbiter,
       .doc = "DAMN-style: inputs vote over candidate (speed, turn) pairs; the best-scoring "
              "candidate wins",
       .params = {param::json("inputs", nullptr, kInputsSchema, "inputs with optional weights"),
                  param::numbers("speeds", Json::array({0.0, 0.5, 1.0}), -1.0, 1.0,
                                 "candidate forward speeds, fractions of max"),
                  param::numbers("turns", Json::array({-1.0, -0.5, -0.2, 0.0, 0.2, 0.5, 1.0}), -1.0,
                                 1.0, "candidate turns, fractions of max (> 0 is left)"),
                  param::number("spread", 0.25, 1e-3, 10.0,
                                "vote width in (speed, turn) space, fraction of max")},
       .make_arbiter = [](const Params& p, BuildContext& ctx) -> std::unique_ptr<Arbiter> {
         auto inputs = readInputs(p, "inputs", ctx);
         const auto speeds = p.numbers("speeds");
         const auto turns = p.numbers("turns");
         for (const char* key : {"speeds", "turns"}) {
           if (p.numbers(key).empty()) {
             throw ConfigError("", p.at(key).to_string(), "at least one candidate value",
                               "an empty array");
           }
         }
         std::vector<Candidate> candidates;
         for (double s : speeds) {
           for (double t : turns) candidates.push_back({s, t});
         }
         return std::make_unique<Voting>(std::move(inputs), std::move(candidates),
                                         p.number("spread"));
       }});
  registry.add({.name = "state_machine",
                .kind = NodeKind::Arbiter,
                .doc = "states with their own arbiter; transitions on conditions, with actions",
                .params = {param::string("initial", nullptr, "the state at the start"),
                           detail::statesSpec(), detail::transitionsSpec()},
                .make_arbiter = makeStateMachine});
}

}  // namespace vehicles::arbiters
