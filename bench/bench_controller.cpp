// Controller::step per tick: fear + avoid_obstacles + cruise under subsumption, weighted fusion
// and voting, and the mobbing state machine of configs/mobbing/controller.json, each on a percept
// of 8 light and 8 proximity sensors at the e-puck's yaws (the mobbing vehicle with a two-message
// inbox). Each runs with a fresh decision per tick ("returning") and with one reused decision
// ("reusing"). items_per_second is controller steps per second; allocs_per_step counts heap
// allocations inside the timed loop (not under ASan).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <string>
#include <vector>

#include "count_allocations.h"
#include "vehicles/arbiters/arbiters.h"
#include "vehicles/behaviors/behaviors.h"
#include "vehicles/core/controller.h"
#include "vehicles/testing.h"

namespace {

using vehicles::Controller;
using vehicles::Decision;
using vehicles::Json;
using vehicles::Percept;
using vehicles::Registry;

// e-puck light / proximity sensor yaws ps0..ps7, rad (as tests/epuck_ring.h).
const std::vector<double> kEpuckYaws = {-0.3008, -0.8008, -1.5708, -2.6440,
                                        2.6392,  1.5708,  0.7992,  0.2992};

const Registry& registry() {
  static const Registry r = [] {
    Registry reg;
    vehicles::behaviors::registerBehaviors(reg);
    vehicles::arbiters::registerArbiters(reg);
    return reg;
  }();
  return r;
}

// Light ahead-left, an obstacle ahead-right: every behaviour is active.
Percept percept(bool with_inbox) {
  vehicles::testing::PerceptBuilder b;
  b.ring("light", kEpuckYaws)
      .stimulus("light", 0.6, 0.8)
      .ring("proximity", kEpuckYaws)
      .stimulus("proximity", -0.4, 0.5)
      .time(1.0)
      .tick(31);
  if (with_inbox) b.receive("must mob", 1, 0.2).receive("ok", 2, 0.3);
  return b.build();
}

Controller fromArbiter(const char* arbiter) {
  Json config = Json::parse(R"({"behaviors": {
      "fear": {"type": "fear", "sensor": "light", "gain": 2.0},
      "avoid": {"type": "avoid_obstacles", "sensor": "proximity"},
      "cruise": {"type": "cruise", "speed": 0.5, "activation": 0.1}}})");
  config["arbiter"] = Json::parse(arbiter);
  return Controller::fromJson(config, registry());
}

Controller mobbing() {
  const std::string path = std::string(VEHICLES_SOURCE_DIR) + "/configs/mobbing/controller.json";
  return vehicles::controllerFromDocument(vehicles::loadJsonFile(path), registry(), path);
}

// How a benchmark calls the controller.
enum class Call {
  Returning,  // Decision step(const Percept&): a fresh decision every tick
  Reusing,    // step(const Percept&, Decision&): one decision reused, as a simulator would
};

// Runs Controller::step on one percept; steps a few ticks before timing.
void run(benchmark::State& state, Controller controller, const Percept& p, Call call) {
  Decision d;
  for (int i = 0; i < 10; ++i) controller.step(p, d);
  const std::size_t allocations = vehicles::bench::allocationsDuring([&] {
    if (call == Call::Returning) {
      for (auto _ : state) {
        Decision fresh = controller.step(p);
        benchmark::DoNotOptimize(fresh);
      }
    } else {
      for (auto _ : state) {
        controller.step(p, d);
        benchmark::DoNotOptimize(d);
      }
    }
  });
  state.SetItemsProcessed(state.iterations());
  if (vehicles::bench::kCountAllocations) {
    state.counters["allocs_per_step"] =
        static_cast<double>(allocations) / static_cast<double>(state.iterations());
  }
}

void BM_Subsumption(benchmark::State& state, Call call) {
  run(state, fromArbiter(R"({"type": "subsumption", "layers": ["fear", "avoid", "cruise"]})"),
      percept(false), call);
}
void BM_Weighted(benchmark::State& state, Call call) {
  run(state, fromArbiter(R"({"type": "weighted", "inputs": ["fear", "avoid", "cruise"]})"),
      percept(false), call);
}
void BM_Voting(benchmark::State& state, Call call) {
  run(state, fromArbiter(R"({"type": "voting", "inputs": ["fear", "avoid", "cruise"]})"),
      percept(false), call);
}
void BM_Mobbing(benchmark::State& state, Call call) { run(state, mobbing(), percept(true), call); }

BENCHMARK_CAPTURE(BM_Subsumption, returning, Call::Returning);
BENCHMARK_CAPTURE(BM_Subsumption, reusing, Call::Reusing);
BENCHMARK_CAPTURE(BM_Weighted, returning, Call::Returning);
BENCHMARK_CAPTURE(BM_Weighted, reusing, Call::Reusing);
BENCHMARK_CAPTURE(BM_Voting, returning, Call::Returning);
BENCHMARK_CAPTURE(BM_Voting, reusing, Call::Reusing);
BENCHMARK_CAPTURE(BM_Mobbing, returning, Call::Returning);
BENCHMARK_CAPTURE(BM_Mobbing, reusing, Call::Reusing);

}  // namespace

BENCHMARK_MAIN();
