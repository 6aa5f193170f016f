// The replay: a page shows what a trace file holds (a replay recorded in memory equals one read
// back from the trace file), the trace header, trace errors, and base64.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "vehicles/builtins.h"
#include "vehicles/core/errors.h"
#include "vehicles/sim/observers.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/viewer/replay.h"
#include "vehicles/viewer/snapshot.h"

using namespace vehicles;

namespace {

const Registry& registry() {
  static const Registry r = builtinRegistry();
  return r;
}

sim::Scenario mobbing(double duration_s) {
  return sim::loadScenario(std::string(VEHICLES_SOURCE_DIR) + "/configs/mobbing/world.json", 3,
                           duration_s);
}

// Runs the scenario with a recorder and a trace writer on one world; returns the trace text and
// the recorded replay's panel.
std::pair<std::string, Json> recordBoth(const sim::Scenario& scenario, std::uint64_t every) {
  sim::World world = sim::buildWorld(scenario, registry());
  viewer::Replay replay(world, every);
  viewer::Recorder recorder(replay, every);
  std::ostringstream trace;
  sim::TraceWriter writer(trace, world, every);
  world.addObserver(&recorder);
  world.addObserver(&writer);
  const auto steps = static_cast<std::uint64_t>(std::llround(scenario.duration_s / 0.032));
  for (std::uint64_t k = 0; k < steps; ++k) world.step();
  return {trace.str(), replay.panel("", nullptr, nullptr)};
}

}  // namespace

TEST_CASE("replay: recorded in memory equals the replay of the trace file", "[viewer]") {
  for (std::uint64_t every : {1, 3}) {
    INFO("every " << every);
    const sim::Scenario scenario = mobbing(2.0);
    const auto [trace, recorded] = recordBoth(scenario, every);
    const sim::World world = sim::buildWorld(scenario, registry());
    std::istringstream in(trace);
    const viewer::Replay read = viewer::readTrace(in, "t.jsonl", world);
    CHECK(read.panel("", nullptr, nullptr) == recorded);
    CHECK(recorded["frames"] == 63 / every);  // (2 s / 0.032 s rounds to 63 steps)
    CHECK(recorded["count"] == 10);
    // Names in order of first appearance ("" first among the states).
    const auto sorted = [](Json names) {
      std::sort(names.begin(), names.end());
      return names;
    };
    CHECK(sorted(recorded["payloads"]) == Json::array({"must mob", "ok"}));
    CHECK(sorted(recorded["states"]) == Json::array({"", "avoid", "mob"}));
    CHECK(recorded["states"][0] == "");
  }
}

TEST_CASE("replay: frames hold the traced poses and states", "[viewer]") {
  const sim::Scenario scenario = mobbing(1.0);
  const auto [trace, panel] = recordBoth(scenario, 1);
  const sim::World world = sim::buildWorld(scenario, registry());
  std::istringstream in(trace);
  const viewer::Replay replay = viewer::readTrace(in, "t.jsonl", world);
  std::istringstream lines(trace);
  std::string line;
  std::getline(lines, line);
  const Json header = Json::parse(line);
  CHECK(header["format"] == "vehicles-trace");
  CHECK(header["version"] == 2);
  CHECK(header["robots"] == 10);
  for (std::size_t f = 0; std::getline(lines, line); ++f) {
    const Json t = Json::parse(line);
    REQUIRE(f < replay.frames());
    CHECK(replay.tick(f) == t["tick"]);
    for (std::size_t r = 0; r < replay.robots(); ++r) {
      const Json& robot = t["robots"][r];
      const sim::Pose p = replay.pose(f, r);
      CHECK(p.x_m == Approx(robot["x_m"].get<double>()).margin(1e-6));
      CHECK(p.y_m == Approx(robot["y_m"].get<double>()).margin(1e-6));
      CHECK(replay.state(f, r) == robot["state"]);
      // Every evaluated behaviour, the sensor groups of the model, raw and normalised.
      CHECK(robot["behaviors"].size() == 3);
      CHECK(robot["sensors"]["light"]["raw"].size() == 8);
      CHECK(robot["sensors"]["proximity"]["value"].size() == 8);
    }
  }
}

TEST_CASE("replay: a trace of another kind, version or world is refused", "[viewer]") {
  const sim::Scenario scenario = mobbing(0.5);
  const auto [trace, panel] = recordBoth(scenario, 1);
  const sim::World world = sim::buildWorld(scenario, registry());
  const auto error = [&](const std::string& text) {
    std::istringstream in(text);
    try {
      viewer::readTrace(in, "t.jsonl", world);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error(""), Catch::Contains("t.jsonl") && Catch::Contains("an empty file"));
  CHECK_THAT(error("{\"tick\": 1, \"robots\": []}\n"),
             Catch::Contains("line 1") && Catch::Contains("vehicles run --trace"));
  const std::string header = trace.substr(0, trace.find('\n') + 1);
  std::string v1 = header;
  v1.replace(v1.find("\"version\":2"), 11, "\"version\":1");
  CHECK_THAT(error(v1), Catch::Contains("version 2") && Catch::Contains("found version 1"));
  // Another world: the robot count differs.
  sim::Scenario three = scenario;
  three.robots.resize(3);
  const sim::World small = sim::buildWorld(three, registry());
  std::istringstream in(trace);
  CHECK_THROWS_WITH(viewer::readTrace(in, "t.jsonl", small),
                    Catch::Contains("3 robots") && Catch::Contains("--save-world"));
  // A broken line is named by its number.
  const std::string second = trace.substr(0, trace.find('\n', header.size()) + 1);
  CHECK_THAT(error(second + "{\"tick\": 99, \"robots\": 7}\n"),
             Catch::Contains("line 3") && Catch::Contains("10 robots"));
  CHECK_THAT(error(second + "{not json\n"), Catch::Contains("line 3"));
  CHECK_THAT(error(second + second.substr(header.size())),
             Catch::Contains("line 3") && Catch::Contains("increasing"));
}

TEST_CASE("replay: base64 as RFC 4648's test vectors", "[viewer]") {
  const std::vector<std::pair<std::string, std::string>> vectors = {{"", ""},
                                                                    {"f", "Zg=="},
                                                                    {"fo", "Zm8="},
                                                                    {"foo", "Zm9v"},
                                                                    {"foob", "Zm9vYg=="},
                                                                    {"fooba", "Zm9vYmE="},
                                                                    {"foobar", "Zm9vYmFy"}};
  for (const auto& [text, encoded] : vectors) {
    CHECK(viewer::base64(text.data(), text.size()) == encoded);
  }
  const unsigned char bytes[] = {0xff, 0xfe, 0x00, 0x3e, 0x3f};
  CHECK(viewer::base64(bytes, sizeof bytes) == "//4APj8=");
}

TEST_CASE("replay: the page inlines the document without ending its script early", "[viewer]") {
  const Json doc = viewer::replayDocument("a </script> title", {});
  const std::string page = viewer::replayPage(doc);
  CHECK(page.find("</script> title") == std::string::npos);
  CHECK(page.find("<\\/script> title") != std::string::npos);
  CHECK(page.find("@VEHICLES_DATA@") == std::string::npos);
  CHECK(page.find("/*@VEHICLES_JS@*/") == std::string::npos);
}

TEST_CASE("snapshot: one robot disc per robot at the frame's pose", "[viewer]") {
  const sim::Scenario scenario = mobbing(1.0);
  sim::World world = sim::buildWorld(scenario, registry());
  viewer::Replay replay(world, 1);
  viewer::Recorder recorder(replay, 1);
  world.addObserver(&recorder);
  for (int k = 0; k < 31; ++k) world.step();
  const std::string svg = viewer::snapshotSvg(replay, {.frame = 30, .trail_from = 0});
  std::size_t discs = 0;
  for (std::size_t at = svg.find("class=\"robot\""); at != std::string::npos;
       at = svg.find("class=\"robot\"", at + 1)) {
    ++discs;
  }
  CHECK(discs == 10);
  CHECK(svg.find("class=\"trail\"") != std::string::npos);
  CHECK_THROWS_AS(viewer::snapshotSvg(replay, {.frame = 31}), std::invalid_argument);
  CHECK_THROWS_AS(viewer::snapshotSvg(replay, {.frame = 3, .trail_from = 4}),
                  std::invalid_argument);
}

TEST_CASE("replay: the floor's patches and the robots' lamps are in the document and the snapshot",
          "[viewer]") {
  const sim::Scenario scenario = sim::loadScenario(
      std::string(VEHICLES_SOURCE_DIR) + "/configs/examples/ground_patches.json", 1, 0.1);
  sim::World world = sim::buildWorld(scenario, registry());
  viewer::Replay replay(world, 1);
  viewer::Recorder recorder(replay, 1);
  world.addObserver(&recorder);
  world.step();
  const Json doc = replay.panel("", Json::object(), nullptr);
  REQUIRE(doc.contains("floor"));
  REQUIRE(doc["floor"]["patches"].size() == 3);
  CHECK(doc["floor"]["patches"][2]["radius_m"] == 0.15);
  CHECK(doc["floor"]["patches"][2]["grey"] == 0.0);
  const std::string svg = viewer::snapshotSvg(replay, {.frame = 0, .trail_from = 0});
  std::size_t patches = 0;
  for (std::size_t at = svg.find("class=\"floor-patch\""); at != std::string::npos;
       at = svg.find("class=\"floor-patch\"", at + 1)) {
    ++patches;
  }
  CHECK(patches == 3);
  // A plain white floor adds nothing; lamps are listed per robot.
  const sim::Scenario lamps = sim::loadScenario(
      std::string(VEHICLES_SOURCE_DIR) + "/configs/examples/lamps_chase.json", 1, 0.1);
  sim::World lit = sim::buildWorld(lamps, registry());
  viewer::Replay lamp_replay(lit, 1);
  const Json lamp_doc = lamp_replay.panel("", Json::object(), nullptr);
  CHECK_FALSE(lamp_doc.contains("floor"));
  CHECK(lamp_doc["robots"][0]["lamp_intensity"] == 0.01);
}
