// A behaviour: a pure step from (percept, own state) to a proposal.
#pragma once

#include <string>
#include <vector>

#include "vehicles/core/types.h"

namespace vehicles {

class Behavior {
 public:
  virtual ~Behavior() = default;

  // One control step. Called at most once per tick, and only in ticks in which an arbiter
  // on the active path asks for this behaviour's proposal.
  virtual Proposal step(const Percept& percept) = 0;

  // Back to the state right after construction.
  virtual void reset() {}

  // Sensor groups this behaviour reads, so hosts can check a robot model before running.
  virtual std::vector<std::string> sensorGroups() const { return {}; }
};

}  // namespace vehicles
