#include "vehicles/core/controller.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "vehicles/core/errors.h"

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

// Keeps a JSON pointer of the parser's position, to name duplicate keys.
class DuplicateKeyCheck {
 public:
  explicit DuplicateKeyCheck(std::string file) : file_(std::move(file)) {}

  bool operator()(int, Json::parse_event_t event, Json& parsed) {
    using Event = Json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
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

}  // namespace

struct Controller::Impl : TickContext {
  std::vector<Node> nodes;
  Input root;
  // Per-tick evaluation cache.
  std::vector<Arbitration> cache;
  std::vector<std::uint64_t> evaluated_in;  // generation in which cache[i] was computed
  std::vector<char> in_progress;
  std::uint64_t generation = 0;
  // Tick state.
  const Percept* current = nullptr;
  Memory memory_;
  std::vector<OutgoingMessage> outbox;
  std::vector<StateChange> changes;

  const Percept& percept() const override { return *current; }
  Memory& memory() override { return memory_; }
  void send(OutgoingMessage message) override { outbox.push_back(std::move(message)); }
  void stateChanged(StateChange change) override { changes.push_back(std::move(change)); }

  const Arbitration& evaluate(NodeId id) override {
    if (id >= nodes.size()) throw std::logic_error("evaluate: no such node");
    if (evaluated_in[id] == generation) return cache[id];
    if (in_progress[id]) throw std::logic_error("evaluate: cycle through " + nodes[id].name);
    // Cleared on every exit, so that an exception (e.g. a PerceptError) leaves the node usable.
    struct Guard {
      char& flag;
      ~Guard() { flag = 0; }
    } guard{in_progress[id] = 1};
    Node& node = nodes[id];
    Arbitration result;
    if (node.behavior) {
      result.proposal = node.behavior->step(*current);
      const double a = result.proposal.activation;
      result.proposal.activation = std::isnan(a) ? 0.0 : std::clamp(a, 0.0, 1.0);
      result.proposal.command = clamped(result.proposal.command);
      result.contributions.push_back(
          {node.name, result.proposal.activation, result.proposal.active() ? 1.0 : 0.0});
    } else {
      result = node.arbiter->arbitrate(*this);
    }
    cache[id] = std::move(result);
    evaluated_in[id] = generation;
    return cache[id];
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
    const std::size_t n = impl->nodes.size();
    impl->cache.resize(n);
    impl->evaluated_in.assign(n, 0);
    impl->in_progress.assign(n, 0);
    return Controller(std::move(impl));
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
}

Decision Controller::step(const Percept& percept) {
  Impl& s = *impl_;
  ++s.generation;
  s.current = &percept;
  s.outbox.clear();
  s.changes.clear();
  const Arbitration& result = s.evaluate(s.root.node);
  Decision d;
  const bool active = result.proposal.activation > s.root.threshold;
  d.activation = active ? result.proposal.activation : 0.0;
  d.command = active ? clamped(result.proposal.command) : WheelCommand{};
  d.contributions = result.contributions;
  if (!active) {
    for (auto& c : d.contributions) c.weight = 0.0;
  }
  d.winner = active ? result.winner() : std::string();
  d.outbox = std::move(s.outbox);
  d.state_changes = std::move(s.changes);
  s.outbox = {};
  s.changes = {};
  s.current = nullptr;
  return d;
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

std::vector<std::string> Controller::nodeNames() const {
  std::vector<std::string> names;
  for (const auto& node : impl_->nodes) names.push_back(node.name);
  return names;
}

const Memory& Controller::memory() const { return impl_->memory_; }

Json loadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(path, "", "a readable JSON file",
                      std::string("an error opening it: ") + std::strerror(errno));
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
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
