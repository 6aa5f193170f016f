// The vocabulary every module shares: what a robot senses, what a behaviour proposes, what a
// controller commands and what the radio carries. No simulator types here.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory_resource>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vehicles/core/symbol.h"

namespace vehicles {

// Wheel speeds as fractions of the robot's maximum wheel speed, each in [-1, 1].
struct WheelCommand {
  double left = 0.0;   // fraction of max wheel speed, [-1, 1]
  double right = 0.0;  // fraction of max wheel speed, [-1, 1]

  friend bool operator==(const WheelCommand&, const WheelCommand&) = default;
};

// The command with both wheels clamped to [-1, 1] (NaN becomes 0). Inline: every behaviour and
// arbiter calls it each tick.
inline WheelCommand clamped(WheelCommand command) {
  const auto unit = [](double v) { return std::isnan(v) ? 0.0 : std::clamp(v, -1.0, 1.0); };
  return {unit(command.left), unit(command.right)};
}

// What a behaviour (or a nested arbiter) wants: a command and how strongly it wants it.
// activation is in [0, 1]; 0 means "nothing to say" and the command is then ignored.
struct Proposal {
  WheelCommand command;
  double activation = 0.0;  // [0, 1]

  bool active() const { return activation > 0.0; }
  friend bool operator==(const Proposal&, const Proposal&) = default;
};

// A radio message as received: channel, payload, who sent it and from how far. The payload is a
// name bound once (a Symbol), so that messages are copied and compared as numbers.
struct Message {
  int channel = 1;
  Symbol payload;
  int sender = -1;          // robot id of the emitter
  double distance_m = 0.0;  // emitter-receiver distance at delivery (start of the next tick), m

  friend bool operator==(const Message&, const Message&) = default;
};

// A message a controller wants to send this tick (the radio model adds sender and distance).
struct OutgoingMessage {
  int channel = 1;
  Symbol payload;

  friend bool operator==(const OutgoingMessage&, const OutgoingMessage&) = default;
};

// One double per sensor of a group (its readings, or where the sensors sit): a std::vector
// with a polymorphic allocator, so that a host may say where the values live. The simulator
// keeps all of a robot's per-sensor values in one line-aligned run, the robots in order, which
// sensing writes and deciding reads in a row (faster than a vector per list scattered over the
// heap: docs/performance.md); values made anywhere else, and any copy, live on the heap.
using PerSensor = std::pmr::vector<double>;

// One named group of identical sensors (e.g. the eight IR proximity sensors). All lists have
// the group's size. value is normalised to [0, 1] (0 nothing, 1 strongest stimulus); raw is the
// lookup-table output beside it. The poses say where each sensor sits: y_m > 0 is the robot's
// left side, yaw_rad is the sensor axis counter-clockwise from the robot's forward x axis.
struct SensorGroup {
  PerSensor value;    // normalised, [0, 1]
  PerSensor raw;      // lookup-table units (e.g. 0..4095 for the e-puck)
  PerSensor x_m;      // sensor position, robot frame, m
  PerSensor y_m;      // sensor position, robot frame, m (y > 0 is left)
  PerSensor yaw_rad;  // sensor axis, robot frame, rad

  std::size_t size() const { return value.size(); }
};

// A percept's sensor groups by name: a few (name, group) pairs in the order they were added,
// found by comparing Symbols (numbers), so that a behaviour, which binds its group's name to a
// Symbol when it is built, finds its group without comparing text. Map-like: operator[] adds an
// empty group, find returns end() when there is none.
class SensorGroups {
 public:
  using value_type = std::pair<Symbol, SensorGroup>;
  using iterator = std::vector<value_type>::iterator;
  using const_iterator = std::vector<value_type>::const_iterator;

  SensorGroup& operator[](Symbol name) {
    if (auto it = find(name); it != end()) return it->second;
    return items_.emplace_back(name, SensorGroup{}).second;
  }
  iterator find(Symbol name) {
    return std::find_if(begin(), end(), [&](const value_type& v) { return v.first == name; });
  }
  const_iterator find(Symbol name) const {
    return std::find_if(begin(), end(), [&](const value_type& v) { return v.first == name; });
  }
  // Adds the group unless one of that name is there (like std::map::emplace).
  std::pair<iterator, bool> emplace(Symbol name, SensorGroup group) {
    if (auto it = find(name); it != end()) return {it, false};
    items_.emplace_back(name, std::move(group));
    return {std::prev(end()), true};
  }
  bool contains(Symbol name) const { return find(name) != end(); }
  std::size_t size() const { return items_.size(); }
  bool empty() const { return items_.empty(); }
  iterator begin() { return items_.begin(); }
  iterator end() { return items_.end(); }
  const_iterator begin() const { return items_.begin(); }
  const_iterator end() const { return items_.end(); }

 private:
  std::vector<value_type> items_;
};

// Everything a controller may know in one tick.
struct Percept {
  SensorGroups groups;
  std::vector<Message> inbox;  // messages delivered this tick
  double time_s = 0.0;         // simulated time, s
  std::uint64_t tick = 0;      // index of this control step, from 0
  int robot_id = 0;
  std::uint64_t seed = 0;  // run seed; behaviours key their random streams on it

  // The named group, or throws PerceptError naming the group and the ones present.
  const SensorGroup& group(Symbol name) const;
  bool hasGroup(Symbol name) const { return groups.contains(name); }
};

}  // namespace vehicles
