#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/script.h"

using namespace vehicles;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / ("vehicles_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

ConfigError loadError(const std::string& path) {
  try {
    loadJsonFile(path);
  } catch (const ConfigError& e) {
    return e;
  }
  FAIL("no error loading " << path);
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("every vehicle shipped in configs/ builds", "[files]") {
  const Registry registry = builtinRegistry();
  int count = 0;
  for (const auto& entry :
       fs::directory_iterator(fs::path(VEHICLES_SOURCE_DIR) / "configs/vehicles")) {
    if (entry.path().extension() != ".json") continue;
    INFO(entry.path());
    CHECK_NOTHROW(controllerFromDocument(loadJsonFile(entry.path().string()), registry,
                                         entry.path().string()));
    ++count;
  }
  CHECK(count >= 3);
}

TEST_CASE("file errors name the file, and syntax errors the line and column", "[files]") {
  const ConfigError missing = loadError("/nonexistent/vehicle.json");
  CHECK(missing.file() == "/nonexistent/vehicle.json");
  CHECK_THAT(missing.what(), Contains("No such file"));

  const std::string path = writeTemp("syntax.json", "{\n  \"behaviors\": {\n    \"a\": [1,, 2]\n}");
  const ConfigError syntax = loadError(path);
  CHECK(syntax.file() == path);
  CHECK_THAT(syntax.what(), Contains("line 3, column"));
}

TEST_CASE("numbers too large for a double are an error, not infinity", "[files]") {
  const std::string path = writeTemp("overflow.json", R"({"gain": 1e999})");
  const ConfigError e = loadError(path);
  CHECK(e.file() == path);
  CHECK_THAT(e.what(), Contains("1e999"));
}

TEST_CASE("duplicate keys are an error, with their pointer", "[files]") {
  const std::string path =
      writeTemp("duplicate.json",
                R"({"behaviors": {"f": {"type": "fear", "gain": 1, "gain": 2}}, "arbiter": "f"})");
  const ConfigError e = loadError(path);
  CHECK(e.pointer() == "/behaviors/f/gain");
  CHECK_THAT(e.what(), Contains("the key \"gain\" a second time"));

  const std::string in_array =
      writeTemp("duplicate_array.json", R"({"list": [{"a": 1}, {"b": 1, "b": 2}]})");
  CHECK(loadError(in_array).pointer() == "/list/1/b");
  // The same key in sibling objects is fine.
  const std::string siblings = writeTemp("siblings.json", R"({"x": {"a": 1}, "y": {"a": 2}})");
  CHECK_NOTHROW(loadJsonFile(siblings));
}

TEST_CASE("nesting deeper than 256 levels is an error, not a stack overflow", "[files]") {
  // A controller of inline subsumption nodes, each two levels (object and layers array).
  auto nested = [](int nodes) {
    std::string text = R"({"behaviors": {"c": {"type": "cruise"}}, "arbiter": )";
    for (int i = 0; i < nodes; ++i) text += R"({"type": "subsumption", "layers": [)";
    text += R"("c")";
    for (int i = 0; i < nodes; ++i) text += "]}";
    return text + "}";
  };
  const Registry registry = builtinRegistry();
  // 1 + 2 * 127 = 255 levels: read, built and run.
  const std::string deepest = writeTemp("nested_127.json", nested(127));
  Controller c = controllerFromDocument(loadJsonFile(deepest), registry, deepest);
  CHECK(c.nodeNames().size() == 128);
  CHECK(c.step(Percept{}).command.left == 0.5);
  // 257 levels: the 257th (the last node's layers) is refused where it starts.
  const ConfigError e = loadError(writeTemp("nested_128.json", nested(128)));
  CHECK_THAT(e.expected(), Contains("nested at most 256 levels deep"));
  std::string at = "/arbiter";
  for (int i = 0; i < 127; ++i) at += "/layers/0";
  CHECK(e.pointer() == at + "/layers");
  // Some thousands of levels (which crashed, copying the document): the same error.
  CHECK_THAT(loadError(writeTemp("nested_5000.json", nested(5000))).expected(),
             Contains("at most 256"));
  CHECK_THAT(
      loadError(writeTemp("arrays.json", std::string(100000, '[') + std::string(100000, ']')))
          .pointer(),
      Contains("/0/0/0"));
}

TEST_CASE("percept scripts hold values, repeat ticks and deliver each inbox once", "[files]") {
  const Json script = Json::parse(R"({
    "dt_s": 0.5, "robot_id": 3, "seed": 9,
    "groups": {"light": {"yaw_rad": [0.5, -0.5], "y_m": [0.01, -0.01]}},
    "ticks": [{"light": [0.2, 0.4], "inbox": ["must mob"], "repeat": 2},
              {"inbox": [{"payload": "ok", "sender": 4, "distance_m": 0.3}]},
              {"light": [1, 0], "raw": {"light": [0, 4095]}}]})");
  const auto percepts = perceptsFromScript(script, "s.json");
  REQUIRE(percepts.size() == 4);
  CHECK(percepts[1].time_s == 0.5);
  CHECK(percepts[3].tick == 3);
  CHECK(percepts[0].robot_id == 3);
  CHECK(percepts[0].seed == 9);
  CHECK(percepts[1].inbox.size() == 1);
  CHECK(percepts[2].group("light").value == PerSensor{0.2, 0.4});  // held
  REQUIRE(percepts[2].inbox.size() == 1);
  CHECK(percepts[2].inbox[0] == Message{1, "ok", 4, 0.3});
  CHECK(percepts[3].inbox.empty());
  CHECK(percepts[3].group("light").raw == PerSensor{0, 4095});
  CHECK(percepts[0].group("light").raw == PerSensor{0.2, 0.4});
}

TEST_CASE("percept script errors point at the tick", "[files]") {
  const char* base = R"({"groups": {"light": {"yaw_rad": [0.5, -0.5]}}, "ticks": [%s]})";
  auto pointerOf = [&](const std::string& tick) {
    std::string text = base;
    text.replace(text.find("%s"), 2, tick);
    try {
      perceptsFromScript(Json::parse(text), "s.json");
    } catch (const ConfigError& e) {
      CHECK(e.file() == "s.json");
      return e.pointer();
    }
    return std::string("no error");
  };
  CHECK(pointerOf(R"({"light": [0.1]})") == "/ticks/0/light");             // wrong size
  CHECK(pointerOf(R"({}, {"light": [0.1, 1.5]})") == "/ticks/1/light/1");  // above 1
  CHECK(pointerOf(R"({"ligth": [0.1, 0.2]})") == "/ticks/0/ligth");        // unknown group
  CHECK(pointerOf(R"({"repeat": 0})") == "/ticks/0/repeat");
  CHECK(pointerOf(R"({"inbox": [{"payload": "x", "sendr": 1}]})") == "/ticks/0/inbox/0/sendr");
  CHECK(pointerOf(R"({"repeat": 2.5})") == "/ticks/0/repeat");  // not an integer (was taken as 2)
  CHECK(pointerOf(R"({"raw": {"ligth": [1, 2]}})") == "/ticks/0/raw/ligth");
  CHECK(pointerOf(R"({"raw": {"light": [1]}})") == "/ticks/0/raw/light");
  CHECK(pointerOf(R"({"inbox": [{"payload": "x", "sender": 1.5}]})") == "/ticks/0/inbox/0/sender");
}

TEST_CASE("percept script errors are reported all at once, with defaults filled", "[files]") {
  const Json script = Json::parse(R"({
    "dt_s": 0, "robot_id": -1,
    "groups": {"light": {"yaw_rad": [0.5, -0.5], "x_m": [0.1]}, "ir": {"y_m": [0]}},
    "ticks": [{"light": [0.1, 2], "repeat": 2.5}, {"ligth": [0, 0]}]})");
  try {
    perceptsFromScript(script, "s.json");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "s.json");
    std::vector<std::string> pointers = {e.pointer()};
    for (const ConfigError& m : e.more()) pointers.push_back(m.pointer());
    std::sort(pointers.begin(), pointers.end());
    CHECK(pointers == std::vector<std::string>{"/dt_s", "/groups/ir/yaw_rad", "/robot_id",
                                               "/ticks/0/light/1", "/ticks/0/repeat",
                                               "/ticks/1/ligth"});
    CHECK_THAT(e.what(), Contains("at /ticks/0/repeat: expected an integer in [1, 1000000], "
                                  "found the number 2.5"));
  }
  // Defaults: dt_s 0.032, robot id and seed 0, one tick a repeat, no groups.
  const auto percepts = perceptsFromScript(Json::parse(R"({"ticks": [{}, {"repeat": 3.0}]})"), "");
  REQUIRE(percepts.size() == 4);
  CHECK(percepts[3].time_s == Approx(0.096));
  CHECK(percepts[0].robot_id == 0);
  CHECK(percepts[0].groups.size() == 0);
}
