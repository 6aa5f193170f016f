// Building a controller's nodes from JSON (private to core): names declared first so that
// references may point forwards, inline nodes built where they appear, cycles refused.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controller_spec.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"

namespace vehicles::detail {

struct Node {
  std::string name;
  JsonPointer where;
  std::unique_ptr<Behavior> behavior;
  std::unique_ptr<Arbiter> arbiter;
  std::vector<std::string> states;  // a state machine's state names (StateChange indices)
  // The groups the node reads, each with the pointer where it is named (Controller::groupReaders).
  std::vector<std::pair<std::string, std::string>> group_pointers;
};

// A reference from one node (or the root entry) to another, kept to find cycles.
struct Edge {
  NodeId from;
  NodeId to;
  JsonPointer where;
};

class Builder : public BuildContext {
 public:
  Builder(const Registry& registry, std::vector<Node>& nodes)
      : registry_(registry), nodes_(nodes) {}

  void declare(const std::string& name, NodeId id) { names_[name] = id; }

  // Builds a node object into slot id (which must exist).
  void build(NodeId id, const Json& object, const JsonPointer& where) {
    const Params params = registry_.validate(object, where, nodes_[id].name);
    building_.push_back(id);
    std::vector<std::string> groups;
    if (params.type().kind == NodeKind::Behavior) {
      auto behavior = params.type().make_behavior(params);
      groups = behavior->sensorGroups();
      nodes_[id].behavior = std::move(behavior);
    } else {
      auto arbiter = params.type().make_arbiter(params, *this);
      nodes_[id].states = arbiter->stateNames();
      groups = arbiter->sensorGroups();
      nodes_[id].arbiter = std::move(arbiter);
    }
    // Where each group is named: the node's "sensor" key, or one of a condition's inside it.
    for (const std::string& g : groups) {
      nodes_[id].group_pointers.emplace_back(g, sensorKey(object, g, where).to_string());
    }
    building_.pop_back();
  }

  // The pointer of the first "sensor" key naming group in value (depth first), or where.
  static JsonPointer sensorKey(const Json& value, const std::string& group,
                               const JsonPointer& where) {
    if (value.is_object()) {
      const auto it = value.find("sensor");
      if (it != value.end() && it->is_string() && *it == group) return where / "sensor";
      for (const auto& item : value.items()) {
        if (!item.value().is_structured()) continue;
        const JsonPointer at = sensorKey(item.value(), group, where / item.key());
        if (at != where / item.key()) return at;
      }
    } else if (value.is_array()) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        const JsonPointer at = sensorKey(value[i], group, where / i);
        if (at != where / i) return at;
      }
    }
    return where;
  }

  Input input(const Json& entry, const JsonPointer& where) override {
    Input in;
    if (entry.is_object() && entry.contains("use")) {
      const Json e = checked(detail::useEntrySpec(), entry, where);
      in.weight = e["weight"].get<double>();
      in.threshold = e["threshold"].get<double>();
      if (in.threshold >= 1.0) {
        throw ConfigError("", (where / "threshold").to_string(),
                          "a threshold in [0, 1) (an input is active when its activation "
                          "exceeds it)",
                          describe(entry["threshold"]));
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

        throw ConfigError(
            "", where.to_string(),
            "the name of a behaviour defined under \"behaviors\" (" +
                (known.empty() ? std::string("none is defined") : "one of: " + joinNames(known)) +
                ")",
            "the undefined name \"" + name + "\"" + didYouMean(name, known));
      }
      target = it->second;
    } else if (entry.is_object()) {
      target = nodes_.size();
      nodes_.push_back(Node{where.to_string(), where, nullptr, nullptr, {}, {}});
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

}  // namespace vehicles::detail
