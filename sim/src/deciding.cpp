// Phase 3, deciding: every controller on its robot's percept, in parallel (each writes only
// its own decision); then the decisions' state changes and sent messages become events, in
// robot order, so that the log never depends on the thread count.
#include "prefetch_ahead.h"
#include "vehicles/core/controller_hints.h"
#include "vehicles/core/prefetch.h"
#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

void World::decide() { impl_->decideAll(); }

void World::Impl::decideAll() {
  const bool hints = robots.size() >= kPrefetchMinRobots;
  pool->run(robots.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      RobotState& r = robots[i];
      if (hints) prefetchAhead(i, end, [&](std::size_t j, int stage) { prefetchDecide(j, stage); });
      r.controller.step(r.percept, r.decision);  // reuses the decision's storage
      r.command = r.decision.command;
      r.outbox = r.decision.outbox;
      has_events[i] = !r.decision.state_changes.empty() || !r.outbox.empty();
    }
  });
  // The decisions' state changes and sent messages become events, in robot order (so the log
  // never depends on the thread count): plain records, cheaper to write here than to gather
  // per worker and merge.
  for (std::size_t i = 0; i < robots.size(); ++i) {
    if (!has_events[i]) continue;
    const Decision& d = robots[i].decision;
    for (const auto& c : d.state_changes) {
      Event& e = appendEvent(events, Event::Kind::StateChange, tick, time_s(), static_cast<int>(i));
      e.machine = c.machine;
      e.from = c.from;
      e.to = c.to;
    }
    for (const auto& m : d.outbox) {
      Event& e = appendEvent(events, Event::Kind::Sent, tick, time_s(), static_cast<int>(i));
      e.channel = m.channel;
      e.payload = m.payload;
    }
  }
}

void World::Impl::prefetchDecide(std::size_t i, int stage) const {
  const RobotState& r = robots[i];
  vehicles::detail::ControllerHints::prefetch(r.controller, stage);
  if (stage == 1) {
    for (std::size_t k = 0; k < groupCount(i); ++k) {
      prefetchBytes(groupsOf(i)[k].group, sizeof(SensorGroup));
    }
  } else if (stage == 2) {
    for (std::size_t k = 0; k < groupCount(i); ++k) {
      const SensorGroup* g = groupsOf(i)[k].group;
      for (const double* v : {g->value.data(), g->y_m.data(), g->yaw_rad.data()}) {
        prefetchBytes(v, 0);
      }
    }
    prefetchBytes(r.decision.contributions.data(), 0);
  }
}

}  // namespace vehicles::sim
