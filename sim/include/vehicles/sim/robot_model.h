// A robot model from JSON: body and wheel geometry, wheel-speed limit, sensor groups (per-sensor
// pose, lookup table, noise) and radio settings. Nothing robot-specific lives in C++: the
// e-puck is configs/robots/epuck.json.
#pragma once

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vehicles/core/controller.h"
#include "vehicles/core/registry.h"
#include "vehicles/sim/branchless.h"

namespace vehicles::sim {

// A sensor's response: raw value and relative noise sigma as functions of the stimulus (distance
// for proximity sensors, irradiance for light sensors), linearly interpolated between rows and
// clamped to the end rows.
class LookupTable {
 public:
  // The identity on [0, 1] without noise (rows [0, 0, 0] and [1, 1, 0]).
  LookupTable() : LookupTable({0.0, 1.0}, {0.0, 1.0}, {0.0, 0.0}) {}
  // Rows (inputs[k], values[k], noises[k]); noises are relative standard deviations of the
  // value. Throws std::invalid_argument unless there are at least 2 rows, the three lists are
  // equally long and the inputs strictly increase.
  LookupTable(std::vector<double> inputs, std::vector<double> values, std::vector<double> noises)
      : input_(std::move(inputs)), value_(std::move(values)), noise_(std::move(noises)) {
    if (input_.size() < 2 || value_.size() != input_.size() || noise_.size() != input_.size()) {
      throw std::invalid_argument("a lookup table needs at least 2 rows of input, value, noise");
    }
    for (std::size_t k = 0; k + 1 < input_.size(); ++k) {
      const double width = input_[k + 1] - input_[k];
      if (!(width > 0)) throw std::invalid_argument("lookup table inputs must increase");
      value_slope_.push_back((value_[k + 1] - value_[k]) / width);
      noise_slope_.push_back((noise_[k + 1] - noise_[k]) / width);
    }
  }

  const std::vector<double>& input() const { return input_; }  // strictly increasing
  const std::vector<double>& value() const { return value_; }
  const std::vector<double>& noise() const { return noise_; }

  struct Sample {
    double value;
    double sigma;
  };
  // The row below x is a count of the inputs at or below it, not a binary search: the tables
  // are short, and a count has no data-dependent branch (a sensor's reading is data no
  // predictor guesses well). The one branch is the table's end, where a proximity ray that
  // hits nothing reads, as most do (skipping the count there saves instructions:
  // docs/performance.md). The first row is exact at
  // the low end (dx = 0).
  Sample at(double x) const {
    const std::size_t last = input_.size() - 1;
    const double xc = branchless::clamp(x, input_.front(), input_[last]);
    if (xc >= input_[last]) return {value_[last], noise_[last]};
    std::size_t lo = 0;
    for (std::size_t k = 1; k < last; ++k) lo += input_[k] <= xc;
    const double dx = xc - input_[lo];
    return {value_[lo] + dx * value_slope_[lo], noise_[lo] + dx * noise_slope_[lo]};
  }

 private:
  // The rows, and per row k < size - 1 d value / d input and d noise / d input towards row
  // k + 1 (so that reading the table divides nothing). Private, so that they always agree.
  std::vector<double> input_, value_, noise_;
  std::vector<double> value_slope_, noise_slope_;
};

struct SensorType;

struct SensorPose {
  double x_m = 0.0;  // robot frame, x forward
  double y_m = 0.0;  // robot frame, y left
  double z_m = 0.0;  // height above the floor
  double yaw_rad = 0.0;
};

struct SensorGroupModel {
  std::string name;
  const SensorType* type = nullptr;  // its kind (sensor_type.h); set by the model reader
  Json params = Json::object();      // the type's own parameters, validated, defaults filled in
  std::vector<SensorPose> sensors;
  LookupTable table;
  bool noise = true;  // apply the table's noise column
  // Raw values with no stimulus and with the strongest one, for normalisation: the ends of the
  // table, "nothing" at the type's rest row (SensorType::rest) and "full" at the other.
  double raw_none = 0.0;
  double raw_full = 1.0;

  const std::string& kind() const;  // the type's name
  double rayLength_m() const { return table.input().back(); }
  // A number among the type's parameters (its default filled in), or `otherwise` when the type
  // has no such parameter.
  double number(const std::string& param, double otherwise) const {
    const auto it = params.find(param);
    return it != params.end() && it->is_number() ? it->get<double>() : otherwise;
  }
  bool flag(const std::string& param, bool otherwise) const {
    const auto it = params.find(param);
    return it != params.end() && it->is_boolean() ? it->get<bool>() : otherwise;
  }
  // (raw - raw_none) / (raw_full - raw_none), clamped to [0, 1], computed as (raw - raw_none)
  // times inverseSpan(); sensing keeps the inverse per group and calls normaliseWith.
  double normalise(double raw) const { return normaliseWith(raw, raw_none, inverseSpan()); }
  double inverseSpan() const { return 1.0 / (raw_full - raw_none); }
  static double normaliseWith(double raw, double raw_none, double inverse_span) {
    return branchless::clamp((raw - raw_none) * inverse_span, 0.0, 1.0);
  }
};

// A lamp the robot carries: a point light (Light in world.h) that moves with it, so that other
// robots' light sensors see it (the robot's own do not).
struct LampModel {
  double x_m = 0.0;  // robot frame
  double y_m = 0.0;
  double z_m = 0.03;  // height above the floor
  double intensity = 1.0;
  std::array<double, 3> attenuation = {1.0, 0.0, 0.0};
  double ambient = 0.0;

  friend bool operator==(const LampModel&, const LampModel&) = default;
};

struct RadioModel {
  bool enabled = true;
  int channel = 1;                // emitter and receiver channel; -1 listens to all
  double range_m = -1.0;          // -1: infinite
  double aperture_rad = -1.0;     // -1: omnidirectional; else full cone angle about +x
  double loss_probability = 0.0;  // each received copy lost with this probability (seeded)
  bool blocked_by_boxes = false;  // infra-red type: boxes between emitter and receiver block
  int buffer_size = -1;           // -1: unlimited; else at most this many messages per tick
};

// The member defaults are the e-puck's, for models built in code (tests); a model file must give
// every geometry and wheel value itself.
struct RobotModel {
  std::string name;
  double body_radius_m = 0.037;
  double height_m = 0.045;
  double wheel_radius_m = 0.02;
  double axle_length_m = 0.052;
  double max_wheel_speed_rad_s = 6.28;
  std::vector<SensorGroupModel> groups;
  RadioModel radio;
  std::optional<LampModel> lamp;  // none unless the model (or the scenario's robot) gives one

  double maxSpeed_m_s() const { return max_wheel_speed_rad_s * wheel_radius_m; }
  const SensorGroupModel* group(const std::string& name) const;
};

// Parses a robot model document; throws ConfigError naming file and pointer.
RobotModel robotModelFromJson(const Json& document, const std::string& file);
// A model document with its "base" chain (paths relative to file) merged in, as
// robotModelFromJson reads it: for writing a model inline in another document.
Json robotModelWithBase(const Json& document, const std::string& file);

// JSON Schema (draft-07) of a robot model document, with a group object per registered sensor
// type.
Json robotModelSchema();

// The first sensor group the controller reads and the model lacks (its reader), if any.
std::optional<Controller::GroupReader> missingSensorGroup(const Controller& controller,
                                                          const RobotModel& model);
// The names of the model's sensor groups, in its order.
std::vector<std::string> groupNames(const RobotModel& model);

// Checks that a controller reads only sensor groups the model has. On the first group it lacks,
// throws ConfigError in the controller's file at the pointer where the group is named (prefix +
// Controller::groupReaders' pointer), naming the reading node, the model's groups and the
// nearest of them (the caller adds the documents that include it: ConfigError::includedFrom).
void checkSensorGroups(const Controller& controller, const RobotModel& model,
                       const std::string& file, const std::string& prefix = "");

// Reads a lamp object ({"x_m", "y_m", "z_m", "intensity", "attenuation", "ambient"}) checked
// against its spec, with its defaults; throws ConfigError at its pointer for an attenuation of
// all 0. Also used for a scenario's robots[].lamp.
LampModel readLamp(const Json& value, const JsonPointer& at);

}  // namespace vehicles::sim
