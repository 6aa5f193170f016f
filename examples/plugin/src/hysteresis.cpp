// "hysteresis": winner-take-all with a minimum hold. The active input with the largest
// weight x activation wins (the first listed on ties), as in winner_take_all, but a winner keeps
// the command for at least hold_s seconds from the tick it won, whatever the others propose,
// unless it becomes inactive: then the best active input wins at once. So two behaviours of
// similar activation do not take turns every tick (dithering).
//
// Like the built-in list arbiters, every input is evaluated every tick, so that the trace
// reports the activation of those that lost (share 0), and the steady-state tick allocates
// nothing: the inputs and the held winner are members sized at construction, and the result is
// built in place with Arbitration::add.
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "curious/curious.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"

namespace curious {

namespace {

using vehicles::Arbitration;
using vehicles::Input;
using vehicles::TickContext;

bool isActive(const Arbitration& r, const Input& in) {
  return r.proposal.activation > in.threshold;
}

class Hysteresis : public vehicles::Arbiter {
 public:
  Hysteresis(std::vector<Input> inputs, double hold_s)
      : inputs_(std::move(inputs)), hold_s_(hold_s) {}

  void arbitrate(TickContext& ctx, Arbitration& out) override {
    const double now_s = ctx.percept().time_s;
    std::size_t best = kNone;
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
    // The held winner stays while it is active and its hold lasts (a clock that went back, as
    // in a new run without reset, ends the hold).
    const bool holding = held_ != kNone &&
                         isActive(ctx.evaluate(inputs_[held_].node), inputs_[held_]) &&
                         now_s >= since_s_ && now_s - since_s_ < hold_s_;
    if (!holding && best != held_) {
      held_ = best;
      since_s_ = now_s;
    }
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      const Arbitration& r = ctx.evaluate(inputs_[i].node);
      if (i == held_) out.proposal = r.proposal;
      out.add(r, i == held_ ? 1.0 : 0.0);
    }
  }

  void reset() override {
    held_ = kNone;
    since_s_ = 0.0;
  }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<Input> inputs_;
  double hold_s_;
  std::size_t held_ = kNone;  // the current winner's input, kNone when nothing is active
  double since_s_ = 0.0;      // when it won, s
};

// An arbiter input list as the built-ins declare it: each item an input entry of the schema.
const vehicles::Json kInputsSchema = {
    {"type", "array"}, {"minItems", 1}, {"items", {{"$ref", "#/definitions/entry"}}}};

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

void registerHysteresisArbiter(vehicles::Registry& types) {
  namespace param = vehicles::param;
  types.add(
      {.name = "hysteresis",
       .kind = vehicles::NodeKind::Arbiter,
       .doc = "winner-take-all that keeps its winner for at least hold_s unless it becomes "
              "inactive (first on ties)",
       .params = {param::json("inputs", nullptr, kInputsSchema, "inputs with optional weights"),
                  param::number("hold_s", 1.0, 0.0, kInf,
                                "the shortest time a winner keeps the command while active, s")
                      .typically(0.0, 60.0, "is it in milliseconds?")},
       .make_arbiter = [](const vehicles::Params& p,
                          vehicles::BuildContext& ctx) -> std::unique_ptr<vehicles::Arbiter> {
         const vehicles::Json& list = p.json("inputs");
         const vehicles::JsonPointer at = p.at("inputs");
         if (!list.is_array() || list.empty()) {
           throw vehicles::ConfigError("", at.to_string(),
                                       "a non-empty array of inputs (behaviour names or inline "
                                       "nodes)",
                                       vehicles::describe(list));
         }
         std::vector<Input> inputs;
         for (std::size_t i = 0; i < list.size(); ++i) inputs.push_back(ctx.input(list[i], at / i));
         return std::make_unique<Hysteresis>(std::move(inputs), p.number("hold_s"));
       }});
}

}  // namespace curious
