// Simulator throughput in robot-steps per second (robots x steps / CPU second, one thread):
// e-pucks with all 8 IR and 8 light sensors, the radio and the fear + avoid controller, at a
// constant density of 10 robots per square metre (3 boxes per square metre, one light), for
// N = 10 ... 10000; the same with sensing only (no decide phase, a fixed command); and the
// full step timed phase by phase (sense, decide, act: nanoseconds per robot-step). Each
// iteration times ticks 20 to 119 of a fresh world (see runFreshWorlds). Last, setting such a
// world up (generation and building) for N = 1000 ... 100000, in robots per second; and the
// cost per robot-step at 10,000 robots over that at 10, both timed side by side (scaling), and
// two threads against one at 10,000 robots, timed side by side (threads); and the limit
// (limit.h, a hand-fused step of the same work) at N = 10 and 10,000, alone (limit) and timed
// side by side with the library's step (limitRatio).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>

#include "bench_world.h"
#include "limit.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/sim/scenario.h"

namespace {

using namespace vehicles;
using namespace vehicles::sim;

// The benchmark world, or with radio its variant where every robot sends every tick, stepped
// on `threads` threads.
World makeWorld(int robots, bool radio, int threads = 1) {
  static const Registry registry = builtinRegistry();
  const std::string root = VEHICLES_SOURCE_DIR;
  Json scenario = radio ? bench::radioScenario(robots, root) : bench::benchScenario(robots, root);
  scenario["threads"] = threads;
  return buildWorld(scenarioFromJson(scenario, root + "/bench/scene.json"), registry);
}

// Every iteration times the same work: ticks 20 to 119 of a fresh benchmark world (built and
// warmed up with the timer paused). A world that ran on from one iteration to the next would
// change as it ran (robots flee the light and crowd at the walls), and with it the cost of a
// step, so that a figure would depend on how many iterations the library chose.
constexpr int kWarmUpSteps = 20;
constexpr int kTimedSteps = 100;

// Runs the benchmark loop: per iteration a fresh, warmed-up world, then timed(world) (which
// runs kTimedSteps steps), and reports robots x timed steps as items and as the
// robot_steps_per_s rate bench/run prints; returns that count.
template <class Timed>
std::int64_t runFreshWorlds(benchmark::State& state, Timed timed, bool radio = false) {
  const int robots = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    World world = makeWorld(robots, radio);
    for (int k = 0; k < kWarmUpSteps; ++k) world.step();
    state.ResumeTiming();
    timed(world);
    state.PauseTiming();  // (the world's destruction is not timed)
    { World gone = std::move(world); }
    state.ResumeTiming();
  }
  const auto robot_steps = state.iterations() * kTimedSteps * state.range(0);
  state.SetItemsProcessed(robot_steps);
  state.counters["robot_steps_per_s"] =
      benchmark::Counter(static_cast<double>(robot_steps), benchmark::Counter::kIsRate);
  return robot_steps;
}

// kTimedSteps full steps of the benchmark world, or with radio of its variant with traffic.
void timeFullSteps(benchmark::State& state, bool radio) {
  runFreshWorlds(
      state,
      [](World& world) {
        for (int k = 0; k < kTimedSteps; ++k) world.step();
      },
      radio);
}

void fullStep(benchmark::State& state) { timeFullSteps(state, false); }

// fullStep with radio traffic: each robot hears about 8 messages a tick (10 robots per m^2
// within 0.5 m), at any N.
void radioStep(benchmark::State& state) { timeFullSteps(state, true); }

void senseOnly(benchmark::State& state) {
  runFreshWorlds(state, [](World& world) {
    for (int k = 0; k < kTimedSteps; ++k) {
      world.sense();
      for (int i = 0; i < static_cast<int>(world.robotCount()); ++i) {
        world.setCommand(i, {0.3, 0.35});
      }
      world.act();
    }
  });
}

// The full step with each phase timed by the steady clock: where a robot-step's time goes.
void phases(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  Clock::duration sense{}, decide{}, act{};
  const auto robot_steps = static_cast<double>(runFreshWorlds(state, [&](World& world) {
    for (int k = 0; k < kTimedSteps; ++k) {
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
  }));
  auto perRobotStep = [&](Clock::duration d) {
    return std::chrono::duration<double, std::nano>(d).count() / robot_steps;
  };
  state.counters["sense_ns"] = perRobotStep(sense);
  state.counters["decide_ns"] = perRobotStep(decide);
  state.counters["act_ns"] = perRobotStep(act);
}

// The second target as one figure: the cost per robot-step at 10,000 robots over that at 10,
// both timed in each iteration, interleaved: ten times 5 fresh 10-robot worlds (ticks 20 to
// 119 each), then 10 ticks of one fresh 10,000-robot world (ticks 20 to 119 in all), so that
// the machine's speed, which drifts for minutes at a time on a shared host, is the same for
// both halves of the ratio.
void scaling(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  constexpr int kSmall = 10, kLarge = 10000, kChunks = 10, kSmallWorlds = 5;
  const auto timed = [](World& world, int steps) {
    const auto t0 = Clock::now();
    for (int k = 0; k < steps; ++k) world.step();
    return std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  };
  double small_ns = 0.0, large_ns = 0.0;
  for (auto _ : state) {
    World large = makeWorld(kLarge, false);
    for (int k = 0; k < kWarmUpSteps; ++k) large.step();
    for (int chunk = 0; chunk < kChunks; ++chunk) {
      for (int w = 0; w < kSmallWorlds; ++w) {
        World small = makeWorld(kSmall, false);
        for (int k = 0; k < kWarmUpSteps; ++k) small.step();
        small_ns += timed(small, kTimedSteps);
      }
      large_ns += timed(large, kTimedSteps / kChunks);
    }
  }
  const double iterations = static_cast<double>(state.iterations());
  const double small = small_ns / (iterations * kChunks * kSmallWorlds * kTimedSteps * kSmall);
  const double large = large_ns / (iterations * kTimedSteps * kLarge);
  state.counters["ns_10"] = small;
  state.counters["ns_10000"] = large;
  state.counters["ratio"] = large / small;
}

// Two threads against one at 10,000 robots: two copies of the benchmark world, one stepped on
// one thread and one on two, in alternating chunks of 10 ticks (ticks 20 to 119 of each), so
// that the machine's drifting speed is the same for both. The copies stay alike (results do not
// depend on the thread count), so both time the same work.
void threads(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  constexpr int kRobots = 10000, kChunks = 10;
  const auto timed = [](World& world, int steps) {
    const auto t0 = Clock::now();
    for (int k = 0; k < steps; ++k) world.step();
    return std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  };
  double one_ns = 0.0, two_ns = 0.0;
  for (auto _ : state) {
    World one = makeWorld(kRobots, false, 1), two = makeWorld(kRobots, false, 2);
    for (int k = 0; k < kWarmUpSteps; ++k) {
      one.step();
      two.step();
    }
    for (int chunk = 0; chunk < kChunks; ++chunk) {
      one_ns += timed(one, kTimedSteps / kChunks);
      two_ns += timed(two, kTimedSteps / kChunks);
    }
  }
  const double steps = static_cast<double>(state.iterations()) * kTimedSteps * kRobots;
  state.counters["ns_1_thread"] = one_ns / steps;
  state.counters["ns_2_threads"] = two_ns / steps;
  state.counters["speedup"] = one_ns / two_ns;
}

// Setting a world up: the scenario with its generated placements, then the world built from it
// (robot models, controllers, grids), in robots per second.
void buildAll(benchmark::State& state) {
  static const Registry registry = builtinRegistry();
  const std::string root = VEHICLES_SOURCE_DIR;
  const Json scenario = bench::benchScenario(static_cast<int>(state.range(0)), root);
  for (auto _ : state) {
    World world = buildWorld(scenarioFromJson(scenario, root + "/bench/scene.json"), registry);
    benchmark::DoNotOptimize(world.robotCount());
    state.PauseTiming();  // (the world's destruction is not timed)
    { World gone = std::move(world); }
    state.ResumeTiming();
  }
  state.counters["robots_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}

// The limit's copy of a fresh benchmark world (the vehicle file read once).
bench::LimitWorld makeLimit(const World& world) {
  static const Json vehicle = Json::parse(
      std::ifstream(std::string(VEHICLES_SOURCE_DIR) + "/configs/vehicles/fear_avoid.json"));
  return bench::LimitWorld(world, vehicle);
}

// fullStep for the limit: per iteration a fresh world's limit, warmed up with the timer paused,
// then kTimedSteps steps timed (ticks 20 to 119, as fullStep).
void limit(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    std::optional<bench::LimitWorld> world;
    world.emplace(makeLimit(makeWorld(robots, false)));
    for (int k = 0; k < kWarmUpSteps; ++k) world->step();
    state.ResumeTiming();
    for (int k = 0; k < kTimedSteps; ++k) world->step();
    state.PauseTiming();  // (the world's destruction is not timed)
    world.reset();
    state.ResumeTiming();
  }
  const auto robot_steps = state.iterations() * kTimedSteps * state.range(0);
  state.SetItemsProcessed(robot_steps);
  state.counters["robot_steps_per_s"] =
      benchmark::Counter(static_cast<double>(robot_steps), benchmark::Counter::kIsRate);
}

// The library's step over the limit's, per robot-step: one fresh world and its limit, both
// warmed up, then stepped in alternating chunks of 10 ticks (ticks 20 to 119 of each), so that
// the machine's drifting speed is the same for both. Both do the same work (they stay on the
// same trajectories, tests/sim/test_limit.cpp); at 10 robots, as in scaling, each iteration
// takes 5 worlds, so that a chunk is not too short to time.
void limitRatio(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const int robots = static_cast<int>(state.range(0));
  const int worlds = robots < 100 ? 5 : 1;
  constexpr int kChunks = 10;
  double library_ns = 0.0, limit_ns = 0.0;
  for (auto _ : state) {
    for (int w = 0; w < worlds; ++w) {
      World world = makeWorld(robots, false);
      bench::LimitWorld fused = makeLimit(world);
      for (int k = 0; k < kWarmUpSteps; ++k) {
        world.step();
        fused.step();
      }
      for (int chunk = 0; chunk < kChunks; ++chunk) {
        const auto t0 = Clock::now();
        for (int k = 0; k < kTimedSteps / kChunks; ++k) world.step();
        const auto t1 = Clock::now();
        for (int k = 0; k < kTimedSteps / kChunks; ++k) fused.step();
        const auto t2 = Clock::now();
        library_ns += std::chrono::duration<double, std::nano>(t1 - t0).count();
        limit_ns += std::chrono::duration<double, std::nano>(t2 - t1).count();
      }
      benchmark::DoNotOptimize(fused.poseHash());
    }
  }
  const double steps = static_cast<double>(state.iterations()) * worlds * kTimedSteps * robots;
  state.counters["ns_library"] = library_ns / steps;
  state.counters["ns_limit"] = limit_ns / steps;
  state.counters["ratio"] = library_ns / limit_ns;
}

}  // namespace

BENCHMARK(fullStep)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(radioStep)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(senseOnly)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(phases)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(scaling)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(threads)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(limit)->Arg(10)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(limitRatio)->Arg(10)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(buildAll)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
