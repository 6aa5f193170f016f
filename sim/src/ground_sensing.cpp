// Phase 2, ground sensing: infra-red sensors that look down at the floor, as the e-puck's
// ground-sensor module. The stimulus is the effective distance Webots' infra-red distance
// sensor computes, the sensor's height divided by the floor's reflection factor
// f = 0.2 + 0.8 grey (WbDistanceSensor.cpp, for a red channel of `grey`, no roughness or
// occlusion map), so that a dark floor reads as if it were far.
#include <algorithm>
#include <cmath>

#include "robot_sensing.h"
#include "vehicles/core/errors.h"

namespace vehicles::sim {

using namespace detail;

namespace {

bool patchHolds(const FloorPatch& p, double x, double y) {
  const double dx = x - p.x_m, dy = y - p.y_m;
  if (p.radius_m > 0) return dx * dx + dy * dy <= p.radius_m * p.radius_m;
  const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  return std::abs(u) <= 0.5 * p.size_x_m && std::abs(v) <= 0.5 * p.size_y_m;
}

}  // namespace

double World::Impl::floorGrey(double x, double y) const {
  const auto& patches = def.floor.patches;
  for (std::size_t k = patches.size(); k-- > 0;) {
    if (patchHolds(patches[k], x, y)) return patches[k].grey;
  }
  return def.floor.grey;
}

double World::Impl::RobotSensing::floorGrey(double x, double y) const {
  return impl.floorGrey(x, y);
}

SensorType groundSensorType() {
  SensorType t;
  t.name = "ground";
  t.doc =
      "infra-red ground sensor looking down: its height over the floor divided by the floor's "
      "reflection factor 0.2 + 0.8 grey (the table's input, m)";
  t.rest = SensorType::Rest::LastRow;  // a black floor reads as far as the table goes
  t.check = [](const SensorGroupModel& g, const JsonPointer& at) {
    requireDistanceInputs(g, at, "a ground sensor");
    for (std::size_t n = 0; n < g.sensors.size(); ++n) {
      if (!(g.sensors[n].z_m > 0)) {
        throw ConfigError("", (at / "sensors" / n / "z_m").to_string(),
                          "the sensor's height over the floor, above 0 m",
                          describe(Json(g.sensors[n].z_m)));
      }
    }
  };
  t.stimulus = [](const SensingContext& context, const SensorGroupModel& g, double* stimulus) {
    for (std::size_t n = 0; n < g.sensors.size(); ++n) {
      const SensingContext::Placed p = context.sensor(n);
      const double grey = std::clamp(context.floorGrey(p.x_m, p.y_m), 0.0, 1.0);
      stimulus[n] = p.z_m / (0.2 + 0.8 * grey);
    }
  };
  return t;
}

}  // namespace vehicles::sim
