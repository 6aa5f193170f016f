// Comparisons: paired t and Wilcoxon signed-rank against hand-computed values (with ties and
// zeros as documented in paired.h), an arbiter compared with itself (zero differences, p = 1,
// bit for bit), and the arbitration trace and metric in a scripted world.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "vehicles/builtins.h"
#include "vehicles/experiment/compare.h"
#include "vehicles/experiment/paired.h"
#include "vehicles/experiment/stats.h"
#include "vehicles/experiment/sweep.h"
#include "vehicles/sim/observers.h"
#include "vehicles/sim/scenario.h"

using namespace vehicles;
using namespace vehicles::experiment;
namespace fs = std::filesystem;
using Catch::Matchers::WithinRel;

namespace {

const std::string kSource = VEHICLES_SOURCE_DIR;

const Registry& registry() {
  static const Registry r = builtinRegistry();
  return r;
}

}  // namespace

TEST_CASE("paired t against hand-computed values", "[compare]") {
  // d = 2, 3, 0, 4, 1, 3: mean 13/6, SD sqrt(13/6), t = sqrt(13), df 5.
  const PairedT r = pairedT({12, 15, 9, 18, 12, 16}, {10, 12, 9, 14, 11, 13});
  CHECK(r.n == 6);
  CHECK_THAT(r.mean_difference, WithinRel(13.0 / 6.0, 1e-14));
  CHECK_THAT(r.sd_difference, WithinRel(std::sqrt(13.0 / 6.0), 1e-14));
  CHECK_THAT(r.t, WithinRel(std::sqrt(13.0), 1e-14));
  CHECK(r.df == 5);
  // P(|T_5| > sqrt 13) by numerical integration of the t density (Simpson, 2e5 intervals).
  CHECK_THAT(r.p, WithinRel(0.0154526212859, 1e-9));

  const PairedT s = pairedT({1.5, -0.5, 2, 3, 4, -2.5}, std::vector<double>(6, 0.0));
  CHECK_THAT(s.t, WithinRel(1.28529466616, 1e-10));
  CHECK_THAT(s.p, WithinRel(0.255001650339, 1e-9));
}

TEST_CASE("paired t: identical samples give p = 1, constant shifts p = 0, n < 2 nothing",
          "[compare]") {
  const PairedT same = pairedT({1, 2, 3}, {1, 2, 3});
  CHECK(same.mean_difference == 0.0);
  CHECK(same.sd_difference == 0.0);
  CHECK(std::isnan(same.t));
  CHECK(same.p == 1.0);
  const PairedT shift = pairedT({2, 3, 4}, {1, 2, 3});
  CHECK(shift.t == std::numeric_limits<double>::infinity());
  CHECK(shift.p == 0.0);
  const PairedT one = pairedT({2}, {1});
  CHECK(std::isnan(one.p));
  CHECK_THROWS_AS(pairedT({1, 2}, {1}), std::invalid_argument);
}

TEST_CASE("Wilcoxon signed-rank: exact without ties or zeros", "[compare]") {
  // |d| ranks 2 1 3 5 6 4, positive ranks 2 + 3 + 5 + 6 = 16; 10 of the 64 subsets of {1..6}
  // sum to 5 or less, so P(V >= 16) = 10/64 and p = 2 * 10/64.
  const SignedRank r = signedRank({1.5, -0.5, 2, 3, 4, -2.5}, std::vector<double>(6, 0.0));
  CHECK(r.exact);
  CHECK(r.n == 6);
  CHECK(r.v == 16);
  CHECK(r.p == 20.0 / 64.0);
  // All five differences positive: p = 2 / 2^5.
  const SignedRank all = signedRank({1, 2, 3, 4, 5}, {0, 0, 0, 0, 0});
  CHECK(all.v == 15);
  CHECK(all.p == 2.0 / 32.0);
}

TEST_CASE("Wilcoxon signed-rank: zeros dropped, ties averaged, normal approximation", "[compare]") {
  // d = 2, 3, 0, 4, 1, 3: the zero is dropped; |d| 2 3 4 1 3 rank 2, 3.5, 5, 1, 3.5; V = 15.
  // Var = 5*6*11/24 - (2^3 - 2)/48 = 13.625; z = (15 - 7.5 - 0.5) / sqrt(13.625).
  const SignedRank r = signedRank({12, 15, 9, 18, 12, 16}, {10, 12, 9, 14, 11, 13});
  CHECK_FALSE(r.exact);
  CHECK(r.n == 5);
  CHECK(r.zeros == 1);
  CHECK(r.v == 15);
  CHECK_THAT(r.z, WithinRel(7.0 / std::sqrt(13.625), 1e-14));
  CHECK_THAT(r.p, WithinRel(std::erfc(7.0 / std::sqrt(13.625) / std::sqrt(2.0)), 1e-12));
  // Only zeros: V = 0, p = 1; no pairs: undefined.
  const SignedRank none = signedRank({1, 2}, {1, 2});
  CHECK(none.n == 0);
  CHECK(none.p == 1.0);
  CHECK(std::isnan(signedRank({}, {}).p));
  CHECK(bonferroni(0.3, 3) == Approx(0.9));
  CHECK(bonferroni(0.5, 3) == 1.0);
}

TEST_CASE("summarise: mean, SD and the t interval", "[compare]") {
  const CellSummary d = summarise({1, 2, 3, 4, 5});
  CHECK(d.mean == 3);
  CHECK_THAT(d.sd, WithinRel(std::sqrt(2.5), 1e-15));
  // t(0.975, 4) = 2.7764451051977987.
  const double half = 2.7764451051977987 * std::sqrt(2.5) / std::sqrt(5.0);
  CHECK_THAT(d.ci_low, WithinRel(3 - half, 1e-12));
  CHECK_THAT(d.ci_high, WithinRel(3 + half, 1e-12));
  CHECK(std::isnan(summarise({1}).sd));
  CHECK(std::isnan(summarise({}).mean));
}

TEST_CASE("compare: an arbiter compared with itself gives zero differences and p = 1",
          "[compare]") {
  const fs::path dir =
      fs::temp_directory_path() / ("vehicles_test_self_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Json doc = Json::parse(R"({
    "scenario": ")" + kSource + R"(/configs/compare/cluttered.json",
    "duration_s": 5, "worlds": {"count": 3, "seed": 1},
    "factors": [{"name": "arbiter", "pointer": "/vehicle/controller/arbiter", "levels": [
      {"label": "a", "value": {"type": "weighted", "inputs": ["avoid", "love", "cruise"]}},
      {"label": "b", "value": {"type": "weighted", "inputs": ["avoid", "love", "cruise"]}}]}],
    "metrics": [{"type": "motion"}],
    "compare": {"factor": "arbiter", "baseline": "a"}})");
  const Experiment e = experimentFromJson(doc, (dir / "self.json").string(), registry());
  // The arbitration metric was added, with the vehicle's behaviours.
  REQUIRE(e.measure("won_love"));
  REQUIRE(e.compare);
  SweepOptions o;
  o.out_dir = dir.string();
  o.jobs = 2;
  std::ostringstream progress;
  runSweep(e, registry(), o, progress);
  // The runs' values as the sweep wrote them (runs.jsonl, in runColumns() order).
  std::vector<std::vector<Json>> rows;
  std::ifstream jsonl(dir / "runs.jsonl");
  for (std::string line; std::getline(jsonl, line);) {
    const Json run = Json::parse(line);
    std::vector<Json> values;
    for (const std::string& c : runColumns(e)) values.push_back(run.at(c));
    rows.push_back(std::move(values));
  }
  REQUIRE(rows.size() == e.runCount());
  const CompareReport report = compareRuns(e, *e.compare, rows);
  REQUIRE(report.json["differences"].size() == e.compare->measures.size());
  int defined = 0;
  for (const Json& d : report.json["differences"]) {
    INFO(d.dump());
    if (d["n"] == 0) {
      // Undefined in every run (e.g. time_to_light_s when no robot got there): nothing to test.
      CHECK(d["p_t"].is_null());
      CHECK(d["p_wilcoxon"].is_null());
      continue;
    }
    ++defined;
    CHECK(d["n"] == 3);
    CHECK(d["mean_difference"] == 0.0);
    CHECK(d["sd_difference"] == 0.0);
    CHECK(d["p_t"] == 1.0);
    CHECK(d["p_wilcoxon"] == 1.0);
    CHECK(d["p_t_bonferroni"] == 1.0);
  }
  CHECK(defined >= 8);
  for (const Json& m : report.json["measures"]) {
    CHECK(m["levels"]["a"] == m["levels"]["b"]);
  }
  // The written files are the report's.
  CHECK(Json::parse(std::ifstream(dir / "compare.json")) == report.json);
  CHECK(report.svg.find("<svg") == 0);
  fs::remove_all(dir);
}

namespace {

// One e-puck 0.2 m from the east wall, facing it, driving at it slowly.
sim::World wallWorld(const std::string& arbiter) {
  const Json doc = Json::parse(R"({
    "arena": {"width_m": 1.0, "height_m": 1.0}, "seed": 3,
    "robot": ")" + kSource + R"(/configs/robots/epuck.json",
    "vehicle": {"controller": {
      "behaviors": {"avoid": {"type": "avoid_obstacles", "activation_threshold": 0.05},
                    "cruise": {"type": "cruise", "speed": 0.3, "activation": 0.4}},
      "arbiter": )" + arbiter + R"(}},
    "robots": [{"x_m": 0.75, "y_m": 0.5, "yaw_rad": 0.1}]})");
  return sim::buildWorld(sim::scenarioFromJson(doc, kSource + "/tests/inline.json"), registry());
}

// A traced robot's share per active behaviour, and its suppressed behaviours (active, share 0).
std::map<std::string, double> shares(const Json& robot) {
  std::map<std::string, double> out;
  for (const Json& b : robot["behaviors"]) {
    if (b["activation"].get<double>() > 0) out[b["name"]] = b["share"].get<double>();
  }
  return out;
}
std::vector<std::string> suppressed(const Json& robot) {
  std::vector<std::string> out;
  for (const auto& [name, share] : shares(robot)) {
    if (share == 0) out.push_back(name);
  }
  return out;
}

}  // namespace

TEST_CASE("arbitration trace: subsumption names the winning layer each tick", "[compare]") {
  sim::World world = wallWorld(R"({"type": "subsumption", "layers": ["avoid", "cruise"]})");
  std::ostringstream trace;
  sim::TraceWriter writer(trace, world, 1);
  world.addObserver(&writer);
  std::vector<std::string> expected;
  int avoiding = 0;
  for (int k = 0; k < 300; ++k) {
    world.step();
    // The avoid layer is active when a sensor within its field of view (|yaw| <= 1.6 rad)
    // reads above its threshold; then it wins and cruise is suppressed.
    const SensorGroup& ps = world.robot(0).percept.group("proximity");
    bool active = false;
    for (std::size_t j = 0; j < ps.size(); ++j) {
      active = active || (std::abs(ps.yaw_rad[j]) <= 1.6 && ps.value[j] > 0.05);
    }
    expected.push_back(active ? "avoid" : "cruise");
    avoiding += active;
  }
  CHECK(avoiding > 10);
  CHECK(avoiding < 290);
  std::istringstream lines(trace.str());
  std::string header;
  std::getline(lines, header);
  CHECK(Json::parse(header)["version"] == sim::kTraceVersion);
  std::size_t k = 0;
  for (std::string line; std::getline(lines, line); ++k) {
    INFO("tick " << k);
    const Json r = Json::parse(line)["robots"][0];
    REQUIRE(k < expected.size());
    CHECK(r["winner"] == expected[k]);
    CHECK(shares(r)[expected[k]] == 1.0);
    if (expected[k] == "avoid") {
      CHECK(suppressed(r) == std::vector<std::string>{"cruise"});
    } else {
      CHECK(suppressed(r).empty());
    }
  }
  CHECK(k == 300);
}

TEST_CASE("arbitration trace: weighted fusion reports every contributing weight, summing to 1",
          "[compare]") {
  sim::World world = wallWorld(R"({"type": "weighted", "inputs": ["avoid", "cruise"]})");
  std::ostringstream trace;
  sim::TraceWriter writer(trace, world, 1);
  world.addObserver(&writer);
  // The arbitration metric counts the same ticks.
  const MetricType* type = metricTypes().find("arbitration");
  const Json node = {{"type", "arbitration"}, {"behaviors", {"avoid", "cruise"}}};
  auto metric = type->make(metricTypes().validate(node, JsonPointer()));
  metric->begin(world);
  world.addObserver(metric.get());
  for (int k = 0; k < 300; ++k) world.step();
  std::istringstream lines(trace.str());
  std::string header;
  std::getline(lines, header);
  int both = 0, won_avoid = 0, switches = 0;
  std::string last;
  for (std::string line; std::getline(lines, line);) {
    const Json r = Json::parse(line)["robots"][0];
    double sum = 0.0;
    for (const auto& [name, share] : shares(r)) sum += share;
    CHECK_THAT(sum, WithinRel(1.0, 1e-12));
    both += shares(r).size() == 2;
    won_avoid += r["winner"] == "avoid";
    if (!last.empty() && r["winner"] != last) ++switches;
    last = r["winner"];
    CHECK(suppressed(r).empty());  // fusion suppresses nobody
  }
  CHECK(both > 10);  // avoid and cruise blended near the wall
  const MeasureValues v = metric->finish(world);
  // won_avoid, active_avoid, won_cruise, active_cruise, switches_per_min, idle_share
  REQUIRE(v.scalars.size() == 6);
  CHECK(v.scalars[0].get<double>() == won_avoid / 300.0);
  CHECK(v.scalars[3].get<double>() == 1.0);  // cruise always contributes
  CHECK_THAT(v.scalars[4].get<double>(), WithinRel(switches / (300 * 0.032 / 60.0), 1e-12));
  CHECK(v.scalars[5].get<double>() == 0.0);
}
