// Unit tests of the Braitenberg behaviours (fear, aggression, love, explorer, the general wiring
// with its transfer functions), obstacle avoidance, cruise and wander, on synthetic percepts.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "../epuck_ring.h"
#include "vehicles/behaviors/behaviors.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"
#include "vehicles/testing.h"

namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using vehicles::Json;
using vehicles::Percept;
using vehicles::Proposal;
using vehicles::testing::PerceptBuilder;
namespace vb = vehicles::behaviors;

constexpr double kPi = std::numbers::pi;
constexpr double kLeft = kPi / 2;    // bearing of a stimulus on the robot's left
constexpr double kRight = -kPi / 2;  // bearing of a stimulus on the robot's right

using vehicles::testsupport::kEpuckYaws;
constexpr double kRingRadius = 0.035;  // m

// Mean over the four left-side sensors of cos(yaw - pi/2), i.e. of sin(yaw) for ps4..ps7:
// (sin 2.6392 + sin 1.5708 + sin 0.7992 + sin 0.2992) / 4
//   = (0.481524 + 1.000000 + 0.716798 + 0.294756) / 4 = 0.623270.
// By the pose weights (each side averaged) this is a motor's drive for a unit stimulus on the
// left; the same for the right side gives (0.296284 + 0.717913 + 1.0 + 0.477312) / 4 = 0.622877.
constexpr double kSideDrive = 0.623270;
constexpr double kSideDriveRight = 0.622877;

vehicles::Registry behaviorRegistry() {
  vehicles::Registry registry;
  vb::registerBehaviors(registry);
  return registry;
}

// Builds one behaviour from a node object, the way a controller would.
std::unique_ptr<vehicles::Behavior> make(const Json& node) {
  static const vehicles::Registry registry = behaviorRegistry();
  const vehicles::Params params = registry.validate(node, vehicles::JsonPointer(), "under_test");
  return params.type().make_behavior(params);
}

Percept light(double bearing, double strength) {
  return PerceptBuilder()
      .ring("light", kEpuckYaws, kRingRadius)
      .stimulus("light", bearing, strength)
      .build();
}

Percept lightValues(const std::vector<double>& values) {
  return PerceptBuilder().ring("light", kEpuckYaws, kRingRadius).values("light", values).build();
}

Percept proximity(const std::vector<double>& values) {
  return PerceptBuilder()
      .ring("proximity", kEpuckYaws, kRingRadius)
      .values("proximity", values)
      .build();
}

double meanSpeed(const Proposal& p) { return 0.5 * (p.command.left + p.command.right); }

}  // namespace

// --- the Braitenberg presets ---------------------------------------------------------------

TEST_CASE("fear (2a) turns away from the light: the lit side's wheel runs faster", "[behaviors]") {
  auto fear = make({{"type", "fear"}});

  SECTION("light on the left: left wheel faster, the robot turns right") {
    const Proposal p = fear->step(light(kLeft, 1.0));
    // Uncrossed excitatory: left motor = mean of left sensors = 0.623270, right motor = 0.
    CHECK_THAT(p.command.left, WithinAbs(kSideDrive, 1e-5));
    CHECK_THAT(p.command.right, WithinAbs(0.0, 1e-12));
    CHECK(p.command.left > p.command.right);
  }
  SECTION("light on the right: right wheel faster, the robot turns left") {
    const Proposal p = fear->step(light(kRight, 1.0));
    CHECK_THAT(p.command.left, WithinAbs(0.0, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(kSideDriveRight, 1e-5));
    CHECK(p.command.right > p.command.left);
  }
  SECTION("light dead ahead: equal wheels") {
    // e-puck ring: left = (cos 0.7992 + cos 0.2992) / 4 = (0.697280 + 0.955573) / 4 = 0.413213,
    // right = (cos 0.3008 + cos 0.8008) / 4 = (0.955100 + 0.696133) / 4 = 0.412808: equal to
    // 4e-4, the ring's own asymmetry.
    const Proposal p = fear->step(light(0.0, 1.0));
    CHECK_THAT(p.command.left, WithinAbs(0.413213, 1e-5));
    CHECK_THAT(p.command.right, WithinAbs(0.412808, 1e-5));
    CHECK_THAT(p.command.left - p.command.right, WithinAbs(0.0, 1e-3));
    // On an exactly symmetric ring the wheels agree to rounding (the sides sum in opposite
    // orders).
    const Percept sym = PerceptBuilder()
                            .ring("light", {-0.3, -0.8, -1.5, 1.5, 0.8, 0.3}, kRingRadius)
                            .stimulus("light", 0.0, 1.0)
                            .build();
    const Proposal q = fear->step(sym);
    CHECK_THAT(q.command.left - q.command.right, WithinAbs(0.0, 1e-12));
    CHECK(q.command.left > 0.0);
  }
}

TEST_CASE("aggression (2b) turns toward the light and speeds up as it grows", "[behaviors]") {
  auto aggression = make({{"type", "aggression"}});

  SECTION("light on the left: right wheel faster, the robot turns left (toward)") {
    const Proposal p = aggression->step(light(kLeft, 1.0));
    // Crossed: the left sensors' mean 0.623270 drives the right motor.
    CHECK_THAT(p.command.left, WithinAbs(0.0, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(kSideDrive, 1e-5));
  }
  SECTION("light on the right: left wheel faster") {
    const Proposal p = aggression->step(light(kRight, 1.0));
    CHECK_THAT(p.command.left, WithinAbs(kSideDriveRight, 1e-5));
    CHECK_THAT(p.command.right, WithinAbs(0.0, 1e-12));
  }
  SECTION("mean wheel speed grows with the stimulus strength") {
    double previous = -1.0;
    for (double strength : {0.0, 0.2, 0.5, 0.8, 1.0}) {
      const double mean = meanSpeed(aggression->step(light(kLeft, strength)));
      // Linear transfer, no bias: mean = strength x 0.623270 / 2.
      CHECK_THAT(mean, WithinAbs(strength * kSideDrive / 2, 1e-5));
      CHECK(mean > previous);
      previous = mean;
    }
  }
}

TEST_CASE("love (3a) slows as the stimulus grows and turns toward it", "[behaviors]") {
  auto love = make({{"type", "love"}});

  SECTION("mean speed strictly decreasing over strengths 0.2, 0.5, 0.8") {
    // Uncrossed inhibitory, bias 1: left = 1 - s x 0.623270, right = 1, mean = 1 - 0.311635 s:
    // 0.937673, 0.844183, 0.750692.
    const double m2 = meanSpeed(love->step(light(kLeft, 0.2)));
    const double m5 = meanSpeed(love->step(light(kLeft, 0.5)));
    const double m8 = meanSpeed(love->step(light(kLeft, 0.8)));
    CHECK_THAT(m2, WithinAbs(0.937673, 1e-5));
    CHECK_THAT(m5, WithinAbs(0.844183, 1e-5));
    CHECK_THAT(m8, WithinAbs(0.750692, 1e-5));
    CHECK(m2 > m5);
    CHECK(m5 > m8);
  }
  SECTION("full speed with no stimulus") {
    const Proposal p = love->step(light(kLeft, 0.0));
    CHECK(p.command.left == 1.0);
    CHECK(p.command.right == 1.0);
  }
  SECTION("light on the left: right wheel faster, turns toward the source") {
    const Proposal p = love->step(light(kLeft, 0.8));
    // left = 1 - 0.8 x 0.623270 = 0.501384, right = 1.
    CHECK_THAT(p.command.left, WithinAbs(0.501384, 1e-5));
    CHECK_THAT(p.command.right, WithinAbs(1.0, 1e-12));
    CHECK(p.command.right > p.command.left);
  }
  SECTION("light on the right: left wheel faster") {
    const Proposal p = love->step(light(kRight, 0.8));
    CHECK(p.command.left > p.command.right);
  }
}

TEST_CASE("explorer (3b) slows near the stimulus and turns away from it", "[behaviors]") {
  auto explorer = make({{"type", "explorer"}});

  SECTION("slows as the stimulus grows") {
    // Crossed inhibitory, bias 1: mean = 1 - 0.311635 s.
    const double m2 = meanSpeed(explorer->step(light(kLeft, 0.2)));
    const double m8 = meanSpeed(explorer->step(light(kLeft, 0.8)));
    CHECK_THAT(m8, WithinAbs(0.750692, 1e-5));
    CHECK(m2 > m8);
    CHECK(m8 < 1.0);
  }
  SECTION("light on the left: left wheel faster, turns right (away)") {
    const Proposal p = explorer->step(light(kLeft, 0.8));
    // The left sensors inhibit the right motor: right = 1 - 0.8 x 0.623270 = 0.501384.
    CHECK_THAT(p.command.left, WithinAbs(1.0, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(0.501384, 1e-5));
  }
  SECTION("light on the right: right wheel faster") {
    const Proposal p = explorer->step(light(kRight, 0.8));
    CHECK(p.command.right > p.command.left);
  }
}

TEST_CASE("wiring activation is the strongest normalised value, above activation_threshold",
          "[behaviors]") {
  const std::vector<double> values = {0.1, 0.2, 0.7, 0.0, 0.0, 0.0, 0.3, 0.0};

  SECTION("0 with no stimulus") {
    for (const char* type : {"fear", "aggression", "love", "explorer", "wiring"}) {
      CAPTURE(type);
      CHECK(make({{"type", type}})->step(light(kLeft, 0.0)).activation == 0.0);
      CHECK_FALSE(make({{"type", type}})->step(light(kLeft, 0.0)).active());
    }
  }
  SECTION("the max normalised value otherwise") {
    CHECK(make({{"type", "fear"}})->step(lightValues(values)).activation == 0.7);
    CHECK(make({{"type", "love"}})->step(lightValues(values)).activation == 0.7);
  }
  SECTION("values above 1 count as 1") {
    CHECK(make({{"type", "fear"}})->step(lightValues({0, 0, 0, 0, 0, 0, 0, 3.0})).activation ==
          1.0);
  }
  SECTION("activation_threshold: active only when the max strictly exceeds it") {
    CHECK(make({{"type", "fear"}, {"activation_threshold", 0.7}})
              ->step(lightValues(values))
              .activation == 0.0);
    CHECK(make({{"type", "fear"}, {"activation_threshold", 0.69}})
              ->step(lightValues(values))
              .activation == 0.7);
    CHECK(make({{"type", "aggression"}, {"activation_threshold", 0.9}})
              ->step(lightValues(values))
              .activation == 0.0);
  }
  SECTION("the command is still computed below the threshold") {
    // fear, values above: left = (0 + 0 + 0.3 + 0) / 4 = 0.075, right = (0.1 + 0.2 + 0.7) / 4.
    const Proposal p =
        make({{"type", "fear"}, {"activation_threshold", 0.9}})->step(lightValues(values));
    CHECK_THAT(p.command.left, WithinAbs(0.075, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(0.25, 1e-12));
  }
}

// --- transfer functions --------------------------------------------------------------------

TEST_CASE("applyTransfer values at hand-computed points", "[behaviors]") {
  using vb::applyTransfer;
  using vb::Transfer;
  SECTION("linear is the identity") {
    CHECK(applyTransfer(Transfer::Linear, 0.0, 0.5, 10, 0.2) == 0.0);
    CHECK(applyTransfer(Transfer::Linear, 0.3, 0.5, 10, 0.2) == 0.3);
    CHECK(applyTransfer(Transfer::Linear, 1.0, 0.5, 10, 0.2) == 1.0);
  }
  SECTION("threshold is a step at center (inclusive)") {
    CHECK(applyTransfer(Transfer::Threshold, 0.49, 0.5, 10, 0.2) == 0.0);
    CHECK(applyTransfer(Transfer::Threshold, 0.5, 0.5, 10, 0.2) == 1.0);
    CHECK(applyTransfer(Transfer::Threshold, 0.9, 0.5, 10, 0.2) == 1.0);
    CHECK(applyTransfer(Transfer::Threshold, 0.0, 0.2, 10, 0.2) == 0.0);
    CHECK(applyTransfer(Transfer::Threshold, 0.25, 0.2, 10, 0.2) == 1.0);
  }
  SECTION("sigmoid is 0.5 at center, 1 / (1 + e^-1) one unit of 1/slope above") {
    CHECK_THAT(applyTransfer(Transfer::Sigmoid, 0.5, 0.5, 10, 0.2), WithinAbs(0.5, 1e-15));
    // slope 10, s - center = 0.1: 1 / (1 + exp(-1)) = 0.7310585786.
    CHECK_THAT(applyTransfer(Transfer::Sigmoid, 0.6, 0.5, 10, 0.2), WithinAbs(0.7310585786, 1e-9));
    // s - center = -0.1: 1 / (1 + e) = 0.2689414214.
    CHECK_THAT(applyTransfer(Transfer::Sigmoid, 0.4, 0.5, 10, 0.2), WithinAbs(0.2689414214, 1e-9));
    // center 0.3, slope 20, s = 0.4: 1 / (1 + exp(-2)) = 0.8807970780.
    CHECK_THAT(applyTransfer(Transfer::Sigmoid, 0.4, 0.3, 20, 0.2), WithinAbs(0.8807970780, 1e-9));
  }
  SECTION("bell peaks at 1 at center and is exp(-1/2) one width away") {
    CHECK_THAT(applyTransfer(Transfer::Bell, 0.5, 0.5, 10, 0.2), WithinAbs(1.0, 1e-15));
    // (0.2)^2 / (2 x 0.2^2) = 0.5: exp(-0.5) = 0.6065306597, on both sides.
    CHECK_THAT(applyTransfer(Transfer::Bell, 0.7, 0.5, 10, 0.2), WithinAbs(0.6065306597, 1e-9));
    CHECK_THAT(applyTransfer(Transfer::Bell, 0.3, 0.5, 10, 0.2), WithinAbs(0.6065306597, 1e-9));
    // (0.3)^2 / 0.08 = 1.125: exp(-1.125) = 0.3246524674.
    CHECK_THAT(applyTransfer(Transfer::Bell, 0.8, 0.5, 10, 0.2), WithinAbs(0.3246524674, 1e-9));
  }
}

TEST_CASE("a wiring with transfer bell (vehicle 4) drives non-monotonically in the stimulus",
          "[behaviors]") {
  auto vehicle4 = make(
      {{"type", "wiring"}, {"transfer", "bell"}, {"center", 0.5}, {"width", 0.2}, {"gain", 1.0}});
  // Every sensor at s: each motor = mean over its side of bell(s) = bell(s).
  auto drive = [&](double s) {
    return vehicle4->step(lightValues(std::vector<double>(8, s))).command.left;
  };
  // bell(0.2) = bell(0.8) = exp(-0.09 / 0.08) = 0.3246524674; bell(0.5) = 1.
  const double low = drive(0.2), peak = drive(0.5), high = drive(0.8);
  CHECK_THAT(low, WithinAbs(0.3246524674, 1e-9));
  CHECK_THAT(peak, WithinAbs(1.0, 1e-12));
  CHECK_THAT(high, WithinAbs(0.3246524674, 1e-9));
  CHECK(peak > low);
  CHECK(peak > high);  // more stimulus, less drive: not monotonic
  // The activation still follows the stimulus, monotonically.
  CHECK(vehicle4->step(lightValues(std::vector<double>(8, 0.8))).activation == 0.8);
}

TEST_CASE("wiring with transfer threshold and sigmoid through the registry", "[behaviors]") {
  // Threshold at 0.5: sensors below drive nothing. Fear-like uncrossed wiring, values on the left
  // ps5 = 0.6 (counts), ps6 = 0.4 (does not): left = (0 + 1 + 0 + 0) / 4 = 0.25.
  auto step_fn = make({{"type", "wiring"}, {"transfer", "threshold"}, {"center", 0.5}});
  const Proposal p = step_fn->step(lightValues({0, 0, 0, 0, 0, 0.6, 0.4, 0}));
  CHECK_THAT(p.command.left, WithinAbs(0.25, 1e-12));
  CHECK_THAT(p.command.right, WithinAbs(0.0, 1e-12));

  // Sigmoid at center 0.5 slope 10: all-zero sensors still drive 1 / (1 + e^5) = 0.0066928509.
  auto sig = make({{"type", "wiring"}, {"transfer", "sigmoid"}});
  const Proposal q = sig->step(lightValues(std::vector<double>(8, 0.0)));
  CHECK_THAT(q.command.left, WithinAbs(0.0066928509, 1e-9));
  CHECK(q.activation == 0.0);
}

// --- explicit weights and poses ------------------------------------------------------------

TEST_CASE("explicit 2 x 8 weights are used as given", "[behaviors]") {
  const Json weights = {{1.0, 0, 0, 0, 0, 0, 0, 0.5}, {0, -1.0, 0, 0, 0, 0, 0, 0}};
  const std::vector<double> values = {0.2, 0.4, 0, 0, 0, 0, 0, 0.6};
  // left  = bias + gain (1 x 0.2 + 0.5 x 0.6) = 0.1 + 0.5 x 0.5 = 0.35
  // right = bias + gain (-1 x 0.4)            = 0.1 - 0.5 x 0.4 = -0.1
  SECTION("general wiring") {
    auto w = make({{"type", "wiring"}, {"weights", weights}, {"gain", 0.5}, {"bias", 0.1}});
    const Proposal p = w->step(lightValues(values));
    CHECK_THAT(p.command.left, WithinAbs(0.35, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(-0.1, 1e-12));
    CHECK(p.activation == 0.6);
  }
  SECTION("crossed and excitatory do not alter explicit weights") {
    auto w = make({{"type", "wiring"},
                   {"weights", weights},
                   {"gain", 0.5},
                   {"bias", 0.1},
                   {"crossed", true},
                   {"excitatory", false}});
    const Proposal p = w->step(lightValues(values));
    CHECK_THAT(p.command.left, WithinAbs(0.35, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(-0.1, 1e-12));
  }
  SECTION("a preset (aggression) with weights uses them too") {
    auto w = make({{"type", "aggression"}, {"weights", weights}, {"gain", 0.5}, {"bias", 0.1}});
    const Proposal p = w->step(lightValues(values));
    CHECK_THAT(p.command.left, WithinAbs(0.35, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(-0.1, 1e-12));
  }
  SECTION("constructed directly") {
    vb::WiringDef def;
    def.weights =
        std::vector<std::vector<double>>{{1.0, 0, 0, 0, 0, 0, 0, 0.5}, {0, -1.0, 0, 0, 0, 0, 0, 0}};
    def.gain = 0.5;
    def.bias = 0.1;
    vb::Wiring w(def);
    const Proposal p = w.step(lightValues(values));
    CHECK_THAT(p.command.left, WithinAbs(0.35, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(-0.1, 1e-12));
    CHECK(w.sensorGroups() == std::vector<std::string>{"light"});
  }
}

TEST_CASE("percepts that do not fit a wiring raise PerceptError", "[behaviors]") {
  SECTION("weights with the wrong number of columns for the group") {
    auto w = make({{"type", "wiring"}, {"weights", {{1, 0, 0}, {0, 0, 1}}}});
    CHECK_THROWS_AS(w->step(lightValues(std::vector<double>(8, 0.5))), vehicles::PerceptError);
    CHECK_THROWS_WITH(w->step(lightValues(std::vector<double>(8, 0.5))),
                      Contains("\"light\"") && Contains("8"));
  }
  SECTION("a group without poses (y_m empty) and no weights") {
    Percept p = lightValues(std::vector<double>(8, 0.5));
    p.groups["light"].y_m.clear();
    auto fear = make({{"type", "fear"}});
    CHECK_THROWS_AS(fear->step(p), vehicles::PerceptError);
    CHECK_THROWS_WITH(fear->step(p), Contains("y_m"));
    // With explicit weights the poses are not needed.
    auto w = make({{"type", "wiring"},
                   {"weights", {std::vector<double>(8, 0.25), std::vector<double>(8, 0.0)}}});
    CHECK_THAT(w->step(p).command.left, WithinAbs(1.0, 1e-12));  // 8 x 0.25 x 0.5 = 1
  }
  SECTION("a missing group, named in the message") {
    auto fear = make({{"type", "fear"}, {"sensor", "heat"}});
    CHECK_THROWS_AS(fear->step(light(kLeft, 1.0)), vehicles::PerceptError);
    CHECK_THROWS_WITH(fear->step(light(kLeft, 1.0)), Contains("\"heat\""));
    auto avoid = make({{"type", "avoid_obstacles"}});
    CHECK_THROWS_AS(avoid->step(light(kLeft, 1.0)), vehicles::PerceptError);
    CHECK_THROWS_WITH(avoid->step(light(kLeft, 1.0)), Contains("\"proximity\""));
  }
}

// Weights given in C++ (the JSON registry checks them earlier) are checked at step time.
TEST_CASE("directly constructed wiring with malformed weights raises PerceptError", "[behaviors]") {
  const Percept p = lightValues(std::vector<double>(8, 0.5));
  SECTION("ragged rows: row 0 fits, row 1 is short") {
    vb::WiringDef def;
    def.weights = std::vector<std::vector<double>>{std::vector<double>(8, 1.0), {1.0, 1.0}};
    vb::Wiring w(def);
    CHECK_THROWS_AS(w.step(p), vehicles::PerceptError);
  }
  SECTION("no rows at all") {
    vb::WiringDef def;
    def.weights.emplace();  // present, with no rows (not "= {}": GCC 12 warns falsely there)
    vb::Wiring w(def);
    CHECK_THROWS_AS(w.step(p), vehicles::PerceptError);
  }
}

TEST_CASE("poseWeights averages each side, signs by excitatory, swaps rows when crossed",
          "[behaviors]") {
  const vehicles::SensorGroup g =
      PerceptBuilder().ring("light", kEpuckYaws, kRingRadius).build().group("light");
  auto sum = [](const std::vector<double>& row) {
    double s = 0;
    for (double v : row) s += v;
    return s;
  };
  for (bool excitatory : {true, false}) {
    CAPTURE(excitatory);
    const double sign = excitatory ? 1.0 : -1.0;
    const auto w = vb::poseWeights(g, false, excitatory, "light");
    REQUIRE(w.size() == 2);
    REQUIRE(w[0].size() == 8);
    REQUIRE(w[1].size() == 8);
    CHECK_THAT(sum(w[0]), WithinAbs(sign, 1e-12));
    CHECK_THAT(sum(w[1]), WithinAbs(sign, 1e-12));
    // Uncrossed: the left motor reads ps4..ps7 (y > 0) at 1/4 each, the right motor ps0..ps3.
    for (std::size_t j = 0; j < 8; ++j) {
      CAPTURE(j);
      CHECK(w[0][j] == (j >= 4 ? sign * 0.25 : 0.0));
      CHECK(w[1][j] == (j < 4 ? sign * 0.25 : 0.0));
    }
    const auto x = vb::poseWeights(g, true, excitatory, "light");
    CHECK(x[0] == w[1]);
    CHECK(x[1] == w[0]);
  }
  SECTION("a centred sensor counts half to each side") {
    // yaws 0.5 (left), 0 (centre, y snapped to 0), -0.5 (right): left membership 1, 0.5, 0,
    // n_left = 1.5 -> row 0 = (1/1.5, 0.5/1.5, 0) = (2/3, 1/3, 0); row 1 mirrored.
    const vehicles::SensorGroup c =
        PerceptBuilder().ring("light", {0.5, 0.0, -0.5}).build().group("light");
    const auto w = vb::poseWeights(c, false, true, "light");
    CHECK_THAT(w[0][0], WithinAbs(2.0 / 3, 1e-12));
    CHECK_THAT(w[0][1], WithinAbs(1.0 / 3, 1e-12));
    CHECK_THAT(w[0][2], WithinAbs(0.0, 1e-12));
    CHECK_THAT(w[1][0], WithinAbs(0.0, 1e-12));
    CHECK_THAT(w[1][1], WithinAbs(1.0 / 3, 1e-12));
    CHECK_THAT(w[1][2], WithinAbs(2.0 / 3, 1e-12));
  }
  SECTION("missing poses") {
    vehicles::SensorGroup bare;
    bare.value.assign(3, 0.0);
    CHECK_THROWS_AS(vb::poseWeights(bare, false, true, "ir"), vehicles::PerceptError);
    CHECK_THROWS_WITH(vb::poseWeights(bare, false, true, "ir"), Contains("\"ir\""));
  }
}

// --- obstacle avoidance --------------------------------------------------------------------

TEST_CASE("avoid_obstacles yields when nothing is near", "[behaviors]") {
  auto avoid = make({{"type", "avoid_obstacles"}});
  SECTION("all zeros") {
    const Proposal p = avoid->step(proximity(std::vector<double>(8, 0.0)));
    CHECK(p.activation == 0.0);
    CHECK_FALSE(p.active());
    CHECK(p == Proposal{});
  }
  SECTION("all at or below activation_threshold (0.05)") {
    CHECK_FALSE(avoid->step(proximity(std::vector<double>(8, 0.04))).active());
    CHECK_FALSE(avoid->step(proximity(std::vector<double>(8, 0.05))).active());
    CHECK(avoid->step(proximity(std::vector<double>(8, 0.06))).active());
  }
  SECTION("a raised activation_threshold") {
    auto picky = make({{"type", "avoid_obstacles"}, {"activation_threshold", 0.5}});
    CHECK_FALSE(picky->step(proximity({0, 0, 0, 0, 0, 0, 0, 0.5})).active());
    CHECK(picky->step(proximity({0, 0, 0, 0, 0, 0, 0, 0.51})).activation == 0.51);
  }
}

TEST_CASE("avoid_obstacles turns away from the nearer side", "[behaviors]") {
  auto avoid = make({{"type", "avoid_obstacles"}});  // gain 0.6, speed 0.3
  SECTION("obstacle front-left: turns right (left wheel faster)") {
    // ps7 (yaw 0.2992) = 0.8, ps6 = 0.4: L = 0.8, R = 0, F = 0.8. turn = 0.6 x 0.8 = 0.48,
    // forward = 0.3 x (1 - 0.8) = 0.06 -> left 0.54, right -0.42.
    const Proposal p = avoid->step(proximity({0, 0, 0, 0, 0, 0, 0.4, 0.8}));
    CHECK_THAT(p.command.left, WithinAbs(0.54, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(-0.42, 1e-12));
    CHECK(p.activation == 0.8);
  }
  SECTION("obstacle front-right: turns left (right wheel faster)") {
    const Proposal p = avoid->step(proximity({0.8, 0.4, 0, 0, 0, 0, 0, 0}));
    CHECK_THAT(p.command.left, WithinAbs(-0.42, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(0.54, 1e-12));
  }
  SECTION("both front sensors, left stronger: turns right by gain x nearest") {
    // L = 0.7, R = 0.3, F = 0.7: turn = 0.6 x 0.7 = 0.42 away from the left,
    // forward = 0.3 x (1 - 0.7) = 0.09 -> left 0.51, right -0.33.
    const Proposal p = avoid->step(proximity({0.3, 0, 0, 0, 0, 0, 0, 0.7}));
    CHECK_THAT(p.command.left, WithinAbs(0.51, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(-0.33, 1e-12));
  }
  SECTION("head-on symmetric obstacle: still turns, not stuck") {
    // L = R = 0.7: a tie turns right, turn = gain x F = 0.42;
    // forward 0.09 -> left 0.51, right -0.33.
    const Proposal p = avoid->step(proximity({0.7, 0, 0, 0, 0, 0, 0, 0.7}));
    CHECK_THAT(p.command.left, WithinAbs(0.51, 1e-12));
    CHECK_THAT(p.command.right, WithinAbs(-0.33, 1e-12));
    CHECK(p.command.left != p.command.right);
    // Also with a synthetic stimulus dead ahead (nearly symmetric on the e-puck ring).
    const Percept ahead = PerceptBuilder()
                              .ring("proximity", kEpuckYaws, kRingRadius)
                              .stimulus("proximity", 0.0, 0.9)
                              .build();
    const Proposal q = avoid->step(ahead);
    CHECK(q.active());
    CHECK(std::abs(q.command.left - q.command.right) > 0.5);
  }
  SECTION("rear-only obstacle (|yaw| > pi/2) is ignored with the default field of view") {
    // ps3 (yaw -2.6440) and ps4 (yaw 2.6392) face backwards.
    CHECK_FALSE(avoid->step(proximity({0, 0, 0, 0.9, 0.9, 0, 0, 0})).active());
    CHECK_FALSE(avoid->step(proximity({0, 0, 0, 0.9, 0, 0, 0, 0})).active());
    vb::AvoidObstacles direct{vb::AvoidObstaclesDef{}};
    CHECK_FALSE(direct.step(proximity({0, 0, 0, 0.9, 0.9, 0, 0, 0})).active());
    // A full field of view sees them.
    auto all_round = make({{"type", "avoid_obstacles"}, {"field_of_view_rad", 2 * kPi}});
    CHECK(all_round->step(proximity({0, 0, 0, 0.9, 0, 0, 0, 0})).activation == 0.9);
  }
}

// The e-puck's side sensors ps2/ps5 sit at |yaw| = 1.5708, 3.7e-6 over pi/2: the default field
// of view (kDefaultFieldOfViewRad, the same for the struct and the registry) includes them.
TEST_CASE("avoid_obstacles keeps its turn direction until the way is clear", "[behaviors]") {
  auto avoid = make({{"type", "avoid_obstacles"}});  // gain 0.6, speed 0.3, threshold 0.05
  // Obstacle front-left first: it turns right (left wheel faster).
  CHECK(avoid->step(proximity({0, 0, 0, 0, 0, 0, 0, 0.5})).command.left > 0.1);
  // Now the right side is nearer, but it keeps turning right: L = 0.2, R = 0.6, F = 0.6,
  // turn = 0.6 x 0.6 = 0.36 right, forward 0.3 x 0.4 = 0.12 -> left 0.48, right -0.24.
  Proposal p = avoid->step(proximity({0.6, 0, 0, 0, 0, 0, 0, 0.2}));
  CHECK_THAT(p.command.left, WithinAbs(0.48, 1e-12));
  CHECK_THAT(p.command.right, WithinAbs(-0.24, 1e-12));
  // Once nothing is in view it chooses afresh: the right side now turns it left.
  CHECK_FALSE(avoid->step(proximity(std::vector<double>(8, 0.0))).active());
  p = avoid->step(proximity({0.6, 0, 0, 0, 0, 0, 0, 0.2}));
  CHECK_THAT(p.command.left, WithinAbs(-0.24, 1e-12));
  CHECK_THAT(p.command.right, WithinAbs(0.48, 1e-12));
  // reset() forgets the direction too.
  avoid->step(proximity({0, 0, 0, 0, 0, 0, 0, 0.5}));
  avoid->reset();
  CHECK(avoid->step(proximity({0.6, 0, 0, 0, 0, 0, 0, 0.2})).command.right > 0.1);
}

TEST_CASE("avoid_obstacles slowdown scales the braking", "[behaviors]") {
  // slowdown 4, F = 0.2: forward = 0.3 x max(0, 1 - 0.8) = 0.06; turn = 0.6 x 0.2 = 0.12.
  auto avoid = make({{"type", "avoid_obstacles"}, {"slowdown", 4.0}});
  const Proposal p = avoid->step(proximity({0, 0, 0, 0, 0, 0, 0, 0.2}));
  CHECK_THAT(p.command.left, WithinAbs(0.18, 1e-12));
  CHECK_THAT(p.command.right, WithinAbs(-0.06, 1e-12));
  // slowdown 10 at F = 0.2 would give a negative forward: it stops instead.
  auto hard = make({{"type", "avoid_obstacles"}, {"slowdown", 10.0}});
  const Proposal q = hard->step(proximity({0, 0, 0, 0, 0, 0, 0, 0.2}));
  CHECK_THAT(q.command.left + q.command.right, WithinAbs(0.0, 1e-12));
}

TEST_CASE("avoid_obstacles: the default field of view includes the side sensors", "[behaviors]") {
  const Percept side = proximity({0, 0, 0, 0, 0, 0.9, 0, 0});  // ps5, yaw 1.5708
  vb::AvoidObstacles direct{vb::AvoidObstaclesDef{}};
  auto registered = make({{"type", "avoid_obstacles"}});
  const Proposal d = direct.step(side);
  CHECK(d == registered->step(side));
  CHECK(d.activation == 0.9);
  CHECK(d.command.left > d.command.right);  // obstacle on the left: turns right
}

// --- cruise and wander ---------------------------------------------------------------------

TEST_CASE("cruise proposes a constant command and activation", "[behaviors]") {
  vb::Cruise cruise(0.5, 0.1);
  const Proposal a = cruise.step(light(kLeft, 1.0));
  const Proposal b = cruise.step(PerceptBuilder().time(42.0).tick(7).robot(3).build());
  CHECK(a == Proposal{{0.5, 0.5}, 0.1});
  CHECK(b == a);
  // Registry defaults: speed 0.5, activation 1.
  auto registered = make({{"type", "cruise"}});
  CHECK(registered->step(Percept{}) == Proposal{{0.5, 0.5}, 1.0});
  CHECK(make({{"type", "cruise"}, {"speed", -0.2}, {"activation", 0.3}})->step(Percept{}) ==
        Proposal{{-0.2, -0.2}, 0.3});
}

TEST_CASE("wander is reproducible for a seed and differs between seeds and robots", "[behaviors]") {
  auto at = [](std::uint64_t seed, int robot, double t) {
    return PerceptBuilder().seed(seed).robot(robot).time(t).build();
  };
  auto wander = make({{"type", "wander"}});
  auto twin = make({{"type", "wander"}});
  auto reseeded = make({{"type", "wander"}, {"seed", 7}});

  SECTION("same percept seed, robot and time: bit-identical proposals") {
    for (double t : {0.0, 0.37, 1.5, 12.25}) {
      CAPTURE(t);
      const Proposal p = wander->step(at(5, 2, t));
      CHECK(wander->step(at(5, 2, t)) == p);  // again, same instance
      CHECK(twin->step(at(5, 2, t)) == p);    // another instance
    }
  }
  SECTION("differs between percept seeds, robots and its own seed parameter") {
    const Proposal base = wander->step(at(5, 2, 0.37));
    CHECK_FALSE(wander->step(at(6, 2, 0.37)) == base);
    CHECK_FALSE(wander->step(at(5, 3, 0.37)) == base);
    CHECK_FALSE(reseeded->step(at(5, 2, 0.37)) == base);
  }
  SECTION("forward speed constant, turn bounded by max_turn") {
    auto narrow = make({{"type", "wander"}, {"max_turn", 0.1}, {"speed", 0.2}});
    double largest = 0.0;
    for (int i = 0; i < 400; ++i) {
      const Proposal p = narrow->step(at(static_cast<std::uint64_t>(i % 7), i % 3, 0.173 * i));
      const double turn = 0.5 * (p.command.right - p.command.left);
      CHECK_THAT(meanSpeed(p), WithinAbs(0.2, 1e-12));
      CHECK(std::abs(turn) <= 0.1 + 1e-12);
      largest = std::max(largest, std::abs(turn));
      CHECK(p.activation == 1.0);
    }
    CHECK(largest > 0.05);  // it does turn
  }
  SECTION("continuous in time, including across period boundaries") {
    // The turn rate changes by at most 2 max_turn per period: 0.6 per s with the defaults.
    for (double t : {0.2, 0.999999, 1.0, 3.5, 9.999999}) {
      CAPTURE(t);
      const Proposal a = wander->step(at(5, 2, t));
      const Proposal b = wander->step(at(5, 2, t + 1e-6));
      CHECK_THAT(a.command.left - b.command.left, WithinAbs(0.0, 1e-5));
      CHECK_THAT(a.command.right - b.command.right, WithinAbs(0.0, 1e-5));
    }
  }
  SECTION("varies over time") {
    CHECK_FALSE(wander->step(at(5, 2, 0.5)) == wander->step(at(5, 2, 2.5)));
  }
}

// --- clamping ------------------------------------------------------------------------------

TEST_CASE("every behaviour clamps its command to the unit range with large gains", "[behaviors]") {
  const Percept lit = light(kLeft, 1.0);
  auto inRange = [](const Proposal& p) {
    return p.command.left >= -1.0 && p.command.left <= 1.0 && p.command.right >= -1.0 &&
           p.command.right <= 1.0;
  };
  // fear gain 10: left = 10 x 0.623270 = 6.23 -> 1.
  const Proposal fear = make({{"type", "fear"}, {"gain", 10.0}})->step(lit);
  CHECK(fear.command.left == 1.0);
  CHECK(fear.command.right == 0.0);
  // aggression gain 10: right -> 1.
  CHECK(make({{"type", "aggression"}, {"gain", 10.0}})->step(lit).command.right == 1.0);
  // love gain 10: left = 1 - 6.23 -> -1.
  const Proposal love = make({{"type", "love"}, {"gain", 10.0}})->step(lit);
  CHECK(love.command.left == -1.0);
  CHECK(love.command.right == 1.0);
  // explorer gain 10: right = 1 - 6.23 -> -1.
  CHECK(make({{"type", "explorer"}, {"gain", 10.0}})->step(lit).command.right == -1.0);
  // negative gain, wiring: left = -10 x 0.623 -> -1.
  CHECK(make({{"type", "wiring"}, {"gain", -10.0}})->step(lit).command.left == -1.0);
  // explicit weights of 100: 100 x 8 x 0.5 -> 1 and -1.
  const Proposal heavy =
      make({{"type", "wiring"},
            {"weights", {std::vector<double>(8, 100.0), std::vector<double>(8, -100.0)}},
            {"gain", 10.0}})
          ->step(lightValues(std::vector<double>(8, 0.5)));
  CHECK(heavy.command.left == 1.0);
  CHECK(heavy.command.right == -1.0);
  // avoid gain 10: turn = 10 x 0.8 = 8 -> left 1, right -1.
  const Proposal avoid = make({{"type", "avoid_obstacles"}, {"gain", 10.0}})
                             ->step(proximity({0, 0, 0, 0, 0, 0, 0, 0.8}));
  CHECK(avoid.command.left == 1.0);
  CHECK(avoid.command.right == -1.0);
  // wander speed 1, max_turn 1: speed +- turn may reach 2 before clamping.
  auto wild = make({{"type", "wander"}, {"speed", 1.0}, {"max_turn", 1.0}});
  for (int i = 0; i < 50; ++i) {
    CHECK(inRange(wild->step(PerceptBuilder().seed(3).time(0.31 * i).build())));
  }
  CHECK(inRange(fear));
  CHECK(inRange(love));
}
