// Truth tables of the stateless arbiters (subsumption, weighted, winner_take_all, voting) over
// mock behaviours with fixed proposals, built from inline JSON like a user's config; plus the
// per-input settings, nesting, evaluate-once caching and the arbitration trace.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "../rig.h"
#include "vehicles/arbiters/arbiters.h"
#include "vehicles/builtins.h"
#include "vehicles/core/arbiter.h"
#include "vehicles/core/controller.h"
#include "vehicles/testing.h"

namespace {

using Catch::Matchers::WithinAbs;
using vehicles::Contribution;
using vehicles::Controller;
using vehicles::Decision;
using vehicles::Json;
using vehicles::Percept;
using vehicles::Proposal;
using vehicles::testing::named;
using vehicles::testing::NamedDecision;
namespace vt = vehicles::testing;

using vehicles::testsupport::kEpuckYaws;

using vehicles::testsupport::Rig;

const NamedDecision::Contribution& contribution(const NamedDecision& d, const std::string& name) {
  for (const auto& c : d.contributions) {
    if (c.behavior == name) return c;
  }
  throw std::runtime_error("no contribution named " + name);
}

std::vector<std::string> names(const NamedDecision& d) {
  std::vector<std::string> out;
  for (const auto& c : d.contributions) out.push_back(c.behavior);
  return out;
}

double weightSum(const NamedDecision& d) {
  double s = 0.0;
  for (const auto& c : d.contributions) s += c.weight;
  return s;
}

// Three mocks a, b, c with distinct commands; activations are set per row.
Json threeMocks(const char* arbiter, double a, double b, double c) {
  Json config = Json::parse(R"({
    "behaviors": {
      "a": {"type": "mock", "left": 0.2, "right": 0.6},
      "b": {"type": "mock", "left": 1.0, "right": 0.0},
      "c": {"type": "mock", "left": -0.4, "right": 0.4}
    }})");
  config["behaviors"]["a"]["activation"] = a;
  config["behaviors"]["b"]["activation"] = b;
  config["behaviors"]["c"]["activation"] = c;
  config["arbiter"] = Json::parse(arbiter);
  return config;
}

struct Row {
  double a, b, c;      // activations
  double left, right;  // expected command
  double activation;   // expected root activation
  std::string winner;  // expected winner
  double wa, wb, wc;   // expected contribution weights
};

void checkRow(const Rig& rig, const char* arbiter, const Row& row) {
  CAPTURE(row.a, row.b, row.c);
  Controller controller = rig.build(threeMocks(arbiter, row.a, row.b, row.c));
  const auto d = named(controller, controller.step(Percept{}));
  CHECK_THAT(d.command.left, WithinAbs(row.left, 1e-12));
  CHECK_THAT(d.command.right, WithinAbs(row.right, 1e-12));
  CHECK_THAT(d.activation, WithinAbs(row.activation, 1e-12));
  CHECK(d.winner == row.winner);
  REQUIRE(names(d) == std::vector<std::string>{"a", "b", "c"});
  CHECK_THAT(contribution(d, "a").weight, WithinAbs(row.wa, 1e-12));
  CHECK_THAT(contribution(d, "b").weight, WithinAbs(row.wb, 1e-12));
  CHECK_THAT(contribution(d, "c").weight, WithinAbs(row.wc, 1e-12));
  // Every contribution reports the behaviour's own activation, suppressed or not.
  CHECK(contribution(d, "a").activation == row.a);
  CHECK(contribution(d, "b").activation == row.b);
  CHECK(contribution(d, "c").activation == row.c);
  CHECK_THAT(weightSum(d), WithinAbs(row.winner.empty() ? 0.0 : 1.0, 1e-12));
  CHECK(d.outbox.empty());
  CHECK(d.state_changes.empty());
}

}  // namespace

// --- subsumption ---------------------------------------------------------------------------

TEST_CASE("subsumption truth table: the first active layer wins, the rest are suppressed",
          "[arbiters]") {
  Rig rig;
  const char* arbiter = R"({"type": "subsumption", "layers": ["a", "b", "c"]})";
  // a = (0.2, 0.6), b = (1, 0), c = (-0.4, 0.4).
  const std::vector<Row> rows = {
      {1.0, 1.0, 1.0, 0.2, 0.6, 1.0, "a", 1, 0, 0},
      {0.3, 0.0, 0.9, 0.2, 0.6, 0.3, "a", 1, 0, 0},  // a's own activation, not the max
      {0.0, 0.7, 1.0, 1.0, 0.0, 0.7, "b", 0, 1, 0},
      {0.0, 0.0, 0.2, -0.4, 0.4, 0.2, "c", 0, 0, 1},
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, "", 0, 0, 0},
  };
  for (const Row& row : rows) checkRow(rig, arbiter, row);
}

TEST_CASE("subsumption evaluates suppressed layers and reports them with weight 0", "[arbiters]") {
  Rig rig;
  Controller controller =
      rig.build(threeMocks(R"({"type": "subsumption", "layers": ["a", "b", "c"]})", 0.9, 0.7, 0.4));
  const auto d = named(controller, controller.step(Percept{}));
  CHECK(contribution(d, "b") == NamedDecision::Contribution{"b", 0.7, 0.0});
  CHECK(contribution(d, "c") == NamedDecision::Contribution{"c", 0.4, 0.0});
  CHECK(contribution(d, "a") == NamedDecision::Contribution{"a", 0.9, 1.0});
  CHECK(rig.calls("a") == 1);
  CHECK(rig.calls("b") == 1);
  CHECK(rig.calls("c") == 1);
}

// --- weighted ------------------------------------------------------------------------------

TEST_CASE("weighted truth table: normalised weight x activation fusion", "[arbiters]") {
  Rig rig;
  const char* arbiter = R"({"type": "weighted", "inputs": [{"use": "a", "weight": 3}, "b", "c"]})";
  // a = (0.2, 0.6) weight 3, b = (1, 0), c = (-0.4, 0.4); share_i = w_i act_i / sum w act.
  const std::vector<Row> rows = {
      // total = 3 x 0.5 + 1 = 2.5: shares 0.6, 0.4. left = 0.6 x 0.2 + 0.4 x 1 = 0.52,
      // right = 0.6 x 0.6 = 0.36; activation = max(0.5, 1) = 1.
      {0.5, 1.0, 0.0, 0.52, 0.36, 1.0, "a", 0.6, 0.4, 0.0},
      // total = 0.6 + 0.4 + 0.8 = 1.8: shares 1/3, 2/9, 4/9.
      // left = (0.6 x 0.2 + 0.4 x 1 - 0.8 x 0.4) / 1.8 = 0.2 / 1.8 = 1/9,
      // right = (0.6 x 0.6 + 0.8 x 0.4) / 1.8 = 0.68 / 1.8 = 17/45.
      {0.2, 0.4, 0.8, 1.0 / 9, 17.0 / 45, 0.8, "c", 1.0 / 3, 2.0 / 9, 4.0 / 9},
      // b and c tie at 0.5 each: left = 0.5 - 0.2 = 0.3, right = 0.2; winner the first (b).
      {0.0, 0.5, 0.5, 0.3, 0.2, 0.5, "b", 0.0, 0.5, 0.5},
      {1.0, 0.0, 0.0, 0.2, 0.6, 1.0, "a", 1.0, 0.0, 0.0},
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, "", 0.0, 0.0, 0.0},
  };
  for (const Row& row : rows) checkRow(rig, arbiter, row);
}

TEST_CASE("weighted: a per-input threshold removes an input from the fusion", "[arbiters]") {
  Rig rig;
  // a (activation 0.5) is active only above 0.6: only b counts, share 1.
  Controller controller = rig.build(threeMocks(
      R"({"type": "weighted", "inputs": [{"use": "a", "weight": 3, "threshold": 0.6}, "b"]})", 0.5,
      1.0, 0.0));
  const auto d = named(controller, controller.step(Percept{}));
  CHECK(d.command == vehicles::WheelCommand{1.0, 0.0});
  CHECK(d.winner == "b");
  CHECK(contribution(d, "a") == NamedDecision::Contribution{"a", 0.5, 0.0});
  CHECK(contribution(d, "b") == NamedDecision::Contribution{"b", 1.0, 1.0});
}

// --- winner-take-all -----------------------------------------------------------------------

TEST_CASE("winner_take_all truth table: largest weight x activation, first on ties", "[arbiters]") {
  Rig rig;
  const char* arbiter =
      R"({"type": "winner_take_all", "inputs": ["a", {"use": "b", "weight": 0.5}, "c"]})";
  const std::vector<Row> rows = {
      // scores a 0.4, b 0.5 x 0.8 = 0.4 (exact), c 0: tie -> a, the first listed.
      {0.4, 0.8, 0.0, 0.2, 0.6, 0.4, "a", 1, 0, 0},
      // b 0.5 x 0.9 = 0.45 > 0.4: b wins with its own activation 0.9.
      {0.4, 0.9, 0.0, 1.0, 0.0, 0.9, "b", 0, 1, 0},
      // a 0.3, b 0.1, c 0.35: c.
      {0.3, 0.2, 0.35, -0.4, 0.4, 0.35, "c", 0, 0, 1},
      {0.0, 0.0, 0.1, -0.4, 0.4, 0.1, "c", 0, 0, 1},
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, "", 0, 0, 0},
  };
  for (const Row& row : rows) checkRow(rig, arbiter, row);
}

TEST_CASE("winner_take_all: on equal weight x activation the first listed wins, not the name",
          "[arbiters]") {
  Rig rig;
  for (const char* order : {R"(["a", "b"])", R"(["b", "a"])"}) {
    CAPTURE(order);
    Controller controller = rig.build(
        threeMocks((std::string(R"({"type": "winner_take_all", "inputs": )") + order + "}").c_str(),
                   0.7, 0.7, 0.0));
    const auto d = named(controller, controller.step(Percept{}));
    const std::string first = Json::parse(order)[0];
    CHECK(d.winner == first);
    CHECK(d.command ==
          (first == "a" ? vehicles::WheelCommand{0.2, 0.6} : vehicles::WheelCommand{1.0, 0.0}));
  }
}

TEST_CASE("winner_take_all: threshold and a zero weight keep an input from winning", "[arbiters]") {
  Rig rig;
  SECTION("threshold") {
    Controller controller = rig.build(threeMocks(
        R"({"type": "winner_take_all", "inputs": [{"use": "a", "threshold": 0.8}, "b"]})", 0.8, 0.1,
        0.0));
    CHECK(named(controller, controller.step(Percept{})).winner == "b");  // 0.8 is not above 0.8
  }
  SECTION("weight 0") {
    Controller controller = rig.build(
        threeMocks(R"({"type": "winner_take_all", "inputs": [{"use": "a", "weight": 0}, "b"]})",
                   1.0, 0.1, 0.0));
    CHECK(named(controller, controller.step(Percept{})).winner == "b");
  }
}

// --- voting --------------------------------------------------------------------------------

TEST_CASE("vote is a Gaussian of the (speed, turn) distance", "[arbiters]") {
  using vehicles::arbiters::vote;
  // (0.5, 0.5): speed 0.5, turn 0.
  const Proposal straight{{0.5, 0.5}, 1.0};
  CHECK_THAT(vote(straight, {0.5, 0.0}, 0.25), WithinAbs(1.0, 1e-15));
  // d = 0.25 = spread: exp(-1/2) = 0.6065306597.
  CHECK_THAT(vote(straight, {0.5, 0.25}, 0.25), WithinAbs(0.6065306597, 1e-9));
  CHECK_THAT(vote(straight, {0.25, 0.0}, 0.25), WithinAbs(0.6065306597, 1e-9));
  // (0, 1): speed 0.5, turn +0.5 (left); d to (0.5, 0) = 0.5: exp(-0.25 / 0.125) = exp(-2).
  const Proposal left_turn{{0.0, 1.0}, 1.0};
  CHECK_THAT(vote(left_turn, {0.5, 0.0}, 0.25), WithinAbs(0.1353352832, 1e-9));
  CHECK_THAT(vote(left_turn, {0.5, 0.5}, 0.25), WithinAbs(1.0, 1e-15));
  // The activation does not enter the vote itself.
  CHECK(vote({{0.0, 1.0}, 0.1}, {0.5, 0.0}, 0.25) == vote(left_turn, {0.5, 0.0}, 0.25));
}

TEST_CASE("voting picks the best-scoring candidate over a small candidate set", "[arbiters]") {
  Rig rig;
  // a: (0.5, 0.5) -> speed 0.5, turn 0, activation 1; b: (0, 1) -> speed 0.5, turn 0.5,
  // activation 0.6. Candidates (0.5, -0.5), (0.5, 0), (0.5, 0.5), spread 0.25.
  const char* base = R"({
    "behaviors": {
      "a": {"type": "mock", "left": 0.5, "right": 0.5, "activation": 1.0},
      "b": {"type": "mock", "left": 0.0, "right": 1.0, "activation": 0.6}
    }})";
  const Proposal pa{{0.5, 0.5}, 1.0}, pb{{0.0, 1.0}, 0.6};
  using vehicles::arbiters::vote;

  SECTION("equal weights: straight ahead wins") {
    // Scores: (0.5,-0.5): e^-2 + 0.6 e^-8 = 0.135537; (0.5,0): 1 + 0.6 e^-2 = 1.081201;
    // (0.5,0.5): e^-2 + 0.6 = 0.735335. Winner (0.5, 0): left = right = 0.5.
    Json config = Json::parse(base);
    config["arbiter"] = Json::parse(
        R"({"type": "voting", "inputs": ["a", "b"], "speeds": [0.5], "turns": [-0.5, 0, 0.5],
            "spread": 0.25})");
    Controller controller = rig.build(config);
    const auto d = named(controller, controller.step(Percept{}));
    CHECK_THAT(d.command.left, WithinAbs(0.5, 1e-12));
    CHECK_THAT(d.command.right, WithinAbs(0.5, 1e-12));
    CHECK(d.activation == 1.0);  // the strongest active input
    CHECK(d.winner == "a");
    // Shares: each input's weighted vote for the winner over the winner's score:
    // a = 1 / 1.081201 = 0.924897, b = 0.6 e^-2 / 1.081201 = 0.075103.
    const double va = 1.0 * vote(pa, {0.5, 0.0}, 0.25);
    const double vb = 0.6 * vote(pb, {0.5, 0.0}, 0.25);
    CHECK_THAT(contribution(d, "a").weight, WithinAbs(va / (va + vb), 1e-12));
    CHECK_THAT(contribution(d, "b").weight, WithinAbs(vb / (va + vb), 1e-12));
    CHECK_THAT(contribution(d, "a").weight, WithinAbs(0.924897, 1e-6));
    CHECK_THAT(contribution(d, "b").weight, WithinAbs(0.075103, 1e-6));
    CHECK_THAT(weightSum(d), WithinAbs(1.0, 1e-12));
  }
  SECTION("b at weight 2 pulls the vote to the left turn") {
    // Scores: (0.5,0): 1 + 1.2 e^-2 = 1.162402; (0.5,0.5): e^-2 + 1.2 = 1.335335 -> winner
    // (0.5, 0.5): left = 0.5 - 0.5 = 0, right = 1.
    Json config = Json::parse(base);
    config["arbiter"] = Json::parse(
        R"({"type": "voting", "inputs": ["a", {"use": "b", "weight": 2}], "speeds": [0.5],
            "turns": [-0.5, 0, 0.5], "spread": 0.25})");
    Controller controller = rig.build(config);
    const auto d = named(controller, controller.step(Percept{}));
    CHECK_THAT(d.command.left, WithinAbs(0.0, 1e-12));
    CHECK_THAT(d.command.right, WithinAbs(1.0, 1e-12));
    CHECK(d.winner == "b");
    // Shares: a = e^-2 / 1.335335 = 0.101349, b = 1.2 / 1.335335 = 0.898651.
    CHECK_THAT(contribution(d, "a").weight, WithinAbs(0.101349, 1e-6));
    CHECK_THAT(contribution(d, "b").weight, WithinAbs(0.898651, 1e-6));
  }
  SECTION("a threshold excludes b from the vote") {
    Json config = Json::parse(base);
    config["arbiter"] = Json::parse(
        R"({"type": "voting", "inputs": ["a", {"use": "b", "weight": 2, "threshold": 0.6}],
            "speeds": [0.5], "turns": [-0.5, 0, 0.5], "spread": 0.25})");
    Controller controller = rig.build(config);
    const auto d = named(controller, controller.step(Percept{}));
    CHECK(d.command == vehicles::WheelCommand{0.5, 0.5});
    CHECK(contribution(d, "b") == NamedDecision::Contribution{"b", 0.6, 0.0});
    CHECK(contribution(d, "a").weight == 1.0);
  }
}

TEST_CASE("voting: on a tie the first candidate wins", "[arbiters]") {
  Rig rig;
  // a: (1, 0) -> speed 0.5, turn -0.5; b: (0, 1) -> speed 0.5, turn +0.5; both activation 1.
  // Candidate -0.5 scores 1 + e^-8, candidate +0.5 scores e^-8 + 1: an exact tie.
  for (const char* turns : {"[-0.5, 0.5]", "[0.5, -0.5]"}) {
    CAPTURE(turns);
    Json config = Json::parse(R"({
      "behaviors": {
        "a": {"type": "mock", "left": 1.0, "right": 0.0},
        "b": {"type": "mock", "left": 0.0, "right": 1.0}
      }})");
    config["arbiter"] = Json::parse(R"({"type": "voting", "inputs": ["a", "b"], "speeds": [0.5]})");
    config["arbiter"]["turns"] = Json::parse(turns);
    Controller controller = rig.build(config);
    const auto d = named(controller, controller.step(Percept{}));
    const double first = Json::parse(turns)[0];
    // Candidate (0.5, t): left = 0.5 - t, right = 0.5 + t.
    CHECK_THAT(d.command.left, WithinAbs(0.5 - first, 1e-12));
    CHECK_THAT(d.command.right, WithinAbs(0.5 + first, 1e-12));
  }
}

// The contract of Arbitration: shares sum to 1 when anything is active. With a narrow spread
// every raw vote underflows to 0 in double; votes are scaled by the smallest distance, so the
// nearest candidate still wins with its voter's full share.
TEST_CASE("voting: an active decision has shares summing to 1 even when every vote underflows",
          "[arbiters]") {
  Rig rig;
  // a: (0.2, 0.4) -> speed 0.3, turn 0.1; the nearest default candidate (0.5, 0.2) is at
  // d^2 = 0.05, vote = exp(-0.05 / 2e-6) = 0 in double.
  Controller controller = rig.build(R"({
    "behaviors": {"a": {"type": "mock", "left": 0.2, "right": 0.4}},
    "arbiter": {"type": "voting", "inputs": ["a"], "spread": 0.001}})");
  const auto d = named(controller, controller.step(Percept{}));
  REQUIRE(d.activation == 1.0);
  CHECK_THAT(weightSum(d), WithinAbs(1.0, 1e-12));
  CHECK(d.winner == "a");
  // The nearest candidates are (0.5, 0) and (0.5, 0.2), both at d^2 = 0.05; the first listed,
  // (speed 0.5, turn 0), wins: left = right = 0.5.
  CHECK_THAT(d.command.left, WithinAbs(0.5, 1e-12));
  CHECK_THAT(d.command.right, WithinAbs(0.5, 1e-12));
}

// --- every arbiter with nothing active -----------------------------------------------------

TEST_CASE("every arbiter proposes nothing when all inputs are inactive", "[arbiters]") {
  Rig rig;
  for (const char* arbiter : {R"({"type": "subsumption", "layers": ["a", "b", "c"]})",
                              R"({"type": "weighted", "inputs": ["a", "b", "c"]})",
                              R"({"type": "winner_take_all", "inputs": ["a", "b", "c"]})",
                              R"({"type": "voting", "inputs": ["a", "b", "c"]})",
                              R"({"type": "state_machine", "initial": "s",
            "states": {"s": {"arbiter": {"type": "weighted", "inputs": ["a", "b", "c"]}}}})"}) {
    CAPTURE(arbiter);
    rig.log->clear();
    checkRow(rig, arbiter, {0, 0, 0, 0, 0, 0, "", 0, 0, 0});
    // Inactive inputs are still evaluated (and traced), once each.
    CHECK(rig.calls("a") == 1);
    CHECK(rig.calls("b") == 1);
    CHECK(rig.calls("c") == 1);
  }
}

TEST_CASE("a root threshold makes a weakly active controller stop", "[arbiters]") {
  Rig rig;
  Controller controller = rig.build(
      threeMocks(R"({"use": {"type": "subsumption", "layers": ["a", "b"]}, "threshold": 0.5})", 0.4,
                 0.0, 0.0));
  const auto d = named(controller, controller.step(Percept{}));
  CHECK(d.command == vehicles::WheelCommand{});
  CHECK(d.activation == 0.0);
  CHECK(d.winner.empty());
  CHECK(contribution(d, "a") == NamedDecision::Contribution{"a", 0.4, 0.0});
}

// --- per-input settings, nesting and evaluate-once ------------------------------------------

TEST_CASE("subsumption: a layer's threshold lets a lower layer through", "[arbiters]") {
  Rig rig;
  const char* arbiter =
      R"({"type": "subsumption", "layers": [{"use": "a", "threshold": 0.5}, "b", "c"]})";
  SECTION("a at 0.5 is not above its threshold") {
    checkRow(rig, arbiter, {0.5, 0.7, 0.0, 1.0, 0.0, 0.7, "b", 0, 1, 0});
  }
  SECTION("a at 0.51 is") {
    checkRow(rig, arbiter, {0.51, 0.7, 0.0, 0.2, 0.6, 0.51, "a", 1, 0, 0});
  }
}

TEST_CASE("nesting: an inline arbiter as a subsumption layer", "[arbiters]") {
  Rig rig;
  const char* arbiter = R"({"type": "subsumption", "layers": [
      {"type": "weighted", "inputs": [{"use": "a", "weight": 3}, "b"]}, "c"]})";
  SECTION("the fused layer is active: shares 0.6 / 0.4 of the whole") {
    // As in the weighted table: (0.52, 0.36), activation max(0.5, 1) = 1.
    checkRow(rig, arbiter, {0.5, 1.0, 1.0, 0.52, 0.36, 1.0, "a", 0.6, 0.4, 0.0});
  }
  SECTION("the fused layer is inactive: c") {
    checkRow(rig, arbiter, {0.0, 0.0, 0.3, -0.4, 0.4, 0.3, "c", 0.0, 0.0, 1.0});
  }
}

TEST_CASE("nesting: a named arbiter under behaviors, referenced by name", "[arbiters]") {
  Rig rig;
  Controller controller = rig.build(R"({
    "behaviors": {
      "a": {"type": "mock", "left": 0.2, "right": 0.6, "activation": 0.5},
      "b": {"type": "mock", "left": 1.0, "right": 0.0, "activation": 1.0},
      "c": {"type": "mock", "left": -0.4, "right": 0.4, "activation": 0.0},
      "fused": {"type": "weighted", "inputs": [{"use": "a", "weight": 3}, "b"]}
    },
    "arbiter": {"type": "subsumption", "layers": ["c", "fused"]}})");
  const auto d = named(controller, controller.step(Percept{}));
  CHECK_THAT(d.command.left, WithinAbs(0.52, 1e-12));
  CHECK_THAT(d.command.right, WithinAbs(0.36, 1e-12));
  CHECK(d.winner == "a");
  // The trace lists behaviours only (no entry for the arbiter "fused"), first-evaluated first.
  CHECK(names(d) == std::vector<std::string>{"c", "a", "b"});
  CHECK_THAT(contribution(d, "a").weight, WithinAbs(0.6, 1e-12));
  CHECK_THAT(contribution(d, "b").weight, WithinAbs(0.4, 1e-12));
  CHECK(contribution(d, "c") == NamedDecision::Contribution{"c", 0.0, 0.0});
  CHECK(controller.nodeNames() == std::vector<std::string>{"a", "b", "c", "fused", "/arbiter"});
}

TEST_CASE("an inline behaviour is named by its JSON pointer", "[arbiters]") {
  Rig rig;
  Controller controller = rig.build(R"({
    "arbiter": {"type": "subsumption",
                "layers": [{"type": "mock", "activation": 0.0}, {"type": "mock", "left": 0.3}]}})");
  const auto d = named(controller, controller.step(Percept{}));
  CHECK(d.winner == "/arbiter/layers/1");
  CHECK(d.command == vehicles::WheelCommand{0.3, 0.0});
  CHECK(rig.calls("/arbiter/layers/0") == 1);
  CHECK(rig.calls("/arbiter/layers/1") == 1);
}

TEST_CASE("each behaviour is evaluated exactly once per tick even when referenced twice",
          "[arbiters]") {
  Rig rig;
  // a referenced directly, again with weight 2, and inside a named subsumption that is itself
  // referenced twice. Every input is active with activation 1:
  // total = 1 (a) + 1 (both, a wins) + 2 (a, weight 2) + 1 (both) = 5, so a's share is
  // 1/5 + 1/5 + 2/5 + 1/5 = 1 and b's 0; the command is a's.
  Controller controller = rig.build(R"({
    "behaviors": {
      "a": {"type": "mock", "left": 0.2, "right": 0.6},
      "b": {"type": "mock", "left": 1.0, "right": 0.0},
      "both": {"type": "subsumption", "layers": ["a", "b"]}
    },
    "arbiter": {"type": "weighted",
                "inputs": ["a", "both", {"use": "a", "weight": 2}, {"use": "both"}]}})");
  for (int tick = 1; tick <= 3; ++tick) {
    CAPTURE(tick);
    Percept p;
    p.tick = static_cast<std::uint64_t>(tick);
    const auto d = named(controller, controller.step(p));
    CHECK(rig.calls("a") == tick);
    CHECK(rig.calls("b") == tick);
    // One trace entry per behaviour, merged.
    CHECK(names(d) == std::vector<std::string>{"a", "b"});
    CHECK_THAT(contribution(d, "a").weight, WithinAbs(1.0, 1e-12));
    CHECK(contribution(d, "b") == NamedDecision::Contribution{"b", 1.0, 0.0});
    CHECK_THAT(d.command.left, WithinAbs(0.2, 1e-12));
    CHECK_THAT(d.command.right, WithinAbs(0.6, 1e-12));
  }
}

// --- the arbitration trace ------------------------------------------------------------------

TEST_CASE("the trace names the winning layer at each tick", "[arbiters]") {
  Rig rig;
  Controller controller = rig.build(R"({
    "behaviors": {
      "avoid": {"type": "avoid_obstacles"},
      "flee": {"type": "fear", "sensor": "light"},
      "cruise": {"type": "cruise", "speed": 0.5, "activation": 0.1}
    },
    "arbiter": {"type": "subsumption", "layers": ["avoid", "flee", "cruise"]}})");
  struct Tick {
    double obstacle;  // proximity of ps7 (front-left)
    double light;     // light strength from the left
    std::string winner;
  };
  const std::vector<Tick> script = {{0.0, 0.0, "cruise"}, {0.8, 0.0, "avoid"},
                                    {0.8, 0.9, "avoid"},  {0.0, 0.9, "flee"},
                                    {0.0, 0.0, "cruise"}, {0.04, 0.0, "cruise"}};
  std::uint64_t tick = 0;
  for (const Tick& t : script) {
    CAPTURE(tick, t.obstacle, t.light);
    const Percept p = vt::PerceptBuilder()
                          .ring("proximity", kEpuckYaws)
                          .values("proximity", {0, 0, 0, 0, 0, 0, 0, t.obstacle})
                          .ring("light", kEpuckYaws)
                          .stimulus("light", std::numbers::pi / 2, t.light)
                          .tick(tick)
                          .time(0.032 * static_cast<double>(tick))
                          .build();
    ++tick;
    const auto d = named(controller, controller.step(p));
    CHECK(d.winner == t.winner);
    REQUIRE(names(d) == std::vector<std::string>{"avoid", "flee", "cruise"});
    for (const auto& c : d.contributions) {
      CAPTURE(c.behavior);
      CHECK(c.weight == (c.behavior == t.winner ? 1.0 : 0.0));
    }
    if (t.winner == "avoid") {
      // avoid_obstacles, ps7 = 0.8: left 0.54, right -0.42 (see test_behaviors).
      CHECK_THAT(d.command.left, WithinAbs(0.54, 1e-12));
      CHECK_THAT(d.command.right, WithinAbs(-0.42, 1e-12));
      CHECK(contribution(d, "avoid").activation == 0.8);
    } else if (t.winner == "cruise") {
      CHECK(d.command == vehicles::WheelCommand{0.5, 0.5});
      CHECK(d.activation == 0.1);
    } else {
      CHECK(d.command.left > d.command.right);  // fear turns away from the light on the left
    }
  }
}

TEST_CASE("Arbitration::winner and accumulate", "[arbiters]") {
  using vehicles::Arbitration;
  SECTION("winner: largest share, first on ties, empty when nothing has a share") {
    Arbitration r;
    r.contributions = {{7, 1.0, 0.25}, {8, 1.0, 0.375}, {9, 1.0, 0.375}};
    CHECK(r.winner() == 8);
    r.contributions = {{7, 1.0, 0.0}, {8, 0.5, 0.0}};
    CHECK(r.winner() == vehicles::kNoNode);
    CHECK(Arbitration{}.winner() == vehicles::kNoNode);
  }
  SECTION("accumulate scales by the share and merges entries of the same behaviour") {
    std::vector<Contribution> out = {{0, 0.2, 0.5}};
    Arbitration child;
    child.contributions = {{0, 0.6, 1.0}, {1, 0.3, 0.0}};
    vehicles::accumulate(out, child, 0.25);
    // 0: activation max(0.2, 0.6) = 0.6, weight 0.5 + 0.25 x 1 = 0.75; 1 appended at 0.
    REQUIRE(out.size() == 2);
    CHECK(out[0] == Contribution{0, 0.6, 0.75});
    CHECK(out[1] == Contribution{1, 0.3, 0.0});
  }
}

TEST_CASE("typical ranges: a nested inline node's unusual number is warned about at its pointer",
          "[arbiters]") {
  const vehicles::Registry registry = vehicles::builtinRegistry();
  const auto doc = vehicles::Json::parse(R"({"behaviors": {"w": {"type": "wander"}},
    "arbiter": {"type": "subsumption", "layers": [
      {"type": "wander", "period_s": 0.2}, {"use": {"type": "wander", "period_s": 5}}, "w"]}})");
  const auto warnings = vehicles::typicalRangeWarnings(doc, registry, "c.json");
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].pointer == "/arbiter/layers/0/period_s");
  CHECK(
      warnings[0].text().starts_with("c.json: at /arbiter/layers/0/period_s: warning: "
                                     "\"period_s\" is 0.2, outside its typical range 0.5 to 60"));
}
