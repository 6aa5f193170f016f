#include "vehicles/core/memory_reserve.h"

#include <atomic>
#include <cstdlib>
#include <mutex>
#include <new>

namespace vehicles {
namespace {

std::atomic<bool> exhausted{false};
std::mutex reserve_mutex;
void* first_half = nullptr;
void* second_half = nullptr;

void drawOnReserve() {
  const std::lock_guard lock(reserve_mutex);
  if (first_half != nullptr) {
    std::free(first_half);
    first_half = nullptr;
    exhausted.store(true, std::memory_order_relaxed);
    return;  // operator new retries
  }
  if (second_half != nullptr) {
    std::free(second_half);
    second_half = nullptr;
  }
  std::set_new_handler(nullptr);
  throw std::bad_alloc();
}

}  // namespace

void installMemoryReserve(std::size_t size_bytes) {
  const std::lock_guard lock(reserve_mutex);
  if (first_half != nullptr || second_half != nullptr) return;
  first_half = std::malloc(size_bytes / 2);
  second_half = std::malloc(size_bytes - size_bytes / 2);
  if (first_half != nullptr && second_half != nullptr) {
    std::set_new_handler(drawOnReserve);
  } else {
    std::free(first_half);
    std::free(second_half);
    first_half = second_half = nullptr;
  }
}

bool memoryExhausted() noexcept { return exhausted.load(std::memory_order_relaxed); }

void throwIfMemoryExhausted() {
  if (memoryExhausted()) throw std::bad_alloc();
}

}  // namespace vehicles
