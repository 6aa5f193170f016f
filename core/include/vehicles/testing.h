// Helpers for unit-testing behaviours and arbiters without a world: a percept builder and a
// mock behaviour type with a fixed proposal and a call counter. Public, for users' own tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "vehicles/core/controller.h"
#include "vehicles/core/registry.h"
#include "vehicles/core/types.h"

namespace vehicles::testing {

// Builds a Percept step by step:
//   Percept p = PerceptBuilder().ring("light", yaws).stimulus("light", M_PI / 2, 0.8).build();
class PerceptBuilder {
 public:
  // A group of sensors on a circle of radius_m, axes pointing outwards at the given yaws
  // (rad, counter-clockwise from forward); values start at 0.
  PerceptBuilder& ring(const std::string& group, const std::vector<double>& yaw_rad,
                       double radius_m = 0.035) {
    SensorGroup g;
    for (double yaw : yaw_rad) {
      g.yaw_rad.push_back(yaw);
      g.x_m.push_back(radius_m * std::cos(yaw));
      // Snap tiny lateral offsets to 0 so that a sensor at yaw 0 counts as centred.
      const double y = radius_m * std::sin(yaw);
      g.y_m.push_back(std::abs(y) < 1e-12 ? 0.0 : y);
    }
    g.value.assign(yaw_rad.size(), 0.0);
    g.raw.assign(yaw_rad.size(), 0.0);
    percept_.groups[Symbol(group)] = std::move(g);
    return *this;
  }

  // Sets normalised values (raw = value).
  PerceptBuilder& values(const std::string& group, const std::vector<double>& values) {
    SensorGroup& g = require(group);
    g.value.assign(values.begin(), values.end());
    g.raw.assign(values.begin(), values.end());
    return *this;
  }

  // A synthetic stimulus from a direction: sensor j reads strength * max(0, cos(yaw_j - bearing)).
  PerceptBuilder& stimulus(const std::string& group, double bearing_rad, double strength) {
    SensorGroup& g = require(group);
    for (std::size_t j = 0; j < g.size(); ++j) {
      g.value[j] = strength * std::max(0.0, std::cos(g.yaw_rad[j] - bearing_rad));
      g.raw[j] = g.value[j];
    }
    return *this;
  }

  PerceptBuilder& receive(const std::string& payload, int sender = 1, double distance_m = 0.1,
                          int channel = 1) {
    percept_.inbox.push_back({channel, Symbol(payload), sender, distance_m});
    return *this;
  }
  PerceptBuilder& time(double time_s) {
    percept_.time_s = time_s;
    return *this;
  }
  PerceptBuilder& tick(std::uint64_t tick) {
    percept_.tick = tick;
    return *this;
  }
  PerceptBuilder& robot(int id) {
    percept_.robot_id = id;
    return *this;
  }
  PerceptBuilder& seed(std::uint64_t seed) {
    percept_.seed = seed;
    return *this;
  }

  Percept build() const { return percept_; }

 private:
  SensorGroup& require(const std::string& group) {
    auto it = percept_.groups.find(Symbol(group));
    if (it == percept_.groups.end()) throw std::logic_error("declare group " + group + " first");
    return it->second;
  }
  Percept percept_;
};

// A decision with its indices turned back into names, for readable assertions:
//   const auto d = named(controller, controller.step(percept));
//   CHECK(d.winner == "fear");
struct NamedDecision {
  struct Contribution {
    std::string behavior;
    double activation = 0.0;
    double weight = 0.0;
    friend bool operator==(const Contribution&, const Contribution&) = default;
  };
  struct StateChange {
    std::string machine, from, to;
    double time_s = 0.0;
    friend bool operator==(const StateChange&, const StateChange&) = default;
  };
  WheelCommand command;
  double activation = 0.0;
  std::vector<Contribution> contributions;
  std::string winner;  // "" when none
  std::vector<OutgoingMessage> outbox;
  std::vector<StateChange> state_changes;
};

inline NamedDecision named(const Controller& controller, const Decision& d) {
  NamedDecision out{d.command, d.activation, {}, controller.nodeName(d.winner), d.outbox, {}};
  for (const auto& c : d.contributions) {
    out.contributions.push_back({controller.nodeName(c.behavior), c.activation, c.weight});
  }
  for (const auto& s : d.state_changes) {
    out.state_changes.push_back({controller.nodeName(s.machine),
                                 controller.stateName(s.machine, s.from),
                                 controller.stateName(s.machine, s.to), s.time_s});
  }
  return out;
}

// Calls of every mock node by name.
using CallLog = std::map<std::string, int>;

// A behaviour with a fixed proposal that counts its calls in a shared log.
class MockBehavior : public Behavior {
 public:
  MockBehavior(std::string name, Proposal proposal, std::shared_ptr<CallLog> log)
      : name_(std::move(name)), proposal_(proposal), log_(std::move(log)) {}
  Proposal step(const Percept&) override {
    ++(*log_)[name_];
    return proposal_;
  }

 private:
  std::string name_;
  Proposal proposal_;
  std::shared_ptr<CallLog> log_;
};

// Registers the type "mock" {left, right, activation}: a MockBehavior logging into log.
inline void registerMock(Registry& registry, std::shared_ptr<CallLog> log) {
  registry.add({.name = "mock",
                .kind = NodeKind::Behavior,
                .doc = "test double: a fixed proposal, calls counted",
                .params = {param::number("left", 0.0, -1.0, 1.0, "left wheel, fraction of max"),
                           param::number("right", 0.0, -1.0, 1.0, "right wheel, fraction of max"),
                           param::number("activation", 1.0, 0.0, 1.0, "fixed activation")},
                .make_behavior = [log](const Params& p) -> std::unique_ptr<Behavior> {
                  return std::make_unique<MockBehavior>(
                      p.nodeName(),
                      Proposal{{p.number("left"), p.number("right")}, p.number("activation")}, log);
                }});
}

}  // namespace vehicles::testing
