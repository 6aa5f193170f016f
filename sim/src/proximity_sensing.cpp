// Phase 2, proximity sensing: the stimulus of each IR proximity sensor, the slant distance
// along its tilted ray to the first wall, box or robot within the ray's length, cast against
// what the robot's rays may reach (gathered once per robot from the grids).
#include "world_state.h"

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

std::uint32_t World::Impl::proximityStimulus(std::size_t i, const GroupConstants& k,
                                             std::size_t count, double c, double s,
                                             SenseScratch& near, bool& near_ready,
                                             double* stimulus) const {
  if (!near_ready) gatherNear(i, near);
  near_ready = true;
  const double px = robots[i].pose.x_m, py = robots[i].pose.y_m;
  // Slant distance along the tilted ray; a miss reads the ray's full length. With nothing
  // within reach every ray misses, and the casts are skipped.
  const bool clear = !near.walls && near.boxes.empty() && near.discs.empty();
  if (clear) {
    std::fill_n(stimulus, count, std::min(k.ray_horizontal_m / k.cos_elevation, k.ray_m));
    return 0;
  }
  for (std::size_t n = 0; n < count; ++n) {
    const GroupConstants::Placed p = k.place(n, px, py, c, s);
    const double h =
        castRayLocal(p.x, p.y, p.dx, p.dy, k.ray_horizontal_m, k.z[n], k.tan_elevation, near);
    stimulus[n] = std::min(h / k.cos_elevation, k.ray_m);
  }
  return static_cast<std::uint32_t>(count);
}

}  // namespace vehicles::sim
