// An arbiter fuses the proposals of its inputs (behaviours or nested arbiters) into one proposal,
// and may send messages and keep state (the state machine). It reports which behaviours
// contributed, and with what share of the command: the arbitration trace.
#pragma once

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "vehicles/core/types.h"

namespace vehicles {

// One behaviour's part in an arbitration result. weight is its share of the final command in
// [0, 1] (shares of a result sum to 1 when anything is active); an active behaviour with weight
// 0 was suppressed.
struct Contribution {
  std::string behavior;
  double activation = 0.0;  // the behaviour's own activation this tick, [0, 1]
  double weight = 0.0;      // share of the command, [0, 1]

  friend bool operator==(const Contribution&, const Contribution&) = default;
};

struct Arbitration {
  Proposal proposal;
  std::vector<Contribution> contributions;  // in first-evaluated order, one per behaviour

  // The behaviour with the largest share ("" when nothing was active); ties go to the first.
  std::string winner() const;
};

// Adds child's contributions, scaled by share, into out (merging entries of the same behaviour).
void accumulate(std::vector<Contribution>& out, const Arbitration& child, double share);

// Index of a node (behaviour or arbiter) inside its controller.
using NodeId = std::size_t;

// An arbiter's input: a node plus the per-input settings every arbiter honours.
struct Input {
  NodeId node = 0;
  double weight = 1.0;     // relative weight (weighted, winner-take-all, voting)
  double threshold = 0.0;  // the input counts as active only when activation > threshold
  std::string name;        // the node's name, for traces and messages
};

// Controller-wide memory that conditions and actions read and write.
struct Memory {
  std::set<std::string> flags;  // flags set by `set` actions and not cleared since
  std::set<std::string> sent;   // payloads this robot has sent (any channel)
};

// A state machine changed state.
struct StateChange {
  std::string machine;  // node name of the state machine
  std::string from;
  std::string to;
  double time_s = 0.0;

  friend bool operator==(const StateChange&, const StateChange&) = default;
};

// What an arbiter may do during one tick.
class TickContext {
 public:
  virtual ~TickContext() = default;
  virtual const Percept& percept() const = 0;
  // The node's result for this tick; each node is evaluated at most once per tick.
  virtual const Arbitration& evaluate(NodeId node) = 0;
  virtual void send(OutgoingMessage message) = 0;
  virtual Memory& memory() = 0;
  virtual void stateChanged(StateChange change) = 0;
};

class Arbiter {
 public:
  virtual ~Arbiter() = default;
  virtual Arbitration arbitrate(TickContext& context) = 0;
  // Back to the state right after construction.
  virtual void reset() {}
  // The current state for state machines, "" for stateless arbiters.
  virtual std::string state() const { return {}; }
  // Sensor groups the arbiter itself reads (in conditions), not those of its inputs.
  virtual std::vector<std::string> sensorGroups() const { return {}; }
};

}  // namespace vehicles
