// Simulator throughput in robot-steps per second (robots x steps / wall second, one thread):
// e-pucks with all 8 IR and 8 light sensors, the radio and the fear + avoid controller, at a
// constant density of 10 robots per square metre (3 boxes per square metre, one light), for
// N = 10 ... 10000; the same with sensing only (no decide phase, a fixed command); and the
// full step timed phase by phase (sense, decide, act: nanoseconds per robot-step).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>

#include "bench_world.h"
#include "vehicles/core/controller.h"
#include "vehicles/sim/builtins.h"
#include "vehicles/sim/scenario.h"

namespace {

using namespace vehicles;
using namespace vehicles::sim;

World makeWorld(int robots) {
  static const Registry registry = builtinRegistry();
  const std::string root = VEHICLES_SOURCE_DIR;
  const Json scenario = bench::benchScenario(robots, root);
  return buildWorld(scenarioFromJson(scenario, root + "/bench/scene.json"), registry);
}

// Robots x iterations as items and as the robot_steps_per_s rate bench/run prints.
void reportRobotSteps(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["robot_steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}

void fullStep(benchmark::State& state) {
  World world = makeWorld(static_cast<int>(state.range(0)));
  for (int k = 0; k < 20; ++k) world.step();  // warm-up
  for (auto _ : state) world.step();
  reportRobotSteps(state);
}

void senseOnly(benchmark::State& state) {
  World world = makeWorld(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    world.sense();
    for (int i = 0; i < static_cast<int>(world.robotCount()); ++i) world.setCommand(i, {0.3, 0.35});
    world.act();
  }
  reportRobotSteps(state);
}

// The full step with each phase timed by the steady clock: where a robot-step's time goes.
void phases(benchmark::State& state) {
  World world = makeWorld(static_cast<int>(state.range(0)));
  for (int k = 0; k < 20; ++k) world.step();  // warm-up
  using Clock = std::chrono::steady_clock;
  Clock::duration sense{}, decide{}, act{};
  for (auto _ : state) {
    const auto t0 = Clock::now();
    world.sense();
    const auto t1 = Clock::now();
    world.decide();
    const auto t2 = Clock::now();
    world.act();
    const auto t3 = Clock::now();
    sense += t1 - t0;
    decide += t2 - t1;
    act += t3 - t2;
  }
  const double robot_steps = static_cast<double>(state.iterations() * state.range(0));
  auto perRobotStep = [&](Clock::duration d) {
    return std::chrono::duration<double, std::nano>(d).count() / robot_steps;
  };
  state.counters["sense_ns"] = perRobotStep(sense);
  state.counters["decide_ns"] = perRobotStep(decide);
  state.counters["act_ns"] = perRobotStep(act);
  reportRobotSteps(state);
}

}  // namespace

BENCHMARK(fullStep)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(senseOnly)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(phases)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
