#include "vehicles/experiment/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "experiment_reading.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"
#include "vehicles/core/random.h"
#include "vehicles/sim/observers.h"
#include "vehicles/sim/robot_model.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::experiment {

namespace {

std::string expandVehicle(Json& vehicle, const std::string& base_file) {
  std::string vehicle_file = base_file;
  if (vehicle.is_string()) {
    vehicle_file = resolvePath(base_file, vehicle.get<std::string>());
    vehicle = loadJsonFile(vehicle_file);
  }
  std::string model;
  if (vehicle.is_object() && vehicle.contains("robot") && vehicle["robot"].is_string()) {
    model = resolvePath(vehicle_file, vehicle["robot"].get<std::string>());
    vehicle.erase("robot");
  }
  return model;
}

// (a model file's "base" is relative to that file, so it is merged in before the model is
// written inline)
void expandModel(Json& robot, const std::string& base_file) {
  if (!robot.is_string()) return;
  const std::string file = resolvePath(base_file, robot.get<std::string>());
  robot = sim::robotModelWithBase(loadJsonFile(file), file);
}

}  // namespace

std::string hashText(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

Json expandScenario(const Json& scenario, const std::string& file) {
  Json doc = scenario;
  if (!doc.is_object()) return doc;
  // Precedence as in buildWorld: a robot's own model, then the scenario's, then its vehicle's.
  if (doc.contains("vehicle")) {
    const std::string model = expandVehicle(doc["vehicle"], file);
    if (!model.empty() && !doc.contains("robot")) doc["robot"] = model;
  }
  if (doc.contains("robot")) expandModel(doc["robot"], file);
  if (doc.contains("robots") && doc["robots"].is_array()) {
    for (Json& r : doc["robots"]) {
      if (!r.is_object()) continue;
      if (r.contains("vehicle")) {
        const std::string model = expandVehicle(r["vehicle"], file);
        if (!model.empty() && !r.contains("robot") && !doc.contains("robot")) r["robot"] = model;
      }
      if (r.contains("robot")) expandModel(r["robot"], file);
    }
  }
  return doc;
}

const MeasureSpec* Experiment::measure(const std::string& name) const {
  for (const auto& specs : metric_measures) {
    for (const MeasureSpec& s : specs) {
      if (s.name == name) return &s;
    }
  }
  return nullptr;
}

std::vector<std::string> Experiment::measureNames(bool categorical) const {
  std::vector<std::string> out;
  for (const auto& specs : metric_measures) {
    for (const MeasureSpec& s : specs) {
      if (s.categories.empty() != categorical) out.push_back(s.name);
    }
  }
  return out;
}

std::size_t Experiment::cells() const {
  std::size_t n = 1;
  for (const Factor& f : factors) n *= f.levels.size();
  return n;
}

std::vector<std::string> runColumns(const Experiment& e) {
  std::vector<std::string> columns = {"run", "world", "replicate", "world_seed", "seed"};
  for (const Factor& f : e.factors) columns.push_back(f.name);
  for (const auto& specs : e.metric_measures) {
    for (const MeasureSpec& s : specs) columns.push_back(s.name);
  }
  columns.push_back("steps");
  return columns;
}

RunSpec runSpec(const Experiment& e, std::size_t id) {
  RunSpec r;
  r.id = id;
  std::size_t cell = id % e.cells();
  const std::size_t rest = id / e.cells();
  r.replicate = static_cast<int>(rest % static_cast<std::size_t>(e.replicates));
  r.world = static_cast<int>(rest / static_cast<std::size_t>(e.replicates));
  r.levels.assign(e.factors.size(), 0);
  for (std::size_t k = e.factors.size(); k-- > 0;) {
    r.levels[k] = cell % e.factors[k].levels.size();
    cell /= e.factors[k].levels.size();
  }
  const auto world = static_cast<std::uint64_t>(r.world);
  r.world_seed = RandomStream(e.master_seed, world, 0, "world-seed").nextU64() >> 11;
  r.seed = RandomStream(e.master_seed, world, static_cast<std::uint64_t>(r.replicate), "run-seed")
               .nextU64() >>
           11;
  return r;
}

Json runScenario(const Experiment& e, const RunSpec& run) {
  Json doc = e.scenario;
  for (std::size_t k = 0; k < e.factors.size(); ++k) {
    for (const auto& [pointer, value] : e.factors[k].levels[run.levels[k]].sets)
      doc[pointer] = value;
  }
  doc["seed"] = run.seed;
  doc["world_seed"] = run.world_seed;
  if (e.duration_s) doc["duration_s"] = *e.duration_s;
  doc["threads"] = 1;
  return doc;
}

namespace {

// Collects a run's events as JSON Lines tagged with the run id: all, or only state changes.
class EventCollector : public sim::Observer {
 public:
  EventCollector(std::size_t run, std::string& out, bool states_only)
      : run_(run), out_(out), states_only_(states_only) {}
  void onStep(const sim::World& world) override {
    for (const sim::Event& ev : world.events()) {
      if (states_only_ && ev.kind != sim::Event::Kind::StateChange) continue;
      Json j = sim::eventToJson(world, ev);
      j["run"] = run_;
      out_.append(j.dump()).push_back('\n');
    }
  }

 private:
  std::size_t run_;
  std::string& out_;
  bool states_only_;
};

}  // namespace

RunResult executeRun(const Experiment& e, const RunSpec& run, const Registry& registry,
                     const MetricRegistry& metrics, sim::Observer* watcher) {
  const auto start = std::chrono::steady_clock::now();
  RunResult result;
  result.id = run.id;
  const sim::Scenario scenario = sim::scenarioFromJson(runScenario(e, run), e.scenario_file);
  sim::World world = sim::buildWorld(scenario, registry);
  std::vector<std::unique_ptr<Metric>> observers;
  std::vector<std::size_t> declared;  // measures per metric: its columns of runs.csv
  for (std::size_t i = 0; i < e.metrics.size(); ++i) {
    const Params p = metrics.validate(e.metrics[i], JsonPointer("/metrics") / i);
    declared.push_back(e.metric_types[i]->measuresFor(p).size());
    observers.push_back(e.metric_types[i]->make(p));
    observers.back()->begin(world);
    world.addObserver(observers.back().get());
  }
  EventCollector events(run.id, result.events, e.record.events == RecordSpec::Events::States);
  if (e.record.events != RecordSpec::Events::None) world.addObserver(&events);
  if (watcher) world.addObserver(watcher);
  const auto steps =
      static_cast<std::uint64_t>(std::llround(scenario.duration_s / scenario.world.dt_s));
  for (std::uint64_t k = 0; k < steps; ++k) world.step();

  result.values = {run.id, run.world, run.replicate, run.world_seed, run.seed};
  for (std::size_t k = 0; k < e.factors.size(); ++k) {
    result.values.push_back(e.factors[k].levels[run.levels[k]].label);
  }
  result.details = Json::object();
  for (std::size_t i = 0; i < observers.size(); ++i) {
    MeasureValues v = observers[i]->finish(world);
    // A metric returning more or fewer values than it declares would shift every later column.
    if (v.scalars.size() != declared[i]) {
      throw std::logic_error("metric \"" + e.metric_types[i]->info.name + "\" (/metrics/" +
                             std::to_string(i) + ") returned " + std::to_string(v.scalars.size()) +
                             " values for its " + std::to_string(declared[i]) +
                             " declared measures in run " + std::to_string(run.id) +
                             ": the metric is wrong, not the experiment");
    }
    for (Json& s : v.scalars) result.values.push_back(std::move(s));
    if (e.record.details) result.details[e.metric_types[i]->info.name] = std::move(v.details);
  }
  result.values.push_back(steps);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

Json experimentSchema(const MetricRegistry& metrics) {
  return paramSchema(detail::experimentSpec(metrics));
}

}  // namespace vehicles::experiment
