#include <catch2/catch.hpp>
#include <limits>

#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"
#include "vehicles/testing.h"

using namespace vehicles;
using Catch::Contains;

namespace {

// A user-defined behaviour: spins in place at a configurable rate.
class Spin : public Behavior {
 public:
  explicit Spin(double rate) : rate_(rate) {}
  Proposal step(const Percept&) override { return {{-rate_, rate_}, 1.0}; }

 private:
  double rate_;
};

TypeInfo spinType() {
  return {.name = "spin",
          .kind = NodeKind::Behavior,
          .doc = "spins in place",
          .params = {param::number("rate", 0.5, 0.0, 1.0, "wheel speed, fraction of max")},
          .make_behavior = [](const Params& p) -> std::unique_ptr<Behavior> {
            return std::make_unique<Spin>(p.number("rate"));
          }};
}

}  // namespace

TEST_CASE("users register their own types the way built-ins are", "[registry]") {
  Registry registry = builtinRegistry();
  registry.add(spinType());
  auto c = Controller::fromJson(Json::parse(R"({"behaviors": {"s": {"type": "spin", "rate": 0.25}},
                                               "arbiter": "s"})"),
                                registry);
  const Decision d = c.step(testing::PerceptBuilder().build());
  CHECK(d.command == WheelCommand{-0.25, 0.25});
  CHECK(c.nodeName(d.winner) == "s");
}

TEST_CASE("registration rejects duplicates, missing factories and reserved keys", "[registry]") {
  Registry registry;
  registry.add(spinType());
  CHECK_THROWS_AS(registry.add(spinType()), std::logic_error);
  CHECK_THROWS_WITH(registry.add(spinType()), Contains("already registered"));

  TypeInfo no_factory = spinType();
  no_factory.name = "broken";
  no_factory.make_behavior = nullptr;
  CHECK_THROWS_WITH(registry.add(no_factory), Contains("no factory"));

  TypeInfo reserved = spinType();
  reserved.name = "reserved";
  reserved.params.push_back(param::string("type", "x", "clashes with the node's type key"));
  CHECK_THROWS_WITH(registry.add(reserved), Contains("reserved key \"type\""));
}

TEST_CASE("validation fills defaults and keeps given values", "[registry]") {
  const Registry registry = builtinRegistry();
  const Params p = registry.validate(Json::parse(R"({"type": "fear", "gain": 2.5})"),
                                     JsonPointer("/behaviors/f"), "f");
  CHECK(p.number("gain") == 2.5);
  CHECK(p.number("bias") == 0.0);
  CHECK(p.string("sensor") == "light");
  CHECK(p.string("transfer") == "linear");
  CHECK_FALSE(p.has("weights"));  // optional, absent
  CHECK(p.at("gain").to_string() == "/behaviors/f/gain");
  CHECK(p.nodeName() == "f");
  CHECK_THROWS_AS(p.number("undeclared"), std::logic_error);
  CHECK_THROWS_AS(p.matrix("weights"), std::logic_error);
}

TEST_CASE("non-finite numbers built in code are rejected", "[registry]") {
  const Registry registry = builtinRegistry();
  Json node = {{"type", "fear"}, {"gain", std::numeric_limits<double>::infinity()}};
  CHECK_THROWS_WITH(registry.validate(node, JsonPointer("/f"), "f"),
                    Contains("/f/gain: expected a finite number in [-10, 10], found a non-finite"));
  node["gain"] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(registry.validate(node, JsonPointer("/f"), "f"), Contains("non-finite"));
}

TEST_CASE("every built-in type is described and has a schema definition", "[registry][schema]") {
  const Registry registry = builtinRegistry();
  const Json schema = registry.schema();
  CHECK(schema["$schema"] == "http://json-schema.org/draft-07/schema#");
  for (const char* name :
       {"wiring", "fear", "aggression", "love", "explorer", "avoid_obstacles", "cruise", "wander",
        "subsumption", "weighted", "winner_take_all", "voting", "state_machine"}) {
    INFO(name);
    const TypeInfo* type = registry.find(name);
    REQUIRE(type != nullptr);
    CHECK_FALSE(type->doc.empty());
    for (const auto& p : type->params) CHECK_FALSE(p.doc.empty());
    const Json& def = schema["definitions"][std::string("type_") + name];
    REQUIRE(def.is_object());
    CHECK(def["additionalProperties"] == false);
    CHECK(def["properties"]["type"]["const"] == name);
    for (const auto& p : type->params) {
      CHECK(def["properties"].contains(p.name));
      if (!p.default_value.is_null())
        CHECK(def["properties"][p.name]["default"] == p.default_value);
    }
  }
  CHECK(schema["definitions"]["type_fear"]["properties"]["gain"]["minimum"] == -10.0);
  CHECK(schema["definitions"]["type_state_machine"]["required"] ==
        Json::array({"type", "initial", "states"}));
  CHECK(schema["definitions"]["node"]["properties"]["type"]["enum"].size() ==
        registry.types().size());
}

TEST_CASE("closest-match suggestions and value descriptions", "[errors]") {
  CHECK(closestMatch("gian", {"gain", "bias", "sensor"}) == "gain");
  CHECK(closestMatch("Gain", {"gain"}) == "gain");
  CHECK(closestMatch("zzzzzz", {"gain", "bias"}).empty());
  CHECK(describe(Json("abc")) == "the string \"abc\"");
  CHECK(describe(Json(-3)) == "the number -3");
  CHECK(describe(Json::array({1, 2})) == "an array of 2 elements");
  CHECK(describe(Json(nullptr)) == "null");
  CHECK(describe(Json(true)) == "the boolean true");
  CHECK(describe(Json::object()) == "an empty object");
  const ConfigError e("f.json", "/a/b", "a number", "the string \"x\"");
  CHECK(std::string(e.what()) == "f.json: at /a/b: expected a number, found the string \"x\"");
  CHECK(std::string(ConfigError("", "", "x", "y").what()) ==
        "<inline>: at the document root: expected x, found y");
  CHECK(e.inFile("g.json").file() == "g.json");
  CHECK(e.inFile("g.json").pointer() == "/a/b");
}
