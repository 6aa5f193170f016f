// The limit's set-up (limit.h): the world, robot model and controller numbers copied out of a
// library world into flat arrays, and the grids and light index laid out as the library lays
// out its own (world.cpp, light_index.cpp, grid.h), so that the step visits things in the same
// order.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "limit.h"
#include "limit_geometry.h"
#include "vehicles/behaviors/behaviors.h"
#include "vehicles/core/random.h"
#include "vehicles/sim/robot_model.h"

namespace vehicles::bench {

using namespace limit;

namespace {

std::size_t gridCells(std::size_t items) { return std::max<std::size_t>(1024, 4 * items); }

// The robot count the library's robot grid was last sized for after adding `robots` robots one
// by one and stepping (World::addRobot and rebuildRobotGrid): its cells depend on it.
std::size_t gridRobots(std::size_t robots) {
  std::size_t sized = 0, gridded = 0;
  const auto rebuild = [&](std::size_t n) {
    if (n > sized) sized = 2 * n;
    gridded = n;
  };
  for (std::size_t n = 1; n <= robots; ++n) {
    if (n == 1) {
      rebuild(1);  // the first robot sets the cell size
    } else if (static_cast<double>(n - gridded) >
               std::max(64.0, 4 * std::sqrt(static_cast<double>(n)))) {
      rebuild(n);
    }
  }
  if (gridded != robots) rebuild(robots);  // the first tick's
  return sized;
}

void copyGroup(const sim::SensorGroupModel& g, LimitWorld::Group& out) {
  if (g.sensors.size() != 8)
    throw std::invalid_argument("the limit's sensor groups have 8 sensors");
  for (std::size_t n = 0; n < 8; ++n) {
    const sim::SensorPose& p = g.sensors[n];
    out.x[n] = p.x_m;
    out.y[n] = p.y_m;
    out.z[n] = p.z_m;
    out.cos_yaw[n] = std::cos(p.yaw_rad);
    out.sin_yaw[n] = std::sin(p.yaw_rad);
  }
  LimitWorld::Table& t = out.table;
  t.input = g.table.input();
  t.value = g.table.value();
  t.noise = g.table.noise();
  for (std::size_t k = 0; k + 1 < t.input.size(); ++k) {
    const double width = t.input[k + 1] - t.input[k];
    t.value_slope.push_back((t.value[k + 1] - t.value[k]) / width);
    t.noise_slope.push_back((t.noise[k + 1] - t.noise[k]) / width);
  }
  out.raw_min = std::min(t.value.front(), t.value.back());
  out.raw_max = std::max(t.value.front(), t.value.back());
  out.raw_none = g.raw_none;
  out.inverse_span = g.inverseSpan();
  out.noisy = g.noise;
  out.purpose = purposeKey(g.name);
}

// The behaviour named by a layer of the controller's subsumption, of the given type.
const Json& layer(const Json& controller, std::size_t k, const std::string& type) {
  const Json& arbiter = controller.at("arbiter");
  const Json& layers = arbiter.at("layers");
  if (arbiter.at("type") != "subsumption" || layers.size() != 3 || !layers[k].is_string()) {
    throw std::invalid_argument("the limit's controller is a subsumption of 3 named layers");
  }
  const Json& b = controller.at("behaviors").at(layers[k].get<std::string>());
  if (b.at("type") != type || b.contains("weights") || b.value("transfer", "linear") != "linear") {
    throw std::invalid_argument("the limit's layers are fear, avoid_obstacles and cruise");
  }
  return b;
}

}  // namespace

void LimitWorld::Grid::setup(double width_m, double height_m, double cell_m_min,
                             std::size_t max_cells) {
  const double most = static_cast<double>(max_cells);
  cell_m = std::max(
      {cell_m_min, 1e-3, std::sqrt(width_m * height_m / most), std::max(width_m, height_m) / most});
  nx = std::max(1, static_cast<int>(std::ceil(width_m / cell_m)));
  ny = std::max(1, static_cast<int>(std::ceil(height_m / cell_m)));
  start.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
  count.assign(static_cast<std::size_t>(nx) * ny, 0);
}
LimitWorld::LimitWorld(const sim::World& world, const Json& vehicle) {
  const sim::WorldDef& d = world.def();
  if (world.robotCount() == 0 || world.tick() != 0) {
    throw std::invalid_argument("the limit copies a world with robots before its first step");
  }
  width_m_ = d.width_m;
  height_m_ = d.height_m;
  wall_height_m_ = d.wall_height_m;
  ambient_irradiance_ = d.ambient_irradiance;
  dt_s_ = d.dt_s;
  tolerance_m_ = d.tolerance_m;
  seed_ = d.seed;
  tick_ = 0;
  const sim::RobotModel& m = *world.robot(0).model;
  const std::size_t n = world.robotCount();
  for (std::size_t i = 0; i < n; ++i) {
    if (world.robot(static_cast<int>(i)).model.get() != &m || m.lamp) {
      throw std::invalid_argument("the limit's robots share one robot model without a lamp");
    }
  }
  radius_m_ = m.body_radius_m;
  robot_top_m_ = m.height_m;
  wheel_radius_m_ = m.wheel_radius_m;
  axle_m_ = m.axle_length_m;
  max_wheel_rad_s_ = m.max_wheel_speed_rad_s;
  const sim::SensorGroupModel* prox = nullptr;
  const sim::SensorGroupModel* lit = nullptr;
  double max_reach = 0.0, max_offset = 0.0;
  for (const auto& g : m.groups) {
    if (g.kind() == "proximity" && !prox) prox = &g;
    if (g.kind() == "light" && !lit) lit = &g;
    for (const auto& sp : g.sensors) {
      max_offset = std::max(max_offset, std::hypot(sp.x_m, sp.y_m));
      if (g.kind() == "proximity") {
        max_reach = std::max(max_reach, std::hypot(sp.x_m, sp.y_m) + g.rayLength_m());
      }
    }
  }
  if (!prox || !lit || m.groups.size() != 2 || !lit->flag("occlusion", true)) {
    throw std::invalid_argument("the limit's robots have a proximity and an occluded light group");
  }
  copyGroup(*prox, prox_);
  copyGroup(*lit, lit_);
  const double elevation_rad = prox->number("elevation_rad", 0.0);
  cos_elevation_ = std::cos(elevation_rad);
  tan_elevation_ = std::tan(elevation_rad);
  ray_m_ = prox->rayLength_m();
  ray_horizontal_m_ = ray_m_ * cos_elevation_;
  reach_m_ = padded(max_reach);

  // The controller: fear (uncrossed excitatory wiring) over avoid_obstacles over cruise.
  const Json& controller = vehicle.contains("controller") ? vehicle.at("controller") : vehicle;
  const Json& fear = layer(controller, 0, "fear");
  const Json& avoid = layer(controller, 1, "avoid_obstacles");
  const Json& cruise = layer(controller, 2, "cruise");
  if (fear.value("sensor", "light") != lit->name ||
      avoid.value("sensor", "proximity") != prox->name) {
    throw std::invalid_argument("the limit's fear reads light, its avoid_obstacles proximity");
  }
  fear_gain_ = fear.value("gain", 1.0);
  fear_bias_ = fear.value("bias", 0.0);
  fear_threshold_ = fear.value("activation_threshold", 0.0);
  double left[8], right[8], n_left = 0, n_right = 0;  // behaviors::poseWeights
  for (int j = 0; j < 8; ++j) {
    const double y = lit_.y[j];
    left[j] = y > 0 ? 1.0 : (y < 0 ? 0.0 : 0.5);
    right[j] = 1.0 - left[j];
    n_left += left[j];
    n_right += right[j];
  }
  for (int j = 0; j < 8; ++j) {
    fear_w0_[j] = n_left > 0 ? 1.0 * left[j] / n_left : 0.0;
    fear_w1_[j] = n_right > 0 ? 1.0 * right[j] / n_right : 0.0;
  }
  avoid_gain_ = avoid.value("gain", 0.6);
  avoid_speed_ = avoid.value("speed", 0.3);
  avoid_threshold_ = avoid.value("activation_threshold", 0.05);
  avoid_slowdown_ = avoid.value("slowdown", 1.0);
  const double fov_rad = avoid.value("field_of_view_rad", behaviors::kDefaultFieldOfViewRad);
  for (int j = 0; j < 8; ++j) {
    avoid_seen_[j] = !(std::abs(prox->sensors[j].yaw_rad) > fov_rad / 2 + 1e-9);
    avoid_side_[j] = prox_.y[j];
  }
  cruise_speed_ = cruise.value("speed", 0.5);
  cruise_activation_ = cruise.value("activation", 1.0);

  // Boxes, their cores (shrunk by the largest sensor offset) and their grid.
  double cell = 0.1;
  for (const sim::Box& b : d.boxes) cell = std::max({cell, b.size_x_m, b.size_y_m});
  box_grid_.setup(width_m_, height_m_, cell, gridCells(d.boxes.size()));
  const auto bounds = [&](const sim::Box& b, auto f) {
    const double c = std::abs(std::cos(b.yaw_rad)), s = std::abs(std::sin(b.yaw_rad));
    const double ex = 0.5 * (c * b.size_x_m + s * b.size_y_m);
    const double ey = 0.5 * (s * b.size_x_m + c * b.size_y_m);
    for (int y = box_grid_.cy(b.y_m - ey); y <= box_grid_.cy(b.y_m + ey); ++y) {
      for (int x = box_grid_.cx(b.x_m - ex); x <= box_grid_.cx(b.x_m + ex); ++x) {
        f(box_grid_.cell(x, y));
      }
    }
  };
  for (const sim::Box& b : d.boxes) bounds(b, [&](std::size_t c) { ++box_grid_.count[c]; });
  for (std::size_t c = 0; c < box_grid_.count.size(); ++c) {
    box_grid_.start[c + 1] = box_grid_.start[c] + box_grid_.count[c];
  }
  box_grid_.items.resize(box_grid_.start.back());
  std::fill(box_grid_.count.begin(), box_grid_.count.end(), 0);
  const double shrink_m = padded(max_offset);
  for (std::size_t k = 0; k < d.boxes.size(); ++k) {
    const sim::Box& b = d.boxes[k];
    bounds(b, [&](std::size_t c) {
      box_grid_.items[box_grid_.start[c] + box_grid_.count[c]++] = static_cast<std::uint32_t>(k);
    });
    boxes_.push_back({b.x_m, b.y_m, std::cos(b.yaw_rad), std::sin(b.yaw_rad), 0.5 * b.size_x_m,
                      0.5 * b.size_y_m, b.height_m});
    Frame core = boxes_.back();
    core.hx -= shrink_m;
    core.hy -= shrink_m;
    has_core_.push_back(core.hx > 0 && core.hy > 0);
    cores_.push_back(core);
  }

  // Per light, the boxes that may occlude it by direction from it (World::buildLightIndex).
  for (const sim::Light& light : d.lights) {
    Lamp li{light.x_m,
            light.y_m,
            light.z_m,
            light.intensity,
            light.attenuation[0],
            light.attenuation[1],
            light.attenuation[2],
            light.ambient,
            {},
            {}};
    std::vector<std::vector<Entry>> bins(kBins);
    for (std::size_t k = 0; k < d.boxes.size(); ++k) {
      const sim::Box& b = d.boxes[k];
      const double r = padded(0.5 * std::hypot(b.size_x_m, b.size_y_m) + max_offset);
      const double wx = b.x_m - li.x, wy = b.y_m - li.y;
      const double dist = std::hypot(wx, wy);
      Entry e{0.0, b.x_m, b.y_m, r * r, static_cast<std::uint32_t>(k)};
      if (dist <= r * (1 + 1e-9)) {
        for (auto& bin : bins) bin.push_back(e);
        continue;
      }
      e.min_d = std::max(0.0, (dist - r) * (1 - 1e-12) - 1e-12);
      const double sin_a = r / dist, cos_a = std::sqrt(1 - sin_a * sin_a);
      const double ux = wx / dist, uy = wy / dist;
      const double lo = pseudoAngle(ux * cos_a + uy * sin_a, uy * cos_a - ux * sin_a);
      const double hi = pseudoAngle(ux * cos_a - uy * sin_a, uy * cos_a + ux * sin_a);
      const int b0 = binOf(lo) - 1;
      int b1 = binOf(hi) + 1;
      if (hi < lo) b1 += kBins;
      for (int bi = b0; bi <= b1; ++bi) {
        bins[static_cast<std::size_t>((bi + kBins) % kBins)].push_back(e);
      }
    }
    li.start.assign(1, 0);
    for (auto& bin : bins) {
      std::stable_sort(bin.begin(), bin.end(),
                       [](const Entry& p, const Entry& q) { return p.min_d < q.min_d; });
      li.entries.insert(li.entries.end(), bin.begin(), bin.end());
      li.start.push_back(static_cast<std::uint32_t>(li.entries.size()));
    }
    lights_.push_back(std::move(li));
  }

  // The robots, and the robot grid with the library's cells.
  for (std::size_t i = 0; i < n; ++i) {
    const sim::RobotState& r = world.robot(static_cast<int>(i));
    x_.push_back(r.pose.x_m);
    y_.push_back(r.pose.y_m);
    yaw_.push_back(r.pose.yaw_rad);
    in_contact_.push_back(r.in_contact);
  }
  px_ = x_;
  py_ = y_;
  pyaw_ = yaw_;
  trig_bits_.assign(n, 0);  // (the cos and sin of yaw 0)
  cos_.assign(n, 1.0);
  sin_.assign(n, 0.0);
  turn_sign_.assign(n, 0);
  hint_.assign(n * lights_.size(), kNoBox);
  robot_grid_.setup(width_m_, height_m_, std::max(2 * radius_m_, max_reach + radius_m_),
                    gridCells(gridRobots(n)));
  rebuildRobotGrid();

  discs_.resize(n);
  disc_of_.resize(n);
  box_seen_.assign(d.boxes.size(), 0);
  near_boxes_.reserve(d.boxes.size());
  near_discs_.reserve(n);
  occluders_.reserve(d.boxes.size() * lights_.size());
  end_.assign(lights_.size(), 0);
  shadowed_.assign(lights_.size(), 0);
  for (auto* flags : {&pinned_, &touching_, &settled_, &marked_, &moved_}) flags->assign(n, 0);
  active_.reserve(n);
}

}  // namespace vehicles::bench
