#include "vehicles/core/controller.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "controller_builder.h"
#include "controller_spec.h"
#include "vehicles/core/controller_hints.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/prefetch.h"

namespace vehicles {

using detail::Builder;
using detail::Node;

namespace {

// What ControllerHints::prefetch asks for of each behaviour or arbiter object: its first lines,
// where the small ones keep all their parameters and state.
constexpr std::size_t kObjectBytes = 128;

const std::string kNoName;

}  // namespace

// What a tick reads of a node, in one array in node order: its object, and its result cached for
// the tick (rebuilt in place every tick, keeping its storage). The Node itself (name, JSON
// pointer, ownership) is read only on errors and when names are written.
struct Slot {
  Behavior* behavior = nullptr;  // exactly one of the two is set
  Arbiter* arbiter = nullptr;
  std::uint64_t evaluated_in = 0;  // generation in which result was computed
  bool in_progress = false;
  Arbitration result;
};

// What every tick reads comes first (see ControllerHints::prefetch): a tick of a controller in a
// large simulation waits for each cache line of its state it reads.
struct Controller::Impl : TickContext {
  std::vector<Slot> slots;
  std::uint64_t generation = 0;
  // Tick state: the percept and the decision being written (set only inside step), and the
  // arbiter being evaluated (whose state changes are reported).
  const Percept* current = nullptr;
  Decision* out = nullptr;
  NodeId evaluating = kNoNode;
  Input root;
  Memory memory_;
  std::vector<Node> nodes;

  const Percept& percept() const override { return *current; }
  Memory& memory() override { return memory_; }
  void send(OutgoingMessage message) override { out->outbox.push_back(message); }
  void stateChanged(StateChange change) override {
    change.machine = evaluating;
    out->state_changes.push_back(change);
  }

  const Arbitration& evaluate(NodeId id) override {
    if (id >= slots.size()) throw std::logic_error("evaluate: no such node");
    Slot& slot = slots[id];
    Arbitration& result = slot.result;
    if (slot.evaluated_in == generation) return result;
    if (slot.in_progress) throw std::logic_error("evaluate: cycle through " + nodes[id].name);
    // Cleared on every exit, so that an exception (e.g. a PerceptError) leaves the node usable.
    struct Guard {
      bool& flag;
      NodeId& evaluating;
      NodeId outer;
      ~Guard() {
        flag = false;
        evaluating = outer;
      }
    } guard{slot.in_progress = true, evaluating, evaluating};
    // (slots is never resized during a tick, so result stays valid while inputs are evaluated)
    if (slot.behavior) {
      Proposal p = slot.behavior->step(*current);
      p.activation = std::isnan(p.activation) ? 0.0 : std::clamp(p.activation, 0.0, 1.0);
      p.command = clamped(p.command);
      result.clear();
      result.add(id, p.activation, p.active() ? 1.0 : 0.0);
      result.proposal = p;
    } else {
      result.clear();
      evaluating = id;
      slot.arbiter->arbitrate(*this, result);
    }
    slot.evaluated_in = generation;
    return result;
  }
};

Controller::Controller(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Controller::Controller(Controller&&) noexcept = default;
Controller& Controller::operator=(Controller&&) noexcept = default;
Controller::~Controller() = default;

Controller Controller::fromJson(const Json& config, const Registry& registry,
                                const std::string& file, const JsonPointer& where) {
  try {
    checked(detail::controllerSpec(), config, where);
    auto impl = std::make_unique<Impl>();
    Builder builder(registry, impl->nodes);
    const Json empty = Json::object();
    const Json& behaviors = config.contains("behaviors") ? config["behaviors"] : empty;
    // Declare every name first, so that references may point forwards.
    for (const auto& item : behaviors.items()) {
      if (item.key().empty()) {
        throw ConfigError("", (where / "behaviors").to_string(), "non-empty behaviour names",
                          "an empty name");
      }
      builder.declare(item.key(), impl->nodes.size());
      impl->nodes.push_back(
          Node{item.key(), where / "behaviors" / item.key(), nullptr, nullptr, {}, {}});
    }
    // Each named node, and the root, on its own: the mistakes of all are reported at once.
    ErrorList errors;
    NodeId id = 0;
    for (const auto& item : behaviors.items()) {
      try {
        builder.build(id, item.value(), where / "behaviors" / item.key());
      } catch (const ConfigError& e) {
        errors.add(e);
      }
      ++id;
    }
    try {
      impl->root = builder.input(config["arbiter"], where / "arbiter");
    } catch (const ConfigError& e) {
      errors.add(e);
    }
    errors.throwIfAny();
    builder.rejectCycles();
    for (const Node& node : impl->nodes) {
      impl->slots.push_back({node.behavior.get(), node.arbiter.get(), 0, false, {}});
    }
    return Controller(std::move(impl));
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
}

Decision Controller::step(const Percept& percept) {
  Decision d;
  step(percept, d);
  return d;
}

void Controller::step(const Percept& percept, Decision& out) {
  Impl& s = *impl_;
  ++s.generation;
  // Cleared on every exit, so that nothing points at the caller's objects between ticks.
  struct Guard {
    Impl& s;
    ~Guard() {
      s.current = nullptr;
      s.out = nullptr;
    }
  } guard{s};
  s.current = &percept;
  s.out = &out;
  out.outbox.clear();  // (the lists keep their capacity: a warm tick does not allocate)
  out.state_changes.clear();
  const Arbitration& result = s.evaluate(s.root.node);
  const bool active = result.proposal.activation > s.root.threshold;
  out.activation = active ? result.proposal.activation : 0.0;
  out.command = active ? clamped(result.proposal.command) : WheelCommand{};
  out.contributions.assign(result.contributions.begin(), result.contributions.end());
  out.winner = active ? result.winner() : kNoNode;
  if (!active) {
    for (auto& c : out.contributions) c.weight = 0.0;
  }
}

void detail::ControllerHints::prefetch(const Controller& controller, int stage) {
  const Controller::Impl& s = *controller.impl_;
  if (stage <= 0) {
    // The part every tick reads (see Impl).
    const auto* begin = reinterpret_cast<const char*>(&s);
    prefetchBytes(begin, static_cast<std::size_t>(reinterpret_cast<const char*>(&s.nodes) - begin));
  } else if (stage == 1) {
    prefetchBytes(s.slots.data(), s.slots.size() * sizeof(Slot));
  } else {
    for (const Slot& slot : s.slots) {
      prefetchBytes(slot.behavior ? static_cast<const void*>(slot.behavior) : slot.arbiter,
                    kObjectBytes);
      const auto& c = slot.result.contributions;
      prefetchBytes(c.data(), c.size() * sizeof(Contribution));
    }
  }
}

void Controller::reset() {
  Impl& s = *impl_;
  for (auto& node : s.nodes) {
    if (node.behavior) node.behavior->reset();
    if (node.arbiter) node.arbiter->reset();
  }
  s.memory_ = {};
  ++s.generation;
}

std::string Controller::state() const {
  std::vector<std::pair<std::string, std::string>> states;
  for (const auto& node : impl_->nodes) {
    if (node.arbiter && !node.arbiter->state().empty()) {
      states.emplace_back(node.name, node.arbiter->state());
    }
  }
  if (states.size() == 1) return states.front().second;
  std::string out;
  for (const auto& [name, state] : states) out += (out.empty() ? "" : ", ") + name + "=" + state;
  return out;
}

std::vector<std::string> Controller::sensorGroups() const {
  std::set<std::string> groups;  // (each node's, as it said when built: see groupReaders)
  for (const auto& node : impl_->nodes) {
    for (const auto& [group, pointer] : node.group_pointers) groups.insert(group);
  }
  return {groups.begin(), groups.end()};
}

std::vector<Controller::GroupReader> Controller::groupReaders() const {
  std::vector<GroupReader> out;
  for (const auto& node : impl_->nodes) {
    for (const auto& [group, pointer] : node.group_pointers)
      out.push_back({group, node.name, pointer});
  }
  return out;
}

std::optional<Controller::GroupMisfit> Controller::groupMisfit(
    const std::function<std::size_t(const std::string&)>& sensors) const {
  for (const auto& node : impl_->nodes) {
    if (!node.behavior) continue;
    for (const auto& [group, pointer] : node.group_pointers) {
      if (auto m = node.behavior->misfit(group, sensors(group))) {
        return GroupMisfit{{group, node.name, (node.where / m->key).to_string()},
                           std::move(m->expected),
                           std::move(m->found)};
      }
    }
  }
  return std::nullopt;
}

std::size_t Controller::messagesPerTick() const {
  std::size_t most = 0;
  for (const auto& node : impl_->nodes) {
    if (node.arbiter) most += node.arbiter->messagesPerTick();
  }
  return most;
}

const std::string& Controller::nodeName(NodeId node) const {
  return node < impl_->nodes.size() ? impl_->nodes[node].name : kNoName;
}

const std::string& Controller::stateName(NodeId machine, std::size_t state) const {
  const auto& states = stateNames(machine);
  return state < states.size() ? states[state] : kNoName;
}

const std::vector<std::string>& Controller::stateNames(NodeId machine) const {
  static const std::vector<std::string> none;
  return machine < impl_->nodes.size() ? impl_->nodes[machine].states : none;
}

NodeId Controller::node(std::string_view name) const {
  for (NodeId id = 0; id < impl_->nodes.size(); ++id) {
    if (impl_->nodes[id].name == name) return id;
  }
  return kNoNode;
}

std::vector<std::string> Controller::nodeNames() const {
  std::vector<std::string> names;
  for (const auto& node : impl_->nodes) names.push_back(node.name);
  return names;
}

const Memory& Controller::memory() const { return impl_->memory_; }

Controller controllerFromDocument(const Json& document, const Registry& registry,
                                  const std::string& file) {
  try {
    requireObject(document, JsonPointer(), "a vehicle or controller object");
    if (document.contains("controller")) {
      checked(detail::vehicleSpec(), document, JsonPointer());
      return Controller::fromJson(document["controller"], registry, file,
                                  JsonPointer("/controller"));
    }
    if (document.contains("arbiter") || document.contains("behaviors")) {
      return Controller::fromJson(document, registry, file);
    }
    // Neither kind: name the first key that is off, with the closest vehicle key.
    std::vector<std::string> vehicle_keys;
    for (const ParamSpec& f : detail::vehicleSpec().fields) vehicle_keys.push_back(f.name);
    rejectUnknownKeys(document, JsonPointer(), vehicle_keys, "a vehicle");
    throw ConfigError("", "",
                      "a vehicle (an object with \"controller\") or a controller (an object with "
                      "\"behaviors\" and \"arbiter\")",
                      describe(document));
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(file) : e;
  }
}

}  // namespace vehicles
