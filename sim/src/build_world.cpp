// A scenario made into a World (buildWorld, in scenario.h): every robot's model and vehicle
// read once per file (or per distinct inline document), its controller built, the robot added;
// then the world's memory estimated and refused past its budget.
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/sim/scenario.h"

namespace vehicles::sim {

namespace {

std::string lampKey(const LampModel& l) {
  return Json({l.x_m, l.y_m, l.z_m, l.intensity, l.attenuation, l.ambient}).dump();
}

}  // namespace

MemoryEstimate estimateMemory(const World& world) {
  MemoryEstimate m;
  const std::size_t n = world.robotCount();
  const double area_m2 = world.def().width_m * world.def().height_m;
  // A robot's state: its record, controller and readings (measured: about 4 KB for the e-puck
  // with the mobbing controller; twice that, to be safe).
  m.robots_bytes = 8192.0 * static_cast<double>(n);
  // Messages in reach of a receiver: every other robot's for an infinite range, else those of
  // the robots in a disc of the range, at the world's mean density; each robot sending the most
  // its controller may send in a tick.
  double sent_in_reach = 0.0;
  std::size_t senders = 0;
  bool unlimited_range = false;
  for (std::size_t s = 0; s < n; ++s) {
    const RobotState& robot = world.robot(static_cast<int>(s));
    const RadioModel& r = robot.model->radio;
    const auto sends = static_cast<double>(robot.controller.messagesPerTick());
    if (!r.enabled || sends == 0) continue;
    senders += 1;
    unlimited_range = unlimited_range || r.range_m < 0;
    sent_in_reach +=
        sends * (r.range_m < 0 ? 1.0 : std::min(1.0, 3.14159 * r.range_m * r.range_m / area_m2));
  }
  bool unbuffered = false;
  for (std::size_t r = 0; r < n; ++r) {
    const RadioModel& radio = world.robot(static_cast<int>(r)).model->radio;
    if (!radio.enabled) continue;
    unbuffered = unbuffered || radio.buffer_size < 0;
    const double heard = std::max(0.0, sent_in_reach - 1.0);  // (about: never itself)
    m.deliveries_per_tick +=
        radio.buffer_size < 0 ? heard : std::min(heard, static_cast<double>(radio.buffer_size));
  }
  // Each delivery is an inbox message and a "received" event, with their payload strings.
  m.radio_bytes = m.deliveries_per_tick * static_cast<double>(sizeof(Message) + sizeof(Event) + 64);
  std::ostringstream cause;
  cause.precision(3);
  if (m.radio_bytes > m.robots_bytes) {
    cause << "the radio: up to " << m.deliveries_per_tick << " messages delivered a tick ("
          << senders << " of " << n << " robots may send, as many as their controllers can"
          << (unlimited_range ? ", some of infinite range" : "") << "); bound them with the robot "
          << "model's radio \"buffer_size\" (messages kept per receiver and tick"
          << (unbuffered ? "; now unlimited" : "") << ") or a finite \"range_m\"";
  } else {
    cause << n << " robots of about 8 KB each";
  }
  m.cause = cause.str();
  return m;
}

World buildWorld(const Scenario& scenario, const Registry& registry) {
  World world(scenario.world);
  std::map<std::string, std::shared_ptr<const RobotModel>> models;
  std::vector<std::pair<const Json*, std::shared_ptr<const RobotModel>>> inline_models;
  std::map<std::pair<const RobotModel*, std::string>, std::shared_ptr<const RobotModel>> lamped;
  std::map<std::string, Json> vehicles;
  std::set<std::pair<std::string, const RobotModel*>> checked;  // (vehicle, model) pairs
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
    throwIfMemoryExhausted();  // (where unwinding is safe; see memory_reserve.h)
    const RobotSpec& spec = scenario.robots[i];
    const std::string where = (JsonPointer("/robots") / i).to_string();
    // The vehicle (a file or inline) may name its robot model; the scenario's takes precedence.
    // (read in place, not copied for every robot)
    const Json* vehicle = &spec.vehicle_json;
    std::string vehicle_file = spec.vehicle.empty() ? scenario.file : spec.vehicle;
    if (!spec.vehicle.empty()) {
      auto it = vehicles.find(spec.vehicle);
      if (it == vehicles.end())
        it = vehicles
                 .emplace(spec.vehicle, loadReferencedJson(spec.vehicle, scenario.file,
                                                           spec.vehicle_at, "a vehicle file"))
                 .first;
      vehicle = &it->second;
    }
    const Json& doc = *vehicle;
    std::shared_ptr<const RobotModel> model;
    if (!spec.model_json.is_null()) {
      // Inline models are parsed once per distinct content.
      for (const auto& [json, parsed] : inline_models) {
        if (*json == spec.model_json) model = parsed;
      }
      if (!model) {
        try {
          model = std::make_shared<const RobotModel>(robotModelFromJson(spec.model_json, ""));
        } catch (const ConfigError& e) {
          // Found in the scenario (top-level or per robot): point into it.
          throw e.movedInto(scenario.file, spec.model_at);
        }
        inline_models.emplace_back(&spec.model_json, model);
      }
    } else {
      std::string model_file = spec.model;
      std::string named_in = scenario.file, named_at = spec.model_at;
      if (model_file.empty() && doc.is_object() && doc.contains("robot") &&
          doc["robot"].is_string()) {
        model_file = resolvePath(vehicle_file, doc["robot"].get<std::string>());
        named_in = vehicle_file;
        named_at = (spec.vehicle.empty() ? spec.vehicle_at : std::string()) + "/robot";
      }
      if (model_file.empty()) {
        throw ConfigError(scenario.file, where,
                          "a robot model (\"robot\" in the scenario, the robot or its vehicle)",
                          "none");
      }
      auto m = models.find(model_file);
      if (m == models.end()) {
        const Json model_document =
            loadReferencedJson(model_file, named_in, named_at, "a robot model file");
        try {
          m = models
                  .emplace(model_file, std::make_shared<const RobotModel>(
                                           robotModelFromJson(model_document, model_file)))
                  .first;
        } catch (const ConfigError& e) {
          // (a mistake in the model file, which the scenario or the vehicle names)
          ConfigError included = e.includedFrom(named_in, named_at);
          if (named_in != scenario.file) {
            included = included.includedFrom(scenario.file, spec.vehicle_at);
          }
          throw included;
        }
      }
      model = m->second;
    }
    if (spec.lamp && model->lamp != spec.lamp) {
      // The robot's own lamp: a model of its own (robots with equal lamps on one model share
      // it, so that the world keeps one set of sensor constants for them).
      auto& with = lamped[{model.get(), lampKey(*spec.lamp)}];
      if (!with) {
        auto copy = std::make_shared<RobotModel>(*model);
        copy->lamp = spec.lamp;
        with = std::move(copy);
      }
      model = with;
    }
    Controller controller = [&] {
      if (!spec.vehicle.empty()) {
        try {
          return controllerFromDocument(doc, registry, vehicle_file);
        } catch (const ConfigError& e) {
          throw e.includedFrom(scenario.file, spec.vehicle_at);
        }
      }
      try {
        return controllerFromDocument(doc, registry, scenario.file);
      } catch (const ConfigError& e) {
        // Found in the scenario (top-level or per robot): point into it, as for a model.
        throw e.movedInto(scenario.file, spec.vehicle_at);
      }
    }();
    // A group the controller reads and the model lacks is a mistake in the vehicle: said there
    // (once per vehicle and model), not at the robot.
    if (checked.insert({vehicle_file + "#" + spec.vehicle_at, model.get()}).second) {
      if (spec.vehicle.empty()) {
        checkSensorGroups(controller, *model, scenario.file, spec.vehicle_at);
      } else {
        try {
          checkSensorGroups(controller, *model, vehicle_file, "");
        } catch (const ConfigError& e) {
          throw e.includedFrom(scenario.file, spec.vehicle_at);
        }
      }
    }
    try {
      world.addRobot(model, spec.pose, std::move(controller));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(scenario.file, where, "a robot that fits its world", e.what());
    }
  }
  // Refused before it runs, rather than failing with std::bad_alloc after minutes.
  const MemoryEstimate m = estimateMemory(world);
  const double budget = static_cast<double>(scenario.memory_budget_mb) * 1048576.0;
  if (m.total() > budget) {
    std::ostringstream found;
    found.precision(3);
    const double gib = m.total() / 1073741824.0;
    found << "a world estimated at " << (gib >= 1024 ? gib / 1024 : gib)
          << (gib >= 1024 ? " TiB" : " GiB") << " in a tick, mostly " << m.cause
          << "; or raise \"memory_budget_mb\"";
    throw ConfigError(scenario.file, "",
                      "a world within its memory budget of " +
                          std::to_string(scenario.memory_budget_mb) + " MB (\"memory_budget_mb\")",
                      found.str());
  }
  return world;
}

}  // namespace vehicles::sim
