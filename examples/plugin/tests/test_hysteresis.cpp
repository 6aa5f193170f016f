// The "hysteresis" arbiter: winner-take-all that holds its winner for hold_s unless it becomes
// inactive. Its inputs are fear nodes on one-sensor groups a, b and c, whose activation is the
// group's reading, so that each tick's activations are set by hand.
#include <catch2/catch.hpp>
#include <cstdint>
#include <random>
#include <string>

#include "support.h"
#include "vehicles/testing.h"

using namespace vehicles;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using curious::testsupport::controller;

namespace {

// Readings of groups a, b, c at time_s.
Percept readings(double a, double b, double c, double time_s) {
  return testing::PerceptBuilder()
      .ring("a", {0.0})
      .ring("b", {0.0})
      .ring("c", {0.0})
      .values("a", {a})
      .values("b", {b})
      .values("c", {c})
      .time(time_s)
      .build();
}

// A controller of fear on a, b and c under the given arbiter.
Controller over(const std::string& arbiter) {
  return controller(R"({"behaviors": {"a": {"type": "fear", "sensor": "a"},
                                      "b": {"type": "fear", "sensor": "b"},
                                      "c": {"type": "fear", "sensor": "c"}},
                        "arbiter": )" +
                    arbiter + "}");
}

testing::NamedDecision step(Controller& c, double a, double b, double time_s, double cc = 0.0) {
  return testing::named(c, c.step(readings(a, b, cc, time_s)));
}

double shareOf(const testing::NamedDecision& d, const std::string& name) {
  for (const auto& c : d.contributions) {
    if (c.behavior == name) return c.weight;
  }
  FAIL("no contribution of " << name);
  return -1.0;
}

}  // namespace

TEST_CASE("hysteresis keeps its winner for hold_s, then the best active input wins") {
  Controller c = over(R"({"type": "hysteresis", "inputs": ["a", "b"], "hold_s": 1.0})");
  CHECK(step(c, 0.5, 0.3, 0.0).winner == "a");
  // b is stronger, but a holds the command until 1 s after it won.
  for (double t : {0.1, 0.5, 0.99}) {
    const auto d = step(c, 0.5, 0.8, t);
    CAPTURE(t);
    CHECK(d.winner == "a");
    CHECK(d.command == WheelCommand{0.5, 0.5});  // a's proposal, as it proposed it
    CHECK(d.activation == 0.5);
    // Contributions as the built-ins report them: every input, its activation, share 0 or 1.
    REQUIRE(d.contributions.size() == 2);
    CHECK(d.contributions[0] == testing::NamedDecision::Contribution{"a", 0.5, 1.0});
    CHECK(d.contributions[1] == testing::NamedDecision::Contribution{"b", 0.8, 0.0});
  }
  CHECK(step(c, 0.5, 0.8, 1.0).winner == "b");
  // Now b holds until 2 s.
  CHECK(step(c, 0.9, 0.8, 1.5).winner == "b");
  CHECK(step(c, 0.9, 0.8, 1.99).winner == "b");
  CHECK(step(c, 0.9, 0.8, 2.0).winner == "a");
  // Past its hold a winner that is still the best stays, and is replaced as soon as another is
  // better.
  CHECK(step(c, 0.9, 0.8, 5.0).winner == "a");
  CHECK(step(c, 0.7, 0.8, 5.032).winner == "b");
}

TEST_CASE(
    "hysteresis lets an inactive winner go at once, and proposes nothing when none is active") {
  Controller c = over(R"({"type": "hysteresis", "inputs": ["a", "b"], "hold_s": 10.0})");
  CHECK(step(c, 0.5, 0.3, 0.0).winner == "a");
  CHECK(step(c, 0.0, 0.3, 0.1).winner == "b");
  CHECK(step(c, 0.9, 0.3, 0.2).winner == "b");  // held from 0.1
  const auto none = step(c, 0.0, 0.0, 0.3);
  CHECK(none.winner.empty());
  CHECK(none.activation == 0.0);
  CHECK(none.command == WheelCommand{0.0, 0.0});
  CHECK(shareOf(none, "a") == 0.0);
  CHECK(shareOf(none, "b") == 0.0);
  CHECK(step(c, 0.2, 0.3, 0.4).winner == "b");
  // A threshold makes an input inactive below it: b's 0.3 no longer counts, and a takes over.
  Controller t = over(
      R"({"type": "hysteresis", "inputs": ["a", {"use": "b", "threshold": 0.4}], "hold_s": 10})");
  CHECK(step(t, 0.2, 0.5, 0.0).winner == "b");
  CHECK(step(t, 0.2, 0.3, 0.1).winner == "a");
}

TEST_CASE("hysteresis with hold_s 0 decides exactly as winner_take_all") {
  const std::string inputs = R"(["a", {"use": "b", "weight": 2}, {"use": "c", "threshold": 0.3}])";
  Controller h = over(R"({"type": "hysteresis", "hold_s": 0, "inputs": )" + inputs + "}");
  Controller w = over(R"({"type": "winner_take_all", "inputs": )" + inputs + "}");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int switches = 0;
  std::string last;
  for (int k = 0; k < 500; ++k) {
    // Often exactly 0 (inactive), sometimes ties (0.25 twice, b's weight doubling a 0.5).
    auto reading = [&] {
      const double x = u(rng);
      return x < 0.2 ? 0.0 : (x < 0.3 ? 0.25 : (x < 0.35 ? 0.5 : u(rng)));
    };
    const Percept p = readings(reading(), reading(), reading(), 0.032 * k);
    const auto dh = testing::named(h, h.step(p));
    const auto dw = testing::named(w, w.step(p));
    CAPTURE(k);
    CHECK(dh.winner == dw.winner);
    CHECK(dh.command == dw.command);
    CHECK(dh.activation == dw.activation);
    CHECK(dh.contributions == dw.contributions);
    switches += dh.winner != last;
    last = dh.winner;
  }
  CHECK(switches > 100);  // the sequence does make winner_take_all change its mind
}

TEST_CASE("hysteresis switches at most once per hold_s while its winner stays active") {
  const double hold_s = 0.5, dt = 0.032;
  Controller h = over(R"({"type": "hysteresis", "hold_s": 0.5, "inputs": ["a", "b", "c"]})");
  Controller w = over(R"({"type": "winner_take_all", "inputs": ["a", "b", "c"]})");
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.05, 1.0);  // always active
  std::string last, last_w;
  double since = 0.0;
  int switches = 0, switches_w = 0;
  for (int k = 0; k < 1000; ++k) {
    const double t = dt * k;
    const Percept p = readings(u(rng), u(rng), u(rng), t);
    const auto d = testing::named(h, h.step(p));
    const auto dw = testing::named(w, w.step(p));
    CAPTURE(k, t, since);
    if (k > 0 && d.winner != last) {
      CHECK(t - since >= hold_s - 1e-9);
      // It switches to what winner_take_all picks this tick.
      CHECK(d.winner == dw.winner);
      ++switches;
      since = t;
    }
    if (k > 0 && dw.winner != last_w) ++switches_w;
    last = d.winner;
    last_w = dw.winner;
  }
  CHECK(switches > 0);
  CHECK(switches <= static_cast<int>(1000 * dt / hold_s) + 1);
  CHECK(switches < switches_w);
}

TEST_CASE("hysteresis forgets its winner on reset() and when the clock goes back") {
  Controller c = over(R"({"type": "hysteresis", "inputs": ["a", "b"], "hold_s": 5})");
  CHECK(step(c, 0.5, 0.3, 0.0).winner == "a");
  CHECK(step(c, 0.5, 0.8, 0.1).winner == "a");
  c.reset();
  CHECK(step(c, 0.5, 0.8, 0.1).winner == "b");
  // A new run without reset: time 0 again.
  CHECK(step(c, 0.9, 0.8, 0.0).winner == "a");
}

TEST_CASE("hysteresis passes a nested arbiter's shares on, and is checked like a built-in") {
  Controller c = over(R"({"type": "hysteresis", "hold_s": 1,
                          "inputs": [{"use": {"type": "weighted", "inputs": ["a", "b"]}}, "c"]})");
  const auto d = step(c, 0.6, 0.2, 0.0, 0.5);  // the nested arbiter's activation 0.6 wins
  CHECK_THAT(shareOf(d, "a"), WithinAbs(0.75, 1e-12));
  CHECK_THAT(shareOf(d, "b"), WithinAbs(0.25, 1e-12));
  CHECK(shareOf(d, "c") == 0.0);
  CHECK(d.winner == "a");

  CHECK_THROWS_WITH(over(R"({"type": "hysteresis", "inputs": []})"), Contains("/arbiter/inputs"));
  CHECK_THROWS_WITH(over(R"({"type": "hysteresis", "inputs": ["a"], "hold_s": -1})"),
                    Contains("/arbiter/hold_s"));
  CHECK_THROWS_WITH(over(R"({"type": "hysteresis", "inputs": ["a", "d"]})"),
                    Contains("/arbiter/inputs/1"));
  CHECK_THROWS_WITH(over(R"({"type": "hysteresis", "inputs": ["a"], "hold": 1})"),
                    Contains("did you mean \"hold_s\"?"));
  CHECK_THROWS_WITH(over(R"({"type": "hysterisis", "inputs": ["a"]})"),
                    Contains("did you mean \"hysteresis\"?"));
}
