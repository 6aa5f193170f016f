// The controller's steady-state tick does not allocate: Controller::step(percept, decision) on a
// warm controller and a reused decision makes no heap allocation, and decides exactly as
// Controller::step(percept). The global operator new / delete are replaced by counting versions
// (bench/count_allocations.h) for the whole binary; they count only while a test enables them.
// Under AddressSanitizer (which supplies its own allocator) nothing is replaced and the count is
// not checked.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include "../../bench/bench_world.h"
#include "../../bench/count_allocations.h"
#include "../epuck_ring.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/testing.h"

using vehicles::bench::allocationsDuring;

using namespace vehicles;

namespace {

using testsupport::kEpuckYaws;

const std::string kMobbingPath =
    std::string(VEHICLES_SOURCE_DIR) + "/configs/mobbing/controller.json";

// 8 light and 8 proximity sensors at the e-puck's yaws: light from the left at `light`, an
// obstacle ahead-right, and the given inbox.
Percept ring(double light, const std::vector<std::string>& inbox, std::uint64_t tick) {
  testing::PerceptBuilder b;
  b.ring("light", kEpuckYaws)
      .stimulus("light", std::numbers::pi / 4, light)
      .ring("proximity", kEpuckYaws)
      .stimulus("proximity", -0.4, 0.5)
      .tick(tick)
      .time(0.032 * static_cast<double>(tick));
  int sender = 1;
  for (const auto& payload : inbox) b.receive(payload, sender++, 0.2);
  return b.build();
}

// Heap allocations made by 100 ticks of step(percept, decision), after 10 warm-up ticks, the
// percepts taken in turn.
std::size_t allocationsInSteadyState(Controller& controller, const std::vector<Percept>& percepts) {
  Decision d;
  std::size_t tick = 0;
  for (int i = 0; i < 10; ++i) controller.step(percepts[tick++ % percepts.size()], d);
  return allocationsDuring([&] {
    for (int i = 0; i < 100; ++i) controller.step(percepts[tick++ % percepts.size()], d);
  });
}

void checkSame(const Decision& a, const Decision& b) {
  CHECK(a.command == b.command);
  CHECK(a.activation == b.activation);
  CHECK(a.winner == b.winner);
  CHECK(a.outbox == b.outbox);
  CHECK(a.state_changes == b.state_changes);
  CHECK(a.contributions == b.contributions);
}

// Two controllers built from the same document: one stepped with step(percept), the other with
// step(percept, decision) reusing one decision; they decide the same, bit for bit.
template <class Make>
void checkReuseDecidesTheSame(Make make, const std::vector<Percept>& percepts) {
  Controller fresh = make(), reusing = make();
  Decision d;
  for (std::size_t tick = 0; tick < 3 * percepts.size() + 5; ++tick) {
    const Percept& p = percepts[tick % percepts.size()];
    const Decision expected = fresh.step(p);
    reusing.step(p, d);
    CAPTURE(tick);
    checkSame(d, expected);
  }
  CHECK(fresh.state() == reusing.state());
}

void checkNoAllocation(Controller& controller, const std::vector<Percept>& percepts) {
  const std::size_t allocations = allocationsInSteadyState(controller, percepts);
  if (!VEHICLES_COUNT_ALLOCATIONS) {
    WARN("allocations are not counted under AddressSanitizer");
    return;
  }
  CHECK(allocations == 0);
}

Controller mobbing(const Registry& registry) {
  return controllerFromDocument(loadJsonFile(kMobbingPath), registry, kMobbingPath);
}

// fear + avoid_obstacles + cruise under the given arbiter.
Controller threeBehaviours(const Registry& registry, const char* arbiter) {
  Json config = Json::parse(R"({"behaviors": {
      "fear": {"type": "fear", "sensor": "light", "gain": 2.0},
      "avoid": {"type": "avoid_obstacles", "sensor": "proximity"},
      "cruise": {"type": "cruise", "speed": 0.5, "activation": 0.1}}})");
  config["arbiter"] = Json::parse(arbiter);
  return Controller::fromJson(config, registry);
}

}  // namespace

TEST_CASE("a warm controller does not allocate: the mobbing vehicle", "[controller][allocation]") {
  const Registry registry = builtinRegistry();
  SECTION("avoiding, calling \"must mob\" every other tick") {
    const std::vector<Percept> percepts = {ring(0.8, {}, 0), ring(0.3, {}, 1)};
    Controller c = mobbing(registry);
    checkNoAllocation(c, percepts);
    CHECK(c.state() == "avoid");
    checkReuseDecidesTheSame([&] { return mobbing(registry); }, percepts);
  }
  SECTION("mobbing, with a two-message inbox every other tick") {
    const std::vector<Percept> percepts = {ring(0.8, {"must mob", "ok"}, 0), ring(0.5, {}, 1)};
    Controller c = mobbing(registry);
    checkNoAllocation(c, percepts);
    CHECK(c.state() == "mob");
    checkReuseDecidesTheSame([&] { return mobbing(registry); }, percepts);
  }
}

TEST_CASE("a warm controller does not allocate: three behaviours under each stateless arbiter",
          "[controller][allocation]") {
  const Registry registry = builtinRegistry();
  const std::vector<Percept> percepts = {ring(0.8, {}, 0), ring(0.0, {}, 1)};
  for (const char* arbiter :
       {R"({"type": "subsumption", "layers": ["fear", "avoid", "cruise"]})",
        R"({"type": "weighted", "inputs": ["fear", "avoid", "cruise"]})",
        R"({"type": "winner_take_all", "inputs": ["fear", "avoid", "cruise"]})",
        R"({"type": "voting", "inputs": ["fear", "avoid", "cruise"]})"}) {
    CAPTURE(arbiter);
    Controller c = threeBehaviours(registry, arbiter);
    checkNoAllocation(c, percepts);
    checkReuseDecidesTheSame([&] { return threeBehaviours(registry, arbiter); }, percepts);
  }
}

TEST_CASE("a warm controller does not allocate: long names, changing traces and transitions",
          "[controller][allocation]") {
  // Inline behaviours are named by their JSON pointers, longer than a short-string buffer, and
  // the payload is too; the machine changes state twice every three ticks, so the trace and the
  // outbox change size from tick to tick.
  const Registry registry = builtinRegistry();
  const Json config = Json::parse(R"({
    "behaviors": {"cruise": {"type": "cruise", "speed": 0.5, "activation": 0.1}},
    "arbiter": {"type": "state_machine", "initial": "a",
      "states": {"a": {"arbiter": {"type": "subsumption", "layers": [
                         {"type": "fear", "sensor": "light"},
                         {"type": "weighted", "inputs": [{"type": "avoid_obstacles"}, "cruise"]}]},
                       "while": [{"when": {"sensor": "light", "max_above": 0.6},
                                  "send": "a payload longer than any short-string buffer"}]},
                 "b": {"arbiter": "cruise"}},
      "transitions": [{"from": "a", "to": "b", "when": {"sensor": "light", "max_below": 0.1}},
                      {"from": "b", "to": "a", "when": {"sensor": "light", "max_above": 0.6}}]}})");
  const auto make = [&] { return Controller::fromJson(config, registry); };
  const std::vector<Percept> percepts = {ring(0.8, {}, 0), ring(0.0, {}, 1), ring(0.0, {}, 2)};
  Controller c = make();
  checkNoAllocation(c, percepts);
  checkReuseDecidesTheSame(make, percepts);
}

namespace {

// Heap allocations made by `steps` steps of a world after `warmup` steps.
std::size_t worldAllocations(sim::World& world, int warmup, int steps) {
  for (int k = 0; k < warmup; ++k) world.step();
  return allocationsDuring([&] {
    for (int k = 0; k < steps; ++k) world.step();
  });
}

void checkWorldDoesNotAllocate(sim::World& world, int warmup = 50) {
  if (!VEHICLES_COUNT_ALLOCATIONS) {
    world.step();  // (still run: the sanitizers check the step)
    WARN("allocations are not counted under AddressSanitizer");
    return;
  }
  CHECK(worldAllocations(world, warmup, 200) == 0);
}

}  // namespace

TEST_CASE("a warm world does not allocate in step(): the benchmark's world", "[sim][allocation]") {
  // bench/bench_sim.cpp's world at N = 100 (bench/bench_world.h): 30 boxes and a light in a
  // sqrt(10) m square arena.
  const std::string root = VEHICLES_SOURCE_DIR;
  const Json scenario = bench::benchScenario(100, root);
  sim::World world = sim::buildWorld(sim::scenarioFromJson(scenario, root + "/bench/scene.json"),
                                     builtinRegistry());
  checkWorldDoesNotAllocate(world);
}

TEST_CASE("a warm world does not allocate in step(): the benchmark's world with radio traffic",
          "[sim][allocation]") {
  // bench_sim's radioStep world: every robot sends a message every tick, heard within 0.5 m.
  const std::string root = VEHICLES_SOURCE_DIR;
  const Json scenario = bench::radioScenario(100, root);
  sim::World world = sim::buildWorld(sim::scenarioFromJson(scenario, root + "/bench/scene.json"),
                                     builtinRegistry());
  // (the traffic is there: messages arrive in the measured steps)
  for (int k = 0; k < 5; ++k) world.step();
  std::size_t received = 0;
  for (const sim::Event& e : world.events()) received += e.kind == sim::Event::Kind::Received;
  CHECK(received > 0);
  // Warm means every buffer at its largest: an inbox or the event log grows when a robot hears
  // more senders than it ever has, which here goes on for a few hundred steps (17 allocations
  // in steps 50-250; none after 2000).
  checkWorldDoesNotAllocate(world, 2000);
}

TEST_CASE("a warm world does not allocate in step(): mobbing with radio messages",
          "[sim][allocation]") {
  sim::World world = sim::buildWorld(
      sim::loadScenario(std::string(VEHICLES_SOURCE_DIR) + "/tests/sim/data/golden.json"),
      builtinRegistry());
  checkWorldDoesNotAllocate(world);
}
