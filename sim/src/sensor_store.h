// Storage for the robots' per-sensor values (private to vehicles::sim): lent to their percept
// groups (PerSensor::lend).
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>
#include <vector>

#include "vehicles/core/prefetch.h"

namespace vehicles::sim::detail {

// Storage lent to the robots' per-sensor values (PerSensor::lend): each robot's readings and
// sensor poses in one run of doubles, the robots in order, each robot's starting on a cache
// line, in blocks that never move (so that adding robots moves none of them).
class SensorStore {
 public:
  // Room for n doubles after those taken before.
  double* take(std::size_t n) {
    if (blocks_.empty() || used_ + n > capacity_) {
      capacity_ = std::max(kBlockDoubles, n);
      blocks_.emplace_back(new (std::align_val_t(kCacheLineBytes)) double[capacity_]);
      used_ = 0;
    }
    double* p = blocks_.back().get() + used_;
    used_ += n;
    return p;
  }
  // Starts the next robot's values on a cache line.
  void alignNext() { used_ = std::min(capacity_, (used_ + kLine - 1) / kLine * kLine); }
  struct Mark {
    std::size_t blocks, used, capacity;
  };
  Mark mark() const { return {blocks_.size(), used_, capacity_}; }
  // Forgets what was taken since the mark.
  void release(Mark m) {
    blocks_.resize(m.blocks);
    used_ = m.used;
    capacity_ = m.capacity;
  }

 private:
  static constexpr std::size_t kLine = kCacheLineBytes / sizeof(double);  // doubles a line
  static constexpr std::size_t kBlockDoubles = 1 << 13;                   // 64 KiB
  struct AlignedDelete {
    void operator()(double* p) const { ::operator delete[](p, std::align_val_t(kCacheLineBytes)); }
  };
  std::vector<std::unique_ptr<double[], AlignedDelete>> blocks_;
  std::size_t used_ = 0, capacity_ = 0;  // in the last block
};

}  // namespace vehicles::sim::detail
