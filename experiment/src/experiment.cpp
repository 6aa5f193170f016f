#include "vehicles/experiment/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/random.h"
#include "vehicles/sim/observers.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::experiment {

namespace fs = std::filesystem;

namespace {

std::string resolve(const std::string& base_file, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(base_file).parent_path() / p;
  return fs::absolute(p).lexically_normal().string();
}

long long readInteger(const Json& object, const JsonPointer& at, const char* key, long long def,
                      long long min, long long max) {
  auto it = object.find(key);
  return it == object.end() ? def : vehicles::readInteger(*it, at / key, min, max);
}

std::vector<std::string> stringList(const Json& object, const JsonPointer& at, const char* key) {
  std::vector<std::string> out;
  auto it = object.find(key);
  if (it == object.end()) return out;
  if (!it->is_array())
    throw ConfigError("", (at / key).to_string(), "an array of names", vehicles::describe(*it));
  for (std::size_t i = 0; i < it->size(); ++i) {
    out.push_back(readString((*it)[i], at / key / i, "a measure name"));
  }
  return out;
}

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
    const std::string close = closestMatch(last, keys);
    if (!close.empty()) found.append(" (did you mean \"").append(close).append("\"?)");
  } else if (p.is_array()) {
    found.append("; \"").append(parent.to_string()).append("\" is ").append(vehicles::describe(p));
  } else {
    found.append("; \"").append(parent.to_string()).append("\" is ").append(vehicles::describe(p));
  }
  return found;
}

// Expands a vehicle reference (file name or inline object) and returns its robot model file
// ("" when it names none); the vehicle's own "robot" key is removed.
std::string expandVehicle(Json& vehicle, const std::string& base_file) {
  std::string vehicle_file = base_file;
  if (vehicle.is_string()) {
    vehicle_file = resolve(base_file, vehicle.get<std::string>());
    vehicle = loadJsonFile(vehicle_file);
  }
  std::string model;
  if (vehicle.is_object() && vehicle.contains("robot") && vehicle["robot"].is_string()) {
    model = resolve(vehicle_file, vehicle["robot"].get<std::string>());
    vehicle.erase("robot");
  }
  return model;
}

void expandModel(Json& robot, const std::string& base_file) {
  if (robot.is_string()) robot = loadJsonFile(resolve(base_file, robot.get<std::string>()));
}

std::string levelLabel(const Json& value) {
  return value.is_string() ? value.get<std::string>() : value.dump();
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

// The "record" entry: {"events": "all" | "states" | "none", "details": true | false}.
RecordSpec readRecord(const Json& value) {
  const JsonPointer at("/record");
  requireObject(value, at, "{\"events\": \"all\" | \"states\" | \"none\", \"details\": bool}");
  rejectUnknownKeys(value, at, {"events", "details", "doc"}, "the record entry");
  RecordSpec r;
  if (value.contains("events")) {
    const std::string events = readString(value["events"], at / "events", "a string");
    if (events == "all") {
      r.events = RecordSpec::Events::All;
    } else if (events == "states") {
      r.events = RecordSpec::Events::States;
    } else if (events == "none") {
      r.events = RecordSpec::Events::None;
    } else {
      throw ConfigError("", (at / "events").to_string(), "\"all\", \"states\" or \"none\"",
                        "\"" + events + "\"");
    }
  }
  if (value.contains("details")) {
    if (!value["details"].is_boolean()) {
      throw ConfigError("", (at / "details").to_string(), "true or false", value["details"].dump());
    }
    r.details = value["details"].get<bool>();
  }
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

}  // namespace

Experiment experimentFromJson(const Json& document, const std::string& file,
                              const Registry& registry, const MetricRegistry& metrics) {
  Experiment e;
  e.file = file;
  try {
    const JsonPointer root;
    requireObject(document, root, "an experiment object");
    rejectUnknownKeys(
        document, root,
        {"$schema", "description", "doc", "scenario", "duration_s", "worlds", "replicates",
         "factors", "metrics", "summary", "analysis", "compare", "record"},
        "an experiment");
    if (!document.contains("scenario")) {
      throw ConfigError("", "/scenario", "the base scenario's file name", "no such key");
    }
    e.scenario_file = resolve(
        file, readString(document["scenario"], JsonPointer("/scenario"), "a scenario file"));
    if (document.contains("duration_s")) {
      e.duration_s =
          readNumber(document["duration_s"], JsonPointer("/duration_s"), 0.0, sim::kMaxDuration_s);
    }
    if (document.contains("worlds")) {
      const Json& w = document["worlds"];
      const JsonPointer at("/worlds");
      requireObject(w, at, "{\"count\": n, \"seed\": s}");
      rejectUnknownKeys(w, at, {"count", "seed", "doc"}, "the worlds");
      e.worlds = static_cast<int>(readInteger(w, at, "count", 1, 1, 1000000));
      e.master_seed = static_cast<std::uint64_t>(
          readInteger(w, at, "seed", 0, 0, static_cast<long long>(sim::kMaxSeed)));
    }
    e.replicates = static_cast<int>(readInteger(document, root, "replicates", 1, 1, 1000000));
    if (document.contains("record")) e.record = readRecord(document["record"]);

    // The base scenario must work as it is.
    const Json base = loadJsonFile(e.scenario_file);
    sim::buildWorld(sim::scenarioFromJson(base, e.scenario_file), registry);
    e.scenario = expandScenario(base, e.scenario_file);

    // Metrics and their measure names; "motion" (generic measures) is always there.
    std::set<std::string> columns = {"run", "world", "replicate", "world_seed", "seed", "steps"};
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

    // Factors, and where each one's levels write.
    std::vector<std::vector<std::pair<std::string, JsonPointer>>> factor_writes;
    if (document.contains("factors")) {
      const Json& fs_json = document["factors"];
      if (!fs_json.is_array())
        throw ConfigError("", "/factors", "an array of factors", vehicles::describe(fs_json));
      for (std::size_t i = 0; i < fs_json.size(); ++i) {
        const Json& f = fs_json[i];
        const JsonPointer at = JsonPointer("/factors") / i;
        requireObject(f, at, "a factor {\"name\", \"pointer\", \"levels\"}");
        rejectUnknownKeys(f, at, {"name", "pointer", "levels", "doc"}, "a factor");
        if (!f.contains("name"))
          throw ConfigError("", (at / "name").to_string(), "the factor's name", "no such key");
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
                throw ConfigError("", where.to_string(),
                                  "a pointer that no other factor writes, or writes inside",
                                  "\"" + text + "\", which factor \"" + e.factors[other].name +
                                      "\" writes too (\"" + theirs + "\" at " +
                                      their_where.to_string() + ")");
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
                                "the factor's pointer (its levels are plain values)",
                                "no such key");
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

    // Summary (default: every categorical measure, and every other measure as numeric).
    if (document.contains("summary")) {
      const Json& s = document["summary"];
      const JsonPointer at("/summary");
      requireObject(s, at, "{\"categorical\": [...], \"numeric\": [...]}");
      rejectUnknownKeys(s, at, {"categorical", "numeric", "doc"}, "a summary");
      e.summary.categorical = stringList(s, at, "categorical");
      e.summary.numeric = stringList(s, at, "numeric");
      auto check = [&](const std::vector<std::string>& names, const char* key, bool categorical) {
        for (std::size_t i = 0; i < names.size(); ++i) {
          const MeasureSpec* spec = nullptr;
          std::vector<std::string> known;
          for (const auto& specs : e.metric_measures) {
            for (const MeasureSpec& ms2 : specs) {
              if (categorical == !ms2.categories.empty()) known.push_back(ms2.name);
              if (ms2.name == names[i]) spec = &ms2;
            }
          }
          if (!spec || categorical == spec->categories.empty()) {
            throw ConfigError("", (at / key / i).to_string(),
                              std::string(categorical ? "a categorical" : "a numeric") +
                                  " measure of the metrics: " + joinNames(known),
                              "\"" + names[i] + "\"");
          }
        }
      };
      check(e.summary.categorical, "categorical", true);
      check(e.summary.numeric, "numeric", false);
    } else {
      for (const auto& specs : e.metric_measures) {
        for (const MeasureSpec& s : specs) {
          (s.categories.empty() ? e.summary.numeric : e.summary.categorical).push_back(s.name);
        }
      }
    }
    if (document.contains("compare")) {
      const Json& c = document["compare"];
      const JsonPointer at("/compare");
      requireObject(c, at, "{\"factor\", \"baseline\", \"measures\"}");
      rejectUnknownKeys(c, at, {"factor", "baseline", "measures", "doc"}, "a comparison");
      CompareSpec spec;
      std::vector<std::string> names;
      for (const Factor& f : e.factors) names.push_back(f.name);
      if (!c.contains("factor")) {
        throw ConfigError("", (at / "factor").to_string(),
                          "the compared factor, one of: " + joinNames(names), "no such key");
      }
      spec.factor = readString(c["factor"], at / "factor", "a factor name");
      const Factor* factor = nullptr;
      for (const Factor& f : e.factors) {
        if (f.name == spec.factor) factor = &f;
      }
      if (!factor) {
        const std::string close = closestMatch(spec.factor, names);
        throw ConfigError("", (at / "factor").to_string(),
                          "one of the factors: " + joinNames(names),
                          "\"" + spec.factor + "\"" +
                              (close.empty() ? "" : " (did you mean \"" + close + "\"?)"));
      }
      std::vector<std::string> labels;
      for (const Level& l : factor->levels) labels.push_back(l.label);
      spec.baseline = c.contains("baseline")
                          ? readString(c["baseline"], at / "baseline", "a level label")
                          : labels.front();
      if (std::find(labels.begin(), labels.end(), spec.baseline) == labels.end()) {
        const std::string close = closestMatch(spec.baseline, labels);
        throw ConfigError("", (at / "baseline").to_string(),
                          "one of the levels of " + spec.factor + ": " + joinNames(labels),
                          "\"" + spec.baseline + "\"" +
                              (close.empty() ? "" : " (did you mean \"" + close + "\"?)"));
      }
      spec.measures = stringList(c, at, "measures");
      if (!c.contains("measures")) {
        for (const auto& specs : e.metric_measures) {
          for (const MeasureSpec& m : specs) {
            if (m.categories.empty()) spec.measures.push_back(m.name);
          }
        }
      }
      for (std::size_t i = 0; i < spec.measures.size(); ++i) {
        const MeasureSpec* m = e.measure(spec.measures[i]);
        if (!m || !m->categories.empty()) {
          throw ConfigError("", (at / "measures" / i).to_string(),
                            "a numeric measure of the metrics", "\"" + spec.measures[i] + "\"");
        }
      }
      e.compare = spec;
    }
    if (document.contains("analysis")) {
      e.analyses = anovaSpecsFromJson(document["analysis"], file, "/analysis");
      const std::vector<std::string> all = runColumns(e);
      const bool single = document["analysis"].is_object();
      for (std::size_t i = 0; i < e.analyses.size(); ++i) {
        const AnovaSpec& a = e.analyses[i];
        const JsonPointer at = single ? JsonPointer("/analysis") : JsonPointer("/analysis") / i;
        const MeasureSpec* dv = e.measure(a.dv);
        if (!dv || !dv->categories.empty()) {
          throw ConfigError("", (at / "dv").to_string(), "a numeric measure of the metrics",
                            "\"" + a.dv + "\"");
        }
        auto isColumn = [&](const std::string& c) {
          return std::find(all.begin(), all.end(), c) != all.end();
        };
        if (!isColumn(a.subject)) {
          throw ConfigError("", (at / "subject").to_string(), "a column of runs.csv (e.g. world)",
                            "\"" + a.subject + "\"");
        }
        for (std::size_t k = 0; k < a.within.size(); ++k) {
          bool is_factor = a.within[k] == "replicate";
          for (const Factor& f : e.factors) is_factor = is_factor || f.name == a.within[k];
          if (!is_factor) {
            throw ConfigError("", (at / "within" / k).to_string(),
                              "a factor of the experiment (or replicate)",
                              "\"" + a.within[k] + "\"");
          }
        }
      }
    }

    // The version is part of the hash: a newer build may compute different runs.
    Json hashed = {{"version", VEHICLES_VERSION},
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
  } catch (const ConfigError& err) {
    throw err.file().empty() ? err.inFile(file) : err;
  }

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
  return e;
}

Experiment loadExperiment(const std::string& path, const Registry& registry,
                          const MetricRegistry& metrics) {
  return experimentFromJson(loadJsonFile(path), path, registry, metrics);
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
  const Json doc = {{"type", "string"}};
  const Json count = {{"type", "integer"}, {"minimum", 1}};
  const Json names = {{"type", "array"}, {"items", doc}};
  const Json level = {{"anyOf",
                       {{{"type", "object"},
                         {"required", {"label"}},
                         {"additionalProperties", false},
                         {"properties",
                          {{"label", doc},
                           {"value", Json::object()},
                           {"set", {{"type", "object"}}},
                           {"doc", doc}}}},
                        {{"not", {{"type", "object"}, {"required", {"label"}}}}}}}};
  return {
      {"type", "object"},
      {"description", "an experiment: a base scenario, factors, worlds, metrics"},
      {"required", {"scenario", "metrics"}},
      {"additionalProperties", false},
      {"properties",
       {{"$schema", doc},
        {"description", doc},
        {"doc", doc},
        {"scenario", doc},
        {"duration_s", {{"type", "number"}, {"minimum", 0}}},
        {"worlds",
         {{"type", "object"},
          {"additionalProperties", false},
          {"properties",
           {{"count", count}, {"seed", {{"type", "integer"}, {"minimum", 0}}}, {"doc", doc}}}}},
        {"replicates", count},
        {"factors",
         {{"type", "array"},
          {"items",
           {{"type", "object"},
            {"required", {"name", "levels"}},
            {"additionalProperties", false},
            {"properties",
             {{"name", doc},
              {"pointer", doc},
              {"levels", {{"type", "array"}, {"minItems", 1}, {"items", level}}},
              {"doc", doc}}}}}}},
        {"metrics", {{"type", "array"}, {"minItems", 1}, {"items", metrics.schema()}}},
        {"summary",
         {{"type", "object"},
          {"additionalProperties", false},
          {"properties", {{"categorical", names}, {"numeric", names}, {"doc", doc}}}}},
        {"compare",
         {{"type", "object"},
          {"required", {"factor"}},
          {"additionalProperties", false},
          {"properties", {{"factor", doc}, {"baseline", doc}, {"measures", names}, {"doc", doc}}}}},
        {"analysis",
         {{"description", "repeated-measures ANOVAs of runs.csv (one object or a list)"},
          {"type", {"object", "array"}}}},
        {"record",
         {{"type", "object"},
          {"description", "what a sweep keeps of each run besides its measures"},
          {"additionalProperties", false},
          {"properties",
           {{"events", {{"enum", {"all", "states", "none"}}, {"default", "all"}}},
            {"details", {{"type", "boolean"}, {"default", true}}},
            {"doc", doc}}}}}}}};
}

}  // namespace vehicles::experiment
