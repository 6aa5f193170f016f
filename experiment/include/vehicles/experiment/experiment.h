// Experiment files: a base scenario, factors that set values in it by JSON pointer, worlds
// (count and master seed), replicates, the duration, the metrics that turn each run into
// measures, and what to summarise and analyse.
//
//   {"scenario": "world.json", "duration_s": 60,
//    "worlds": {"count": 10, "seed": 1}, "replicates": 1,
//    "factors": [
//      {"name": "range", "pointer": "/robot/radio/range_m",
//       "levels": [{"label": "inf", "value": -1}, 0.5, 0.1]},
//      {"name": "group_size", "pointer": "/generate/robots", "levels": [10, 3]}],
//    "metrics": [{"type": "mobbing"}],   ("motion" is always added when not listed)
//    "summary": {"categorical": ["outcome"], "numeric": ["participation"]},
//    "compare": {"factor": "range", "baseline": "inf", "measures": ["participation"]}}
//
// Pointers address the *expanded* scenario: the base scenario with every file it references
// (robot models, vehicles) replaced by the file's content, so "/robot/radio/range_m" reaches
// into the robot model and "/vehicle/controller/arbiter" into the vehicle even when the
// scenario names files. A pointer must name a value that exists in the expanded scenario (the
// base states the default). A level is a value (number, string, object...; labelled by its
// JSON text unless it is {"label": ..., "value": ...}) or {"label": ..., "set": {pointer:
// value, ...}} to set several values at once.
//
// Runs are numbered world-major: id = ((world * replicates) + replicate) * cells + cell, where
// the cell index runs over the factors' levels with the last factor fastest. Seeds depend on
// (master seed, world, replicate) only, never on the run order: the generator's world_seed on
// (master, world), the run's noise seed on (master, world, replicate).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vehicles/core/registry.h"
#include "vehicles/experiment/metric.h"
#include "vehicles/experiment/stats.h"

namespace vehicles::experiment {

struct Level {
  std::string label;
  std::vector<std::pair<JsonPointer, Json>> sets;  // pointer -> value
  std::vector<std::string> written_at;  // per set: its value's JSON pointer in the experiment
};

struct Factor {
  std::string name;
  std::vector<Level> levels;
};

struct SummarySpec {
  std::vector<std::string> categorical;  // measures tabulated as percent per category
  std::vector<std::string> numeric;      // measures as mean, SD and n
};

// A side-by-side comparison of one factor's levels (e.g. arbiters) on the same worlds and seeds
// ("compare" in an experiment file): the levels are compared with the baseline level by paired
// tests over the runs that share everything else (world, replicate, other factors' levels).
struct CompareSpec {
  std::string factor;                 // the compared factor's name
  std::string baseline;               // the label of the level the others are compared with
  std::vector<std::string> measures;  // numeric measures (default: all of them)
};

// How much of each run a sweep keeps besides its measures ("record" in an experiment file): the
// run's event log in events.jsonl (every event, only the controllers' state changes, or none)
// and the metrics' per-robot details in runs.jsonl. A sweep of 10^5 runs keeps about 10 KB a
// mobbing run of 2 s with every event, and under 1 KB with neither.
struct RecordSpec {
  enum class Events { All, States, None };
  Events events = Events::All;
  bool details = true;
  bool isDefault() const { return events == Events::All && details; }
};

struct Experiment {
  std::string file;           // the experiment file
  std::string scenario_file;  // the base scenario (absolute)
  Json scenario;              // the expanded base scenario (references inlined)
  std::optional<double> duration_s;
  int worlds = 1;
  std::uint64_t master_seed = 0;
  int replicates = 1;
  std::vector<Factor> factors;
  std::vector<Json> metrics;  // validated metric nodes (completed by their type's prepare)
  std::vector<const MetricType*> metric_types;
  std::vector<std::vector<MeasureSpec>> metric_measures;  // per metric, for its parameters

  // The spec of a measure by name (nullptr when no metric reports it).
  const MeasureSpec* measure(const std::string& name) const;
  // The names of its categorical (or else numeric) measures, in metric order.
  std::vector<std::string> measureNames(bool categorical) const;
  SummarySpec summary;
  // The "analysis" entry: repeated-measures ANOVAs of runs.csv that the sweep prints and
  // writes (analysis.txt, analysis.json) with their figures. Checked at load: dv a numeric
  // measure, within the experiment's factors (or replicate), subject a run column.
  std::vector<AnovaSpec> analyses;
  std::optional<CompareSpec> compare;  // the "compare" entry (the "arbitration" metric is added)
  RecordSpec record;                   // the "record" entry
  // 16 hex digits over everything that affects the runs (the expanded scenario, factors,
  // worlds, replicates, duration, metrics and the framework version) and what a run keeps
  // (record, when not the default)
  std::string config_hash;

  std::size_t cells() const;  // product of the factors' level counts
  std::size_t runCount() const { return cells() * worlds * replicates; }
};

struct RunSpec {
  std::size_t id = 0;
  int world = 0;
  int replicate = 0;
  std::vector<std::size_t> levels;  // level index per factor
  std::uint64_t world_seed = 0;
  std::uint64_t seed = 0;
};

// The columns of runs.csv in order: run, world, replicate, world_seed, seed, one per factor,
// one per measure of every metric, steps.
std::vector<std::string> runColumns(const Experiment& experiment);

// Loads and checks an experiment: the base scenario must load and build, every factor pointer
// must exist, and every cell must give a scenario that builds (checked on world 0), so that a
// bad factor is reported before any run starts. Throws ConfigError naming the experiment file
// and the factor or level's pointer.
Experiment loadExperiment(const std::string& path, const Registry& registry,
                          const MetricRegistry& metrics = metricTypes());
Experiment experimentFromJson(const Json& document, const std::string& file,
                              const Registry& registry,
                              const MetricRegistry& metrics = metricTypes());

// Every file reference of a scenario (top-level and per-robot "robot" and "vehicle", and a
// vehicle's own "robot") replaced by the referenced document. Paths resolve relative to file.
Json expandScenario(const Json& scenario, const std::string& file);

// The run with this id.
RunSpec runSpec(const Experiment& experiment, std::size_t id);

// The scenario document of a run: factors applied, seeds and duration set.
Json runScenario(const Experiment& experiment, const RunSpec& run);

// The outcome of one run.
struct RunResult {
  std::size_t id = 0;
  std::vector<Json> values;  // one per runColumns() entry
  Json details;              // per metric name: its details
  std::string events;        // the run's event log as record.events keeps it, JSON Lines with "run"
  double wall_s = 0.0;       // not deterministic: only for timing.csv
};

// Runs one run (single-threaded inside the world) and computes its measures. A watcher, when
// given, observes every step too (after the metrics; e.g. to record a replay of the run).
RunResult executeRun(const Experiment& experiment, const RunSpec& run, const Registry& registry,
                     const MetricRegistry& metrics = metricTypes(),
                     sim::Observer* watcher = nullptr);

// 64-bit FNV-1a of a text, as 16 hex digits.
std::string hashText(const std::string& text);

// The JSON Schema (draft-07) of an experiment document.
Json experimentSchema(const MetricRegistry& metrics = metricTypes());

}  // namespace vehicles::experiment
