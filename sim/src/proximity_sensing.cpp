// Phase 2, proximity sensing: the stimulus of each IR proximity sensor, the slant distance
// along its tilted ray to the first wall, box or robot within the ray's length, cast against
// what the robot's rays may reach (gathered once per robot from the grids).
#include <numbers>

#include "robot_sensing.h"
#include "vehicles/core/errors.h"

namespace vehicles::sim {

using namespace detail;

inline double World::Impl::castRayLocal(double x, double y, double dx, double dy, double max_m,
                                        double z, double rise, const SenseScratch& near) const {
  double best = max_m;
  if (near.walls) best = nearerHit(best, wallExit(x, y, dx, dy), z, rise, def.wall_height_m);
  for (const BoxFrame& b : near.boxes) {
    best = nearerHit(best, rayBox(x, y, dx, dy, b), z, rise, b.top);
  }
  for (const Disc& d : near.discs) {
    best = nearerHit(best, rayDisc(x, y, dx, dy, d.x, d.y, d.r), z, rise, d.top);
  }
  return best;
}

void World::Impl::gatherNear(std::size_t i, SenseScratch& near) const {
  const RobotState& r = robots[i];
  near.box_ids.clear();
  near.boxes.clear();
  near.discs.clear();
  const double reach = proximityReach_m();
  const double x = r.pose.x_m, y = r.pose.y_m;
  near.walls =
      !(x - reach > 0 && x + reach < def.width_m && y - reach > 0 && y + reach < def.height_m);
  // Only what lies within the reach: a ray meets nothing farther from the centre. (The
  // grid cells hold more, and each is tested by every ray: in the benchmark at 10,000
  // robots 1.65 other robots and 0.69 boxes per robot, of which 0.52 and 0.18 are within.)
  const double reach2 = reach * reach;
  box_grid.query(x - reach, y - reach, x + reach, y + reach, [&](std::uint32_t b) {
    if (boxDistance2(x, y, frames[b]) <= reach2 &&
        std::find(near.box_ids.begin(), near.box_ids.end(), b) == near.box_ids.end()) {
      near.box_ids.push_back(b);
      near.boxes.push_back(frames[b]);
    }
  });
  const double rreach = reach + max_radius_m;
  const std::uint32_t self = disc_of[i];  // (not items[k] == i: one read, not one a cell row)
  robot_grid.queryIndex(x - rreach, y - rreach, x + rreach, y + rreach, [&](std::uint32_t k) {
    const Disc& d = grid_discs[k];
    const double dx = d.x - x, dy = d.y - y, limit = reach + d.r;
    if (dx * dx + dy * dy <= limit * limit && k != self) near.discs.push_back(d);
  });
}

void World::Impl::proximityStimulus(RobotSensing& r, double* stimulus) const {
  SenseScratch& near = r.near;
  const GroupConstants& k = *r.k;
  const std::size_t count = r.group->sensors.size();
  r.gatherNear();
  const double px = robots[r.i].pose.x_m, py = robots[r.i].pose.y_m;
  // Slant distance along the tilted ray; a miss reads the ray's full length. With nothing
  // within reach every ray misses, and the casts are skipped.
  const bool clear = !near.walls && near.boxes.empty() && near.discs.empty();
  if (clear) {
    std::fill_n(stimulus, count, std::min(k.ray_horizontal_m / k.cos_elevation, k.ray_m));
    return;
  }
  const double c = r.c, s = r.s;  // (locals: the stores to stimulus could alias them)
  for (std::size_t n = 0; n < count; ++n) {
    const GroupConstants::Placed p = k.place(n, px, py, c, s);
    const double h =
        castRayLocal(p.x, p.y, p.dx, p.dy, k.ray_horizontal_m, k.z[n], k.tan_elevation, near);
    stimulus[n] = std::min(h / k.cos_elevation, k.ray_m);
  }
  r.rays += static_cast<std::uint32_t>(count);
}

double World::Impl::RobotSensing::castRay(double x, double y, double dx, double dy, double max_m,
                                          double z, double rise) const {
  // What the ray may meet was gathered within proximityReach_m() of the robot's centre; a ray
  // reaching farther asks the world's grids.
  const Pose& p = impl.robots[i].pose;
  if (std::hypot(x - p.x_m, y - p.y_m) + max_m > impl.proximityReach_m()) {
    return impl.castRayDir(x, y, dx, dy, max_m, z, rise, static_cast<int>(i));
  }
  const_cast<RobotSensing*>(this)->gatherNear();
  return impl.castRayLocal(x, y, dx, dy, max_m, z, rise, near);
}

SensorType proximitySensorType() {
  SensorType t;
  t.name = "proximity";
  t.doc =
      "infra-red proximity: the slant distance along a tilted ray to the first wall, box or "
      "robot (the table's input, m)";
  t.params = {param::number("elevation_rad", 0.0, -std::numbers::pi / 2 + 1e-6,
                            std::numbers::pi / 2 - 1e-6,
                            "upward tilt of the ray (rad); slant distance = horizontal / cos")};
  t.rest = SensorType::Rest::LastRow;
  t.check = [](const SensorGroupModel& g, const JsonPointer& at) {
    requireDistanceInputs(g, at, "a proximity sensor");
  };
  t.reach_m = [](const SensorGroupModel& g) { return g.rayLength_m(); };
  t.stimulus = [](const SensingContext& context, const SensorGroupModel&, double* stimulus) {
    World::Impl::RobotSensing& r = World::Impl::RobotSensing::of(context, "proximity");
    r.impl.proximityStimulus(r, stimulus);
  };
  return t;
}

}  // namespace vehicles::sim
