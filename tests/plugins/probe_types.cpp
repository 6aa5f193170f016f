// The test plug-in's types, one of every kind a plug-in can add (probe_entry.cpp exports them,
// in the variants the plug-in checks need).
#include "probe_types.h"

#include <stdexcept>

#include "vehicles/core/condition.h"
#include "vehicles/core/registry.h"
#include "vehicles/experiment/metric.h"
#include "vehicles/plugin.h"
#include "vehicles/sim/sensor_type.h"

namespace {

using namespace vehicles;

// Drives a circle: the left wheel at `speed`, the right at half of it.
class Spin : public Behavior {
 public:
  explicit Spin(double speed) : speed_(speed) {}
  Proposal step(const Percept&) override { return {{speed_, speed_ / 2}, 1.0}; }

 private:
  double speed_;
};

// The first active input wins.
class First : public Arbiter {
 public:
  explicit First(std::vector<Input> inputs) : inputs_(std::move(inputs)) {}
  void arbitrate(TickContext& ctx, Arbitration& out) override {
    bool chosen = false;
    for (const Input& in : inputs_) {
      const Arbitration& r = ctx.evaluate(in.node);
      const bool wins = !chosen && r.proposal.activation > in.threshold;
      if (wins) out.proposal = r.proposal;
      out.add(r, wins ? 1.0 : 0.0);
      chosen = chosen || wins;
    }
  }

 private:
  std::vector<Input> inputs_;
};

// {"probe_always": true} holds, {"probe_always": false} does not.
class Always : public Condition {
 public:
  explicit Always(bool value) : value_(value) {}
  bool holds(const ConditionContext&) const override { return value_; }

 private:
  bool value_;
};

// {"probe_mark": "name"} sets the flag "probe:name".
class Mark : public Action {
 public:
  explicit Mark(std::string name) : flag_("probe:" + name) {}
  void run(TickContext& context) const override { context.memory().flags.insert(flag_); }

 private:
  Symbol flag_;
};

// The number of steps a run took.
class Ticks : public experiment::Metric {
 public:
  void begin(const sim::World&) override { steps_ = 0; }
  void onStep(const sim::World&) override { ++steps_; }
  experiment::MeasureValues finish(const sim::World&) const override {
    return {{Json(steps_)}, Json::object()};
  }

 private:
  long long steps_ = 0;
};

}  // namespace

void registerProbeTypes(vehicles::PluginHost& host) {
  using namespace vehicles;
  host.types.add({.name = "probe_spin",
                  .kind = NodeKind::Behavior,
                  .doc = "drives a circle (test plug-in)",
                  .params = {param::number("speed", 0.5, 0.0, 1.0, "the left wheel's speed")},
                  .make_behavior = [](const Params& p) -> std::unique_ptr<Behavior> {
                    return std::make_unique<Spin>(p.number("speed"));
                  }});
  host.types.add(
      {.name = "probe_first",
       .kind = NodeKind::Arbiter,
       .doc = "the first active input wins (test plug-in)",
       .params = {param::json("inputs", nullptr, {{"type", "array"}}, "the inputs, in order")},
       .make_arbiter = [](const Params& p, BuildContext& ctx) -> std::unique_ptr<Arbiter> {
         std::vector<Input> inputs;
         const Json& list = p.json("inputs");
         for (std::size_t i = 0; i < list.size(); ++i) {
           inputs.push_back(ctx.input(list[i], p.at("inputs") / i));
         }
         return std::make_unique<First>(std::move(inputs));
       }});
  host.conditions.add(
      {.info = {.name = "probe_always",
                .doc = "holds when its value is true (test plug-in)",
                .params = {param::boolean("probe_always", true, "whether it holds")}},
       .make = [](const Params& p) -> std::unique_ptr<Condition> {
         return std::make_unique<Always>(p.boolean("probe_always"));
       }});
  host.actions.add({.info = {.name = "probe_mark",
                             .doc = "sets the flag probe:NAME (test plug-in)",
                             .params = {param::string("probe_mark", nullptr, "the flag's NAME")}},
                    .make = [](const Params& p) -> std::unique_ptr<Action> {
                      return std::make_unique<Mark>(p.string("probe_mark"));
                    }});
  host.sensors.add(
      {.name = "probe_constant",
       .doc = "every sensor reads its group's `level` (test plug-in)",
       .params = {param::number("level", 0.5, 0.0, 1e6, "the stimulus")},
       .stimulus = [](const sim::SensingContext&, const sim::SensorGroupModel& g, double* out) {
         const double level = g.params.at("level").get<double>();
         for (std::size_t i = 0; i < g.sensors.size(); ++i) out[i] = level;
       }});
  experiment::MetricType ticks;
  ticks.info.name = "probe_ticks";
  ticks.info.doc = "the number of steps a run took (test plug-in)";
  ticks.measures = {{"probe_steps", "steps in the run"}};
  ticks.make = [](const Params&) { return std::make_unique<Ticks>(); };
  host.metrics.add(std::move(ticks));
}
