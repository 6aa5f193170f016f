// The world's public geometry queries (no noise): a ray's first hit and whether a segment is
// blocked by a box (also what radio delivery asks of boxes in the way).
#include <algorithm>
#include <cmath>

#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

double World::Impl::castRay(double x, double y, double yaw, double max_m, double z,
                            double elevation, int ignore) const {
  return castRayDir(x, y, std::cos(yaw), std::sin(yaw), max_m, z, std::tan(elevation), ignore);
}

double World::Impl::castRayDir(double x, double y, double dx, double dy, double max_m, double z,
                               double rise, int ignore) const {
  // Walls: the ray leaves [0, W] x [0, H] at the smaller exit distance.
  double best = nearerHit(max_m, wallExit(x, y, dx, dy), z, rise, def.wall_height_m);
  const double ex = x + dx * max_m, ey = y + dy * max_m;
  const double x0 = std::min(x, ex), x1 = std::max(x, ex), y0 = std::min(y, ey),
               y1 = std::max(y, ey);
  box_grid.query(x0, y0, x1, y1, [&](std::uint32_t k) {
    best = nearerHit(best, rayBox(x, y, dx, dy, frames[k]), z, rise, frames[k].top);
  });
  queryRobots(x0 - max_radius_m, y0 - max_radius_m, x1 + max_radius_m, y1 + max_radius_m,
              [&](std::size_t j) {
                if (static_cast<int>(j) == ignore) return;
                const RobotState& r = robots[j];
                const double t =
                    rayDisc(x, y, dx, dy, r.pose.x_m, r.pose.y_m, r.model->body_radius_m);
                best = nearerHit(best, t, z, rise, r.model->height_m);
              });
  return best;
}

bool World::Impl::segmentBlocked(double x0, double y0, double x1, double y1) const {
  if (def.boxes.empty()) return false;
  const double dx = x1 - x0, dy = y1 - y0;
  const double length = std::hypot(dx, dy);
  if (length == 0.0) return false;
  const double ux = dx / length, uy = dy / length;
  bool blocked = false;
  walkCells(box_grid, x0, y0, x1, y1, [&](std::size_t cell) {
    for (std::uint32_t k = box_grid.start[cell]; k < box_grid.start[cell + 1]; ++k) {
      if (rayBox(x0, y0, ux, uy, frames[box_grid.items[k]]) <= length) blocked = true;
    }
    return blocked;
  });
  return blocked;
}
double World::castRay(double x_m, double y_m, double yaw_rad, double max_m, double z_m,
                      double elevation_rad, int ignore) const {
  return impl_->castRay(x_m, y_m, yaw_rad, max_m, z_m, elevation_rad, ignore);
}

bool World::segmentBlocked(double x0_m, double y0_m, double x1_m, double y1_m) const {
  return impl_->segmentBlocked(x0_m, y0_m, x1_m, y1_m);
}

}  // namespace vehicles::sim
