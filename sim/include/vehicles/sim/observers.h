// Observers that write a run as JSON Lines: the event log (state changes, messages sent and
// received, collisions) and the trace (format 2: everything the replay page shows of every
// robot, every k ticks).
#pragma once

#include <cstdint>
#include <ostream>
#include <vector>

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

// The version of the trace format that traceHeader() names and traceLine() writes.
inline constexpr int kTraceVersion = 2;

// The trace's first line: {"format": "vehicles-trace", "version": 2, "every" (steps between
// lines), "dt_s", "seed", "robots" (count)}.
Json traceHeader(const World& world, std::uint64_t every);

// One trace line, for the state after the world's last step: {"tick" (steps done), "time_s",
// "robots": [one traceRobot() per robot], "events": [the events given, as the event log writes
// them]}.
Json traceLine(const World& world, const std::vector<Event>& events);

// One robot's traced state: {"id", "x_m", "y_m", "yaw_rad", "left", "right" (the command just
// integrated), "state", "winner", "behaviors": [{"name", "activation", "share"}] (every
// behaviour evaluated this tick, first evaluated first; active with share 0 = suppressed),
// "sensors": {group: {"value": [...] (normalised), "raw": [...]}}, "inbox": [{"sender",
// "channel", "payload", "distance_m"}], "sent": [{"channel", "payload"}], "flags": [...]}.
Json traceRobot(const World& world, int id);

// Writes the header, then a traceLine() after every `every`-th step; each line's "events" are
// those of the steps since the previous line, less the "received" ones (the inboxes hold the
// traced ticks' messages).
class TraceWriter : public Observer {
 public:
  TraceWriter(std::ostream& out, const World& world, std::uint64_t every);
  void onStep(const World& world) override;

 private:
  std::ostream& out_;
  std::uint64_t every_;
  std::vector<Event> pending_;  // events since the last line
};

// The JSON form of an event (as the event log writes it), with the names of its indices looked
// up in world (the event's robot's controller).
Json eventToJson(const World& world, const Event& event);

}  // namespace vehicles::sim
