// A robot model from JSON: body and wheel geometry, wheel-speed limit, sensor groups (per-sensor
// pose, lookup table, noise) and radio settings. Nothing robot-specific lives in C++: the
// e-puck is configs/robots/epuck.json.
#pragma once

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles::sim {

// A sensor's response: raw value and relative noise sigma as functions of the stimulus (distance
// for proximity sensors, irradiance for light sensors), linearly interpolated between rows and
// clamped to the end rows.
struct LookupTable {
  std::vector<double> input;  // strictly increasing
  std::vector<double> value;
  std::vector<double> noise;  // relative standard deviation of the value

  struct Sample {
    double value;
    double sigma;
  };
  Sample at(double x) const {
    if (x <= input.front()) return {value.front(), noise.front()};
    if (x >= input.back()) return {value.back(), noise.back()};
    const auto hi =
        static_cast<std::size_t>(std::upper_bound(input.begin(), input.end(), x) - input.begin());
    const std::size_t lo = hi - 1;
    const double t = (x - input[lo]) / (input[hi] - input[lo]);
    return {value[lo] + t * (value[hi] - value[lo]), noise[lo] + t * (noise[hi] - noise[lo])};
  }
};

enum class SensorKind { Proximity, Light };

struct SensorPose {
  double x_m = 0.0;  // robot frame, x forward
  double y_m = 0.0;  // robot frame, y left
  double z_m = 0.0;  // height above the floor
  double yaw_rad = 0.0;
};

struct SensorGroupModel {
  std::string name;
  SensorKind kind = SensorKind::Proximity;
  std::vector<SensorPose> sensors;
  LookupTable table;
  double elevation_rad = 0.0;  // proximity: upward ray tilt; slant distance = horizontal / cos
  bool occlusion = true;       // light: boxes block the direct term
  bool noise = true;           // apply the table's noise column
  // Raw values with no stimulus and with the strongest one, for normalisation: proximity reads
  // "nothing" at the ray's end (the last input) and "full" at distance 0 (the first); light
  // reads "nothing" at the first input and "full" at the last.
  double raw_none = 0.0;
  double raw_full = 1.0;

  double rayLength_m() const { return table.input.back(); }
  // (raw - raw_none) / (raw_full - raw_none), clamped to [0, 1].
  double normalise(double raw) const {
    return std::clamp((raw - raw_none) / (raw_full - raw_none), 0.0, 1.0);
  }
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

  double maxSpeed_m_s() const { return max_wheel_speed_rad_s * wheel_radius_m; }
  const SensorGroupModel* group(const std::string& name) const;
};

// Parses a robot model document; throws ConfigError naming file and pointer.
RobotModel robotModelFromJson(const Json& document, const std::string& file);

// JSON Schema (draft-07) of a robot model document.
Json robotModelSchema();

}  // namespace vehicles::sim
