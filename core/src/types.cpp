#include "vehicles/core/types.h"

#include <algorithm>
#include <cmath>

#include "vehicles/core/errors.h"

namespace vehicles {

namespace {
double clampUnit(double v) { return std::isnan(v) ? 0.0 : std::clamp(v, -1.0, 1.0); }
}  // namespace

WheelCommand clamped(WheelCommand command) {
  return {clampUnit(command.left), clampUnit(command.right)};
}

const SensorGroup& Percept::group(std::string_view name) const {
  auto it = groups.find(name);
  if (it != groups.end()) return it->second;
  std::vector<std::string> present;
  for (const auto& [key, unused] : groups) present.push_back(key);
  throw PerceptError("the percept has no sensor group \"" + std::string(name) + "\" (it has: " +
                     (present.empty() ? std::string("none") : joinNames(present)) + ")");
}

}  // namespace vehicles
