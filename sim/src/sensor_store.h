// Where the robots' per-sensor values live (private to vehicles::sim): the memory resource of
// every robot's percept groups (PerSensor is a std::pmr::vector).
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <memory_resource>
#include <new>
#include <vector>

#include "vehicles/core/prefetch.h"

namespace vehicles::sim::detail {

// Each robot's readings and sensor poses in one run of doubles, the robots in order, each
// robot's starting on a cache line, in blocks that never move (so that adding robots moves none
// of them). Monotonic: a deallocation returns nothing (a group that is resized leaves its old
// values behind until the world goes); release() forgets what a refused robot took.
class SensorStore final : public std::pmr::memory_resource {
 public:
  SensorStore() = default;
  SensorStore(const SensorStore&) = delete;
  SensorStore& operator=(const SensorStore&) = delete;

  // Starts the next robot's values on a cache line.
  void alignNext() { used_ = std::min(capacity_, (used_ + kLine - 1) / kLine * kLine); }
  struct Mark {
    std::size_t blocks, used, capacity;
  };
  Mark mark() const { return {blocks_.size(), used_, capacity_}; }
  // Forgets what was taken since the mark (whose values must be gone by then).
  void release(Mark m) {
    blocks_.resize(m.blocks);
    used_ = m.used;
    capacity_ = m.capacity;
  }

 private:
  static constexpr std::size_t kLine = kCacheLineBytes / sizeof(double);  // doubles a line
  static constexpr std::size_t kBlockDoubles = 1 << 13;                   // 64 KiB

  void* do_allocate(std::size_t bytes, std::size_t alignment) override {
    if (alignment > kCacheLineBytes) throw std::bad_alloc();
    const std::size_t n = (bytes + sizeof(double) - 1) / sizeof(double);
    const std::size_t step = std::max<std::size_t>(1, alignment / sizeof(double));
    used_ = std::min(capacity_, (used_ + step - 1) / step * step);
    if (blocks_.empty() || used_ + n > capacity_) {
      capacity_ = std::max(kBlockDoubles, n);
      blocks_.emplace_back(new (std::align_val_t(kCacheLineBytes)) double[capacity_]);
      used_ = 0;
    }
    double* p = blocks_.back().get() + used_;
    used_ += n;
    return p;
  }
  void do_deallocate(void*, std::size_t, std::size_t) override {}
  bool do_is_equal(const std::pmr::memory_resource& other) const noexcept override {
    return this == &other;
  }

  struct AlignedDelete {
    void operator()(double* p) const { ::operator delete[](p, std::align_val_t(kCacheLineBytes)); }
  };
  std::vector<std::unique_ptr<double[], AlignedDelete>> blocks_;
  std::size_t used_ = 0, capacity_ = 0;  // in the last block
};

}  // namespace vehicles::sim::detail
