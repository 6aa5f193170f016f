// A behaviour: a pure step from (percept, own state) to a proposal.
#pragma once

#include <cstddef>
#include <optional>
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

  // Why this behaviour cannot read `group` when it has `sensors` sensors (e.g. a weight matrix
  // written for another count), said at one of its keys; nullopt when it can. Hosts check it
  // against a robot model before running, as sensorGroups.
  struct GroupMisfit {
    std::string key;  // the behaviour's parameter at fault ("weights")
    std::string expected;
    std::string found;
  };
  virtual std::optional<GroupMisfit> misfit(const std::string& group, std::size_t sensors) const {
    (void)group;
    (void)sensors;
    return std::nullopt;
  }
};

}  // namespace vehicles
