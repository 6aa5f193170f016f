#include <algorithm>

#include "vehicles/core/arbiter.h"

namespace vehicles {

std::string Arbitration::winner() const {
  const Contribution* best = nullptr;
  for (const auto& c : contributions) {
    if (c.weight > 0.0 && (!best || c.weight > best->weight)) best = &c;
  }
  return best ? best->behavior : std::string();
}

namespace {

// The longest string std::string holds without allocating (15 in libstdc++).
std::size_t shortCapacity() { return std::string().capacity(); }

}  // namespace

void Arbitration::clear() {
  proposal = {};
  // Names too long for the short-string buffer keep their storage for add; last first, so that
  // add takes them back in order: when a node traces the same behaviours every tick, each entry
  // gets the string it had before, already big enough for its name. (Short names are simply
  // built again: that is cheaper than moving them.)
  const std::size_t short_capacity = shortCapacity();
  for (auto it = contributions.rbegin(); it != contributions.rend(); ++it) {
    if (it->behavior.capacity() > short_capacity) spare_names_.push_back(std::move(it->behavior));
  }
  contributions.clear();
}

void Arbitration::add(const std::string& behavior, double activation, double weight) {
  // Filled in place: a temporary Contribution would copy the name twice. (Member by member:
  // emplace_back(behavior, ...) into an aggregate needs C++20's parenthesized aggregate
  // initialization, which clang 14 lacks.)
  Contribution& c = contributions.emplace_back();
  if (behavior.size() > shortCapacity() && !spare_names_.empty()) {
    c.behavior = std::move(spare_names_.back());
    spare_names_.pop_back();
  }
  c.behavior = behavior;
  c.activation = activation;
  c.weight = weight;
}

void Arbitration::add(const Arbitration& child, double share) {
  for (const auto& c : child.contributions) {
    auto it = std::find_if(contributions.begin(), contributions.end(),
                           [&](const Contribution& o) { return o.behavior == c.behavior; });
    if (it == contributions.end()) {
      add(c.behavior, c.activation, c.weight * share);
    } else {
      it->activation = std::max(it->activation, c.activation);
      it->weight += c.weight * share;
    }
  }
}

void Arbitration::assign(const Arbitration& other) {
  if (&other == this) return;
  clear();
  proposal = other.proposal;
  for (const auto& c : other.contributions) add(c.behavior, c.activation, c.weight);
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
