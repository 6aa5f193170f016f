#include "vehicles/core/controller.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "vehicles/core/controller_hints.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"
#include "vehicles/core/prefetch.h"

namespace vehicles {

namespace {

struct Node {
  std::string name;
  JsonPointer where;
  std::unique_ptr<Behavior> behavior;
  std::unique_ptr<Arbiter> arbiter;
};

// A reference from one node (or the root entry) to another, kept to find cycles.
struct Edge {
  NodeId from;
  NodeId to;
  JsonPointer where;
};

constexpr NodeId kNoNode = static_cast<NodeId>(-1);

// What Controller::prefetch asks for of each behaviour or arbiter object: its first lines,
// where the small ones keep all their parameters and state.
constexpr std::size_t kObjectBytes = 128;

class Builder : public BuildContext {
 public:
  Builder(const Registry& registry, std::vector<Node>& nodes)
      : registry_(registry), nodes_(nodes) {}

  void declare(const std::string& name, NodeId id) { names_[name] = id; }

  // Builds a node object into slot id (which must exist).
  void build(NodeId id, const Json& object, const JsonPointer& where) {
    const Params params = registry_.validate(object, where, nodes_[id].name);
    building_.push_back(id);
    if (params.type().kind == NodeKind::Behavior) {
      auto behavior = params.type().make_behavior(params);
      nodes_[id].behavior = std::move(behavior);
    } else {
      auto arbiter = params.type().make_arbiter(params, *this);
      nodes_[id].arbiter = std::move(arbiter);
    }
    building_.pop_back();
  }

  Input input(const Json& entry, const JsonPointer& where) override {
    Input in;
    if (entry.is_object() && entry.contains("use")) {
      rejectUnknownKeys(entry, where, {"use", "weight", "threshold", "doc"}, "an input");
      if (entry.contains("weight")) {
        in.weight =
            readNumber(entry["weight"], where / "weight", 0.0, std::numeric_limits<double>::max());
      }
      if (entry.contains("threshold")) {
        in.threshold = readNumber(entry["threshold"], where / "threshold", 0.0, 1.0);
        if (in.threshold >= 1.0) {
          throw ConfigError("", (where / "threshold").to_string(),
                            "a threshold in [0, 1) (an input is active when its activation "
                            "exceeds it)",
                            describe(entry["threshold"]));
        }
      }
      in.node = reference(entry["use"], where / "use");
    } else {
      in.node = reference(entry, where);
    }
    in.name = nodes_[in.node].name;
    return in;
  }

  // Node id of a reference: a name or an inline node object.
  NodeId reference(const Json& entry, const JsonPointer& where) {
    NodeId target;
    if (entry.is_string()) {
      const std::string name = entry.get<std::string>();
      auto it = names_.find(name);
      if (it == names_.end()) {
        std::vector<std::string> known;
        for (const auto& [n, unused] : names_) known.push_back(n);
        const std::string close = closestMatch(name, known);
        throw ConfigError(
            "", where.to_string(),
            "the name of a behaviour defined under \"behaviors\" (" +
                (known.empty() ? std::string("none is defined") : "one of: " + joinNames(known)) +
                ")",
            "the undefined name \"" + name + "\"" +
                (close.empty() ? "" : " (did you mean \"" + close + "\"?)"));
      }
      target = it->second;
    } else if (entry.is_object()) {
      target = nodes_.size();
      nodes_.push_back(Node{where.to_string(), where, nullptr, nullptr});
      build(target, entry, where);
    } else {
      throw ConfigError("", where.to_string(),
                        "a behaviour name, an inline behaviour or arbiter object, or "
                        "{\"use\": ..., \"weight\": ..., \"threshold\": ...}",
                        describe(entry));
    }
    edges_.push_back({building_.empty() ? kNoNode : building_.back(), target, where});
    return target;
  }

  // Throws ConfigError at the reference that closes the first cycle found.
  void rejectCycles() const {
    std::vector<int> mark(nodes_.size(), 0);  // 0 new, 1 on the current path, 2 done
    std::vector<NodeId> path;
    for (NodeId start = 0; start < nodes_.size(); ++start) visit(start, mark, path);
  }

 private:
  void visit(NodeId id, std::vector<int>& mark, std::vector<NodeId>& path) const {
    if (mark[id] == 2) return;
    mark[id] = 1;
    path.push_back(id);
    for (const auto& e : edges_) {
      if (e.from != id) continue;
      if (mark[e.to] == 1) {
        std::string cycle;
        auto first = std::find(path.begin(), path.end(), e.to);
        for (auto it = first; it != path.end(); ++it) cycle += nodes_[*it].name + " -> ";
        cycle += nodes_[e.to].name;
        throw ConfigError("", e.where.to_string(),
                          "an input that does not lead back to \"" + nodes_[e.to].name + "\"",
                          "a cycle: " + cycle);
      }
      visit(e.to, mark, path);
    }
    path.pop_back();
    mark[id] = 2;
  }

  const Registry& registry_;
  std::vector<Node>& nodes_;
  std::map<std::string, NodeId> names_;
  std::vector<Edge> edges_;
  std::vector<NodeId> building_;
};

// Objects and arrays nested deeper than this are refused: copying and walking such a document
// recurses once per level, and a file nested some thousands deep (no configuration is) would
// overflow the stack rather than be reported.
constexpr std::size_t kMaxJsonDepth = 256;

// Keeps a JSON pointer of the parser's position, to name duplicate keys (and to refuse nesting
// deeper than kMaxJsonDepth).
class DuplicateKeyCheck {
 public:
  explicit DuplicateKeyCheck(std::string file) : file_(std::move(file)) {}

  bool operator()(int, Json::parse_event_t event, Json& parsed) {
    using Event = Json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
        if (frames_.size() == kMaxJsonDepth) {
          throw ConfigError(
              file_, pointer().to_string(),
              "objects and arrays nested at most " + std::to_string(kMaxJsonDepth) + " levels deep",
              "a deeper " + std::string(event == Event::array_start ? "array" : "object"));
        }
        frames_.push_back({event == Event::array_start, 0, {}, {}});
        break;
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        break;
      case Event::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw ConfigError(file_, pointer().to_string(), "each key once per object",
                            "the key \"" + top.key + "\" a second time");
        }
        break;
      }
      case Event::value:
        if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;  // elements seen so far (arrays)
    std::set<std::string> keys;
    std::string key;  // current key (objects)
  };
  JsonPointer pointer() const {
    JsonPointer p;
    for (const auto& f : frames_) p = f.array ? p / (f.index - 1) : p / f.key;
    return p;
  }
  std::string file_;
  std::vector<Frame> frames_;
};

// Per-tick lists in a Decision that the caller reuses: elements dropped when a list shrinks are
// kept in a spare list and taken back when it grows, so that their strings' storage survives.

// Shrinks v to size, moving the dropped elements to spare (the first dropped on top).
template <class T>
void truncate(std::vector<T>& v, std::size_t size, std::vector<T>& spare) {
  while (v.size() > size) {
    spare.push_back(std::move(v.back()));
    v.pop_back();
  }
}

// Appends value to v, assigned into an element taken from spare when there is one.
template <class T, class U>
void append(std::vector<T>& v, std::vector<T>& spare, U&& value) {
  if (spare.empty()) {
    v.push_back(std::forward<U>(value));
    return;
  }
  v.push_back(std::move(spare.back()));
  spare.pop_back();
  v.back() = std::forward<U>(value);
}

// Sets element used of v to value (assigning over an earlier tick's element when there is one)
// and counts it.
template <class T, class U>
void put(std::vector<T>& v, std::size_t& used, std::vector<T>& spare, U&& value) {
  if (used < v.size()) {
    v[used] = std::forward<U>(value);
  } else {
    append(v, spare, std::forward<U>(value));
  }
  ++used;
}

// Makes out a copy of src, assigning over out's elements.
template <class T>
void copyInto(std::vector<T>& out, const std::vector<T>& src, std::vector<T>& spare) {
  truncate(out, src.size(), spare);
  if (out.capacity() < src.size()) out.reserve(src.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = src[i];
  for (std::size_t i = out.size(); i < src.size(); ++i) append(out, spare, src[i]);
}

// The contribution with the largest share (first on ties), null when none has a share; the
// behaviour Arbitration::winner names.
const Contribution* largestShare(const std::vector<Contribution>& contributions) {
  const Contribution* best = nullptr;
  for (const auto& c : contributions) {
    if (c.weight > 0.0 && (!best || c.weight > best->weight)) best = &c;
  }
  return best;
}

}  // namespace

// What a tick reads of a node, in one array in node order: its object, and its result cached for
// the tick (rebuilt in place every tick, keeping its storage). The Node itself (name, JSON
// pointer, ownership) is read only on a node's first evaluation and on errors.
struct Slot {
  Behavior* behavior = nullptr;  // exactly one of the two is set
  Arbiter* arbiter = nullptr;
  std::uint64_t evaluated_in = 0;  // generation in which result was computed
  bool in_progress = false;
  Arbitration result;
};

// What every tick reads comes first (see Controller::prefetch): a tick of a controller in a
// large simulation waits for each cache line of its state it reads.
struct Controller::Impl : TickContext {
  std::vector<Slot> slots;
  std::uint64_t generation = 0;
  // Tick state: the percept and the decision being written (set only inside step). Messages and
  // state changes are written over the decision's earlier ones in place; the lists are cut to
  // these counts at the end of the tick.
  const Percept* current = nullptr;
  Decision* out = nullptr;
  std::size_t messages = 0;
  std::size_t changes = 0;
  Input root;
  std::vector<Node> nodes;
  Memory memory_;
  // Elements dropped from a decision's lists, kept for reuse (see truncate / append).
  std::vector<Contribution> spare_contributions;
  std::vector<OutgoingMessage> spare_messages;
  std::vector<StateChange> spare_changes;

  const Percept& percept() const override { return *current; }
  Memory& memory() override { return memory_; }
  void send(OutgoingMessage message) override {
    put(out->outbox, messages, spare_messages, std::move(message));
  }
  void sendCopy(const OutgoingMessage& message) override {
    put(out->outbox, messages, spare_messages, message);
  }
  void stateChanged(StateChange change) override {
    put(out->state_changes, changes, spare_changes, std::move(change));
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
      ~Guard() { flag = false; }
    } guard{slot.in_progress = true};
    // (slots is never resized during a tick, so result stays valid while inputs are evaluated)
    if (slot.behavior) {
      Proposal p = slot.behavior->step(*current);
      p.activation = std::isnan(p.activation) ? 0.0 : std::clamp(p.activation, 0.0, 1.0);
      p.command = clamped(p.command);
      const double weight = p.active() ? 1.0 : 0.0;
      if (result.contributions.size() == 1) {
        // Only this function writes a behaviour's result: the one entry is this behaviour's, named
        // on its first evaluation.
        result.contributions.front().activation = p.activation;
        result.contributions.front().weight = weight;
      } else {
        result.clear();
        result.add(nodes[id].name, p.activation, weight);
      }
      result.proposal = p;
    } else {
      result.clear();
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
    requireObject(config, where, "a controller object with \"behaviors\" and \"arbiter\"");
    rejectUnknownKeys(config, where, {"$schema", "doc", "behaviors", "arbiter"}, "a controller");
    if (!config.contains("arbiter")) {
      throw ConfigError("", (where / "arbiter").to_string(),
                        "the root \"arbiter\" (an arbiter object, or a behaviour name)",
                        "no such key");
    }
    auto impl = std::make_unique<Impl>();
    Builder builder(registry, impl->nodes);
    const Json empty = Json::object();
    const Json& behaviors = config.contains("behaviors") ? config["behaviors"] : empty;
    requireObject(behaviors, where / "behaviors", "an object of named behaviours");
    // Declare every name first, so that references may point forwards.
    for (const auto& item : behaviors.items()) {
      if (item.key().empty()) {
        throw ConfigError("", (where / "behaviors").to_string(), "non-empty behaviour names",
                          "an empty name");
      }
      builder.declare(item.key(), impl->nodes.size());
      impl->nodes.push_back(Node{item.key(), where / "behaviors" / item.key(), nullptr, nullptr});
    }
    NodeId id = 0;
    for (const auto& item : behaviors.items()) {
      builder.build(id++, item.value(), where / "behaviors" / item.key());
    }
    impl->root = builder.input(config["arbiter"], where / "arbiter");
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
  s.messages = 0;
  s.changes = 0;
  const Arbitration& result = s.evaluate(s.root.node);
  truncate(out.outbox, s.messages, s.spare_messages);
  truncate(out.state_changes, s.changes, s.spare_changes);
  const bool active = result.proposal.activation > s.root.threshold;
  out.activation = active ? result.proposal.activation : 0.0;
  out.command = active ? clamped(result.proposal.command) : WheelCommand{};
  if (s.slots[s.root.node].arbiter) {
    // Nothing reads the root's result again this tick, and an arbiter's result is rebuilt from
    // empty every tick: hand its trace over instead of copying it. (The root gets the
    // decision's old list, whose storage it reuses next tick; a fresh decision's list is given
    // the room first, so that the root does not grow its list again.)
    out.contributions.reserve(result.contributions.size());
    std::swap(out.contributions, s.slots[s.root.node].result.contributions);
  } else {
    // (a behaviour's cached entry is updated in place, so it must stay the controller's own)
    copyInto(out.contributions, result.contributions, s.spare_contributions);
  }
  const Contribution* winner = active ? largestShare(out.contributions) : nullptr;
  if (winner) {
    out.winner = winner->behavior;
  } else {
    out.winner.clear();
  }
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
  std::set<std::string> groups;
  for (const auto& node : impl_->nodes) {
    const auto g = node.behavior ? node.behavior->sensorGroups() : node.arbiter->sensorGroups();
    groups.insert(g.begin(), g.end());
  }
  return {groups.begin(), groups.end()};
}

std::size_t Controller::messagesPerTick() const {
  std::size_t most = 0;
  for (const auto& node : impl_->nodes) {
    if (node.arbiter) most += node.arbiter->messagesPerTick();
  }
  return most;
}

std::vector<std::string> Controller::nodeNames() const {
  std::vector<std::string> names;
  for (const auto& node : impl_->nodes) names.push_back(node.name);
  return names;
}

const Memory& Controller::memory() const { return impl_->memory_; }

Json loadJsonFile(const std::string& path) {
  const std::string text = readRegularFile(path, kMaxDocumentBytes, "a JSON file");
  try {
    return Json::parse(text, DuplicateKeyCheck(path));
  } catch (const Json::parse_error& e) {
    // Turn the byte offset into line and column.
    const std::size_t end = std::min<std::size_t>(e.byte, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    if (auto colon = what.rfind(": "); colon != std::string::npos) what = what.substr(colon + 2);
    throw ConfigError(path, "", "valid JSON",
                      "a syntax error at line " + std::to_string(line) + ", column " +
                          std::to_string(column) + ": " + what);
  } catch (const Json::out_of_range& e) {
    // nlohmann refuses numbers beyond the range of a double (e.g. 1e999).
    std::string what = e.what();
    if (auto bracket = what.find("] "); bracket != std::string::npos)
      what = what.substr(bracket + 2);
    throw ConfigError(path, "", "valid JSON with numbers a double can hold", what);
  }
}

Controller controllerFromDocument(const Json& document, const Registry& registry,
                                  const std::string& file) {
  try {
    requireObject(document, JsonPointer(), "a vehicle or controller object");
    if (document.contains("controller")) {
      rejectUnknownKeys(document, JsonPointer(),
                        {"$schema", "name", "description", "robot", "controller"}, "a vehicle");
      for (const char* key : {"name", "description", "robot", "$schema"}) {
        if (document.contains(key)) {
          readString(document[key], JsonPointer() / key, "a string");
        }
      }
      return Controller::fromJson(document["controller"], registry, file,
                                  JsonPointer("/controller"));
    }
    if (document.contains("arbiter") || document.contains("behaviors")) {
      return Controller::fromJson(document, registry, file);
    }
    // Neither kind: name the first key that is off, with the closest vehicle key.
    rejectUnknownKeys(document, JsonPointer(),
                      {"$schema", "name", "description", "robot", "controller"}, "a vehicle");
    throw ConfigError("", "",
                      "a vehicle (an object with \"controller\") or a controller (an object with "
                      "\"behaviors\" and \"arbiter\")",
                      describe(document));
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(file) : e;
  }
}

}  // namespace vehicles
