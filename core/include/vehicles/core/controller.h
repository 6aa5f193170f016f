// A controller: named behaviours (and named arbiters) plus a root arbiter, built from JSON.
// Each tick every node on the active path is evaluated once; the root's result is the command.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles {

// What a controller decided in one tick.
struct Decision {
  WheelCommand command;     // clamped to [-1, 1]
  double activation = 0.0;  // the root's activation; 0: nothing active, the robot stops
  std::vector<Contribution> contributions;  // arbitration trace: every evaluated behaviour
  NodeId winner = kNoNode;                  // behaviour with the largest share, kNoNode if none
  std::vector<OutgoingMessage> outbox;      // messages to send this tick
  std::vector<StateChange> state_changes;   // state-machine transitions this tick
};

namespace detail {
struct ControllerHints;
}

class Controller {
 public:
  // Builds a controller from {"behaviors": {name: node, ...}, "arbiter": entry}. where is the
  // object's JSON pointer in its file (for messages); file names the file ("" for inline).
  // Throws ConfigError with the file set.
  static Controller fromJson(const Json& config, const Registry& registry,
                             const std::string& file = "",
                             const JsonPointer& where = JsonPointer());

  Controller(Controller&&) noexcept;
  Controller& operator=(Controller&&) noexcept;
  ~Controller();

  Decision step(const Percept& percept);
  // The same decision, written into out and reusing its storage (vector capacity and strings)
  // from earlier ticks: once warm, a tick does not allocate. out's earlier contents are
  // replaced; if the step throws, out is left valid but unspecified.
  void step(const Percept& percept, Decision& out);
  void reset();

  // Current state of every state machine, "name=state" joined by ", " (just "state" when there
  // is one); "" when there is none.
  std::string state() const;
  // Sensor groups any node reads, sorted.
  std::vector<std::string> sensorGroups() const;
  // Who reads each group, for messages: the node's name and the JSON pointer (in the document
  // given to fromJson) of where the group is named: the node's "sensor" key when it names the
  // group, else the node. In node order.
  struct GroupReader {
    std::string group;
    std::string node;
    std::string pointer;
  };
  std::vector<GroupReader> groupReaders() const;
  // The first behaviour that cannot read one of its groups at the size sensors(group) gives
  // (Behavior::misfit), with the pointer of its key at fault.
  struct GroupMisfit {
    GroupReader reader;  // reader.pointer: the key at fault
    std::string expected;
    std::string found;
  };
  std::optional<GroupMisfit> groupMisfit(
      const std::function<std::size_t(const std::string&)>& sensors) const;
  // The most messages the controller may send in one tick (summed over its arbiters).
  std::size_t messagesPerTick() const;
  // The names behind a decision's indices, for writing: a node's name ("" for kNoNode), and a
  // state machine's state ("" for no such machine or state).
  const std::string& nodeName(NodeId node) const;
  const std::string& stateName(NodeId machine, std::size_t state) const;
  // A node's state names, indexed as in StateChange (empty for all but state machines).
  const std::vector<std::string>& stateNames(NodeId machine) const;
  // The node of a name (as nodeNames() lists it), kNoNode when there is none.
  NodeId node(std::string_view name) const;
  // Names of all nodes (indexed by NodeId): named ones first (sorted), then inline ones (named by
  // JSON pointer) in the order they were built, each arbiter before its inline inputs.
  std::vector<std::string> nodeNames() const;
  const Memory& memory() const;

 private:
  friend struct detail::ControllerHints;  // (cache hints for hosts: core/internal/)
  struct Impl;
  explicit Controller(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Reads and parses a JSON file; ConfigError naming the file and line:column on a syntax error.
Json loadJsonFile(const std::string& path);

// Reads a JSON file that another document (referrer) names at pointer. When the file cannot be
// read (missing, not a regular file, too large), the mistake is the referrer's, at that key:
// "expected WHAT (path), found no such file"; a mistake inside the file names the file itself.
Json loadReferencedJson(const std::string& path, const std::string& referrer,
                        const std::string& pointer, const std::string& what);
// Throws what loadReferencedJson would when the file cannot be read, without reading it.
void checkReferencedFile(const std::string& path, const std::string& referrer,
                         const std::string& pointer, const std::string& what);

// Builds a controller from a document that is either a vehicle ({"controller": {...}, optional
// "robot", "name", "description", "$schema"}) or a bare controller ({"behaviors", "arbiter"}).
Controller controllerFromDocument(const Json& document, const Registry& registry,
                                  const std::string& file);

}  // namespace vehicles
