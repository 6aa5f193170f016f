// The registry of sensor types (sensor_type.h), with the built-in ones.
#include <algorithm>
#include <stdexcept>

#include "vehicles/core/document_plugins.h"
#include "vehicles/core/errors.h"
#include "vehicles/sim/robot_model.h"
#include "vehicles/sim/sensor_type.h"

namespace vehicles::sim {

void SensorTypes::add(SensorType type) {
  if (type.name.empty()) throw std::logic_error("a sensor type needs a name");
  if (types_.count(type.name)) {
    throw std::logic_error("sensor type \"" + type.name + "\" is registered twice");
  }
  if (!type.stimulus) {
    throw std::logic_error("sensor type \"" + type.name + "\" has no stimulus function");
  }
  for (const ParamSpec& p : type.params) {
    const auto& common = commonGroupKeys();
    if (std::find(common.begin(), common.end(), p.name) != common.end() || p.name == kPluginsKey) {
      throw std::logic_error("sensor type \"" + type.name + "\" declares parameter \"" + p.name +
                             "\", a key every sensor group has");
    }
  }
  std::string name = type.name;
  types_.emplace(std::move(name), std::move(type));
}

const SensorType* SensorTypes::find(std::string_view name) const {
  const auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> SensorTypes::names() const {
  std::vector<std::string> out;
  for (const auto& [name, type] : types_) out.push_back(name);
  return out;
}

void requireDistanceInputs(const SensorGroupModel& group, const JsonPointer& at,
                           const std::string& what) {
  const double first = group.table.input().front();
  if (!(first >= 0.0)) {
    throw ConfigError("", (at / "lookup_table" / 0 / 0).to_string(), "distances >= 0 for " + what,
                      describe(first));
  }
}

SensorTypes& sensorTypes() {
  static SensorTypes types = [] {
    SensorTypes t;
    t.add(proximitySensorType());
    t.add(lightSensorType());
    t.add(groundSensorType());
    return t;
  }();
  return types;
}

}  // namespace vehicles::sim
