#include "vehicles/core/types.h"

#include "vehicles/core/errors.h"

namespace vehicles {

const SensorGroup& Percept::group(std::string_view name) const {
  // Behaviours look their groups up every tick, and a percept has a few: a scan with ==,
  // which compares lengths before characters, skips most of the tree search's ordered
  // string comparisons.
  if (groups.size() <= 8) {
    for (const auto& [key, group] : groups) {
      if (key == name) return group;
    }
  } else if (auto it = groups.find(name); it != groups.end()) {
    return it->second;
  }
  std::vector<std::string> present;
  for (const auto& [key, unused] : groups) present.push_back(key);
  throw PerceptError("the percept has no sensor group \"" + std::string(name) + "\" (it has: " +
                     (present.empty() ? std::string("none") : joinNames(present)) + ")");
}

}  // namespace vehicles
