// Sensor types, registered like behaviours: a type is the "kind" of a robot model's sensor
// group. It declares its parameters (read from the group's object, and so in the robot-model
// schema and `vehicles list`), how far from its sensor its stimulus may come (the world sizes
// its grids by it), which end of the lookup table reads "nothing", and the function that
// computes each sensor's stimulus while a robot is sensed. The group's lookup table, noise and
// normalisation turn the stimulus into the readings, the same for every type.
//
// Built in: proximity (IR rays), light (irradiance) and ground (floor reflectance), in
// proximity_sensing.cpp, light_sensing.cpp and ground_sensing.cpp. A new type is one source file
// with its registration (docs/sensor-types.md).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles::sim {

struct SensorGroupModel;
struct Pose;

// What a sensor type may read of the world while one robot's group is sensed; valid only
// during the call. Every query reads the frozen snapshot of the tick (as every sensor does),
// so that the thread count never changes a reading.
class SensingContext {
 public:
  virtual ~SensingContext() = default;

  // Sensor n of the group, in the world: its position and height, and the unit axis it faces.
  struct Placed {
    double x_m, y_m, z_m;
    double dx, dy;
  };
  virtual Placed sensor(std::size_t n) const = 0;
  virtual const Pose& pose() const = 0;  // of the robot being sensed
  virtual std::size_t robot() const = 0;

  // Horizontal distance along the unit direction (dx, dy) from (x, y) at height z, rising
  // `rise` metres per metre, to the first wall, box or other robot the ray meets within max_m
  // (max_m when it meets none). Walls, boxes and robots are as tall as the world says.
  virtual double castRay(double x_m, double y_m, double dx, double dy, double max_m, double z_m,
                         double rise) const = 0;
  // Irradiance at (x, y, z) on a surface facing the horizontal unit axis (nx, ny): the world's
  // ambient plus every light's and every other robot's lamp's term (Light in world.h); with
  // occlusion, boxes between the point and a light remove its direct term.
  virtual double irradiance(double x_m, double y_m, double z_m, double nx, double ny,
                            bool occlusion) const = 0;
  // The floor's grey level (reflectance, 0 black to 1 white) at (x, y): the last listed floor
  // patch that holds the point, else the floor's own.
  virtual double floorGrey(double x_m, double y_m) const = 0;

  // The simulator's own context, for its built-in types (which read its state directly);
  // null for any other.
  virtual void* internal() const { return nullptr; }
};

struct SensorType {
  std::string name;  // the group's "kind"
  std::string doc;   // one line
  // The type's own keys of the group object, besides those every group has ("kind", "doc",
  // "noise", "lookup_table", "sensors"): validated as behaviours' parameters are, and kept in
  // SensorGroupModel::params.
  std::vector<ParamSpec> params;
  // Which row of the lookup table reads "nothing" (normalised 0); the other end reads "full"
  // (normalised 1). Proximity: the last (nothing within the ray); light: the first (darkness).
  enum class Rest { FirstRow, LastRow };
  Rest rest = Rest::FirstRow;
  // Checks the group once it is read (e.g. that a table's inputs are distances); throws
  // ConfigError at a pointer under `at`. May be empty.
  std::function<void(const SensorGroupModel&, const JsonPointer& at)> check;
  // How far beyond its sensor a stimulus may come from (m), for the grids that find what a
  // robot's sensors may meet: a proximity ray's length, 0 for what lies under the sensor or is
  // found by other means (lights). May be empty (0).
  std::function<double(const SensorGroupModel&)> reach_m;
  // Writes the stimulus of each of the group's sensors, stimulus[0 .. sensors), that its lookup
  // table maps to raw values.
  std::function<void(const SensingContext&, const SensorGroupModel&, double* stimulus)> stimulus;
};

// The sensor types a robot model may use: the built-in ones, and those added by add().
class SensorTypes {
 public:
  // Registers a type; throws std::logic_error on a duplicate name, a missing stimulus
  // function or a parameter named like a common key of a group.
  void add(SensorType type);
  const SensorType* find(std::string_view name) const;
  const std::map<std::string, SensorType, std::less<>>& types() const { return types_; }
  std::vector<std::string> names() const;

 private:
  std::map<std::string, SensorType, std::less<>> types_;
};

// A check for types whose table's inputs are distances: throws ConfigError at the table's first
// input unless it is >= 0 (`what` names the sensor: "a proximity sensor").
void requireDistanceInputs(const SensorGroupModel& group, const JsonPointer& at,
                           const std::string& what);

// The process's sensor types, with proximity, light and ground registered.
SensorTypes& sensorTypes();

// Keys every sensor group object has, whatever its kind.
inline const std::vector<std::string>& commonGroupKeys() {
  static const std::vector<std::string> keys = {"kind", "doc", "noise", "lookup_table", "sensors"};
  return keys;
}

// The built-in types' registrations (one per sensing file).
SensorType proximitySensorType();
SensorType lightSensorType();
SensorType groundSensorType();

}  // namespace vehicles::sim
