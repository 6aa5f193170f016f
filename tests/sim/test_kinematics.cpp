// Kinematics against closed forms, collisions, invariants under abuse and the golden-hash
// determinism check.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>

#include "sim_support.h"
#include "vehicles/builtins.h"
#include "vehicles/core/random.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/sim/world.h"

using namespace vehicles;
using namespace vehicles::sim;
using Catch::Matchers::WithinAbs;
using vehicles::simtest::pointBoxDistance;

namespace {

constexpr double kPi = std::numbers::pi;

// An e-puck body with no sensors: kinematics and collisions only.
std::shared_ptr<const RobotModel> bareModel() {
  RobotModel m;
  m.name = "bare e-puck";  // radius 0.037, wheel 0.02, axle 0.052, 6.28 rad/s: the defaults
  return std::make_shared<const RobotModel>(m);
}

Controller idle() {
  static const Registry registry = builtinRegistry();
  return Controller::fromJson(
      Json::parse(R"({"behaviors": {"c": {"type": "cruise", "speed": 0}}, "arbiter": "c"})"),
      registry);
}

// Steps with an injected command.
// One step in which every robot i is commanded command(i) instead of what it decided.
template <class Command>
void stepCommanded(World& world, Command command) {
  world.sense();
  world.decide();
  for (int i = 0; i < static_cast<int>(world.robotCount()); ++i) world.setCommand(i, command(i));
  world.act();
}

// steps steps with robot commanded `command` (the others as they decide).
void drive(World& world, int robot, WheelCommand command, int steps) {
  for (int k = 0; k < steps; ++k) {
    stepCommanded(world,
                  [&](int i) { return i == robot ? command : world.robot(i).decision.command; });
  }
}

World openWorld(double size_m = 20.0) {
  WorldDef def;
  def.width_m = def.height_m = size_m;
  return World(def);
}

}  // namespace

TEST_CASE("a straight line at half speed", "[kinematics]") {
  World w = openWorld();
  w.addRobot(bareModel(), {10.0, 10.0, kPi / 6}, idle());
  drive(w, 0, {0.5, 0.5}, 100);
  // v = 0.5 * 6.28 rad/s * 0.02 m = 0.0628 m/s for 100 * 0.032 s = 3.2 s: 0.20096 m.
  const Pose p = w.robot(0).pose;
  CHECK_THAT(p.x_m, WithinAbs(10.0 + 0.20096 * std::cos(kPi / 6), 1e-12));
  CHECK_THAT(p.y_m, WithinAbs(10.0 + 0.20096 * std::sin(kPi / 6), 1e-12));
  CHECK_THAT(p.yaw_rad, WithinAbs(kPi / 6, 1e-12));
  CHECK_THAT(w.time_s(), WithinAbs(3.2, 1e-12));
}

TEST_CASE("spinning in place", "[kinematics]") {
  World w = openWorld();
  w.addRobot(bareModel(), {10.0, 10.0, 0.0}, idle());
  drive(w, 0, {-1.0, 1.0}, 10);
  // yaw rate = r (wR - wL) / axle = 0.02 * 12.56 / 0.052 = 4.830769 rad/s, 0.32 s: 1.545846 rad.
  const Pose p = w.robot(0).pose;
  CHECK_THAT(p.x_m, WithinAbs(10.0, 1e-12));
  CHECK_THAT(p.y_m, WithinAbs(10.0, 1e-12));
  CHECK_THAT(p.yaw_rad, WithinAbs(0.02 * 12.56 / 0.052 * 0.32, 1e-12));
  drive(w, 0, {-1.0, 1.0}, 20);  // 30 steps: 4.637538 rad, wrapped to (-pi, pi]
  CHECK_THAT(w.robot(0).pose.yaw_rad, WithinAbs(p.yaw_rad * 3 - 2 * kPi, 1e-9));
}

TEST_CASE("a constant-curvature arc follows the circle", "[kinematics]") {
  World w = openWorld();
  w.addRobot(bareModel(), {10.0, 10.0, 0.0}, idle());
  // wL = 0.25 * 6.28, wR = 0.75 * 6.28: v = 0.02 * (1.57 + 4.71) / 2 = 0.0628 m/s,
  // w = 0.02 * 3.14 / 0.052 = 1.207692 rad/s; radius v / w = 0.052 m, centre (10, 10.052).
  const int steps = 37;
  drive(w, 0, {0.25, 0.75}, steps);
  const double v = 0.0628, omega = 0.02 * 3.14 / 0.052, t = steps * 0.032;
  const double radius = v / omega;
  const Pose p = w.robot(0).pose;
  CHECK_THAT(p.x_m, WithinAbs(10.0 + radius * std::sin(omega * t), 1e-12));
  CHECK_THAT(p.y_m, WithinAbs(10.0 + radius - radius * std::cos(omega * t), 1e-12));
  CHECK_THAT(std::hypot(p.x_m - 10.0, p.y_m - 10.0 - radius), WithinAbs(radius, 1e-12));
}

TEST_CASE("wheel commands beyond the limit are clamped", "[kinematics]") {
  World a = openWorld(), b = openWorld();
  a.addRobot(bareModel(), {10.0, 10.0, 0.3}, idle());
  b.addRobot(bareModel(), {10.0, 10.0, 0.3}, idle());
  drive(a, 0, {3.0, 7.0}, 20);  // clamped to (1, 1)
  drive(b, 0, {1.0, 1.0}, 20);
  CHECK(a.robot(0).pose == b.robot(0).pose);
  // Full speed is the model's 6.28 rad/s * 0.02 m = 0.1256 m/s.
  CHECK_THAT(std::hypot(a.robot(0).pose.x_m - 10.0, a.robot(0).pose.y_m - 10.0),
             WithinAbs(0.1256 * 20 * 0.032, 1e-12));
}

TEST_CASE("walls and boxes stop a robot driven into them", "[collisions]") {
  WorldDef def;
  def.boxes.push_back({0.5, 0.8, 0.0, 0.1, 0.1, 0.1});
  def.boxes.push_back({0.8, 0.3, kPi / 5, 0.1, 0.1, 0.1});
  World w(def);
  w.addRobot(bareModel(), {0.2, 0.2, -kPi / 2}, idle());  // facing the bottom wall
  w.addRobot(bareModel(), {0.5, 0.6, kPi / 2}, idle());   // facing the box's lower face
  w.addRobot(bareModel(), {0.8, 0.1, kPi / 2}, idle());   // toward the rotated box: slides off
  // Distance from a robot's centre to a box's surface.
  auto gap = [](const Pose& p, const Box& b) { return pointBoxDistance(p.x_m, p.y_m, b); };
  for (int k = 0; k < 200; ++k) {
    stepCommanded(w, [](int) { return WheelCommand{1, 1}; });
    REQUIRE(gap(w.robot(2).pose, def.boxes[1]) >= 0.037 - 1e-6);
  }
  CHECK_THAT(w.robot(0).pose.y_m, WithinAbs(0.037, 1e-9));  // resting against y = 0
  // Robot 1 rests against the box's lower face at y = 0.75: centre at 0.75 - 0.037.
  CHECK_THAT(w.robot(1).pose.y_m, WithinAbs(0.713, 1e-6));
  CHECK_THAT(w.robot(1).pose.x_m, WithinAbs(0.5, 1e-9));
  int collisions = 0;
  for (const auto& e : w.events()) collisions += e.kind == Event::Kind::Collision;
  CHECK(collisions == 0);  // contact began long ago; events mark only its start
}

TEST_CASE("two robots driven head-on do not overlap", "[collisions]") {
  World w = openWorld(1.0);
  w.addRobot(bareModel(), {0.3, 0.5, 0.0}, idle());
  w.addRobot(bareModel(), {0.7, 0.5, kPi}, idle());
  int collision_events = 0;
  for (int k = 0; k < 200; ++k) {
    stepCommanded(w, [](int) { return WheelCommand{1, 1}; });
    for (const auto& e : w.events()) {
      if (e.kind != Event::Kind::Collision) continue;
      ++collision_events;
      CHECK(e.other == 1 - e.robot);  // each names the other robot (robot 0 included)
    }
    const double d = std::hypot(w.robot(0).pose.x_m - w.robot(1).pose.x_m,
                                w.robot(0).pose.y_m - w.robot(1).pose.y_m);
    REQUIRE(d >= 2 * 0.037 - 1e-6);
  }
  CHECK(collision_events == 2);  // one per robot, when they first touch
}

TEST_CASE("a robot pushed against a wall stays put: the pusher comes to rest touching it",
          "[collisions]") {
  // Robot 0 idles against the left wall; robot 1 drives into it from the right. The wall
  // holds robot 0, so robot 1 takes the whole separation and ends in contact (within the
  // tolerance), not reverted to a pose short of it.
  World w = openWorld(1.0);
  w.addRobot(bareModel(), {0.037, 0.5, 0.0}, idle());
  w.addRobot(bareModel(), {0.3, 0.5, kPi}, idle());
  for (int k = 0; k < 200; ++k) {
    stepCommanded(w, [](int i) { return i == 0 ? WheelCommand{0, 0} : WheelCommand{1, 1}; });
    REQUIRE(w.robot(0).pose.x_m >= 0.037 - 1e-9);
  }
  CHECK_THAT(w.robot(0).pose.x_m, WithinAbs(0.037, 1e-9));
  CHECK_THAT(w.robot(0).pose.y_m, WithinAbs(0.5, 1e-9));
  const double d = w.robot(1).pose.x_m - w.robot(0).pose.x_m;
  CHECK(d >= 2 * 0.037 - 1e-6);
  CHECK(d <= 2 * 0.037 + 2e-6);
}

TEST_CASE("addRobot refuses overlapping poses and missing sensor groups", "[collisions]") {
  World w = openWorld(1.0);
  w.addRobot(bareModel(), {0.5, 0.5, 0.0}, idle());
  CHECK_THROWS_AS(w.addRobot(bareModel(), {0.55, 0.5, 0.0}, idle()), std::invalid_argument);
  CHECK_THROWS_AS(w.addRobot(bareModel(), {0.01, 0.5, 0.0}, idle()), std::invalid_argument);
  static const Registry registry = builtinRegistry();
  auto fear = Controller::fromJson(
      Json::parse(R"({"behaviors": {"f": {"type": "fear"}}, "arbiter": "f"})"), registry);
  CHECK_THROWS_WITH(w.addRobot(bareModel(), {0.2, 0.2, 0.0}, std::move(fear)),
                    Catch::Contains("sensor group \"light\"") && Catch::Contains("(it has: none)"));
  CHECK(w.robotCount() == 1);
}

TEST_CASE("addRobot refuses every overlap among many robots, before and after they are sensed",
          "[collisions]") {
  // 400 robots of radius 0.037 m on a lattice of pitch 0.15 m. After each one, a robot on top
  // of the one just added and one on top of an earlier one must both be refused (the world
  // adds robots to its grid in batches, so that either may be out of the grid then).
  World w = openWorld(3.2);
  const auto at = [](int k) { return Pose{0.1 + 0.15 * (k % 20), 0.1 + 0.15 * (k / 20), 0.0}; };
  int refused = 0;
  for (int k = 0; k < 400; ++k) {
    REQUIRE(w.addRobot(bareModel(), at(k), idle()) == k);
    for (const int near : {k, k / 2}) {
      const Pose p = at(near);
      try {
        w.addRobot(bareModel(), {p.x_m + 0.05, p.y_m + 0.02, 0.0}, idle());
      } catch (const std::invalid_argument&) {
        ++refused;
      }
    }
  }
  CHECK(refused == 800);
  CHECK(w.robotCount() == 400);
  // Rays find the latest robots, too: from 0.1 m left of each robot towards it, the ray meets
  // its body at 0.1 - 0.037 m.
  const auto rays = [&] {
    int hits = 0;
    for (int k = 0; k < 400; ++k) {
      const Pose p = at(k);
      const double d = w.castRay(p.x_m - 0.1, p.y_m, 0.0, 0.2, 0.01, 0.0, -1);
      hits += std::abs(d - (0.1 - 0.037)) < 1e-9;
    }
    return hits;
  };
  CHECK(rays() == 400);
  w.step();
  CHECK(rays() == 400);
}

TEST_CASE("random wheel commands for 10^5 steps: nobody leaves or tunnels", "[collisions][abuse]") {
  WorldDef def;
  def.width_m = def.height_m = 2.0;
  def.seed = 99;
  GeneratorDef gen;
  gen.robots = 50;
  gen.boxes = 6;
  gen.clearance_m = 0.02;
  std::vector<RobotSpec> specs;
  generate(gen, def.seed, def, specs, RobotSpec{}, 0.037);
  World w(def);
  for (const auto& s : specs) w.addRobot(bareModel(), s.pose, idle());
  const double r = 0.037, tol = def.tolerance_m;
  for (std::uint64_t k = 0; k < 100000; ++k) {
    RandomStream rng(def.seed, 0, k, "abuse");
    stepCommanded(w, [&](int) {
      return WheelCommand{rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)};
    });
    if (k % 10 != 0) continue;  // checking every step would dominate the test's time
    for (int i = 0; i < 50; ++i) {
      const Pose& p = w.robot(i).pose;
      REQUIRE(p.x_m >= r - tol);
      REQUIRE(p.x_m <= 2.0 - r + tol);
      REQUIRE(p.y_m >= r - tol);
      REQUIRE(p.y_m <= 2.0 - r + tol);
      for (const Box& b : def.boxes) REQUIRE(pointBoxDistance(p.x_m, p.y_m, b) >= r - tol);
      for (int j = i + 1; j < 50; ++j) {
        const Pose& q = w.robot(j).pose;
        REQUIRE(std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= 2 * r - tol);
      }
    }
  }
}

namespace {

// FNV-1a over the bytes of every pose.
std::uint64_t poseHash(const World& w) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < w.robotCount(); ++i) {
    const Pose& p = w.robot(static_cast<int>(i)).pose;
    for (double v : {p.x_m, p.y_m, p.yaw_rad}) {
      unsigned char bytes[sizeof v];
      std::memcpy(bytes, &v, sizeof v);
      for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
    }
  }
  return h;
}

std::uint64_t goldenRun(int threads, bool profiling = false) {
  const std::string path = std::string(VEHICLES_SOURCE_DIR) + "/tests/sim/data/golden.json";
  Scenario s = loadScenario(path);
  s.world.threads = threads;
  World w = buildWorld(s, builtinRegistry());
  w.setProfiling(profiling);
  for (int k = 0; k < 10000; ++k) w.step();
  return poseHash(w);
}

}  // namespace

TEST_CASE("golden hash: 10^4 steps give the committed poses with 1 to 4 threads", "[determinism]") {
  const std::uint64_t one = goldenRun(1);
  const std::uint64_t two = goldenRun(2);
  CHECK(one == two);
  CHECK(goldenRun(3) == one);
  CHECK(goldenRun(4) == one);
  // Committed value; it changes only when the simulation's results change on purpose.
  CHECK(one == 0x945cbf426975e26eull);
  // Profiling times and counts the phases; it changes nothing.
  CHECK(goldenRun(2, true) == one);
}

TEST_CASE("a large world steps to the same poses and events on 1 to 4 threads", "[determinism]") {
  // 600 robots: enough for the phases' large-world paths (prefetch hints from 256 robots,
  // kinematics on the thread pool), the golden scenario's vehicle with its radio.
  const std::string path = std::string(VEHICLES_SOURCE_DIR) + "/tests/sim/data/golden.json";
  Json doc = loadJsonFile(path);
  doc["arena"] = {{"width_m", 8.0}, {"height_m", 8.0}};
  doc["generate"]["robots"] = 600;
  doc["generate"]["boxes"] = 150;
  doc["lights"] = Json::parse(R"([{"x_m": 2, "y_m": 2, "intensity": 0.05, "attenuation": [0, 0, 1]},
                                 {"x_m": 6, "y_m": 5, "intensity": 0.05, "attenuation": [0, 0, 1]}])");
  std::uint64_t first = 0;
  std::size_t first_events = 0;
  for (int threads = 1; threads <= 4; ++threads) {
    Scenario s = scenarioFromJson(doc, path);
    s.world.threads = threads;
    World w = buildWorld(s, builtinRegistry());
    std::size_t events = 0;
    for (int k = 0; k < 60; ++k) {
      w.step();
      events += w.events().size();
    }
    if (threads == 1) {
      first = poseHash(w);
      first_events = events;
      CHECK(events > 0);
    } else {
      CHECK(poseHash(w) == first);
      CHECK(events == first_events);
    }
  }
}

TEST_CASE("profile: every phase is timed and what it did is counted", "[profile]") {
  const std::string path = std::string(VEHICLES_SOURCE_DIR) + "/configs/mobbing/world.json";
  Scenario s = loadScenario(path);
  World w = buildWorld(s, builtinRegistry());
  w.step();
  CHECK(w.profile().steps == 0);  // off by default
  w.setProfiling(true);           // (from tick 1, when the first calls are heard)
  std::uint64_t received = 0;
  const int steps = 300;
  for (int k = 0; k < steps; ++k) {
    w.step();
    for (const Event& e : w.events()) received += e.kind == Event::Kind::Received;
  }
  const PhaseProfile& p = w.profile();
  CHECK(p.steps == steps);
  // Every delivery is a "received" event.
  CHECK(p.messages_delivered == received);
  CHECK(received > 0);
  // At most 8 rays a robot and step (the e-puck's 8 IR sensors); robots near walls cast them.
  CHECK(p.rays_cast > 0);
  CHECK(p.rays_cast <= 8u * w.robotCount() * steps);
  CHECK(p.collision_passes >= static_cast<std::uint64_t>(steps));  // at least one a step
  for (double t :
       {p.radio_s, p.sensing_s, p.deciding_s, p.kinematics_s, p.collisions_s, p.observers_s}) {
    CHECK(t >= 0);
  }
  CHECK(p.sensing_s > 0);
  CHECK(p.total_s() >= p.sensing_s);
  // Turned off, it stops; on again, it starts from zero.
  w.setProfiling(false);
  w.step();
  CHECK(w.profile().steps == steps);
  w.setProfiling(true);
  CHECK(w.profile().steps == 0);
}
