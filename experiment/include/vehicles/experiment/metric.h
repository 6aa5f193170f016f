// Scenario metrics: observers that turn a run (its event log and robot states) into per-run
// measures. They are registered like behaviours: a type name, a one-line doc, parameters checked
// by the core's parameter machinery, and the measures they report, so that an experiment file
// names them ({"type": "mobbing", "state": "mob"}) and `vehicles list` describes them.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vehicles/core/registry.h"
#include "vehicles/sim/world.h"

namespace vehicles::experiment {

// One measure a metric reports per run (one column of runs.csv).
struct MeasureSpec {
  std::string name;
  std::string doc;                      // one line, with units
  std::vector<std::string> categories;  // non-empty: a categorical measure with these values
};

// The values of one run: one scalar per declared measure, in the declared order (a number, a
// string, or null when the measure is undefined in this run, e.g. a decision time when nobody
// decided), and details (per-robot arrays) that only runs.jsonl carries.
struct MeasureValues {
  std::vector<Json> scalars;
  Json details = Json::object();
};

class Metric : public sim::Observer {
 public:
  // Called once with the built world, before its first step.
  virtual void begin(const sim::World& world) = 0;
  // onStep (from Observer) sees every step's events.
  // Called once after the last step.
  virtual MeasureValues finish(const sim::World& world) const = 0;
};

using MetricFactory = std::function<std::unique_ptr<Metric>(const Params&)>;

struct MetricType {
  TypeInfo info;                      // name, doc and parameters (kind and factories unused)
  std::vector<MeasureSpec> measures;  // the measures, when they do not depend on parameters
  MetricFactory make;
  // Optional: the measures for these parameters (e.g. one column per named behaviour).
  std::function<std::vector<MeasureSpec>(const Params&)> measures_for;
  // Optional: completes a metric node before validation from the expanded base scenario (e.g.
  // the behaviour names of its vehicle when the node lists none).
  std::function<void(Json& node, const Json& scenario, const Registry& registry)> prepare;

  std::vector<MeasureSpec> measuresFor(const Params& params) const {
    return measures_for ? measures_for(params) : measures;
  }
};

class MetricRegistry {
 public:
  // Throws std::logic_error on a duplicate name or a missing factory.
  void add(MetricType type);
  const MetricType* find(const std::string& name) const;
  const std::map<std::string, MetricType, std::less<>>& types() const { return types_; }
  // Validates a metric node ({"type": ..., params}); throws ConfigError without a file name.
  Params validate(const Json& node, const JsonPointer& where) const;
  // The JSON Schema of a metric node.
  Json schema() const;

 private:
  std::map<std::string, MetricType, std::less<>> types_;
};

// Registers the built-in metrics: "mobbing", "motion" and "arbitration".
void registerMetrics(MetricRegistry& registry);
// The process's metrics: the built-in ones, and those plug-ins add (vehicles/plugin.h). Add to
// it only before documents are read and runs start (it is not locked).
MetricRegistry& metricTypes();

}  // namespace vehicles::experiment
