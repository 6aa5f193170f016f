#include "vehicles/core/types.h"

#include "vehicles/core/errors.h"

namespace vehicles {

const SensorGroup& Percept::group(std::string_view name) const {
  auto it = groups.find(name);
  if (it != groups.end()) return it->second;
  std::vector<std::string> present;
  for (const auto& [key, unused] : groups) present.push_back(key);
  throw PerceptError("the percept has no sensor group \"" + std::string(name) + "\" (it has: " +
                     (present.empty() ? std::string("none") : joinNames(present)) + ")");
}

}  // namespace vehicles
