#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "../rig.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/controller_hints.h"
#include "vehicles/core/errors.h"
#include "vehicles/testing.h"

using namespace vehicles;
using Catch::Contains;

namespace {

using Fixture = testsupport::Rig;

// Proposes whatever the test sets, to check the controller's clamping.
class Wild : public Behavior {
 public:
  explicit Wild(Proposal p) : p_(p) {}
  Proposal step(const Percept&) override { return p_; }

 private:
  Proposal p_;
};

}  // namespace

TEST_CASE("a behaviour can be the root", "[controller]") {
  Fixture f;
  auto c = f.build(R"({"behaviors": {"m": {"type": "mock", "left": 0.2, "right": 0.4}},
                       "arbiter": "m"})");
  const Decision d = c.step(testing::PerceptBuilder().build());
  CHECK(d.command == WheelCommand{0.2, 0.4});
  CHECK(d.activation == 1.0);
  CHECK(c.nodeName(d.winner) == "m");
  REQUIRE(d.contributions.size() == 1);
  CHECK(d.contributions[0] == Contribution{c.node("m"), 1.0, 1.0});
}

TEST_CASE("an inactive root stops the robot", "[controller]") {
  Fixture f;
  auto c = f.build(R"({"behaviors": {"m": {"type": "mock", "left": 0.7, "right": 0.7,
                                           "activation": 0}}, "arbiter": "m"})");
  const Decision d = c.step(testing::PerceptBuilder().build());
  CHECK(d.command == WheelCommand{0, 0});
  CHECK(d.activation == 0.0);
  CHECK(d.winner == kNoNode);
}

TEST_CASE("the root entry's threshold applies", "[controller]") {
  Fixture f;
  auto c = f.build(R"({"behaviors": {"m": {"type": "mock", "left": 0.7, "right": 0.7,
                                           "activation": 0.4}},
                       "arbiter": {"use": "m", "threshold": 0.5}})");
  const Decision d = c.step(testing::PerceptBuilder().build());
  CHECK(d.command == WheelCommand{0, 0});
  REQUIRE(d.contributions.size() == 1);
  CHECK(d.contributions[0].activation == 0.4);
  CHECK(d.contributions[0].weight == 0.0);
}

TEST_CASE("unused behaviours are never stepped; used ones once per tick", "[controller]") {
  Fixture f;
  auto c = f.build(R"({"behaviors": {"used": {"type": "mock"}, "spare": {"type": "mock"}},
                       "arbiter": {"type": "weighted", "inputs": ["used", "used"]}})");
  for (int i = 0; i < 3; ++i) c.step(testing::PerceptBuilder().tick(i).build());
  CHECK((*f.log)["used"] == 3);
  CHECK(f.log->count("spare") == 0);
}

TEST_CASE("inline nodes are named by their JSON pointer", "[controller]") {
  Fixture f;
  auto c = f.build(R"({"behaviors": {"a": {"type": "mock"}},
                       "arbiter": {"type": "subsumption", "layers": [{"type": "mock"}, "a"]}})");
  const auto names = c.nodeNames();
  // Named nodes first, then inline ones as they are built: parents before their inputs.
  CHECK(names == std::vector<std::string>{"a", "/arbiter", "/arbiter/layers/0"});
  CHECK(c.nodeName(c.step(testing::PerceptBuilder().build()).winner) == "/arbiter/layers/0");
}

TEST_CASE("commands are clamped and activations sanitised", "[controller]") {
  Registry registry;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto wild = [](Proposal p) {
    return TypeInfo{.name = "wild",
                    .kind = NodeKind::Behavior,
                    .doc = "test",
                    .make_behavior = [p](const Params&) -> std::unique_ptr<Behavior> {
                      return std::make_unique<Wild>(p);
                    }};
  };
  registry.add(wild({{5.0, -7.0}, 3.0}));
  auto c = Controller::fromJson(Json::parse(R"({"behaviors": {"w": {"type": "wild"}},
                                               "arbiter": "w"})"),
                                registry);
  Decision d = c.step(testing::PerceptBuilder().build());
  CHECK(d.command == WheelCommand{1.0, -1.0});
  CHECK(d.activation == 1.0);

  Registry registry2;
  registry2.add(wild({{nan, 0.5}, nan}));
  auto c2 = Controller::fromJson(Json::parse(R"({"behaviors": {"w": {"type": "wild"}},
                                                "arbiter": "w"})"),
                                 registry2);
  d = c2.step(testing::PerceptBuilder().build());
  CHECK(d.activation == 0.0);  // NaN activation means nothing to say
  CHECK(d.command == WheelCommand{0, 0});
}

TEST_CASE("sensor groups are collected from behaviours and conditions", "[controller]") {
  const Registry registry = builtinRegistry();
  auto c = Controller::fromJson(Json::parse(R"({
    "behaviors": {"f": {"type": "fear", "sensor": "light"}, "c": {"type": "cruise"}},
    "arbiter": {"type": "state_machine", "initial": "a",
                "states": {"a": {"arbiter": "f",
                                 "while": [{"when": {"sensor": "ground", "max_above": 0.5},
                                            "set": "x"}]}}}})"),
                                registry);
  CHECK(c.sensorGroups() == std::vector<std::string>{"ground", "light"});
  CHECK(c.state() == "a");
}

TEST_CASE("a missing sensor group is a clear runtime error", "[controller]") {
  const Registry registry = builtinRegistry();
  auto c = Controller::fromJson(
      Json::parse(R"({"behaviors": {"f": {"type": "fear"}}, "arbiter": "f"})"), registry);
  const Percept p = testing::PerceptBuilder().ring("proximity", {0.3, -0.3}).build();
  CHECK_THROWS_AS(c.step(p), PerceptError);
  CHECK_THROWS_WITH(c.step(p), Contains("no sensor group \"light\" (it has: proximity)"));
  // The controller stays usable after the error.
  const Percept lit =
      testing::PerceptBuilder().ring("light", {0.3, -0.3}).values("light", {0.5, 0}).build();
  CHECK(c.nodeName(c.step(lit).winner) == "f");
}

TEST_CASE("vehicle documents and bare controllers both load", "[controller]") {
  const Registry registry = builtinRegistry();
  const Json bare = Json::parse(R"({"behaviors": {"c": {"type": "cruise"}}, "arbiter": "c"})");
  const Json vehicle = {{"name", "v"}, {"robot", "robots/epuck.json"}, {"controller", bare}};
  CHECK(controllerFromDocument(bare, registry, "a.json").step({}).command ==
        WheelCommand{0.5, 0.5});
  CHECK(controllerFromDocument(vehicle, registry, "b.json").step({}).command ==
        WheelCommand{0.5, 0.5});
  // Errors inside a vehicle point below /controller and name the file.
  Json bad = vehicle;
  bad["controller"]["behaviors"]["c"]["speed"] = 3;
  try {
    controllerFromDocument(bad, registry, "b.json");
    FAIL("accepted a speed of 3");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "b.json");
    CHECK(e.pointer() == "/controller/behaviors/c/speed");
  }
  CHECK_THROWS_WITH(controllerFromDocument(Json::object(), registry, "c.json"),
                    Contains("expected a vehicle"));
}

TEST_CASE("reset returns to the initial state and clears memory", "[controller]") {
  const Registry registry = builtinRegistry();
  auto c = Controller::fromJson(Json::parse(R"({
    "behaviors": {"c": {"type": "cruise"}},
    "arbiter": {"type": "state_machine", "initial": "a",
                "states": {"a": {"arbiter": "c", "while": [{"send": "hello", "set": "f"}]},
                           "b": {"arbiter": "c"}},
                "transitions": [{"from": "a", "to": "b", "when": {"flag": "f"}}]}})"),
                                registry);
  Decision d = c.step(testing::PerceptBuilder().time(0).build());
  CHECK(c.state() == "a");
  CHECK(d.outbox == std::vector<OutgoingMessage>{{1, "hello"}});
  CHECK(c.memory().flags.contains("f"));
  CHECK(c.memory().sent.contains("hello"));
  d = c.step(testing::PerceptBuilder().time(0.032).build());
  CHECK(c.state() == "b");
  c.reset();
  CHECK(c.state() == "a");
  CHECK(c.memory().flags.empty());
  CHECK(c.memory().sent.empty());
}

TEST_CASE("prefetch hints change no decision and step nothing", "[controller]") {
  // Controller::prefetch only reads (and asks the processor to load) the controller's state:
  // a controller given every stage's hint before each tick decides exactly as one never given
  // any, from the first tick (empty traces) on, and no behaviour is stepped by it.
  Fixture f;
  const char* config = R"({"behaviors": {
      "a": {"type": "mock", "left": 0.2, "right": 0.4, "activation": 0.5},
      "b": {"type": "mock", "left": -0.3, "right": 0.1}},
    "arbiter": {"type": "weighted", "inputs": ["a", {"type": "subsumption",
                                                     "layers": ["b", "a"]}]}})";
  Controller hinted = f.build(config);
  Controller plain = f.build(config);
  const Percept percept = testing::PerceptBuilder().build();
  for (int tick = 0; tick < 3; ++tick) {
    for (int stage = 0; stage < 3; ++stage) detail::ControllerHints::prefetch(hinted, stage);
    const int calls_a = f.calls("a"), calls_b = f.calls("b");
    for (int stage = 0; stage < 3; ++stage) detail::ControllerHints::prefetch(hinted, stage);
    CHECK(f.calls("a") == calls_a);
    CHECK(f.calls("b") == calls_b);
    const Decision h = hinted.step(percept);
    const Decision p = plain.step(percept);
    CHECK(h.command == p.command);
    CHECK(h.activation == p.activation);
    CHECK(h.contributions == p.contributions);
    CHECK(h.winner == p.winner);
  }
}

TEST_CASE("Percept::group finds a group by name among few or many, and names what is there",
          "[controller]") {
  // Among few groups and many, exactly the name asked for is found (names of equal length,
  // prefixes), and a missing one throws.
  auto name = [](int k) { return std::string("g").append(std::to_string(k)); };
  for (const int count : {3, 8, 9, 20}) {
    Percept p;
    for (int k = 0; k < count; ++k) {
      SensorGroup g;
      g.value.assign(static_cast<std::size_t>(k + 1), 0.5);
      p.groups[Symbol(name(k))] = g;
    }
    SensorGroup prefix;
    prefix.value.assign(100, 0.0);
    p.groups["g"] = prefix;  // a prefix of every other name
    for (int k = 0; k < count; ++k) {
      CHECK(p.group(Symbol(name(k))).size() == static_cast<std::size_t>(k + 1));
    }
    CHECK(p.group("g").size() == 100);
    const std::string missing = std::string("no sensor group \"").append(name(count)).append("\"");
    CHECK_THROWS_WITH(p.group(Symbol(name(count))), Contains(missing) && Contains("g0, g1"));
    CHECK_THROWS_AS(p.group("h0"), PerceptError);
  }
}

TEST_CASE("every node's mistakes are reported at once") {
  const Registry registry = builtinRegistry();
  const Json config = Json::parse(R"({
    "behaviors": {"flee": {"type": "fear", "gian": 1, "gain": 99},
                  "seek": {"type": "love", "sensor": 3},
                  "fine": {"type": "cruise"}},
    "arbiter": {"type": "subsumption", "layers": ["flee", "seek", "fien"]}})");
  try {
    Controller::fromJson(config, registry, "c.json");
    FAIL("no error");
  } catch (const ConfigError& e) {
    std::vector<std::string> pointers = {e.pointer()};
    for (const ConfigError& m : e.more()) pointers.push_back(m.pointer());
    CHECK(pointers == std::vector<std::string>{"/behaviors/flee/gian", "/behaviors/flee/gain",
                                               "/behaviors/seek/sensor", "/arbiter/layers/2"});
    for (const ConfigError& m : e.more()) CHECK(m.file() == "c.json");
    CHECK_THAT(e.what(), Contains("(did you mean \"fine\"?)"));
  }
}
