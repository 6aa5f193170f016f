// Changes to a world between steps: a robot's pose, a light's position, a new box. Each
// rebuilds what the world derived from what it changes (the robot grid; the light index and
// the shadow hints of that light; the box grid, the box frames and the light index), so that
// the world then steps as one built that way.
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry.h"
#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

namespace {

bool finite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

void World::setPose(int robot, Pose pose) {
  Impl& s = *impl_;
  if (robot < 0 || static_cast<std::size_t>(robot) >= s.robots.size()) {
    throw std::invalid_argument("setPose: no robot " + std::to_string(robot));
  }
  if (!finite({pose.x_m, pose.y_m, pose.yaw_rad})) {
    throw std::invalid_argument("setPose: a pose of finite numbers");
  }
  const auto i = static_cast<std::size_t>(robot);
  const Pose before = s.robots[i].pose;
  s.robots[i].pose = pose;
  s.rebuildRobotGrid();
  if (s.overlap(i) > s.def.tolerance_m) {
    s.robots[i].pose = before;
    s.rebuildRobotGrid();
    throw std::invalid_argument("setPose: robot " + std::to_string(robot) + " at (" +
                                std::to_string(pose.x_m) + ", " + std::to_string(pose.y_m) +
                                ") overlaps a wall, a box or another robot");
  }
  s.previous[i] = pose;
}

void World::moveLight(std::size_t light, double x_m, double y_m, double z_m) {
  Impl& s = *impl_;
  if (light >= s.def.lights.size()) {
    throw std::invalid_argument("moveLight: no light " + std::to_string(light));
  }
  if (!finite({x_m, y_m, z_m})) throw std::invalid_argument("moveLight: finite coordinates");
  Light& l = s.def.lights[light];
  l.x_m = x_m;
  l.y_m = y_m;
  l.z_m = z_m;
  s.buildLightIndex();
  // (the box that shadowed a robot from the light before says nothing about where it is now)
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    s.blocker[i * s.def.lights.size() + light] = Impl::kNoBox;
  }
}

std::size_t World::addBox(Box box) {
  Impl& s = *impl_;
  if (!finite({box.x_m, box.y_m, box.yaw_rad, box.size_x_m, box.size_y_m, box.height_m}) ||
      !(box.size_x_m > 0) || !(box.size_y_m > 0) || box.height_m < 0) {
    throw std::invalid_argument("addBox: finite numbers, positive sizes");
  }
  double x0, y0, x1, y1;
  boxBounds(box, x0, y0, x1, y1);
  if (x0 < 0 || y0 < 0 || x1 > s.def.width_m || y1 > s.def.height_m) {
    throw std::invalid_argument("addBox: a box inside the arena");
  }
  const BoxFrame frame = frameOf(box);
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const Pose& p = s.robots[i].pose;
    double px = 0, py = 0;
    if (discBoxPush(p.x_m, p.y_m, s.robots[i].model->body_radius_m, frame, px, py) &&
        length(px, py) > s.def.tolerance_m) {
      throw std::invalid_argument("addBox: the box overlaps robot " + std::to_string(i));
    }
  }
  s.def.boxes.push_back(box);
  s.buildBoxes();
  s.buildLightIndex();  // (the hints name boxes by index: those before keep theirs)
  return s.def.boxes.size() - 1;
}

}  // namespace vehicles::sim
