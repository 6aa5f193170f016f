// Sweeps end to end on small experiments built from the mobbing world: records field by field
// (against a world run directly), byte-identical files for any --jobs, after an interruption
// and resume, and from shards; clear errors before any run for bad factors and mixed configs;
// and the mobbing mechanism with an infinite call range.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "vehicles/builtins.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/csv.h"
#include "vehicles/experiment/experiment.h"
#include "vehicles/experiment/sweep.h"
#include "vehicles/sim/observers.h"
#include "vehicles/sim/scenario.h"

using namespace vehicles;
using namespace vehicles::experiment;
namespace fs = std::filesystem;
using Catch::Contains;

namespace {

// A journal line's checksum recomputed after an edit, as the sweep writes it.
void reseal(Json& line) {
  line.erase("check");
  line["check"] = hashText(line.dump());
}

const std::string kSource = VEHICLES_SOURCE_DIR;
const std::vector<std::string> kOutputs = {"runs.csv", "runs.jsonl", "events.jsonl", "summary.txt",
                                           "summary.json"};

const Registry& registry() {
  static const Registry r = builtinRegistry();
  return r;
}

// A fresh folder under the system's temporary directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / ("vehicles_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& leaf) const { return (path / leaf).string(); }
};

// 2 worlds x (range inf, 0.1) x (group 10, 3) of 10 s on the mobbing world.
Json smallExperiment() {
  return Json::parse(R"({
    "scenario": ")" + kSource +
                     R"(/configs/mobbing/world.json",
    "duration_s": 10,
    "worlds": {"count": 2, "seed": 7},
    "factors": [
      {"name": "range", "pointer": "/robot/radio/range_m",
       "levels": [{"label": "inf", "value": -1}, 0.1]},
      {"name": "group_size", "pointer": "/generate/robots", "levels": [10, 3]}],
    "metrics": [{"type": "mobbing"}],
    "summary": {"categorical": ["outcome"], "numeric": ["participation"]}})");
}

Experiment load(const Json& doc, const std::string& file) {
  return experimentFromJson(doc, file, registry());
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SweepOutcome sweep(const Experiment& e, const std::string& out, int jobs, bool resume = false) {
  SweepOptions o;
  o.out_dir = out;
  o.jobs = jobs;
  o.resume = resume;
  std::ostringstream progress;
  return runSweep(e, registry(), o, progress);
}

void checkSameOutputs(const std::string& a, const std::string& b) {
  for (const std::string& f : kOutputs) {
    INFO(f);
    CHECK(read(a + "/" + f) == read(b + "/" + f));
  }
}

// The lines of an event log (events.jsonl) of one run.
std::string eventsOfRun(const std::string& events, std::size_t run) {
  std::string out;
  std::istringstream in(events);
  for (std::string l; std::getline(in, l);) {
    if (Json::parse(l)["run"] == run) out += l + "\n";
  }
  return out;
}

// The run id of a journal line.
std::size_t runOf(const std::string& line) { return Json::parse(line)["run"].get<std::size_t>(); }

ConfigError experimentError(const Json& doc) {
  try {
    load(doc, kSource + "/configs/mobbing/bad.json");
  } catch (const ConfigError& e) {
    return e;
  }
  FAIL("no ConfigError");
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("sweep: every record field, checked against the world run directly", "[sweep]") {
  TempDir dir("records");
  const Experiment e = load(smallExperiment(), dir / "small.json");
  REQUIRE(e.runCount() == 8);
  const SweepOutcome s = sweep(e, dir / "out", 2);
  CHECK(s.complete);
  CHECK(s.ran == 8);

  const CsvTable runs = readCsv(dir / "out/runs.csv");
  CHECK(runs.header == runColumns(e));
  CHECK(runs.header == std::vector<std::string>{"run",
                                                "world",
                                                "replicate",
                                                "world_seed",
                                                "seed",
                                                "range",
                                                "group_size",
                                                "outcome",
                                                "unanimous",
                                                "participation",
                                                "switched",
                                                "robots",
                                                "first_call_s",
                                                "decision_time_mean_s",
                                                "decision_time_last_s",
                                                "messages_sent",
                                                "messages_received",
                                                "distance_m",
                                                "mean_speed_m_s",
                                                "near_obstacle_s",
                                                "collisions",
                                                "min_light_distance_m",
                                                "light_reached",
                                                "time_to_light_s",
                                                "steps"});
  REQUIRE(runs.rows.size() == 8);
  std::istringstream jsonl(read(dir / "out/runs.jsonl"));
  std::istringstream events_text(read(dir / "out/events.jsonl"));
  std::vector<Json> all_events;
  for (std::string line; std::getline(events_text, line);) all_events.push_back(Json::parse(line));

  const char* ranges[] = {"inf", "inf", "0.1", "0.1"};
  const char* groups[] = {"10", "3", "10", "3"};
  for (std::size_t id = 0; id < 8; ++id) {
    INFO("run " << id);
    const auto& row = runs.rows[id];
    auto col = [&](const std::string& name) { return row[runs.column(name)]; };
    std::string line;
    REQUIRE(std::getline(jsonl, line));
    const Json record = Json::parse(line);

    CHECK(col("run") == std::to_string(id));
    CHECK(col("world") == std::to_string(id / 4));
    CHECK(col("replicate") == "0");
    CHECK(col("range") == ranges[id % 4]);
    CHECK(col("group_size") == groups[id % 4]);
    CHECK(col("steps") == "313");  // 10 s / 0.032 s, rounded
    // Seeds depend on the world only (one replicate): the four cells of a world share them.
    CHECK(col("seed") == runs.rows[id - id % 4][runs.column("seed")]);
    CHECK(col("world_seed") == runs.rows[id - id % 4][runs.column("world_seed")]);
    CHECK(col("seed") != runs.rows[(id + 4) % 8][runs.column("seed")]);
    CHECK(record["run"] == id);
    CHECK(record["range"] == ranges[id % 4]);

    // The same run, built and stepped here without the sweep machinery.
    const RunSpec spec = runSpec(e, id);
    CHECK(std::to_string(spec.seed) == col("seed"));
    const sim::Scenario scenario = sim::scenarioFromJson(runScenario(e, spec), e.scenario_file);
    CHECK(scenario.world.seed == spec.seed);
    sim::World world = sim::buildWorld(scenario, registry());
    REQUIRE(col("robots") == std::to_string(world.robotCount()));
    std::ostringstream log;
    sim::EventLogWriter writer(log);
    world.addObserver(&writer);
    // Path lengths and the closest approach to the light, from the poses after every step.
    std::vector<double> path(world.robotCount(), 0.0);
    const sim::Light light = scenario.world.lights.at(0);
    double closest = 1e9;
    auto approach = [&] {
      for (std::size_t r = 0; r < world.robotCount(); ++r) {
        const sim::Pose& p = world.robot(static_cast<int>(r)).pose;
        closest = std::min(closest, std::hypot(p.x_m - light.x_m, p.y_m - light.y_m));
      }
    };
    approach();
    for (int k = 0; k < 313; ++k) {
      std::vector<sim::Pose> before;
      for (std::size_t r = 0; r < world.robotCount(); ++r)
        before.push_back(world.robot(static_cast<int>(r)).pose);
      world.step();
      for (std::size_t r = 0; r < world.robotCount(); ++r) {
        const sim::Pose& p = world.robot(static_cast<int>(r)).pose;
        path[r] += std::hypot(p.x_m - before[r].x_m, p.y_m - before[r].y_m);
      }
      approach();
    }
    double mean_path = 0.0;
    for (double d : path) mean_path += d / static_cast<double>(path.size());
    CHECK_THAT(std::stod(col("distance_m")), Catch::Matchers::WithinRel(mean_path, 1e-12));
    CHECK(std::stod(col("min_light_distance_m")) == closest);
    CHECK(std::stod(col("mean_speed_m_s")) == Approx(mean_path / 10.016).epsilon(1e-12));
    std::vector<double> decided(world.robotCount(), -1.0);
    long long sent = 0, received = 0;
    std::double_t first_call = -1.0;
    std::vector<Json> direct;
    std::istringstream lines(log.str());
    for (std::string l; std::getline(lines, l);) {
      Json ev = Json::parse(l);
      if (ev["kind"] == "state" && ev["to"] == "mob")
        decided[ev["robot"].get<std::size_t>()] = ev["time_s"];
      if (ev["kind"] == "sent") {
        ++sent;
        if (ev["payload"] == "must mob" && first_call < 0) first_call = ev["time_s"];
      }
      if (ev["kind"] == "received") ++received;
      ev["run"] = id;
      direct.push_back(ev);
    }
    int switched = 0;
    for (double t : decided) switched += t >= 0;
    CHECK(col("switched") == std::to_string(switched));
    CHECK(col("messages_sent") == std::to_string(sent));
    CHECK(col("messages_received") == std::to_string(received));
    const int n = static_cast<int>(world.robotCount());
    CHECK(col("outcome") == (switched == n ? "unanimous" : switched == 0 ? "failed" : "partial"));
    CHECK(col("unanimous") == (switched == n ? "1" : "0"));
    CHECK(std::stod(col("participation")) == 100.0 * switched / n);
    if (first_call < 0) {
      CHECK(col("first_call_s").empty());
    } else {
      CHECK(std::stod(col("first_call_s")) == first_call);
    }
    const Json& times = record["details"]["mobbing"]["decision_time_s"];
    REQUIRE(times.size() == decided.size());
    for (std::size_t r = 0; r < decided.size(); ++r) {
      if (decided[r] < 0) {
        CHECK(times[r].is_null());
      } else {
        CHECK(times[r].get<double>() == decided[r]);
      }
    }
    // events.jsonl holds exactly these events, in order, for this run.
    std::vector<Json> logged;
    for (const Json& ev : all_events) {
      if (ev["run"] == id) logged.push_back(ev);
    }
    CHECK(logged == direct);
  }
  // The summary agrees with the records.
  const Json summary = Json::parse(read(dir / "out/summary.json"));
  int unanimous = 0;
  for (const auto& row : runs.rows) unanimous += row[runs.column("outcome")] == "unanimous";
  CHECK(summary["categorical"]["outcome"]["overall"]["n"] == 8);
  CHECK(summary["categorical"]["outcome"]["overall"]["percent"]["unanimous"].get<double>() ==
        100.0 * unanimous / 8);
}

TEST_CASE("sweep: a group of no robots has no participation (blank, not 0)", "[sweep]") {
  TempDir dir("empty_group");
  Json doc = smallExperiment();
  doc["worlds"]["count"] = 1;
  doc["duration_s"] = 1;
  doc["factors"][1]["levels"] = {3, 0};
  const Experiment e = load(doc, dir / "small.json");
  sweep(e, dir / "out", 1);
  const CsvTable runs = readCsv(dir / "out/runs.csv");
  const std::size_t robots = runs.column("robots"), participation = runs.column("participation");
  int empty = 0;
  for (const auto& row : runs.rows) {
    if (row[robots] != "0") continue;
    ++empty;
    CHECK(row[participation].empty());
  }
  CHECK(empty == 2);
}

TEST_CASE("sweep: --jobs 1 and --jobs 2 write byte-identical files", "[sweep]") {
  TempDir dir("jobs");
  const Experiment e = load(smallExperiment(), dir / "small.json");
  sweep(e, dir / "one", 1);
  sweep(e, dir / "two", 2);
  checkSameOutputs(dir / "one", dir / "two");
}

TEST_CASE("sweep: an interrupted sweep resumes to byte-identical files", "[sweep]") {
  TempDir dir("resume");
  const Experiment e = load(smallExperiment(), dir / "small.json");
  sweep(e, dir / "whole", 2);

  // The journal as a sweep killed while writing its fifth entry leaves it: header, 3 complete
  // entries (of runs finished out of order), half a line.
  const std::string journal = read(dir / "whole/journal.jsonl");
  std::vector<std::string> lines;
  std::istringstream in(journal);
  for (std::string l; std::getline(in, l);) lines.push_back(l + "\n");
  REQUIRE(lines.size() == 9);
  fs::create_directories(dir.path / "cut");
  // The event log in the same order, with the events of the fifth run written (they go first)
  // but not its journal line.
  const std::string events = read(dir / "whole/events.jsonl");
  {
    std::ofstream cut(dir / "cut/journal.jsonl", std::ios::binary);
    cut << lines[0] << lines[6] << lines[2] << lines[4] << lines[5].substr(0, lines[5].size() / 2);
    std::ofstream log(dir / "cut/events.jsonl", std::ios::binary);
    for (std::size_t k : {6, 2, 4, 5}) log << eventsOfRun(events, runOf(lines[k]));
  }
  SECTION("resume runs only the missing runs") {
    const SweepOutcome s = sweep(e, dir / "cut", 1, true);
    CHECK(s.recorded == 3);
    CHECK(s.ran == 5);
    checkSameOutputs(dir / "whole", dir / "cut");
    // The torn line is gone and every run is journaled once.
    CHECK(readCsv(dir / "cut/runs.csv").rows.size() == 8);
    // Resuming a finished sweep runs nothing and rewrites the same files, the manifest of the
    // session that ran the runs included (it said jobs 1 and 0 runs/s).
    const std::string manifest = read(dir / "cut/manifest.json");
    const SweepOutcome again = sweep(e, dir / "cut", 2, true);
    CHECK(again.ran == 0);
    checkSameOutputs(dir / "whole", dir / "cut");
    CHECK(read(dir / "cut/manifest.json") == manifest);
  }
  SECTION("without --resume the folder is refused, nothing is overwritten") {
    CHECK_THROWS_WITH(sweep(e, dir / "cut", 1),
                      Contains("already holds a sweep") && Contains("--resume"));
  }
  SECTION("a journal of another config is refused") {
    Json other = smallExperiment();
    other["duration_s"] = 11;
    const Experiment changed = load(other, dir / "small.json");
    CHECK(changed.config_hash != e.config_hash);
    CHECK_THROWS_WITH(sweep(changed, dir / "cut", 1, true), Contains("another configuration") &&
                                                                Contains(e.config_hash) &&
                                                                Contains(changed.config_hash));
  }
}

TEST_CASE("sweep: a run's events are kept once, in events.jsonl, and checked on resume",
          "[sweep]") {
  TempDir dir("events");
  const Experiment e = load(smallExperiment(), dir / "small.json");
  sweep(e, dir / "whole", 2);
  const std::string journal = read(dir / "whole/journal.jsonl");
  const std::string events = read(dir / "whole/events.jsonl");
  std::vector<std::string> lines;
  std::istringstream in(journal);
  for (std::string l; std::getline(in, l);) lines.push_back(l + "\n");
  REQUIRE(lines.size() == 9);
  // The journal holds each run's events' size and hash, not the events (format 2 repeated
  // them: 15.6 KB a mobbing run in the journal and 12.3 KB in events.jsonl).
  std::uint64_t bytes = 0;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const Json j = Json::parse(lines[k]);
    CHECK_FALSE(j.contains("events"));
    const std::string own = eventsOfRun(events, j["run"].get<std::size_t>());
    CHECK(j["events_bytes"] == own.size());
    CHECK(j["events_check"] == hashText(own));
    bytes += own.size();
  }
  CHECK(bytes == events.size());
  CHECK(journal.find("\"kind\"") == std::string::npos);
  // events.jsonl ends in run-id order.
  std::string by_id;
  for (std::size_t id = 0; id < e.runCount(); ++id) by_id += eventsOfRun(events, id);
  CHECK(by_id == events);

  SECTION("journal lines whose events did not reach the disk: those runs run again") {
    // As a machine crash can leave them: four runs journaled, the events of only the first
    // two on disk.
    fs::create_directories(dir.path / "crashed");
    {
      std::ofstream cut(dir / "crashed/journal.jsonl", std::ios::binary);
      cut << lines[0] << lines[6] << lines[2] << lines[4] << lines[5];
      std::ofstream log(dir / "crashed/events.jsonl", std::ios::binary);
      for (std::size_t k : {6, 2}) log << eventsOfRun(events, runOf(lines[k]));
      const std::string third = eventsOfRun(events, runOf(lines[4]));
      log << third.substr(0, third.size() / 3);
    }
    SweepOptions o;
    o.out_dir = dir / "crashed";
    o.resume = true;
    std::ostringstream progress;
    const SweepOutcome s = runSweep(e, registry(), o, progress);
    CHECK(s.recorded == 2);
    CHECK(s.ran == 6);
    CHECK_THAT(progress.str(), Contains("lacks the events of 2 journaled runs; they run again"));
    checkSameOutputs(dir / "whole", dir / "crashed");
  }
  SECTION("an event log edited after it was written is found") {
    fs::copy(dir / "whole", dir / "edited");
    std::string changed = events;
    changed[changed.find("must mob")] = 'M';
    std::ofstream(dir / "edited/events.jsonl", std::ios::binary) << changed;
    // A finished sweep's log no longer matches its journal: the runs run again.
    SweepOptions o;
    o.out_dir = dir / "edited";
    o.resume = true;
    std::ostringstream progress;
    const SweepOutcome s = runSweep(e, registry(), o, progress);
    CHECK(s.ran > 0);
    CHECK_THAT(progress.str(), Contains("they run again"));
    checkSameOutputs(dir / "whole", dir / "edited");
  }
}

TEST_CASE(
    "sweep: \"record\" keeps all events, state changes only, or none, with or without "
    "details",
    "[sweep]") {
  TempDir dir("record");
  Json doc = smallExperiment();
  const Experiment all = load(doc, dir / "small.json");
  sweep(all, dir / "all", 2);
  const CsvTable all_runs = readCsv(dir / "all/runs.csv");
  doc["record"] = {{"events", "states"}};
  const Experiment states = load(doc, dir / "small.json");
  doc["record"] = {{"events", "none"}, {"details", false}};
  const Experiment none = load(doc, dir / "small.json");
  // What a sweep keeps is part of its configuration: a folder cannot mix them.
  CHECK(states.config_hash != all.config_hash);
  CHECK(none.config_hash != states.config_hash);
  sweep(states, dir / "states", 2);
  sweep(none, dir / "none", 2);
  // The measures are the same.
  CHECK(readCsv(dir / "states/runs.csv").rows == all_runs.rows);
  CHECK(readCsv(dir / "none/runs.csv").rows == all_runs.rows);
  CHECK(read(dir / "none/summary.txt") == read(dir / "all/summary.txt"));
  // The state changes of every run, and nothing else.
  std::string state_lines;
  std::istringstream in(read(dir / "all/events.jsonl"));
  for (std::string l; std::getline(in, l);) {
    if (Json::parse(l)["kind"] == "state") state_lines += l + "\n";
  }
  REQUIRE_FALSE(state_lines.empty());
  CHECK(read(dir / "states/events.jsonl") == state_lines);
  // None: no event log, no per-robot details, and a journal line per run of a few hundred
  // bytes.
  CHECK_FALSE(fs::exists(dir / "none/events.jsonl"));
  std::istringstream rows(read(dir / "none/runs.jsonl"));
  for (std::string l; std::getline(rows, l);) CHECK(Json::parse(l)["details"] == Json::object());
  CHECK(fs::file_size(dir / "none/journal.jsonl") < 9 * 1000);
  // A resume of each reads back what it wrote.
  CHECK(sweep(none, dir / "none", 1, true).ran == 0);
  CHECK(sweep(states, dir / "states", 1, true).ran == 0);
  CHECK(read(dir / "states/events.jsonl") == state_lines);
  // A bad value names the key and the choices.
  doc["record"] = {{"events", "some"}};
  const ConfigError bad = experimentError(doc);
  CHECK(bad.pointer() == "/record/events");
  CHECK_THAT(bad.expected(), Contains("one of all, states, none"));
}

TEST_CASE(
    "sweep: a journal line edited or damaged after it was written is refused, before any "
    "output is rewritten",
    "[sweep]") {
  TempDir dir("sealed");
  const Experiment e = load(smallExperiment(), dir / "small.json");
  sweep(e, dir / "whole", 2);
  const std::string journal = read(dir / "whole/journal.jsonl");
  std::vector<std::string> lines;
  std::istringstream in(journal);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(lines.size() == 9);
  // Writes the journal with line k (1-based) replaced, and a stale runs.csv beside it.
  const auto folder = [&](const std::string& name, std::size_t k, const std::string& text) {
    const fs::path d = dir / name;
    fs::create_directories(d);
    std::ofstream out(d / "journal.jsonl", std::ios::binary);
    for (std::size_t i = 0; i < lines.size(); ++i) out << (i + 1 == k ? text : lines[i]) << "\n";
    std::ofstream(d / "runs.csv") << "stale\n";
    return d;
  };
  const auto edited = [&](std::size_t k, auto change) {
    Json j = Json::parse(lines[k - 1]);
    change(j);
    return j.dump();
  };
  // Participation 100 made 700 (the finding: it went into the summary as a mean of 158%).
  const std::size_t measure = runColumns(e).size() - 2;
  const std::string participation = edited(3, [&](Json& j) { j["values"][measure] = 700; });
  const std::string seed = edited(4, [](Json& j) { j["values"][4] = 12345; });
  std::string flipped = lines[5];
  // One bit of a digit (a digit still: '0' ^ 1 is '1', '8' ^ 1 is '9'), in the details.
  flipped[flipped.find_first_of("0123456789", flipped.find("\"details\":"))] ^= 0x01;
  const std::string header = edited(1, [](Json& j) { j["runs"] = 9; });
  const std::string negative = edited(2, [](Json& j) {
    j["run"] = -3;
    reseal(j);
  });
  const std::string unsealed = edited(2, [](Json& j) { j.erase("check"); });
  struct Case {
    std::string name;
    std::size_t line;
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"participation", 3, participation, ":3: the line's checksum does not match its content"},
      {"seed", 4, seed, ":4: the line's checksum does not match"},
      {"bit", 6, flipped, ":6: the line's checksum does not match"},
      {"header", 1, header, ":1: the line's checksum does not match"},
      {"negative", 2, negative, ":2: expected a run id (an integer from 0), found -3"},
      {"unsealed", 2, unsealed, ":2: a journal line without its checksum"}};
  for (const Case& c : cases) {
    INFO(c.name);
    const fs::path d = folder(c.name, c.line, c.text);
    CHECK_THROWS_WITH(sweep(e, d, 1, true), Contains(c.message));
    CHECK(read(d / "runs.csv") == "stale\n");  // nothing rewritten
    // The same journal as a shard, or as the merge's output folder, is refused too.
    CHECK_THROWS_WITH(mergeShards(e, {d}, dir / ("merged_" + c.name), ""), Contains(c.message));
    CHECK_FALSE(fs::exists(fs::path(dir / ("merged_" + c.name)) / "runs.csv"));
  }
}

TEST_CASE("sweep: shards merged give what one machine writes", "[sweep]") {
  TempDir dir("shards");
  const Experiment e = load(smallExperiment(), dir / "small.json");
  sweep(e, dir / "whole", 1);
  for (std::size_t i = 0; i < 3; ++i) {
    SweepOptions o;
    o.out_dir = dir / ("shard" + std::to_string(i));
    o.shard_index = i;
    o.shard_count = 3;
    std::ostringstream progress;
    const SweepOutcome s = runSweep(e, registry(), o, progress);
    CHECK_FALSE(s.complete);
    CHECK(s.total == (i < 2 ? 3u : 2u));
  }
  CHECK_THROWS_WITH(mergeShards(e, {dir / "shard0", dir / "shard2"}, dir / "merged", ""),
                    Contains("lack 3 of 8 runs"));
  mergeShards(e, {dir / "shard0", dir / "shard1", dir / "shard2"}, dir / "merged", "");
  checkSameOutputs(dir / "whole", dir / "merged");
  const std::vector<std::string> shards = {dir / "shard0", dir / "shard1", dir / "shard2"};
  SECTION("merging again, or over the same sweep run on one machine, loses nothing") {
    mergeShards(e, shards, dir / "merged", "");
    checkSameOutputs(dir / "whole", dir / "merged");
    mergeShards(e, shards, dir / "whole", "");
    checkSameOutputs(dir / "merged", dir / "whole");
  }
  SECTION("the output folder may not be a shard: the merged journal would replace its own") {
    const std::string journal = read(dir / "shard1/journal.jsonl");
    CHECK_THROWS_WITH(mergeShards(e, shards, dir / "shard1", ""), Contains("is one of the shards"));
    CHECK_THROWS_WITH(mergeShards(e, shards, dir / "shard1/.", ""),
                      Contains("is one of the shards"));
    CHECK(read(dir / "shard1/journal.jsonl") == journal);
  }
  SECTION("an output folder with runs that differ from the shards' is refused") {
    // whole's journal with one value of run 0 changed: the same experiment, other results.
    std::istringstream lines(read(dir / "whole/journal.jsonl"));
    std::string journal;
    for (std::string line; std::getline(lines, line);) {
      Json j = Json::parse(line);
      if (j.contains("run") && j["run"] == 0) {
        j["values"].back() = j["values"].back().get<int>() + 1;
        reseal(j);  // (a valid journal of other results)
      }
      journal.append(j.dump()).append("\n");
    }
    fs::create_directories(dir / "edited");
    std::ofstream(dir / "edited/journal.jsonl", std::ios::binary) << journal;
    CHECK_THROWS_WITH(mergeShards(e, shards, dir / "edited", ""),
                      Contains("run 0 differs from the same run in the shards"));
    CHECK(read(dir / "edited/journal.jsonl") == journal);
  }
  SECTION("a folder holding outputs but no journal is refused by merge and by sweep") {
    fs::create_directories(dir / "foreign");
    std::ofstream(dir / "foreign/runs.csv") << "precious\n";
    std::ofstream(dir / "foreign/range.svg") << "<svg/>\n";
    CHECK_THROWS_WITH(mergeShards(e, shards, dir / "foreign", ""),
                      Contains("holds runs.csv, range.svg but no sweep journal"));
    CHECK_THROWS_WITH(sweep(e, dir / "foreign", 1), Contains("holds runs.csv, range.svg"));
    CHECK_THROWS_WITH(sweep(e, dir / "foreign", 1, true), Contains("holds runs.csv, range.svg"));
    CHECK(read(dir / "foreign/runs.csv") == "precious\n");
    CHECK_FALSE(fs::exists(dir / "foreign/journal.jsonl"));
  }
  SECTION("every file a finished sweep writes counts as an output (the list keeps up)") {
    fs::remove(dir / "whole/journal.jsonl");
    std::vector<std::string> written;
    for (const auto& item : fs::directory_iterator(dir / "whole")) {
      written.push_back(item.path().filename().string());
    }
    REQUIRE(written.size() >= 7);
    try {
      sweep(e, dir / "whole", 1);
      FAIL("a finished sweep's folder without its journal was accepted");
    } catch (const std::runtime_error& error) {
      for (const std::string& name : written) CHECK_THAT(error.what(), Contains(name));
    }
  }
}

TEST_CASE("sweep: bad factors are errors before any run, naming the pointer", "[sweep]") {
  Json doc = smallExperiment();
  doc["factors"][0]["pointer"] = "/robot/radio/rnage_m";
  ConfigError e = experimentError(doc);
  CHECK(e.file() == kSource + "/configs/mobbing/bad.json");
  CHECK(e.pointer() == "/factors/0/pointer");
  CHECK_THAT(e.found(), Contains("nothing at \"/robot/radio/rnage_m\"") &&
                            Contains("did you mean \"range_m\"?"));

  doc = smallExperiment();
  doc["factors"][1]["levels"][1] = "three";
  e = experimentError(doc);
  CHECK(e.pointer() == "/factors/1/levels/1");
  CHECK_THAT(e.found(), Contains("/generate/robots"));

  doc = smallExperiment();
  doc["factors"][1]["pointer"] = "/seed";
  CHECK(experimentError(doc).pointer() == "/factors/1/pointer");

  doc = smallExperiment();
  doc["factors"][1]["name"] = "outcome";
  CHECK(experimentError(doc).pointer() == "/factors/1/name");

  doc = smallExperiment();
  doc["metrics"][0]["type"] = "mobing";
  e = experimentError(doc);
  CHECK(e.pointer() == "/metrics/0/type");
  CHECK_THAT(e.found(), Contains("did you mean \"mobbing\"?"));

  doc = smallExperiment();
  doc["summary"]["numeric"] = {"outcome"};
  CHECK(experimentError(doc).pointer() == "/summary/numeric/0");

  // Two factors writing one value (or one inside the other's) would overwrite each other's
  // levels: the runs table would name levels that were not run.
  doc = smallExperiment();
  doc["factors"][1]["pointer"] = "/robot/radio/range_m";
  e = experimentError(doc);
  CHECK(e.pointer() == "/factors/1/pointer");
  CHECK_THAT(e.found(), Contains("factor \"range\" writes too") && Contains("/factors/0/pointer"));
  doc = smallExperiment();
  doc["factors"][1] = Json::parse(R"({"name": "radio", "levels": [
      {"label": "a", "set": {"/generate/robots": 3}},
      {"label": "b", "set": {"/robot/radio": {"range_m": 0.2}}}]})");
  CHECK(experimentError(doc).pointer() == "/factors/1/levels/1/set");
  // Neighbouring pointers are not inside each other; one factor may write a pointer twice.
  doc = smallExperiment();
  doc["factors"][1] = Json::parse(R"({"name": "radio", "levels": [
      {"label": "a", "set": {"/robot/radio/channel": 2, "/generate/robots": 3}},
      {"label": "b", "set": {"/robot/radio/channel": 1, "/generate/robots": 10}}]})");
  CHECK_NOTHROW(load(doc, kSource + "/configs/mobbing/ok.json"));
}

TEST_CASE("sweep: with an infinite call range every robot that hears a call mobs", "[sweep]") {
  TempDir dir("mechanism");
  Json doc = smallExperiment();
  doc["worlds"]["count"] = 5;
  doc["factors"] = Json::parse(R"([{"name": "range", "pointer": "/robot/radio/range_m",
                                    "levels": [{"label": "inf", "value": -1}]}])");
  const Experiment e = load(doc, dir / "mechanism.json");
  sweep(e, dir / "out", 2);
  std::istringstream events(read(dir / "out/events.jsonl"));
  // Per run and robot: the first tick it heard "must mob" and the tick it switched.
  std::map<std::pair<int, int>, std::uint64_t> heard, switched;
  std::set<int> called;
  for (std::string line; std::getline(events, line);) {
    const Json ev = Json::parse(line);
    const auto key = std::make_pair(ev["run"].get<int>(), ev["robot"].get<int>());
    const auto tick = ev["tick"].get<std::uint64_t>();
    if (ev["kind"] == "received" && ev["payload"] == "must mob" && !heard.count(key))
      heard[key] = tick;
    if (ev["kind"] == "state" && ev["to"] == "mob") switched[key] = tick;
    if (ev["kind"] == "sent" && ev["payload"] == "must mob") called.insert(key.first);
  }
  REQUIRE_FALSE(heard.empty());
  for (const auto& [key, tick] : heard) {
    INFO("run " << key.first << " robot " << key.second);
    REQUIRE(switched.count(key));
    CHECK(switched[key] <= tick);  // switched on hearing it (or had switched before)
  }
  const CsvTable runs = readCsv(dir / "out/runs.csv");
  for (const auto& row : runs.rows) {
    const int run = std::stoi(row[runs.column("run")]);
    INFO("run " << run);
    // Anyone called, so everyone heard: the whole group mobs.
    CHECK(row[runs.column("outcome")] == (called.count(run) ? "unanimous" : "failed"));
  }
  CHECK(called.size() >= 3);
}

TEST_CASE("sweep: the declared analyses and their figures are written with the records",
          "[sweep]") {
  TempDir dir("analysis");
  Json doc = smallExperiment();
  doc["analysis"] = Json::parse(R"([{"dv": "participation", "within": ["range", "group_size"],
                                     "subject": "world",
                                     "contrasts": [{"factor": "range", "type": "vs_control"}]}])");
  const Experiment e = load(doc, dir / "small.json");
  REQUIRE(e.analyses.size() == 1);
  const SweepOutcome s = sweep(e, dir / "out", 2);
  // The same analysis run on the written runs.csv.
  const AnovaResult direct = rmAnova(readCsv(dir / "out/runs.csv"), e.analyses[0]);
  CHECK(Json::parse(read(dir / "out/analysis.json")) == Json::array({anovaToJson(direct)}));
  std::string text = "\n";
  text.append(formatAnova(direct));
  CHECK(read(dir / "out/analysis.txt") == text);
  CHECK(s.analysis_text == text);
  CHECK(fs::exists(dir.path / "out/outcome_by_range_group_size.svg"));
  CHECK(fs::exists(dir.path / "out/participation_by_range_and_group_size.svg"));
  CHECK(s.figures.size() == 2);

  doc["analysis"][0]["dv"] = "outcome";
  CHECK(experimentError(doc).pointer() == "/analysis/0/dv");
  doc["analysis"][0]["dv"] = "participation";
  doc["analysis"][0]["within"] = {"range", "size"};
  CHECK(experimentError(doc).pointer() == "/analysis/0/within/1");
}

namespace {

// Declares two measures and returns one: the kind of mistake that would shift every later column
// of runs.csv.
class ShortMetric : public experiment::Metric {
 public:
  void begin(const sim::World&) override {}
  void onStep(const sim::World&) override {}
  experiment::MeasureValues finish(const sim::World&) const override { return {{Json(1.0)}, {}}; }
};

}  // namespace

TEST_CASE("sweep: a metric returning fewer values than it declares fails its run, named",
          "[sweep]") {
  experiment::MetricRegistry metrics = experiment::metricTypes();
  metrics.add({.info = {.name = "short", .doc = "declares two measures, returns one"},
               .measures = {{"first", "a number", {}}, {"second", "another", {}}},
               .make = [](const Params&) { return std::make_unique<ShortMetric>(); }});
  Json doc = smallExperiment();
  doc["metrics"] = Json::parse(R"([{"type": "mobbing"}, {"type": "short"}])");
  doc["duration_s"] = 0.1;
  const Experiment e = experimentFromJson(doc, kSource + "/exp.json", registry(), metrics);
  CHECK_THROWS_WITH(executeRun(e, runSpec(e, 0), registry(), metrics),
                    Catch::Matchers::Contains("metric \"short\" (/metrics/1) returned 1 values "
                                              "for its 2 declared measures in run 0"));
}
