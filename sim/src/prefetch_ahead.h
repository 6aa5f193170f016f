// Prefetching a robot's memory ahead of the robot being worked on, in the parallel phases
// (private to vehicles::sim).
#pragma once

#include <cstddef>

namespace vehicles::sim::detail {

// Sensing and deciding prefetch a robot's memory in this many stages, the first this many
// robots ahead (see prefetchSense).
constexpr int kPrefetchStages = 3;
// ... in worlds of at least this many robots (about 1.3 MB of robot state at 5 KB of heap per
// robot, more than a core's 1 MB second-level cache here). In smaller worlds the hints only
// cost instructions: about 230 of a robot-step's 10,200 at 10 robots, by callgrind; at 100
// robots, 621 ns per robot-step with them against 611 without (best of 5).
constexpr std::size_t kPrefetchMinRobots = 256;
// Sensing asks for the lines it will write this many robots ahead (see prefetchWrites): with 8
// instead of 3, sensing at 10,000 robots took 559-569 against 576-593 ns, the fast runs of
// alternating ones.
constexpr std::size_t kPrefetchWritesAhead = 8;

// Before robot i of [.., end) is worked on: stage k of the prefetch for robot
// i + kPrefetchStages - k, for each stage k.
template <class Prefetch>
void prefetchAhead(std::size_t i, std::size_t end, Prefetch prefetch) {
  for (int stage = 0; stage < kPrefetchStages; ++stage) {
    const std::size_t j = i + static_cast<std::size_t>(kPrefetchStages - stage);
    if (j < end) prefetch(j, stage);
  }
}

}  // namespace vehicles::sim::detail
