// The state machine: the mobbing call/acknowledge protocol of configs/mobbing/controller.json
// driven by scripted percepts, and small inline machines for each condition, action and rule of
// the transition semantics.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "../rig.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/testing.h"

namespace {

using vehicles::Controller;
using vehicles::Decision;
using vehicles::Json;
using vehicles::OutgoingMessage;
using vehicles::Percept;
using vehicles::StateChange;
using vehicles::testing::named;
using vehicles::testing::NamedDecision;
using vehicles::testing::PerceptBuilder;
namespace vt = vehicles::testing;

using vehicles::testsupport::kEpuckYaws;
constexpr double kDt = 0.032;  // s per tick in the scripts below

using vehicles::testsupport::Rig;

const std::string kMobbingPath =
    std::string(VEHICLES_SOURCE_DIR) + "/configs/mobbing/controller.json";
// The machine is the inline root arbiter of the vehicle's controller: named by its pointer.
const std::string kMachine = "/controller/arbiter";

Controller loadMobbing(const vehicles::Registry& registry) {
  return vehicles::controllerFromDocument(vehicles::loadJsonFile(kMobbingPath), registry,
                                          kMobbingPath);
}

// One scripted tick of the mobbing robot: light from the left at `light`, nothing near, the
// given inbox.
class Script {
 public:
  Percept next(double light = 0.0, const std::vector<std::string>& inbox = {}) {
    PerceptBuilder b;
    b.ring("light", kEpuckYaws)
        .stimulus("light", std::numbers::pi / 2, light)
        .ring("proximity", kEpuckYaws)
        .tick(tick_)
        .time(kDt * static_cast<double>(tick_));
    for (const auto& payload : inbox) b.receive(payload, 3, 0.2);
    ++tick_;
    return b.build();
  }
  double lastTime() const { return kDt * static_cast<double>(tick_ - 1); }

 private:
  std::uint64_t tick_ = 0;
};

bool sent(const NamedDecision& d, const std::string& payload) {
  return std::any_of(d.outbox.begin(), d.outbox.end(),
                     [&](const OutgoingMessage& m) { return m.payload.text() == payload; });
}

std::vector<std::string> traced(const NamedDecision& d) {
  std::vector<std::string> out;
  for (const auto& c : d.contributions) out.push_back(c.behavior);
  return out;
}

Percept lightValues(const std::vector<double>& values, double time_s = 0.0) {
  return PerceptBuilder().ring("light", kEpuckYaws).values("light", values).time(time_s).build();
}

// The mobbing robot also reads its proximity ring (all zeros here).
Percept withProximity(Percept p) {
  p.groups["proximity"] = PerceptBuilder().ring("proximity", kEpuckYaws).build().group("proximity");
  return p;
}

Percept inbox(const std::vector<std::string>& payloads, double time_s = 0.0) {
  PerceptBuilder b;
  b.time(time_s);
  for (const auto& payload : payloads) b.receive(payload);
  return b.build();
}

}  // namespace

// --- the mobbing protocol ------------------------------------------------------------------

TEST_CASE("mobbing: the robot starts avoiding, cruising when nothing is seen", "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  CHECK(robot.state() == "avoid");
  CHECK(robot.sensorGroups() == std::vector<std::string>{"light", "proximity"});
  Script script;
  const auto d = named(robot, robot.step(script.next()));
  CHECK(robot.state() == "avoid");
  CHECK(d.winner == "cruise");
  CHECK(d.command == vehicles::WheelCommand{0.5, 0.5});
  CHECK(d.activation == 0.1);
  CHECK(d.outbox.empty());
  CHECK(d.state_changes.empty());
  // Only the avoid state's layers are evaluated; chase is not on the active path.
  CHECK(traced(d) == std::vector<std::string>{"flee", "avoid", "cruise"});
}

TEST_CASE("mobbing: hearing \"must mob\" answers \"ok\" and switches to mob in the same tick",
          "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  Script script;
  robot.step(script.next());
  const auto d = named(robot, robot.step(script.next(0.0, {"must mob"})));
  CHECK(robot.state() == "mob");
  REQUIRE(d.state_changes.size() == 1);
  CHECK(d.state_changes[0].machine == kMachine);
  CHECK(d.state_changes[0].from == "avoid");
  CHECK(d.state_changes[0].to == "mob");
  CHECK_THAT(d.state_changes[0].time_s, Catch::Matchers::WithinAbs(script.lastTime(), 1e-12));
  CHECK(sent(d, "ok"));
  CHECK(std::all_of(d.outbox.begin(), d.outbox.end(), [](const OutgoingMessage& m) {
    return m == OutgoingMessage{1, "ok"};
  }));
  CHECK(robot.memory().sent.contains("ok"));
  // The new state's arbiter decides already in this tick.
  CHECK(traced(d) == std::vector<std::string>{"chase", "avoid", "cruise"});
}

TEST_CASE("mobbing: a caller (\"must mob\" sent while light max > 0.9) mobs on hearing \"ok\"",
          "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  Script script;

  // Light 0.95 from the left: max = 0.95 cos(1.5708 - pi/2) ~ 0.95 > 0.9 -> call.
  const auto call = named(robot, robot.step(script.next(0.95)));
  CHECK(robot.state() == "avoid");
  CHECK(call.outbox == std::vector<OutgoingMessage>{{1, "must mob"}});
  CHECK(call.winner == "flee");
  CHECK(call.command.left > call.command.right);  // fleeing: turns away from the light
  CHECK(robot.memory().sent.contains("must mob"));

  const auto ack = named(robot, robot.step(script.next(0.95, {"ok"})));
  CHECK(robot.state() == "mob");
  REQUIRE(ack.state_changes.size() == 1);
  CHECK(ack.state_changes[0].machine == kMachine);
  CHECK(ack.state_changes[0].from == "avoid");
  CHECK(ack.state_changes[0].to == "mob");
  CHECK(ack.outbox.empty());  // nothing to answer; mob sends no calls
  CHECK(ack.winner == "chase");
  CHECK(ack.command.right > ack.command.left);  // chasing: turns toward the light
}

TEST_CASE(
    "mobbing: the call is sent only strictly above 0.9, and only from the next tick on "
    "does it count for \"ok\"",
    "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  SECTION("light max exactly 0.9 or below: no call") {
    CHECK(robot.step(withProximity(lightValues(std::vector<double>(8, 0.9)))).outbox.empty());
    CHECK(robot.step(withProximity(lightValues({0, 0, 0, 0, 0, 0.85, 0, 0}))).outbox.empty());
    CHECK(robot.memory().sent.empty());
  }
  SECTION("calling and hearing \"ok\" in the same first tick does not switch yet") {
    // Transitions are checked before the state's "while" rules send the call.
    Script script;
    const auto first = named(robot, robot.step(script.next(0.95, {"ok"})));
    CHECK(sent(first, "must mob"));
    CHECK(robot.state() == "avoid");
    CHECK(first.state_changes.empty());
    robot.step(script.next(0.95, {"ok"}));
    CHECK(robot.state() == "mob");
  }
}

TEST_CASE("mobbing: \"ok\" without having called does not switch", "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  Script script;
  for (int i = 0; i < 10; ++i) {
    const auto d = named(robot, robot.step(script.next(0.3, {"ok"})));  // light too weak to call
    CHECK(d.state_changes.empty());
    CHECK(d.outbox.empty());
  }
  CHECK(robot.state() == "avoid");
  CHECK(robot.memory().sent.empty());
}

TEST_CASE("mobbing: nothing switches back from mob", "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  Script script;
  robot.step(script.next(0.0, {"must mob"}));
  REQUIRE(robot.state() == "mob");
  for (int i = 0; i < 300; ++i) {
    // No input, strong light, "ok" and both: still mob.
    const double light = (i % 3 == 0) ? 0.95 : 0.0;
    const std::vector<std::string> in =
        (i % 5 == 0) ? std::vector<std::string>{"ok"} : std::vector<std::string>{};
    const auto d = named(robot, robot.step(script.next(light, in)));
    CHECK(d.state_changes.empty());
    CHECK_FALSE(sent(d, "must mob"));  // the mob state never calls
  }
  CHECK(robot.state() == "mob");
}

TEST_CASE("mobbing: the mob state keeps answering \"must mob\" with \"ok\"", "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  Script script;
  robot.step(script.next(0.0, {"must mob"}));
  REQUIRE(robot.state() == "mob");
  for (int i = 0; i < 5; ++i) {
    const auto quiet = named(robot, robot.step(script.next()));
    CHECK(quiet.outbox.empty());
    const auto asked = named(robot, robot.step(script.next(0.5, {"must mob"})));
    CHECK(asked.outbox == std::vector<OutgoingMessage>{{1, "ok"}});
    CHECK(asked.state_changes.empty());
  }
}

TEST_CASE("mobbing: reset() returns to avoid and clears memory", "[state_machine]") {
  Rig rig;
  Controller robot = loadMobbing(rig.registry);
  Script script;
  robot.step(script.next(0.95));  // calls: "must mob" remembered
  robot.step(script.next(0.95, {"ok"}));
  REQUIRE(robot.state() == "mob");
  REQUIRE_FALSE(robot.memory().sent.empty());

  robot.reset();
  CHECK(robot.state() == "avoid");
  CHECK(robot.memory().sent.empty());
  CHECK(robot.memory().flags.empty());
  // The call is forgotten: "ok" alone no longer switches.
  const auto d = named(robot, robot.step(script.next(0.0, {"ok"})));
  CHECK(robot.state() == "avoid");
  CHECK(d.state_changes.empty());
  CHECK(d.winner == "cruise");
}

// --- inline machines: conditions, actions and transition rules ----------------------------

TEST_CASE("in_state_for_s counts from entering the state (first tick, then each transition)",
          "[state_machine]") {
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock", "left": 0.1}, "B": {"type": "mock", "right": 0.1}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {"a": {"arbiter": "A"}, "b": {"arbiter": "B"}},
      "transitions": [{"from": "a", "to": "b", "when": {"in_state_for_s": 2}},
                      {"from": "b", "to": "a", "when": {"in_state_for_s": 1}}]}})");
  // Entered a at the first tick, t = 1.0 (not at t = 0).
  CHECK(named(c, c.step(inbox({}, 1.0))).winner == "A");
  CHECK(named(c, c.step(inbox({}, 2.5))).winner == "A");  // 1.5 s < 2 s
  CHECK(c.state() == "a");
  CHECK(rig.calls("B") == 0);                          // B is not on the active path yet
  const auto to_b = named(c, c.step(inbox({}, 3.0)));  // 3.0 - 1.0 = 2.0 >= 2
  CHECK(c.state() == "b");
  CHECK(to_b.winner == "B");
  CHECK(to_b.state_changes == std::vector<NamedDecision::StateChange>{{"/arbiter", "a", "b", 3.0}});
  CHECK(c.step(inbox({}, 3.5)).state_changes.empty());  // 0.5 s in b
  const auto to_a = named(c, c.step(inbox({}, 4.0)));   // 1.0 s in b
  CHECK(to_a.state_changes == std::vector<NamedDecision::StateChange>{{"/arbiter", "b", "a", 4.0}});
  CHECK(c.state() == "a");
  CHECK(rig.calls("A") == 3);  // t = 1.0, 2.5, 4.0
  CHECK(rig.calls("B") == 2);  // t = 3.0, 3.5

  SECTION("reset re-arms the entry time at the next tick") {
    c.reset();
    CHECK(c.state() == "a");
    c.step(inbox({}, 10.0));
    CHECK(c.step(inbox({}, 11.5)).state_changes.empty());
    CHECK(c.step(inbox({}, 12.0)).state_changes.size() == 1);
    CHECK(c.state() == "b");
  }
}

TEST_CASE("flags: set and clear actions with the flag condition", "[state_machine]") {
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock"}, "B": {"type": "mock"}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {
        "a": {"arbiter": "A", "while": [{"when": {"sensor": "light", "max_above": 0.5},
                                         "set": "seen"}]},
        "b": {"arbiter": "B", "while": [{"when": {"sensor": "light", "max_below": 0.1},
                                         "clear": "seen"}]}},
      "transitions": [{"from": "a", "to": "b", "when": {"flag": "seen"}},
                      {"from": "b", "to": "a", "when": {"not": {"flag": "seen"}}}]}})");
  const std::vector<double> dark(8, 0.0), lit = {0, 0, 0, 0, 0, 0.8, 0, 0};
  c.step(lightValues(dark, 0.0));
  CHECK(c.state() == "a");
  CHECK(c.memory().flags.empty());
  c.step(lightValues(lit, 0.1));  // the transition is checked before the rule sets the flag
  CHECK(c.state() == "a");
  CHECK(c.memory().flags.texts() == std::vector<std::string>{"seen"});
  c.step(lightValues(lit, 0.2));
  CHECK(c.state() == "b");
  CHECK(c.memory().flags.contains("seen"));  // still lit: not cleared
  c.step(lightValues(dark, 0.3));            // b's rule clears it...
  CHECK(c.state() == "b");
  CHECK(c.memory().flags.empty());
  c.step(lightValues(dark, 0.4));  // ...and "not flag" takes it back
  CHECK(c.state() == "a");
}

TEST_CASE("transition actions run send, then set, then clear", "[state_machine]") {
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock"}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {"a": {"arbiter": "A"}, "b": {"arbiter": "A"}},
      "transitions": [{"from": "a", "to": "b", "when": {"received": "go"},
                       "send": ["hello", {"payload": "there", "channel": 4}],
                       "set": ["x", "y"], "clear": "x"}]}})");
  const auto d = named(c, c.step(inbox({"go"})));
  CHECK(c.state() == "b");
  CHECK(d.outbox == std::vector<OutgoingMessage>{{1, "hello"}, {4, "there"}});
  CHECK(c.memory().sent.texts() == std::vector<std::string>{"hello", "there"});
  CHECK(c.memory().flags.texts() == std::vector<std::string>{"y"});  // x set, then cleared
}

TEST_CASE("not / any / all combine conditions", "[state_machine]") {
  Rig rig;
  const char* config = R"({
    "behaviors": {"A": {"type": "mock"}},
    "arbiter": {"type": "state_machine", "initial": "idle",
      "states": {"idle": {"arbiter": "A"}, "go": {"arbiter": "A"}},
      "transitions": [{"from": "idle", "to": "go", "when":
        {"any": [{"received": "x"},
                 {"all": [{"received": "y"}, {"not": {"received": "z"}}]}]}}]}})";
  // when = x or (y and not z)
  struct Case {
    std::vector<std::string> in;
    bool fires;
  };
  const std::vector<Case> cases = {
      {{}, false},    {{"x"}, true},      {{"y"}, true},           {{"y", "z"}, false},
      {{"z"}, false}, {{"x", "z"}, true}, {{"x", "y", "z"}, true}, {{"w"}, false}};
  Controller c = rig.build(config);
  for (const Case& k : cases) {
    CAPTURE(k.in);
    c.reset();
    c.step(inbox(k.in));
    CHECK(c.state() == (k.fires ? "go" : "idle"));
  }
}

TEST_CASE("\"from\" may list several states", "[state_machine]") {
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock"}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {"a": {"arbiter": "A"}, "b": {"arbiter": "A"}, "c": {"arbiter": "A"}},
      "transitions": [{"from": "a", "to": "b", "when": {"received": "next"}},
                      {"from": ["a", "b"], "to": "c", "when": {"received": "jump"}},
                      {"from": "c", "to": "a", "when": {"received": "home"}}]}})");
  c.step(inbox({"jump"}));
  CHECK(c.state() == "c");                               // from a
  CHECK(c.step(inbox({"jump"})).state_changes.empty());  // c is not in "from"
  CHECK(c.state() == "c");
  c.step(inbox({"home"}));
  c.step(inbox({"next"}));
  CHECK(c.state() == "b");
  const auto d = named(c, c.step(inbox({"jump"})));  // from b
  CHECK(c.state() == "c");
  CHECK(d.state_changes == std::vector<NamedDecision::StateChange>{{"/arbiter", "b", "c", 0.0}});
}

TEST_CASE("the first matching transition wins and at most one fires per tick", "[state_machine]") {
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock"}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {"a": {"arbiter": "A"}, "b": {"arbiter": "A"}, "c": {"arbiter": "A"}},
      "transitions": [{"from": "a", "to": "b", "when": {"received": "go"}, "send": "went b"},
                      {"from": "a", "to": "c", "when": {"received": "go"}, "send": "went c"},
                      {"from": "b", "to": "c", "when": {"received": "go"}},
                      {"from": "c", "to": "a", "when": {"received": "never"}}]}})");
  const auto first = named(c, c.step(inbox({"go"})));
  CHECK(c.state() == "b");  // not c, and not on to c through b -> c
  CHECK(first.state_changes ==
        std::vector<NamedDecision::StateChange>{{"/arbiter", "a", "b", 0.0}});
  CHECK(first.outbox ==
        std::vector<OutgoingMessage>{{1, "went b"}});  // the loser's actions don't run
  const auto second = named(c, c.step(inbox({"go"}, 1.0)));
  CHECK(c.state() == "c");
  CHECK(second.state_changes ==
        std::vector<NamedDecision::StateChange>{{"/arbiter", "b", "c", 1.0}});
  CHECK(second.outbox.empty());
}

TEST_CASE("while rules without \"when\" run every tick; with \"when\" only when it holds",
          "[state_machine]") {
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock"}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {"a": {"arbiter": "A", "while": [
        {"send": "ping"},
        {"when": {"received": "q"}, "send": {"payload": "pong", "channel": 3}, "set": "asked"}]}}}})");
  for (int i = 0; i < 4; ++i) {
    CAPTURE(i);
    CHECK(c.step(inbox({}, 0.1 * i)).outbox == std::vector<OutgoingMessage>{{1, "ping"}});
  }
  CHECK(c.memory().flags.empty());
  CHECK(c.step(inbox({"q"})).outbox == std::vector<OutgoingMessage>{{1, "ping"}, {3, "pong"}});
  CHECK(c.memory().flags.texts() == std::vector<std::string>{"asked"});
  CHECK(c.memory().sent.texts() == std::vector<std::string>{"ping", "pong"});
}

TEST_CASE("sensor conditions: max, mean, left and right, above and below (strict)",
          "[state_machine]") {
  Rig rig;
  // ps0..ps3 (right) = 0.1, 0.2, 0.3, 0.4; ps4..ps7 (left) = 0, 0, 0, 0.8.
  // max = 0.8, mean = 1.8 / 8 = 0.225, left (max over y > 0) = 0.8, right (y < 0) = 0.4.
  const Percept p = lightValues({0.1, 0.2, 0.3, 0.4, 0.0, 0.0, 0.0, 0.8});
  struct Case {
    const char* condition;
    bool holds;
  };
  const std::vector<Case> cases = {
      {R"({"sensor": "light", "max_above": 0.7})", true},
      {R"({"sensor": "light", "max_above": 0.8})", false},  // strict
      {R"({"sensor": "light", "max_below": 0.9})", true},
      {R"({"sensor": "light", "max_below": 0.8})", false},
      {R"({"sensor": "light", "mean_above": 0.2})", true},
      {R"({"sensor": "light", "mean_above": 0.25})", false},
      {R"({"sensor": "light", "mean_below": 0.25})", true},
      {R"({"sensor": "light", "mean_below": 0.2})", false},
      {R"({"sensor": "light", "left_above": 0.5})", true},
      {R"({"sensor": "light", "left_below": 0.5})", false},
      {R"({"sensor": "light", "right_above": 0.5})", false},  // right max is only 0.4
      {R"({"sensor": "light", "right_above": 0.3})", true},
      {R"({"sensor": "light", "right_below": 0.5})", true},
      {R"({"sensor": "light", "right_below": 0.4})", false},
  };
  for (const Case& k : cases) {
    CAPTURE(k.condition);
    Json config = Json::parse(R"({
      "behaviors": {"A": {"type": "mock"}},
      "arbiter": {"type": "state_machine", "initial": "idle",
        "states": {"idle": {"arbiter": "A"}, "on": {"arbiter": "A"}},
        "transitions": [{"from": "idle", "to": "on"}]}})");
    config["arbiter"]["transitions"][0]["when"] = Json::parse(k.condition);
    Controller c = Controller::fromJson(config, rig.registry);
    CHECK(c.sensorGroups() == std::vector<std::string>{"light"});
    c.step(p);
    CHECK(c.state() == (k.holds ? "on" : "idle"));
  }
  SECTION("left and right follow a stimulus's side") {
    Controller c = rig.build(R"({
      "behaviors": {"A": {"type": "mock"}},
      "arbiter": {"type": "state_machine", "initial": "idle",
        "states": {"idle": {"arbiter": "A"}, "left": {"arbiter": "A"}, "right": {"arbiter": "A"}},
        "transitions": [
          {"from": "idle", "to": "left", "when": {"all": [
            {"sensor": "light", "left_above": 0.5}, {"sensor": "light", "right_below": 0.1}]}},
          {"from": "idle", "to": "right", "when": {"all": [
            {"sensor": "light", "right_above": 0.5}, {"sensor": "light", "left_below": 0.1}]}}]}})");
    auto from = [](double bearing) {
      return PerceptBuilder().ring("light", kEpuckYaws).stimulus("light", bearing, 0.8).build();
    };
    c.step(from(std::numbers::pi / 2));
    CHECK(c.state() == "left");
    c.reset();
    c.step(from(-std::numbers::pi / 2));
    CHECK(c.state() == "right");
  }
}

TEST_CASE("a state whose arbiter is below its threshold proposes nothing", "[state_machine]") {
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock", "left": 0.7, "right": 0.7, "activation": 0.3}},
    "arbiter": {"type": "state_machine", "initial": "s",
      "states": {"s": {"arbiter": {"use": "A", "threshold": 0.5}}}}})");
  const auto d = named(c, c.step(Percept{}));
  CHECK(d.command == vehicles::WheelCommand{});
  CHECK(d.activation == 0.0);
  CHECK(d.winner.empty());
  REQUIRE(d.contributions.size() == 1);
  CHECK(d.contributions[0] == NamedDecision::Contribution{"A", 0.3, 0.0});
}

TEST_CASE("Controller::state() lists every machine; sensorGroups() what any node reads",
          "[state_machine]") {
  Rig rig;
  SECTION("two named machines: name=state, in node order") {
    Controller c = rig.build(R"({
      "behaviors": {
        "A": {"type": "mock"},
        "alpha": {"type": "state_machine", "initial": "a1", "states": {"a1": {"arbiter": "A"}}},
        "beta": {"type": "state_machine", "initial": "b1",
                 "states": {"b1": {"arbiter": "A"}, "b2": {"arbiter": "A"}},
                 "transitions": [{"from": "b1", "to": "b2", "when": {"received": "go"}}]}
      },
      "arbiter": {"type": "subsumption", "layers": ["alpha", "beta"]}})");
    CHECK(c.state() == "alpha=a1, beta=b1");
    const auto d = named(c, c.step(inbox({"go"})));
    // beta is suppressed by alpha but still evaluated, so it transitions.
    CHECK(c.state() == "alpha=a1, beta=b2");
    CHECK(d.state_changes == std::vector<NamedDecision::StateChange>{{"beta", "b1", "b2", 0.0}});
    CHECK(rig.calls("A") == 1);  // reached through both machines, evaluated once
  }
  SECTION("no machine: empty") {
    Controller c = rig.build(R"({"arbiter": {"type": "mock"}})");
    CHECK(c.state().empty());
  }
  SECTION("groups of behaviours and of conditions, nested or in while rules, sorted") {
    Controller c = rig.build(R"({
      "behaviors": {"flee": {"type": "fear", "sensor": "light"},
                    "avoid": {"type": "avoid_obstacles", "sensor": "ir"},
                    "A": {"type": "mock"}},
      "arbiter": {"type": "state_machine", "initial": "a",
        "states": {"a": {"arbiter": {"type": "subsumption", "layers": ["avoid", "flee", "A"]},
                         "while": [{"when": {"sensor": "floor", "mean_below": 0.2},
                                    "set": "edge"}]},
                   "b": {"arbiter": "A"}},
        "transitions": [{"from": "a", "to": "b", "when": {"all": [
          {"flag": "edge"}, {"not": {"sensor": "bumpers", "max_above": 0.1}}]}}]}})");
    CHECK(c.sensorGroups() == std::vector<std::string>{"bumpers", "floor", "ir", "light"});
    CHECK(c.state() == "a");
  }
}

TEST_CASE("the most messages a state machine may send in a tick", "[state_machine]") {
  // A transition fires (its sends), then the new state's while rules run (theirs); without a
  // transition, the current state's rules. Nested machines add up.
  Rig rig;
  Controller c = rig.build(R"({
    "behaviors": {"A": {"type": "mock", "left": 0.1}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {"a": {"arbiter": "A", "while": [{"send": ["x", "y"]}]},
                 "b": {"arbiter": {"type": "state_machine", "initial": "c",
                                   "states": {"c": {"arbiter": "A", "while": [{"send": "z"}]}}},
                       "while": [{"send": "w"}]}},
      "transitions": [{"from": "a", "to": "b", "when": {"received": "go"}, "send": "left"}]}})");
  // a: 2 (x, y); a -> b: 1 (left) + 1 (w) = 2; plus the inner machine's z: 3.
  CHECK(c.messagesPerTick() == 3);
  CHECK(rig.build(R"({"behaviors": {"A": {"type": "mock"}}, "arbiter": "A"})").messagesPerTick() ==
        0);
  CHECK(loadMobbing(rig.registry).messagesPerTick() == 1);  // "must mob"; "ok" when mobbing
}
