#include <catch2/catch.hpp>

#include "vehicles/core/condition.h"
#include "vehicles/core/errors.h"
#include "vehicles/testing.h"

using namespace vehicles;

namespace {

bool holds(const char* json, const Percept& p, const Memory& m = {}, double in_state_s = 0) {
  const auto c = parseCondition(Json::parse(json), JsonPointer("/when"));
  return c->holds({p, m, in_state_s});
}

// Sensors at +-90 deg (left, right) and straight ahead (centred, y = 0).
Percept sides(double left, double ahead, double right) {
  return testing::PerceptBuilder()
      .ring("light", {1.5707963267948966, 0.0, -1.5707963267948966})
      .values("light", {left, ahead, right})
      .build();
}

class RecordingContext : public TickContext {
 public:
  const Percept& percept() const override { return p; }
  const Arbitration& evaluate(NodeId) override { return a; }
  void send(OutgoingMessage m) override { sent.push_back(m); }
  Memory& memory() override { return mem; }
  void stateChanged(StateChange) override {}
  Percept p;
  Arbitration a;
  Memory mem;
  std::vector<OutgoingMessage> sent;
};

}  // namespace

TEST_CASE("received looks at this tick's inbox, optionally on one channel", "[conditions]") {
  const Percept p = testing::PerceptBuilder().receive("must mob", 4, 0.3, 2).build();
  CHECK(holds(R"({"received": "must mob"})", p));
  CHECK_FALSE(holds(R"({"received": "ok"})", p));
  CHECK(holds(R"({"received": "must mob", "channel": 2})", p));
  CHECK_FALSE(holds(R"({"received": "must mob", "channel": 1})", p));
  CHECK_FALSE(holds(R"({"received": "must mob"})", Percept{}));
}

TEST_CASE("sent, flag and time-in-state read the controller's memory", "[conditions]") {
  Memory m;
  m.sent.insert("must mob");
  m.flags.insert("seen");
  CHECK(holds(R"({"sent": "must mob"})", {}, m));
  CHECK_FALSE(holds(R"({"sent": "ok"})", {}, m));
  CHECK(holds(R"({"flag": "seen"})", {}, m));
  CHECK_FALSE(holds(R"({"flag": "other"})", {}, m));
  CHECK(holds(R"({"in_state_for_s": 2})", {}, m, 2.0));
  CHECK_FALSE(holds(R"({"in_state_for_s": 2})", {}, m, 1.999));
}

TEST_CASE("sensor statistics: max, mean, left and right, strictly above or below", "[conditions]") {
  const Percept p = sides(0.9, 0.3, 0.0);
  CHECK(holds(R"({"sensor": "light", "max_above": 0.8})", p));
  CHECK_FALSE(holds(R"({"sensor": "light", "max_above": 0.9})", p));  // strict
  CHECK(holds(R"({"sensor": "light", "mean_above": 0.39})", p));      // (0.9+0.3+0)/3 = 0.4
  CHECK(holds(R"({"sensor": "light", "mean_below": 0.41})", p));
  CHECK(holds(R"({"sensor": "light", "left_above": 0.85})", p));   // left: the y > 0 sensor only
  CHECK(holds(R"({"sensor": "light", "right_below": 0.01})", p));  // right: y < 0 only
  CHECK_FALSE(holds(R"({"sensor": "light", "right_above": 0.2})", p));
  CHECK_THROWS_AS(holds(R"({"sensor": "sound", "max_above": 0.2})", p), PerceptError);
}

TEST_CASE("all, any and not combine conditions", "[conditions]") {
  Memory m;
  m.sent.insert("must mob");
  const Percept ok = testing::PerceptBuilder().receive("ok").build();
  const char* protocol = R"({"all": [{"sent": "must mob"}, {"received": "ok"}]})";
  CHECK(holds(protocol, ok, m));
  CHECK_FALSE(holds(protocol, ok, Memory{}));
  CHECK_FALSE(holds(protocol, Percept{}, m));
  CHECK(holds(R"({"any": [{"flag": "x"}, {"received": "ok"}]})", ok));
  CHECK_FALSE(holds(R"({"any": [{"flag": "x"}, {"received": "no"}]})", ok));
  CHECK(holds(R"({"not": {"flag": "x"}})", ok));
  CHECK_FALSE(holds(R"({"not": {"received": "ok"}})", ok));
}

TEST_CASE("actions send, set and clear in that order", "[conditions]") {
  const Json rule = Json::parse(
      R"({"send": ["a", {"payload": "b", "channel": 3}], "set": ["x", "y"], "clear": "x"})");
  const Actions actions = parseActions(rule, JsonPointer("/rule"));
  RecordingContext ctx;
  actions.run(ctx);
  CHECK(ctx.sent == std::vector<OutgoingMessage>{{1, "a"}, {3, "b"}});
  CHECK(ctx.mem.sent.texts() == std::vector<std::string>{"a", "b"});
  CHECK(ctx.mem.flags.texts() == std::vector<std::string>{"y"});
  CHECK(parseActions(Json::object(), JsonPointer()).empty());
}

TEST_CASE("condition errors point inside the condition", "[conditions]") {
  auto pointerOf = [](const char* json) {
    try {
      parseCondition(Json::parse(json), JsonPointer("/when"));
    } catch (const ConfigError& e) {
      return e.pointer();
    }
    return std::string("no error");
  };
  CHECK(pointerOf(R"({"all": [{"flag": "x"}, {"flag": 3}]})") == "/when/all/1/flag");
  CHECK(pointerOf(R"({"not": {"sent": ""}})") == "/when/not/sent");
  CHECK(pointerOf(R"({"received": "ok", "channel": "one"})") == "/when/channel");
  CHECK(pointerOf(R"({"sensor": "light", "max_above": 0.5, "mean_above": 0.2})") ==
        "/when/mean_above");
  CHECK(pointerOf(R"({})") == "/when");
  CHECK(pointerOf(R"([])") == "/when");
}

TEST_CASE("the listed condition kinds are the parser's", "[conditions]") {
  // Each listed kind is a key the parser takes: a bad argument is refused at the key, not as an
  // unknown condition at the object.
  for (const TypeInfo& kind : conditionKinds()) {
    INFO(kind.name);
    const Json bad = {{kind.name, Json::array({Json::array()})}};
    try {
      parseCondition(bad, JsonPointer("/c"));
      FAIL("accepted");
    } catch (const ConfigError& e) {
      CHECK(e.pointer().starts_with("/c/" + kind.name));
    }
  }
  CHECK(conditionKinds().size() == 8);
  for (const TypeInfo& action : actionKinds()) {
    const Actions a = parseActions(Json{{action.name, "x"}}, JsonPointer());
    CHECK_FALSE(a.empty());
  }
}
