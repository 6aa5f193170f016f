// Reading an experiment document into an Experiment, in phases: the top-level keys and the base
// scenario, the metrics, the factors and their levels, the outputs (summary, comparison,
// analyses: experiment_outputs.cpp), the configuration hash, and the check that every level and
// cell builds.
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "experiment_reading.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"
#include "vehicles/experiment/experiment.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/version.h"

namespace vehicles::experiment {

namespace {

// "nothing at /a/b/c" with what the deepest existing parent holds.
std::string describeMissing(const Json& doc, const JsonPointer& pointer) {
  std::string found = "nothing at \"" + pointer.to_string() + "\"";
  JsonPointer parent = pointer;
  std::string last;
  while (!parent.empty()) {
    last = parent.back();
    parent.pop_back();
    if (doc.contains(parent)) break;
  }
  const Json& p = doc.at(parent);
  if (p.is_object()) {
    std::vector<std::string> keys;
    for (const auto& [k, unused] : p.items()) keys.push_back(k);
    found.append("; \"").append(parent.to_string()).append("\" has ");
    found.append(keys.empty() ? std::string("no keys") : "the keys " + joinNames(keys));
    found.append(didYouMean(last, keys));
  } else if (p.is_array()) {
    found.append("; \"").append(parent.to_string()).append("\" is ").append(vehicles::describe(p));
  } else {
    found.append("; \"").append(parent.to_string()).append("\" is ").append(vehicles::describe(p));
  }
  return found;
}

// Expands a vehicle reference (file name or inline object) and returns its robot model file
// ("" when it names none); the vehicle's own "robot" key is removed.

std::string levelLabel(const Json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
}

// The "record" entry: {"events": "all" | "states" | "none", "details": true | false}.
RecordSpec readRecord(const Json& value) {
  RecordSpec r;
  const std::string events = value["events"].get<std::string>();
  r.events = events == "states" ? RecordSpec::Events::States
             : events == "none" ? RecordSpec::Events::None
                                : RecordSpec::Events::All;
  r.details = value["details"].get<bool>();
  return r;
}

const char* eventsName(RecordSpec::Events events) {
  switch (events) {
    case RecordSpec::Events::States:
      return "states";
    case RecordSpec::Events::None:
      return "none";
    case RecordSpec::Events::All:
      break;
  }
  return "all";
}

// The top-level keys, and the base scenario, which must work as it is.
void readTopLevel(Experiment& e, const Json& document, const std::string& file,
                  const Registry& registry) {
  e.scenario_file = resolvePath(file, document["scenario"].get<std::string>());
  if (document.contains("duration_s")) e.duration_s = document["duration_s"].get<double>();
  if (document.contains("worlds")) {
    e.worlds = document["worlds"]["count"].get<int>();
    e.master_seed = document["worlds"]["seed"].get<std::uint64_t>();
  }
  e.replicates = document["replicates"].get<int>();
  if (document.contains("record")) e.record = readRecord(document["record"]);

  // The base scenario must work as it is.
  const Json base =
      loadReferencedJson(e.scenario_file, file, "/scenario", "the base scenario file");
  try {
    sim::buildWorld(sim::scenarioFromJson(base, e.scenario_file), registry);
  } catch (const ConfigError& err) {
    throw err.includedFrom(file, "/scenario");
  }
  e.scenario = expandScenario(base, e.scenario_file);
}

// The metrics and their measure names ("motion", generic, is always there); returns the
// columns of runs.csv named so far.
std::set<std::string> readMetrics(Experiment& e, const Json& document,
                                  const MetricRegistry& metrics, const Registry& registry) {
  std::set<std::string> columns = {"run", "world", "replicate", "world_seed", "seed", "steps"};
  // Metrics and their measure names; "motion" (generic measures) is always there.
  std::set<std::string> measures;
  if (!document.contains("metrics")) {
    throw ConfigError("", "/metrics", "a list of metrics, e.g. [{\"type\": \"mobbing\"}]",
                      "no such key");
  }
  Json ms = document["metrics"];
  if (!ms.is_array() || ms.empty()) {
    throw ConfigError("", "/metrics", "a non-empty list of metrics", vehicles::describe(ms));
  }
  bool has_motion = false;
  for (const Json& m : ms)
    has_motion = has_motion || (m.is_object() && m.value("type", Json()) == "motion");
  if (!has_motion) ms.push_back({{"type", "motion"}});
  // A comparison reports how the arbiters decided.
  bool has_arbitration = false;
  for (const Json& m : ms) {
    has_arbitration =
        has_arbitration || (m.is_object() && m.value("type", Json()) == "arbitration");
  }
  if (document.contains("compare") && !has_arbitration) ms.push_back({{"type", "arbitration"}});
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const JsonPointer at = JsonPointer("/metrics") / i;
    Json node = ms[i];
    metrics.validate(node, at);  // type and parameters as written
    const MetricType* type = metrics.find(node["type"].get<std::string>());
    if (type->prepare) type->prepare(node, e.scenario, registry);
    const Params p = metrics.validate(node, at);
    std::vector<MeasureSpec> specs = type->measuresFor(p);
    for (const MeasureSpec& m : specs) {
      if (!measures.insert(m.name).second) {
        throw ConfigError("", at.to_string(), "metrics whose measure names differ",
                          "a second measure \"" + m.name + "\"");
      }
      columns.insert(m.name);
    }
    node.erase("doc");
    e.metrics.push_back(node);
    e.metric_types.push_back(type);
    e.metric_measures.push_back(std::move(specs));
  }
  return columns;
}

// The factors, their levels and where each writes; names join columns.
void readFactors(Experiment& e, const Json& document, std::set<std::string>& columns) {
  // Factors, and where each one's levels write.
  std::vector<std::vector<std::pair<std::string, JsonPointer>>> factor_writes;
  if (document.contains("factors")) {
    const Json& fs_json = document["factors"];
    if (!fs_json.is_array())
      throw ConfigError("", "/factors", "an array of factors", vehicles::describe(fs_json));
    for (std::size_t i = 0; i < fs_json.size(); ++i) {
      const Json& f = fs_json[i];
      const JsonPointer at = JsonPointer("/factors") / i;
      Factor factor;
      factor.name = readString(f["name"], at / "name", "a name");
      if (factor.name.empty() || factor.name.find_first_of(",\"\n\r") != std::string::npos) {
        throw ConfigError("", (at / "name").to_string(),
                          "a non-empty name without commas, quotes or line breaks",
                          vehicles::describe(f["name"]));
      }
      if (!columns.insert(factor.name).second) {
        throw ConfigError("", (at / "name").to_string(),
                          "a name unlike the other factors, the measures and run, world, "
                          "replicate, world_seed, seed, steps",
                          vehicles::describe(f["name"]));
      }
      std::optional<JsonPointer> pointer;
      // Where this factor's levels write (the pointer, and where in the file it was given).
      std::vector<std::pair<std::string, JsonPointer>> writes;
      auto checkPointer = [&](const std::string& text, const JsonPointer& where) {
        JsonPointer p;
        try {
          p = JsonPointer(text);
        } catch (const Json::exception&) {
          throw ConfigError("", where.to_string(), "a JSON pointer such as \"/generate/robots\"",
                            "the string \"" + text + "\"");
        }
        if (p.empty() || !e.scenario.contains(p)) {
          throw ConfigError(
              "", where.to_string(),
              "a JSON pointer to a value of the scenario " + e.scenario_file +
                  " (with its files expanded)",
              p.empty() ? std::string("the whole document") : describeMissing(e.scenario, p));
        }
        const std::string top = p.to_string().substr(1, p.to_string().find('/', 1) - 1);
        if (top == "seed" || top == "world_seed" || top == "threads" ||
            (top == "duration_s" && e.duration_s)) {
          throw ConfigError("", where.to_string(),
                            "a pointer to something the sweep does not set itself (it sets "
                            "seed, world_seed, threads and the duration)",
                            "\"" + text + "\"");
        }
        // Two factors writing the same value (or one inside the other's) would overwrite each
        // other's levels, and the runs table would name levels that were not run.
        const std::string written = p.to_string();
        for (std::size_t other = 0; other < factor_writes.size(); ++other) {
          for (const auto& [theirs, their_where] : factor_writes[other]) {
            const bool overlap = theirs == written || written.rfind(theirs + "/", 0) == 0 ||
                                 theirs.rfind(written + "/", 0) == 0;
            if (overlap) {
              throw ConfigError(
                  "", where.to_string(), "a pointer that no other factor writes, or writes inside",
                  "\"" + text + "\", which factor \"" + e.factors[other].name +
                      "\" writes too (\"" + theirs + "\" at " + their_where.to_string() + ")");
            }
          }
        }
        writes.emplace_back(written, where);
        return p;
      };
      if (f.contains("pointer")) {
        pointer = checkPointer(readString(f["pointer"], at / "pointer", "a JSON pointer"),
                               at / "pointer");
      }
      if (!f.contains("levels") || !f["levels"].is_array() || f["levels"].empty()) {
        throw ConfigError("", (at / "levels").to_string(), "a non-empty array of levels",
                          f.contains("levels") ? vehicles::describe(f["levels"]) : "no such key");
      }
      std::set<std::string> labels;
      for (std::size_t j = 0; j < f["levels"].size(); ++j) {
        const Json& l = f["levels"][j];
        const JsonPointer lat = at / "levels" / j;
        Level level;
        if (l.is_object() && l.contains("label")) {
          rejectUnknownKeys(l, lat, {"label", "value", "set", "doc"}, "a level");
          level.label = readString(l["label"], lat / "label", "a label");
          if (l.contains("value") == l.contains("set")) {
            throw ConfigError("", lat.to_string(), "a level with either \"value\" or \"set\"",
                              l.contains("value") ? "both" : "neither");
          }
          if (l.contains("value")) {
            if (!pointer) {
              throw ConfigError("", (at / "pointer").to_string(),
                                "the factor's pointer (its levels give a \"value\")",
                                "no such key");
            }
            level.sets.emplace_back(*pointer, l["value"]);
            level.written_at.push_back((lat / "value").to_string());
          } else {
            const Json& set = l["set"];
            requireObject(set, lat / "set", "an object {pointer: value}");
            for (const auto& [text, value] : set.items()) {
              level.sets.emplace_back(checkPointer(text, lat / "set"), value);
              level.written_at.push_back((lat / "set" / text).to_string());
            }
          }
        } else {
          if (!pointer) {
            throw ConfigError("", (at / "pointer").to_string(),
                              "the factor's pointer (its levels are plain values)", "no such key");
          }
          level.label = levelLabel(l);
          level.sets.emplace_back(*pointer, l);
          level.written_at.push_back(lat.to_string());
        }
        if (level.label.empty() || !labels.insert(level.label).second) {
          throw ConfigError("", lat.to_string(), "a level whose label is non-empty and unique",
                            "the label \"" + level.label + "\"");
        }
        factor.levels.push_back(std::move(level));
      }
      e.factors.push_back(std::move(factor));
      factor_writes.push_back(std::move(writes));
    }
  }
}

// The hash over everything that affects the runs.
void hashExperiment(Experiment& e) {
  // The version is part of the hash: a newer build may compute different runs.
  Json hashed = {{"version", VEHICLES_VERSION_STRING},
                 {"scenario", e.scenario},
                 {"duration_s", e.duration_s ? Json(*e.duration_s) : Json(nullptr)},
                 {"worlds", e.worlds},
                 {"seed", e.master_seed},
                 {"replicates", e.replicates},
                 {"metrics", e.metrics}};
  Json factors = Json::array();
  for (const Factor& f : e.factors) {
    Json levels = Json::array();
    for (const Level& l : f.levels) {
      Json sets = Json::array();
      for (const auto& [p, v] : l.sets) sets.push_back({p.to_string(), v});
      levels.push_back({{"label", l.label}, {"sets", sets}});
    }
    factors.push_back({{"name", f.name}, {"levels", levels}});
  }
  hashed["factors"] = factors;
  // (only when set: the hashes of experiments written before "record" existed stay valid)
  if (!e.record.isDefault()) {
    hashed["record"] = {{"events", eventsName(e.record.events)}, {"details", e.record.details}};
  }
  e.config_hash = hashText(hashed.dump());
}

void checkBuilds(const Experiment& e, const std::string& file, const Registry& registry) {
  // Every level, then every cell (when there are not too many), must build on world 0. A
  // mistake inside a value a level writes is the experiment file's, where the value is written
  // (the scenario would report it at the place the value was put); any other is said at `at`.
  auto tryBuild = [&](const Json& doc, const std::string& at, const std::string& what,
                      const Level* level) {
    try {
      sim::buildWorld(sim::scenarioFromJson(doc, e.scenario_file), registry);
    } catch (const ConfigError& err) {
      const std::string& p = err.pointer();
      for (std::size_t s = 0; level && err.file() == e.scenario_file && s < level->sets.size();
           ++s) {
        const std::string put = level->sets[s].first.to_string();
        if (p == put || (p.starts_with(put) && p[put.size()] == '/')) {
          throw ConfigError(
              file, level->written_at[s] + p.substr(put.size()), err.expected(),
              err.found() + " (in the level's value, put at " + put + " of the scenario)");
        }
      }
      throw ConfigError(file, at, what + " that gives a valid scenario", err.what());
    }
  };
  const RunSpec first = runSpec(e, 0);
  for (std::size_t k = 0; k < e.factors.size(); ++k) {
    for (std::size_t j = 0; j < e.factors[k].levels.size(); ++j) {
      RunSpec r = first;
      r.levels[k] = j;
      tryBuild(runScenario(e, r), (JsonPointer("/factors") / k / "levels" / j).to_string(),
               "a level", &e.factors[k].levels[j]);
    }
  }
  constexpr std::size_t kCellsChecked = 256;
  if (e.factors.size() > 1 && e.cells() <= kCellsChecked) {
    for (std::size_t c = 0; c < e.cells(); ++c) {
      const RunSpec r = runSpec(e, c);
      tryBuild(runScenario(e, r), "/factors", "a combination of levels", nullptr);
    }
  }
}

}  // namespace

Experiment experimentFromJson(const Json& document, const std::string& file,
                              const Registry& registry, const MetricRegistry& metrics) {
  Experiment e;
  e.file = file;
  try {
    const Json d = readDocument(detail::experimentSpec(metrics), document, file);
    readTopLevel(e, d, file, registry);
    std::set<std::string> columns = readMetrics(e, d, metrics, registry);
    readFactors(e, d, columns);
    detail::readOutputs(e, d, file);
    hashExperiment(e);
  } catch (const ConfigError& err) {
    throw err.file().empty() ? err.inFile(file) : err;
  }
  checkBuilds(e, file, registry);
  return e;
}

Experiment loadExperiment(const std::string& path, const Registry& registry,
                          const MetricRegistry& metrics) {
  return experimentFromJson(loadJsonFile(path), path, registry, metrics);
}

}  // namespace vehicles::experiment
