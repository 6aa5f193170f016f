// Whether a controller fits a robot model: every sensor group it reads is one the model has,
// and a mistake is reported where it is written (the behaviour's "sensor" key), with the nearest
// group the model has.
#include "vehicles/core/errors.h"
#include "vehicles/sim/robot_model.h"

namespace vehicles::sim {

void checkSensorGroups(const Controller& controller, const RobotModel& model,
                       const std::string& file, const std::string& prefix,
                       const std::string& used_by) {
  std::vector<std::string> have;
  for (const auto& g : model.groups) have.push_back(g.name);
  for (const Controller::GroupReader& r : controller.groupReaders()) {
    if (model.group(r.group)) continue;
    const std::string close = closestMatch(r.group, have);
    throw ConfigError(
        file, prefix + r.pointer,
        "a sensor group of robot model \"" + model.name + "\" (" +
            (have.empty() ? std::string("it has none") : "one of: " + joinNames(have)) + ")",
        "the group \"" + r.group + "\"" +
            (close.empty() ? std::string() : " (did you mean \"" + close + "\"?)") +
            ", read by \"" + r.node + "\"" + (used_by.empty() ? "" : "; used by " + used_by));
  }
}

}  // namespace vehicles::sim
