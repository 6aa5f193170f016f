#include "vehicles/arbiters/arbiters.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "state_machine.h"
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

namespace {

std::vector<ParamSpec> stateMachineParams() {
  return {param::string("initial", nullptr, "the state at the start"), detail::statesSpec(),
          detail::transitionsSpec()};
}

}  // namespace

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
                .params = stateMachineParams(),
                .make_arbiter = detail::makeStateMachine});
}

void redeclareStateMachine(Registry& registry) {
  registry.redeclare("state_machine", stateMachineParams());
}

}  // namespace vehicles::arbiters
