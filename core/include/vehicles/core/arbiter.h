// An arbiter fuses the proposals of its inputs (behaviours or nested arbiters) into one proposal,
// and may send messages and keep state (the state machine). It reports which behaviours
// contributed, and with what share of the command: the arbitration trace.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "vehicles/core/types.h"

namespace vehicles {

// Index of a node (behaviour or arbiter) inside its controller: names are bound to these when
// the controller is built, and Controller::nodeName gives a name back for writing.
using NodeId = std::size_t;
inline constexpr NodeId kNoNode = static_cast<NodeId>(-1);

// One behaviour's part in an arbitration result. weight is its share of the final command in
// [0, 1] (shares of a result sum to 1 when anything is active); an active behaviour with weight
// 0 was suppressed.
struct Contribution {
  NodeId behavior = kNoNode;  // the behaviour's node
  double activation = 0.0;    // the behaviour's own activation this tick, [0, 1]
  double weight = 0.0;        // share of the command, [0, 1]

  friend bool operator==(const Contribution&, const Contribution&) = default;
};

struct Arbitration {
  Proposal proposal;
  std::vector<Contribution> contributions;  // in first-evaluated order, one per behaviour

  // The behaviour with the largest share (kNoNode when nothing was active); ties go to the
  // first.
  NodeId winner() const;

  // Building a result in place, as arbiters do each tick (the vector keeps its capacity, so a
  // warm controller does not allocate).

  // Back to no proposal and no contributions.
  void clear();
  // Appends one behaviour's contribution (the caller keeps behaviours unique).
  void add(NodeId behavior, double activation, double weight);
  // Adds child's contributions, scaled by share, merging entries of the same behaviour (as
  // accumulate does).
  void add(const Arbitration& child, double share);
  // Becomes a copy of other (proposal and contributions).
  void assign(const Arbitration& other);
};

// Adds child's contributions, scaled by share, into out (merging entries of the same behaviour).
void accumulate(std::vector<Contribution>& out, const Arbitration& child, double share);

// An arbiter's input: a node plus the per-input settings every arbiter honours.
struct Input {
  NodeId node = 0;
  double weight = 1.0;     // relative weight (weighted, winner-take-all, voting)
  double threshold = 0.0;  // the input counts as active only when activation > threshold
  std::string name;        // the node's name, for messages while building
};

// Controller-wide memory that conditions and actions read and write.
struct Memory {
  SymbolSet flags;  // flags set by `set` actions and not cleared since
  SymbolSet sent;   // payloads this robot has sent (any channel)
};

// A state machine changed state. The states are indices into the machine's
// Arbiter::stateNames() (Controller::stateName gives the names).
struct StateChange {
  NodeId machine = kNoNode;  // the state machine's node (set by the controller)
  std::size_t from = 0;
  std::size_t to = 0;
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
  // The evaluating state machine changed state (the controller sets change.machine).
  virtual void stateChanged(StateChange change) = 0;
};

class Arbiter {
 public:
  virtual ~Arbiter() = default;
  // Fuses this tick's inputs (context.evaluate) into out. out arrives cleared (as after
  // Arbitration::clear) but keeps its storage from earlier ticks: fill it with out.add and
  // out.assign, and keep any per-tick scratch in members sized at construction, so that the
  // controller's steady-state tick does not allocate.
  virtual void arbitrate(TickContext& context, Arbitration& out) = 0;
  // Back to the state right after construction.
  virtual void reset() {}
  // The current state for state machines, "" for stateless arbiters.
  virtual std::string state() const { return {}; }
  // The names of the states StateChange indices refer to (state machines; none for others).
  virtual std::vector<std::string> stateNames() const { return {}; }
  // Sensor groups the arbiter itself reads (in conditions), not those of its inputs.
  virtual std::vector<std::string> sensorGroups() const { return {}; }
  // The most messages the arbiter itself may send in one tick (its actions; for the world's
  // memory estimate), not counting its inputs'.
  virtual std::size_t messagesPerTick() const { return 0; }
};

}  // namespace vehicles
