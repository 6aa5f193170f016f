// `vehicles view` (the replay page) and `vehicles snapshot` (an SVG picture): a run recorded
// into a viewer::Replay, from a scenario, a trace file, or runs of an experiment.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "commands.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"
#include "vehicles/experiment/documents.h"
#include "vehicles/experiment/experiment.h"
#include "vehicles/experiment/files.h"
#include "vehicles/experiment/progress.h"
#include "vehicles/experiment/sweep.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/viewer/replay.h"
#include "vehicles/viewer/snapshot.h"

namespace vehicles::cli {

namespace fs = std::filesystem;

namespace {

// A usage error: the message, and exit code 2.
struct Usage : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string stem(const std::string& path) { return fs::path(path).stem().string(); }

std::uint64_t stepsOf(double duration_s, double dt_s) {
  return static_cast<std::uint64_t>(std::llround(duration_s / dt_s));
}

// Records a scenario's run, every `every` steps.
viewer::Replay recordScenario(const Registry& registry, const sim::Scenario& scenario,
                              std::uint64_t every, bool progress, std::ostream& err) {
  sim::World world = sim::buildWorld(scenario, registry);
  viewer::Replay replay(world, every);
  viewer::Recorder recorder(replay, every);
  world.addObserver(&recorder);
  stepWorld(world, stepsOf(scenario.duration_s, scenario.world.dt_s), progress, err);
  return replay;
}

// One run of an experiment, recorded: its replay, where it came from, and its record (the line
// of runs.jsonl the sweep writes for it, byte for byte, without the line end).
struct RecordedRun {
  viewer::Replay replay;
  Json source;
  std::string record;
};

RecordedRun recordRun(const Registry& registry, const experiment::Experiment& e, std::size_t id,
                      std::uint64_t every) {
  if (id >= e.runCount()) {
    throw Usage(fmt::format("--run: expected a run id in [0, {}], found {}", e.runCount() - 1, id));
  }
  const experiment::RunSpec spec = experiment::runSpec(e, id);
  const sim::Scenario scenario =
      sim::scenarioFromJson(experiment::runScenario(e, spec), e.scenario_file);
  const sim::World shape = sim::buildWorld(scenario, registry);  // (for the replay's layout)
  RecordedRun run{viewer::Replay(shape, every), Json(), ""};
  viewer::Recorder recorder(run.replay, every);
  const experiment::RunResult result =
      experiment::executeRun(e, spec, registry, experiment::metricTypes(), &recorder);
  run.record = experiment::runsJsonlRow(experiment::runColumns(e), result.values, result.details);
  run.record.pop_back();  // ("\n")
  run.source = {{"experiment", e.file},
                {"run", id},
                {"world", spec.world},
                {"replicate", spec.replicate},
                {"seed", spec.seed}};
  for (std::size_t k = 0; k < e.factors.size(); ++k) {
    run.source[e.factors[k].name] = e.factors[k].levels[spec.levels[k]].label;
  }
  return run;
}

// A panel of a recorded run (its record as a string: a JSON object would sort its keys).
Json runPanel(const RecordedRun& run, const std::string& label) {
  return run.replay.panel(label, run.source, run.record);
}

// The ids of world `world`'s runs (replicate 0) with every factor but `factor` at its first
// level, one per level of `factor`, in level order.
std::vector<std::size_t> sideBySideRuns(const experiment::Experiment& e, std::size_t factor,
                                        int world) {
  std::vector<std::size_t> ids(e.factors[factor].levels.size(), e.runCount());
  for (std::size_t id = 0; id < e.runCount(); ++id) {
    const experiment::RunSpec s = experiment::runSpec(e, id);
    if (s.world != world || s.replicate != 0) continue;
    bool others_first = true;
    for (std::size_t k = 0; k < e.factors.size(); ++k) {
      others_first = others_first && (k == factor || s.levels[k] == 0);
    }
    if (others_first) ids[s.levels[factor]] = id;
  }
  return ids;
}

// Writes an output (see experiment::OutputFile) and says so, on stderr when the output itself
// went to standard output.
void writeOutput(const std::string& path, const std::string& content, std::ostream& out,
                 std::ostream& err, const std::string& what) {
  experiment::writeFileAtomically(path, content);
  (path == "-" ? err : out) << fmt::format("wrote {} ({:.2f} MB): {}\n", path,
                                           static_cast<double>(content.size()) / 1e6, what);
}

int viewOrThrow(const Registry& registry, const ViewOptions& o, std::ostream& out,
                std::ostream& err) {
  std::string out_file = o.out;
  std::vector<Json> panels;
  std::string title;
  std::vector<NamedPath> inputs = {{"the input", o.input}, {"--trace", o.trace}};
  if (!o.trace.empty()) inputs.push_back({"--world", o.world});
  if (!o.trace.empty()) {
    // A trace already written, with the world of its run.
    if (o.world.empty()) throw Usage("--trace needs --world W.json (the run's --save-world)");
    if (!o.input.empty()) throw Usage("give either a SCENARIO or --trace with --world, not both");
    if (out_file.empty()) out_file = stem(o.trace) + ".html";
    if (const std::string c = sameFileConflict({{"--out", out_file}}, inputs); !c.empty()) {
      throw Usage(c);
    }
    const sim::Scenario scenario = sim::loadScenario(o.world);
    const sim::World world = sim::buildWorld(scenario, registry);
    checkRegularFile(o.trace, kMaxTableBytes, "a trace file (JSON Lines)");
    std::ifstream in(o.trace, std::ios::binary);
    if (!in) throw std::runtime_error(experiment::systemError("cannot read", o.trace));
    const viewer::Replay replay = viewer::readTrace(in, o.trace, world);
    panels.push_back(replay.panel("", {{"trace", o.trace}, {"world", o.world}}, nullptr));
    title = fmt::format("{} (world {})", o.trace, o.world);
  } else {
    if (o.input.empty()) throw Usage("give a SCENARIO or EXPERIMENT file, or --trace and --world");
    // Without --trace, --world names a comparison's world by its index.
    std::optional<std::uint64_t> world_index;
    if (!o.world.empty()) {
      world_index = parseUnsigned(o.world);
      if (!world_index) {
        throw Usage(
            "--world: expected a world index (an integer) for a comparison, or a world "
            "file together with --trace, found \"" +
            o.world + "\"");
      }
    }
    const Json document = loadJsonFile(o.input);
    if (experiment::isExperiment(document)) {
      if (o.seed || o.duration_s) {
        throw Usage("--seed and --duration are for a scenario; an experiment's runs have theirs");
      }
      if (o.run_id.has_value() == world_index.has_value()) {
        throw Usage(o.input +
                    " is an experiment: give --run ID (one run) or --world I (its "
                    "compared levels side by side)");
      }
      const experiment::Experiment e = experiment::loadExperiment(o.input, registry);
      if (o.run_id) {
        if (out_file.empty()) out_file = fmt::format("{}_run{}.html", stem(o.input), *o.run_id);
        if (const std::string c = sameFileConflict({{"--out", out_file}}, inputs); !c.empty()) {
          throw Usage(c);
        }
        panels.push_back(runPanel(recordRun(registry, e, *o.run_id, o.every), ""));
        title = fmt::format("{}, run {}", o.input, *o.run_id);
      } else {
        if (!e.compare) {
          throw Usage(o.input +
                      " has no \"compare\" block: side by side (--world) shows the "
                      "compared factor's levels; use --run ID for one run");
        }
        if (*world_index >= static_cast<std::size_t>(e.worlds)) {
          throw Usage(fmt::format("--world: expected a world in [0, {}], found {}", e.worlds - 1,
                                  *world_index));
        }
        std::size_t factor = 0;
        while (e.factors[factor].name != e.compare->factor) ++factor;
        if (out_file.empty()) {
          out_file = fmt::format("{}_world{}.html", stem(o.input), *world_index);
        }
        if (const std::string c = sameFileConflict({{"--out", out_file}}, inputs); !c.empty()) {
          throw Usage(c);
        }
        const auto ids = sideBySideRuns(e, factor, static_cast<int>(*world_index));
        experiment::ProgressLine progress(err, o.progress, "runs", ids.size(), 0, 1.0);
        for (std::size_t l = 0; l < ids.size(); ++l) {
          panels.push_back(
              runPanel(recordRun(registry, e, ids[l], o.every), e.factors[factor].levels[l].label));
          progress.update(l + 1);
        }
        progress.finish(ids.size());
        title =
            fmt::format("{}: {} side by side, world {}", o.input, e.compare->factor, *world_index);
      }
    } else {
      if (o.run_id || world_index) {
        throw Usage("--run and --world I are for an experiment; " + o.input + " is not one");
      }
      const sim::Scenario scenario = sim::loadScenario(o.input, o.seed, o.duration_s);
      if (out_file.empty()) out_file = stem(o.input) + ".html";
      if (const std::string c =
              sameFileConflict({{"--out", out_file}}, scenarioInputs(o.input, scenario));
          !c.empty()) {
        throw Usage(c);
      }
      sim::Scenario threaded = scenario;
      if (o.threads > 0) threaded.world.threads = o.threads;
      const viewer::Replay replay = recordScenario(registry, threaded, o.every, o.progress, err);
      panels.push_back(
          replay.panel("", {{"scenario", o.input}, {"seed", scenario.world.seed}}, nullptr));
      title =
          fmt::format("{} (seed {}, {:g} s)", o.input, scenario.world.seed, scenario.duration_s);
    }
  }
  const Json& first = panels.front();
  const std::string what =
      fmt::format("{} frames of {} robots{}", first["frames"].get<std::size_t>(),
                  first["count"].get<std::size_t>(),
                  panels.size() > 1 ? fmt::format(", {} panels", panels.size()) : std::string());
  writeOutput(out_file, viewer::replayPage(viewer::replayDocument(title, std::move(panels))), out,
              err, what);
  return 0;
}

// Runs a command's body, turning its errors into messages and exit codes: 2 for a usage error
// (prefixed by the command), 1 for bad input or a failure.
template <class Body>
int reported(const char* command, std::ostream& err, Body body) {
  try {
    return body();
  } catch (const Usage& e) {
    err << command << ": " << e.what() << "\n";
    return 2;
  } catch (const ConfigError& e) {
    err << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "error: " << errorText(e) << "\n";
    return 1;
  }
}

int snapshotOrThrow(const Registry& registry, const SnapshotOptions& o, std::ostream& out,
                    std::ostream& err) {
  const std::string out_file = o.out.empty() ? stem(o.input) + ".svg" : o.out;
  const Json document = loadJsonFile(o.input);
  const bool is_experiment = experiment::isExperiment(document);
  if (is_experiment != o.run_id.has_value()) {
    throw Usage(is_experiment ? o.input + " is an experiment: give --run ID"
                              : "--run is for an experiment; " + o.input + " is not one");
  }
  std::optional<experiment::Experiment> e;
  std::optional<sim::Scenario> scenario;
  std::vector<NamedPath> inputs = {{"the input", o.input}};
  if (is_experiment) {
    if (o.seed) throw Usage("--seed is for a scenario; an experiment's runs have theirs");
    e = experiment::loadExperiment(o.input, registry);
    if (*o.run_id >= e->runCount()) {
      throw Usage(fmt::format("--run: expected a run id in [0, {}], found {}", e->runCount() - 1,
                              *o.run_id));
    }
    scenario = sim::scenarioFromJson(
        experiment::runScenario(*e, experiment::runSpec(*e, *o.run_id)), e->scenario_file);
  } else {
    scenario = sim::loadScenario(o.input, o.seed);
    inputs = scenarioInputs(o.input, *scenario);
  }
  const double dt_s = scenario->world.dt_s;
  const std::uint64_t at = stepsOf(o.at_s, dt_s);
  const std::uint64_t from = stepsOf(o.trail_from_s.value_or(0.0), dt_s);
  const std::uint64_t steps = stepsOf(scenario->duration_s, dt_s);
  if (at < 1 || (is_experiment && at > steps)) {
    throw Usage(fmt::format(
        "--at: expected a time of at least one step ({:g} s){}, found {:g}", dt_s,
        is_experiment
            ? fmt::format(" and at most the run's {:g} s", static_cast<double>(steps) * dt_s)
            : std::string(),
        o.at_s));
  }
  if (from > at) {
    throw Usage(fmt::format("--trail-from: expected a time at most --at ({:g} s), found {:g}",
                            o.at_s, *o.trail_from_s));
  }
  if (const std::string c = sameFileConflict({{"--out", out_file}}, inputs); !c.empty()) {
    throw Usage(c);
  }
  std::optional<viewer::Replay> replay;
  if (is_experiment) {
    replay.emplace(std::move(recordRun(registry, *e, *o.run_id, 1).replay));
  } else {
    scenario->duration_s = static_cast<double>(at) * dt_s;
    if (o.threads > 0) scenario->world.threads = o.threads;
    replay.emplace(recordScenario(registry, *scenario, 1, o.progress, err));
  }
  // Frame k holds the state after step k + 1.
  viewer::SnapshotDef def;
  def.frame = at - 1;
  def.trail_from = from > 0 ? from - 1 : 0;
  def.title = o.title;
  writeOutput(out_file, viewer::snapshotSvg(*replay, def), out, err,
              fmt::format("{} robots at {:g} s", replay->robots(), static_cast<double>(at) * dt_s));
  return 0;
}

}  // namespace

int view(const Registry& registry, const ViewOptions& options, std::ostream& out,
         std::ostream& err) {
  return reported("vehicles view", err, [&] { return viewOrThrow(registry, options, out, err); });
}

int snapshot(const Registry& registry, const SnapshotOptions& options, std::ostream& out,
             std::ostream& err) {
  return reported("vehicles snapshot", err,
                  [&] { return snapshotOrThrow(registry, options, out, err); });
}

}  // namespace vehicles::cli
