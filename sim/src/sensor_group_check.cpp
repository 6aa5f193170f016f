// Whether a controller fits a robot model: every sensor group it reads is one the model has,
// and a mistake is reported where it is written (the behaviour's "sensor" key), with the nearest
// group the model has.
#include "vehicles/core/errors.h"
#include "vehicles/sim/robot_model.h"

namespace vehicles::sim {

std::optional<Controller::GroupReader> missingSensorGroup(const Controller& controller,
                                                          const RobotModel& model) {
  for (Controller::GroupReader& r : controller.groupReaders()) {
    if (!model.group(r.group)) return std::move(r);
  }
  return std::nullopt;
}

std::vector<std::string> groupNames(const RobotModel& model) {
  std::vector<std::string> names;
  for (const auto& g : model.groups) names.push_back(g.name);
  return names;
}

namespace {

// ", read by \"fear\"", or for an inline node (named by its pointer) ", read by the node at
// /controller/arbiter".
std::string readBy(const std::string& node) {
  return node.starts_with('/') ? ", read by the node at " + node : ", read by \"" + node + "\"";
}

}  // namespace

void checkSensorGroups(const Controller& controller, const RobotModel& model,
                       const std::string& file, const std::string& prefix) {
  const auto r = missingSensorGroup(controller, model);
  if (!r) {
    // Every group is there; each behaviour must also fit its group's size.
    const auto m = controller.groupMisfit(
        [&](const std::string& group) { return model.group(group)->sensors.size(); });
    if (m) {
      throw ConfigError(
          file, prefix + m->reader.pointer, m->expected,
          m->found + ", for robot model \"" + model.name + "\"" + readBy(m->reader.node));
    }
    return;
  }
  const std::vector<std::string> have = groupNames(model);
  throw ConfigError(
      file, prefix + r->pointer,
      "a sensor group of robot model \"" + model.name + "\" (" +
          (have.empty() ? std::string("it has none") : "one of: " + joinNames(have)) + ")",
      "the group \"" + r->group + "\"" + didYouMean(r->group, have) + readBy(r->node));
}

}  // namespace vehicles::sim
