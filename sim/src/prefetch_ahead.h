// Prefetching a robot's memory ahead of the robot being worked on, in the parallel phases
// (private to vehicles::sim).
#pragma once

#include <cstddef>

namespace vehicles::sim::detail {

// Sensing and deciding prefetch a robot's memory in this many stages, the first this many
// robots ahead (see prefetchSense).
constexpr int kPrefetchStages = 3;
// ... in worlds of at least this many robots (more robot state than a core's second-level
// cache). In smaller worlds the hints only cost instructions (docs/performance.md).
constexpr std::size_t kPrefetchMinRobots = 256;
// Sensing asks for the lines it will write this many robots ahead (see prefetchWrites; the
// distance measured in docs/performance.md).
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
