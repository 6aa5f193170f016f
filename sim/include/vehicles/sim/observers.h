// Observers that write a run as JSON Lines: the event log (state changes, messages sent and
// received, collisions) and the trace (poses, commands, controller state and arbitration
// winner of every robot, every k ticks).
#pragma once

#include <ostream>

#include "vehicles/sim/world.h"

namespace vehicles::sim {

// One line per event: {"tick", "time_s", "kind", "robot", ...kind-specific fields}.
class EventLogWriter : public Observer {
 public:
  explicit EventLogWriter(std::ostream& out) : out_(out) {}
  void onStep(const World& world) override;

 private:
  std::ostream& out_;
};

// One line after every `every`-th step: {"tick" (steps done), "time_s", "robots": [{"id", "x_m",
// "y_m", "yaw_rad", "left", "right" (the command just integrated), "state", "winner",
// "contributions" (share of the command per active behaviour; the shares sum to 1),
// "suppressed" (active behaviours whose share is 0)}]}: the arbitration trace.
class TraceWriter : public Observer {
 public:
  TraceWriter(std::ostream& out, std::uint64_t every) : out_(out), every_(every ? every : 1) {}
  void onStep(const World& world) override;

 private:
  std::ostream& out_;
  std::uint64_t every_;
};

// The JSON form of an event (as the event log writes it).
Json eventToJson(const Event& event);

}  // namespace vehicles::sim
