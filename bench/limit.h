// The limit: a hand-fused, single-purpose step of exactly the benchmark world's work (e-pucks with
// 8 IR rays and 8 light sensors with box occlusion, the fear + avoid + cruise controller under
// subsumption, arc integration, collisions), as a reference for how fast sim::World::step could
// be. Its set-up copies the numbers out of a library world; its step uses nothing of the
// library but RandomStream (core), and reproduces the library's trajectories bit for bit
// (tests/sim/test_limit.cpp). docs/performance.md, "The limit", has the measurements.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "vehicles/core/registry.h"
#include "vehicles/sim/world.h"

namespace vehicles::bench {

class LimitWorld {
 public:
  // Copies `world` (every robot on one robot model with a proximity and a light group, no lamps,
  // no radio traffic) and the numbers of its controller, `vehicle` (a vehicle document like
  // configs/vehicles/fear_avoid.json: fear over avoid_obstacles over cruise, by subsumption).
  // Throws std::invalid_argument for a world or vehicle of any other kind.
  LimitWorld(const sim::World& world, const Json& vehicle);

  void step();
  std::size_t robotCount() const { return x_.size(); }
  std::uint64_t tick() const { return tick_; }
  // FNV-1a over the bytes of every robot's x, y and yaw (tests/sim/test_kinematics.cpp).
  std::uint64_t poseHash() const;
  std::uint64_t collisionEvents() const { return collision_events_; }

  // A uniform grid of item indices per cell in compressed rows, laid out as the library's
  // (sim/src/grid.h), so that queries visit items in the same order.
  struct Grid {
    double cell_m = 1.0;
    int nx = 1, ny = 1;
    std::vector<std::uint32_t> start, items, count, item_cell;
    void setup(double width_m, double height_m, double cell_m_min, std::size_t max_cells);
    // (truncation equals floor here: negative quotients clamp to 0 either way)
    int cx(double x) const { return std::clamp(static_cast<int>(x / cell_m), 0, nx - 1); }
    int cy(double y) const { return std::clamp(static_cast<int>(y / cell_m), 0, ny - 1); }
    std::size_t cell(int x, int y) const { return static_cast<std::size_t>(y) * nx + x; }
  };
  struct Frame {  // a box with its orientation's cosine and sine
    double x, y, c, s, hx, hy, top;
  };
  struct Disc {
    double x, y;
    std::uint32_t robot;
  };
  struct Entry {  // a light index entry: a box's circle, nearest to the light first
    double min_d, cx, cy, r2;
    std::uint32_t box;
  };
  // One lookup table: rows and slopes towards the next row.
  struct Table {
    std::vector<double> input, value, noise, value_slope, noise_slope;
  };
  // A sensor group's constants: per sensor position, height and axis.
  struct Group {
    double x[8], y[8], z[8], cos_yaw[8], sin_yaw[8];
    Table table;
    double raw_min, raw_max, raw_none, inverse_span;
    bool noisy;
    std::uint64_t purpose;
  };

 private:
  void senseDecideMove(std::size_t i);
  void proximity(std::size_t i, double px, double py, double c, double s, double* stimulus);
  void light(std::size_t i, double px, double py, double c, double s, double* stimulus);
  void lookUp(const Group& g, std::size_t i, const double* stimulus, double* value) const;
  void integrate(std::size_t i, double left, double right);
  bool resolveStatic(std::size_t i);
  double overlap(std::size_t i) const;
  void rebuildRobotGrid();
  void collide();

  // The world.
  double width_m_, height_m_, wall_height_m_, ambient_irradiance_, dt_s_, tolerance_m_;
  std::uint64_t seed_, tick_;
  std::vector<Frame> boxes_, cores_;
  std::vector<char> has_core_;
  Grid box_grid_, robot_grid_;
  struct Lamp {
    double x, y, z, intensity, a0, a1, a2, ambient;
    std::vector<std::uint32_t> start;  // per angular bin, into entries
    std::vector<Entry> entries;
  };
  std::vector<Lamp> lights_;
  // The robot model.
  double radius_m_, robot_top_m_, wheel_radius_m_, axle_m_, max_wheel_rad_s_;
  double reach_m_;  // of a proximity ray from the robot's centre, padded as the library's
  double cos_elevation_, tan_elevation_, ray_m_, ray_horizontal_m_;
  Group prox_, lit_;
  // The controller.
  double fear_w0_[8], fear_w1_[8], fear_gain_, fear_bias_, fear_threshold_;
  bool avoid_seen_[8];  // within avoid's field of view
  double avoid_side_[8];
  double avoid_gain_, avoid_speed_, avoid_threshold_, avoid_slowdown_;
  double cruise_speed_, cruise_activation_;
  // The robots, structure of arrays.
  std::vector<double> x_, y_, yaw_, px_, py_, pyaw_;  // pose, and before the integration
  std::vector<std::uint64_t> trig_bits_;              // the yaw whose cos and sin are kept
  std::vector<double> cos_, sin_;
  std::vector<int> turn_sign_;       // avoid_obstacles' kept turn direction
  std::vector<std::uint32_t> hint_;  // per robot and light: the box whose core shadowed it
  std::vector<char> in_contact_;
  std::uint64_t collision_events_ = 0;
  // Scratch, sized in the constructor, so that a step allocates nothing.
  std::vector<Disc> discs_;             // the robots in robot grid order (sensing's snapshot)
  std::vector<std::uint32_t> disc_of_;  // robot i's index in discs_
  std::vector<std::uint32_t> box_seen_, near_boxes_, near_discs_, occluders_;
  std::vector<std::uint32_t> end_;  // per light: the end of its candidates in occluders_
  std::vector<char> shadowed_;      // per light: the robot's centre is in a core's shadow
  std::uint32_t stamp_ = 0;
  std::vector<char> pinned_, touching_, settled_, marked_, moved_;
  std::vector<std::uint32_t> active_;
};

}  // namespace vehicles::bench
