// The plug-in's behaviour and arbiter keep the controller's steady-state tick free of heap
// allocations, as the built-ins do: Controller::step(percept, decision) on a warm controller
// with a reused decision allocates nothing. This file replaces the global operator new of
// curious_tests by one that counts while a test asks it to.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "support.h"
#include "vehicles/testing.h"

namespace {
std::atomic<bool> counting{false};
std::atomic<std::size_t> allocations{0};
}  // namespace

// (noinline: so that GCC does not pair the malloc and free inside with the callers' new and
// delete, -Wmismatched-new-delete; the array and nothrow forms forward to these.)
__attribute__((noinline)) void* operator new(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST_CASE("a warm controller of curious under hysteresis does not allocate") {
  vehicles::Controller c = curious::testsupport::controller(R"({
    "behaviors": {"curious": {"type": "curious", "interest_s": 0.5, "recovery_s": 0.5},
                  "cruise": {"type": "cruise", "activation": 0.2}},
    "arbiter": {"type": "hysteresis", "hold_s": 0.2, "inputs": ["curious", "cruise"]}})");
  // Close to the light on the left, then far to the right: the interest falls and recovers and
  // the winner changes, over 1000 ticks.
  std::vector<vehicles::Percept> percepts;
  for (int k = 0; k < 1000; ++k) {
    const bool close = (k / 40) % 2 == 0;
    percepts.push_back(vehicles::testing::PerceptBuilder()
                           .ring("light", curious::testsupport::kEpuckYaws)
                           .stimulus("light", close ? 0.8 : -0.8, close ? 0.9 : 0.3)
                           .time(0.032 * k)
                           .tick(static_cast<std::uint64_t>(k))
                           .build());
  }
  vehicles::Decision d;
  for (int k = 0; k < 10; ++k) c.step(percepts[k], d);
  int winners = 0;
  vehicles::NodeId last = d.winner;
  allocations = 0;
  counting = true;
  for (int k = 10; k < 1000; ++k) {
    c.step(percepts[k], d);
    winners += d.winner != last;
    last = d.winner;
  }
  counting = false;
  CHECK(allocations.load() == 0);
  CHECK(winners > 10);  // (the ticks did change the winner)
}
