#include "vehicles/core/types.h"

#include <algorithm>

#include "vehicles/core/errors.h"

namespace vehicles {

const SensorGroup& Percept::group(Symbol name) const {
  if (auto it = groups.find(name); it != groups.end()) return it->second;
  std::vector<std::string> present;
  for (const auto& [key, unused] : groups) present.push_back(key.text());
  std::sort(present.begin(), present.end());
  throw PerceptError("the percept has no sensor group \"" + name.text() + "\" (it has: " +
                     (present.empty() ? std::string("none") : joinNames(present)) + ")");
}

}  // namespace vehicles
