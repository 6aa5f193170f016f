// Cache hints for a host that steps many controllers in turn (the simulator's deciding phase):
// internal to the project (core/internal/ is not installed), so that no tuning protocol is part
// of the public API.
#pragma once

#include "vehicles/core/controller.h"

namespace vehicles::detail {

struct ControllerHints {
  // A hint, changing no result: asks the processor to start loading the state the controller's
  // next step() reads, so that a host stepping many controllers in turn need not wait for each
  // one's state, scattered over the heap (docs/performance.md). In three stages, each reading
  // only what the one before asked for: stage 0 the controller's own object, 1 its array of
  // nodes' objects and cached results, 2 the behaviour and arbiter objects and the cached
  // traces. Call stage 0 for the controller three ahead, stage 1 for the one two ahead and
  // stage 2 for the next.
  static void prefetch(const Controller& controller, int stage);
};

}  // namespace vehicles::detail
