#include <algorithm>

#include "vehicles/core/arbiter.h"

namespace vehicles {

NodeId Arbitration::winner() const {
  const Contribution* best = nullptr;
  for (const auto& c : contributions) {
    if (c.weight > 0.0 && (!best || c.weight > best->weight)) best = &c;
  }
  return best ? best->behavior : kNoNode;
}

void Arbitration::clear() {
  proposal = {};
  contributions.clear();
}

void Arbitration::add(NodeId behavior, double activation, double weight) {
  contributions.push_back({behavior, activation, weight});
}

void Arbitration::add(const Arbitration& child, double share) {
  accumulate(contributions, child, share);
}

void Arbitration::assign(const Arbitration& other) {
  if (&other == this) return;
  proposal = other.proposal;
  contributions.assign(other.contributions.begin(), other.contributions.end());
}

void accumulate(std::vector<Contribution>& out, const Arbitration& child, double share) {
  for (const auto& c : child.contributions) {
    auto it = std::find_if(out.begin(), out.end(),
                           [&](const Contribution& o) { return o.behavior == c.behavior; });
    if (it == out.end()) {
      out.push_back({c.behavior, c.activation, c.weight * share});
    } else {
      it->activation = std::max(it->activation, c.activation);
      it->weight += c.weight * share;
    }
  }
}

}  // namespace vehicles
