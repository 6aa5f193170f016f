// The "curious" behaviour on percepts built by hand: it steers toward the light, loses interest
// after about interest_s close to it, proposes nothing while bored, and is curious again once
// its interest has recovered; reset() and a second instance start afresh.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "support.h"
#include "vehicles/core/errors.h"
#include "vehicles/testing.h"

using namespace vehicles;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;
using curious::testsupport::controller;
using curious::testsupport::kEpuckYaws;
using curious::testsupport::registries;

namespace {

constexpr double kDt = 0.032;
constexpr double kPi = std::numbers::pi;

// A ring like the e-puck's, made exactly symmetric (the e-puck's is not quite).
const std::vector<double> kSymmetricYaws = {0.3, 0.8, kPi / 2, 2.64, -2.64, -kPi / 2, -0.8, -0.3};

// The light seen from bearing_rad with the given strength, at time_s.
Percept light(double bearing_rad, double strength, double time_s = 0.0,
              const std::vector<double>& yaws = kEpuckYaws) {
  return testing::PerceptBuilder()
      .ring("light", yaws)
      .stimulus("light", bearing_rad, strength)
      .time(time_s)
      .build();
}

double strongest(const Percept& p) {
  const auto& v = p.group(Symbol("light")).value;
  return *std::max_element(v.begin(), v.end());
}

// interest_s 2, recovery_s 4, bored below 0.1, curious again at 0.9, close above 0.5: curious
// under subsumption, with a slow cruise to fall back on.
const char* kSeeker = R"({
  "behaviors": {
    "curious": {"type": "curious", "interest_s": 2, "recovery_s": 4, "bored_below": 0.1,
                "curious_above": 0.9, "close_above": 0.5},
    "cruise": {"type": "cruise", "speed": 0.2, "activation": 0.1}},
  "arbiter": {"type": "subsumption", "layers": ["curious", "cruise"]}})";

}  // namespace

TEST_CASE("curious turns toward a light on its left or right, and goes straight at one ahead") {
  Controller c = controller(R"({"behaviors": {"c": {"type": "curious"}}, "arbiter": "c"})");
  for (double bearing : {kPi / 2, kPi / 4, 0.0, -kPi / 4, -kPi / 2}) {
    c.reset();
    const Percept p = light(bearing, 0.3, 0.0, kSymmetricYaws);
    const Decision d = c.step(p);
    CAPTURE(bearing, d.command.left, d.command.right);
    // A left turn is a faster right wheel; the light's side wheel slows.
    if (bearing > 0) CHECK(d.command.right > d.command.left);
    if (bearing < 0) CHECK(d.command.left > d.command.right);
    if (bearing == 0) CHECK_THAT(d.command.left, WithinRel(d.command.right, 1e-12));
    // Fresh interest: the activation is the strongest reading.
    CHECK(d.activation == strongest(p));
  }
  // Mirror images command mirror images.
  c.reset();
  const Decision left = c.step(light(kPi / 3, 0.4, 0.0, kSymmetricYaws));
  c.reset();
  const Decision right = c.step(light(-kPi / 3, 0.4, 0.0, kSymmetricYaws));
  CHECK_THAT(left.command.left, WithinRel(right.command.right, 1e-9));
  CHECK_THAT(left.command.right, WithinRel(right.command.left, 1e-9));
}

TEST_CASE("curious loses interest after interest_s close to the light and recovers away from it") {
  Controller c = controller(kSeeker);
  const Percept close = light(0.0, 0.9);  // strongest reading 0.9 cos(0.3) > close_above
  const Percept far = light(0.0, 0.3);    // strongest reading < close_above
  const double s_close = strongest(close), s_far = strongest(far);
  REQUIRE(s_close > 0.5);
  REQUIRE(s_far < 0.5);

  // Close: activation = strongest x exp(-t / interest_s) until the interest falls below 0.1.
  std::uint64_t tick = 0;
  auto at = [&](Percept p) {
    p.time_s = kDt * static_cast<double>(tick);
    p.tick = tick++;
    return testing::named(c, c.step(p));
  };
  double interest = 1.0;
  while (true) {
    const double t = kDt * static_cast<double>(tick);
    interest = std::exp(-t / 2.0);
    const auto d = at(close);
    CAPTURE(t);
    if (interest < 0.1) {
      CHECK(d.winner == "cruise");  // bored: curious proposes nothing
      CHECK(d.contributions[0].activation == 0.0);
      break;
    }
    CHECK(d.winner == "curious");
    CHECK_THAT(d.activation, WithinRel(s_close * interest, 1e-9));
  }
  // About interest_s ln(1 / bored_below) close to it.
  CHECK_THAT(kDt * static_cast<double>(tick - 1),
             Catch::Matchers::WithinAbs(2.0 * std::log(10.0), kDt));

  // Still close: still bored, the interest keeps falling.
  for (int k = 0; k < 20; ++k) {
    interest *= std::exp(-kDt / 2.0);
    CHECK(at(close).winner == "cruise");
  }
  // Away: bored until 1 - (1 - interest) exp(-t / recovery_s) reaches 0.9, then curious with
  // activation = strongest x interest.
  int away = 0;
  while (true) {
    interest = 1.0 - (1.0 - interest) * std::exp(-kDt / 4.0);
    const auto d = at(far);
    ++away;
    CAPTURE(away, interest);
    if (interest >= 0.9) {
      CHECK(d.winner == "curious");
      CHECK_THAT(d.activation, WithinRel(s_far * interest, 1e-9));
      break;
    }
    CHECK(d.winner == "cruise");
    REQUIRE(away < 10000);
  }
  // It took about recovery_s ln((1 - i0) / 0.1), i0 the interest when it left: at least the
  // time to recover from 0.1 down to nothing.
  CHECK(kDt * away >= 4.0 * std::log(0.9 / 0.1) - kDt);
  // Curious again, it approaches the light again and its interest falls again.
  const auto back = at(close);
  CHECK(back.winner == "curious");
  CHECK_THAT(back.activation, WithinRel(s_close * interest * std::exp(-kDt / 2.0), 1e-9));
}

TEST_CASE("curious keeps its interest per instance, and reset() restores it") {
  Controller a = controller(kSeeker), b = controller(kSeeker);
  // Bore a: 10 s close.
  for (int k = 0; k <= static_cast<int>(10.0 / kDt); ++k) a.step(light(0.0, 0.9, kDt * k));
  CHECK(testing::named(a, a.step(light(0.0, 0.9, 10.1))).winner == "cruise");
  // b, built from the same document, was not: full interest.
  const Percept p = light(0.0, 0.9, 10.1);
  const auto fresh = testing::named(b, b.step(p));
  CHECK(fresh.winner == "curious");
  CHECK(fresh.activation == strongest(p));
  // Reset, a is as b was.
  a.reset();
  const auto restored = testing::named(a, a.step(p));
  CHECK(restored.winner == "curious");
  CHECK(restored.activation == strongest(p));

  // Two curious nodes in one controller, with different time constants, lose interest apart.
  Controller both = controller(R"({
    "behaviors": {"quick": {"type": "curious", "interest_s": 1},
                  "slow": {"type": "curious", "interest_s": 4}},
    "arbiter": {"type": "weighted", "inputs": ["quick", "slow"]}})");
  testing::NamedDecision d;
  for (int k = 0; k <= 50; ++k) d = testing::named(both, both.step(light(0.0, 0.9, kDt * k)));
  const double t = kDt * 50, s = strongest(p);
  REQUIRE(d.contributions.size() == 2);
  CHECK(d.contributions[0].behavior == "quick");
  CHECK_THAT(d.contributions[0].activation, WithinRel(s * std::exp(-t / 1.0), 1e-9));
  CHECK_THAT(d.contributions[1].activation, WithinRel(s * std::exp(-t / 4.0), 1e-9));
}

TEST_CASE("curious reads its own sensor group and proposes nothing at or below its threshold") {
  Controller c = controller(R"({"behaviors": {"c": {"type": "curious", "sensor": "lamp",
                                 "activation_threshold": 0.2}}, "arbiter": "c"})");
  CHECK(c.sensorGroups() == std::vector<std::string>{"lamp"});
  testing::PerceptBuilder b;
  b.ring("lamp", kEpuckYaws).stimulus("lamp", 0.5, 0.15);
  CHECK(c.step(b.build()).activation == 0.0);
  b.stimulus("lamp", 0.5, 0.6);
  CHECK(c.step(b.build()).activation > 0.2);
  // A percept without the group is an error naming it.
  CHECK_THROWS_WITH(c.step(light(0.0, 0.5)), Contains("lamp"));
}

TEST_CASE("curious's parameters are checked like a built-in's") {
  const TypeInfo* type = registries().types.find("curious");
  REQUIRE(type);
  CHECK(type->kind == NodeKind::Behavior);
  for (const char* name : {"interest_s", "recovery_s"}) {
    const ParamSpec* spec = type->param(name);
    REQUIRE(spec);
    CHECK(spec->min > 0.0);
    CHECK(spec->typical_max < spec->max);  // a typical range, for warnings
    CHECK_THAT(spec->doc, Contains(", s"));
  }
  CHECK_THROWS_WITH(controller(R"({"behaviors": {"c": {"type": "curious", "interest_s": 0}},
                                   "arbiter": "c"})"),
                    Contains("/behaviors/c/interest_s"));
  CHECK_THROWS_WITH(controller(R"({"behaviors": {"c": {"type": "curious", "interest": 3}},
                                   "arbiter": "c"})"),
                    Contains("did you mean \"interest_s\"?"));
  CHECK_THROWS_WITH(controller(R"({"behaviors": {"c": {"type": "curiuos"}}, "arbiter": "c"})"),
                    Contains("did you mean \"curious\"?"));
  CHECK_THROWS_WITH(controller(R"({"behaviors": {"c": {"type": "curious", "bored_below": 0.5,
                                   "curious_above": 0.4}}, "arbiter": "c"})"),
                    Contains("/behaviors/c/curious_above: expected a level at least bored_below "
                             "(0.5), found the number 0.4"));
}
