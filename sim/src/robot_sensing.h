// The context one robot's sensing gives its sensor groups' types (SensingContext in
// sensor_type.h), over the world's private state (private to vehicles::sim).
#pragma once

#include <stdexcept>
#include <string>

#include "world_state.h"

namespace vehicles::sim {

// What one robot's sensing gives its groups' types: the world's state, the robot, its yaw's
// cosine and sine, the scratch of what its sensors may meet (gathered once, on first need), and
// the group being read.
struct World::Impl::RobotSensing final : SensingContext {
  RobotSensing(Impl& impl, std::size_t i, double c, double s, SenseScratch& near)
      : impl(impl), i(i), c(c), s(s), near(near) {}
  Impl& impl;
  std::size_t i;
  double c, s;
  SenseScratch& near;
  const SensorGroupModel* group = nullptr;
  const GroupConstants* k = nullptr;
  bool near_ready = false, occluders_ready = false;

  // The world's context behind `context`, for a built-in type (named by `type`), which reads
  // the world's state directly; std::logic_error when called with another context.
  static RobotSensing& of(const SensingContext& context, const char* type) {
    auto* r = static_cast<RobotSensing*>(context.internal());
    if (!r) {
      throw std::logic_error(std::string("the ") + type +
                             " sensor type reads a world: call it from one");
    }
    return *r;
  }
  // What the robot's rays may meet, gathered on first need.
  void gatherNear() {
    if (!near_ready) impl.gatherNear(i, near);
    near_ready = true;
  }
  std::uint32_t rays = 0;

  Placed sensor(std::size_t n) const override {
    const Pose& p = impl.robots[i].pose;
    const GroupConstants::Placed q = k->place(n, p.x_m, p.y_m, c, s);
    return {q.x, q.y, k->z[n], q.dx, q.dy};
  }
  const Pose& pose() const override { return impl.robots[i].pose; }
  std::size_t robot() const override { return i; }
  // (proximity_sensing.cpp, light_sensing.cpp, ground_sensing.cpp)
  double castRay(double x, double y, double dx, double dy, double max_m, double z,
                 double rise) const override;
  double irradiance(double x, double y, double z, double nx, double ny,
                    bool occlusion) const override;
  double floorGrey(double x, double y) const override;
  void* internal() const override { return const_cast<RobotSensing*>(this); }
};

}  // namespace vehicles::sim
