// The world's private state (World::Impl) and the phases that work on it, one source file
// each (private to vehicles::sim):
//   radio_delivery.cpp     1. messages sent last tick to the receivers in reach
//   sensing.cpp            2. every robot's sensors from the frozen snapshot, in parallel,
//                             each group's stimulus from its sensor type (sensor_type.h):
//   proximity_sensing.cpp     proximity sensors (rays through the grids),
//   light_sensing.cpp         light sensors (irradiance from lights and lamps, occlusion
//   light_index.cpp           by boxes; the occluder index per light),
//   ground_sensing.cpp        ground sensors (the floor's grey level under them)
//   deciding.cpp           3. every controller, in parallel
//   kinematics.cpp         4. differential-drive integration
//   collisions.cpp         5. push-out from walls and boxes, pair separation, collision events
//   world.cpp              6. observers; construction, adding robots, the tick
//   world_queries.cpp      the public geometry queries (castRay, segmentBlocked)
// (robot_sensing.h: the SensingContext a robot's sensing gives its groups' types)
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <vector>

#include "geometry.h"
#include "grid.h"
#include "sensor_store.h"
#include "thread_pool.h"
#include "vehicles/sim/sensor_type.h"
#include "vehicles/sim/world.h"

namespace vehicles::sim {

// A new event at the end of log.
inline Event& appendEvent(std::vector<Event>& log, Event::Kind kind, std::uint64_t tick,
                          double time_s, int robot, int other = -1) {
  Event& e = log.emplace_back();
  e.kind = kind;
  e.tick = tick;
  e.time_s = time_s;
  e.robot = robot;
  e.other = other;
  return e;
}

struct World::Impl {
  // Where every robot's per-sensor values live (declared first: it outlives the percepts).
  detail::SensorStore per_sensor;
  WorldDef def;
  std::vector<RobotState> robots;
  std::vector<Observer*> observers;
  std::vector<Event> events;
  std::vector<std::uint8_t> has_events;  // per robot: its decision holds events (deciding)
  std::vector<Pose> previous;            // poses before the last integration
  std::uint64_t tick = 0;
  detail::Grid box_grid, robot_grid;
  double grid_cell_m = 0.2;   // robot_grid's cell size as asked for (see addRobot)
  double max_radius_m = 0.0;  // over all robots
  double max_reach_m = 0.0;   // sensor offset + ray length, over all robots
  std::unique_ptr<detail::ThreadPool> pool;
  std::vector<detail::BoxFrame> frames;  // def.boxes with precomputed orientation
  double max_sensor_offset_m = 0.0;
  // Per-model constants of each sensor group: sensor axes, tilt and noise-stream purpose.
  struct GroupConstants {
    std::vector<double> x, y, z, cos_yaw, sin_yaw;    // per sensor
    double cos_elevation = 1.0, tan_elevation = 0.0;  // of the "elevation_rad" parameter
    bool occlusion = true;                            // the "occlusion" parameter
    double raw_min = 0.0, raw_max = 0.0;         // the table's value range, to clamp noisy readings
    double inverse_span = 1.0;                   // SensorGroupModel::inverseSpan()
    double ray_m = 0.0, ray_horizontal_m = 0.0;  // proximity: ray length, slant and horizontal
    std::uint64_t purpose = 0;

    // Sensor n in the world, on a robot at (px, py) whose yaw has cosine c and sine s: the
    // robot's pose applied to the sensor's, giving its position and the unit axis it faces.
    struct Placed {
      double x, y, dx, dy;
    };
    Placed place(std::size_t n, double px, double py, double c, double s) const {
      return {px + c * x[n] - s * y[n], py + s * x[n] + c * y[n], c * cos_yaw[n] - s * sin_yaw[n],
              s * cos_yaw[n] + c * sin_yaw[n]};
    }
  };
  std::map<const RobotModel*, std::vector<GroupConstants>> constants;
  std::vector<const std::vector<GroupConstants>*> robot_constants;
  // Each robot's percept groups in model order, robot i's from group_begin[i], with the data
  // sensing writes and deciding reads: one array in robot order, so that a robot's sensing
  // need not look its groups up in the percept (the map's nodes are heap objects of their
  // own). The readings live in `per_sensor`, whose blocks never move, and never change size
  // after addRobot, so the pointers hold.
  struct GroupSlot {
    SensorGroup* group;
    double* raw;
    double* value;
    std::size_t count;  // sensors (the size of raw and value)
  };
  std::vector<GroupSlot> group_slots;
  std::vector<std::size_t> group_begin = {0};  // size robots + 1
  const GroupSlot* groupsOf(std::size_t i) const { return group_slots.data() + group_begin[i]; }
  std::size_t groupCount(std::size_t i) const { return group_begin[i + 1] - group_begin[i]; }

  // Boxes that may occlude a light, by direction from it. Every box whose bounding circle,
  // inflated by the largest sensor offset (radius R), meets a ray from the light is listed in
  // the angular bins the circle spans, nearest first, with the distance from the light at which
  // the ray may first meet it. A sensor within that offset of a robot's centre p can only be
  // cut off from the light by a box whose circle the segment from the light to p crosses: such
  // a box is listed in p's bin at a distance below |p - light|. Bins are of the pseudo-angle
  // (monotone in the angle, no atan2), one bin of slack on either side.
  struct LightIndex {
    static constexpr int kBins = 1024;
    struct Entry {
      double min_d;   // lower bound of the distance from the light to the circle
      double cx, cy;  // circle centre
      double r2;      // squared radius
      std::uint32_t box;
    };
    double x = 0.0, y = 0.0;
    std::vector<std::uint32_t> start;  // per bin, into entries; size kBins + 1
    std::vector<Entry> entries;

    // Direction (dx, dy) to [0, 4): the pseudo-angle, as atan2 from 0 to 2 pi.
    static double pseudoAngle(double dx, double dy) {
      if (dx == 0.0 && dy == 0.0) return 0.0;
      if (dy >= 0.0) return dx >= 0.0 ? dy / (dx + dy) : 1.0 - dx / (dy - dx);
      return dx < 0.0 ? 2.0 - dy / (-dx - dy) : 3.0 + dx / (dx - dy);
    }
    static int binOf(double pa) {
      return std::clamp(static_cast<int>(pa * (kBins / 4.0)), 0, kBins - 1);
    }
    int bin(double px, double py) const { return binOf(pseudoAngle(px - x, py - y)); }
  };

  std::vector<LightIndex> light_index;  // per light
  // Each box shrunk on every side by the largest sensor offset R (and a margin for rounding):
  // when the segment from a robot's centre to a light crosses a box's core, the segment from
  // every sensor within R of the centre crosses the box itself. (A sensor at s and the centre
  // p see the light L along s + t (L - s) and p + t (L - p), never farther apart than
  // (1 - t) R <= R, so where the centre's segment is in the core, the sensor's is in the box.)
  // has_core: whether the box is larger than 2 R both ways.
  std::vector<detail::BoxFrame> cores;
  std::vector<char> has_core;
  // Per robot and light (robot * lights + light): the box whose core cut the robot off from
  // the light when it was last sensed, or kNoBox. A hint only: sensing tests it again.
  static constexpr std::uint32_t kNoBox = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> blocker;

  void buildLightIndex();

  // Boxes that may occlude light `l` from any sensor of a robot centred at (x, y), appended to
  // out (nearest to the light first).
  void occluderCandidates(std::size_t l, double x, double y, std::vector<std::uint32_t>& out) const;

  double time_s() const { return static_cast<double>(tick) * def.dt_s; }

  // Robots [0, gridded) are in robot_grid. addRobot leaves the robots it adds since the last
  // rebuild out of it (rebuilding for each robot made adding N robots take time in N^2);
  // sense() and collide() rebuild it, and queryRobots tests the ones left out as well.
  std::size_t gridded = 0;
  std::size_t grid_robots = 0;  // the robot count robot_grid's cells were sized for

  void rebuildRobotGrid();
  // box_grid and frames from def.boxes (the constructor, addBox).
  void buildBoxes();
  // Calls f(j) for every robot j in the grid cells overlapping [x0, x1] x [y0, y1] (robots
  // may repeat), and for every robot added since the grid was last rebuilt: the query for
  // code that may run between addRobot and the next rebuild (the phases, which rebuild first,
  // query robot_grid directly).
  template <class F>
  void queryRobots(double x0, double y0, double x1, double y1, F f) const {
    robot_grid.query(x0, y0, x1, y1, f);
    for (std::size_t j = gridded; j < robots.size(); ++j) f(j);
  }

  double castRay(double x, double y, double yaw, double max_m, double z, double elevation,
                 int ignore) const;

  // Distance along the unit direction (dx, dy) from (x, y) at which a ray leaves the arena
  // [0, W] x [0, H] (0 for a start on or outside a wall it heads through).
  double wallExit(double x, double y, double dx, double dy) const {
    // The wall ahead on each axis, none when the ray is parallel to it (selects, not branches).
    namespace bl = branchless;
    const double tx = (bl::select(dx > 0, def.width_m, 0.0) - x) / dx;
    const double ty = (bl::select(dy > 0, def.height_m, 0.0) - y) / dy;
    return bl::max(
        bl::min(bl::select(dx != 0, tx, detail::kInf), bl::select(dy != 0, ty, detail::kInf)), 0.0);
  }

  // castRay along the unit direction (dx, dy), rising by `rise` per metre.
  double castRayDir(double x, double y, double dx, double dy, double max_m, double z, double rise,
                    int ignore) const;

  bool segmentBlocked(double x0, double y0, double x1, double y1) const;

  // --- phase 1: radio --------------------------------------------------------------------
  // Every receiver hears senders in id order (the inbox order, and the order of its loss
  // draws). Senders of infinite range may reach anyone; those of finite range only receivers
  // within the largest such range, which the robot grid finds: then a receiver goes through
  // those senders and the infinite-range ones, sorted, instead of every sender. The same
  // messages in the same order, in time proportional to the senders in reach rather than to
  // senders x receivers. (The grid is used when the cells within that range are fewer than
  // the finite-range senders; otherwise every sender is tried, as before.)
  void deliver();
  // deliver(): robots with messages to send, those of them with infinite range, whether each
  // robot sends with a finite range, and the senders that may reach one receiver.
  std::vector<int> senders, unlimited_senders, in_reach;
  std::vector<char> finite_sender;
  bool inboxes_filled = false;  // whether the last delivery put any message in an inbox

  // --- phase 2: sensing one robot from the frozen snapshot -------------------------------

  // Per-thread scratch of senseRobot, reused so that sensing allocates nothing.
  struct Disc {
    double x, y, r, top;
  };
  std::vector<Disc> grid_discs;        // sense(): the robots as discs, in robot_grid.items order
  std::vector<std::uint32_t> disc_of;  // sense(): robot i's index in grid_discs

  struct SenseScratch {
    // What a robot's proximity rays may hit: boxes and the other robots.
    std::vector<std::uint32_t> box_ids;
    std::vector<detail::BoxFrame> boxes;
    std::vector<Disc> discs;
    bool walls = true;  // whether a wall is within reach (else no ray can reach one)
    // Boxes that may occlude a light from the robot: for light l, occluders[end[l-1] .. end[l]).
    std::vector<std::uint32_t> occluders;
    std::vector<std::size_t> end;
    std::vector<char> shadowed;        // per light: every sensor is cut off from it (see blocker)
    std::vector<double> stimulus;      // per sensor of the group being read
    std::uint32_t occluder_tests = 0;  // by the robot being sensed
  };

  // castRayDir against the walls and the given boxes and discs only.
  double castRayLocal(double x, double y, double dx, double dy, double max_m, double z, double rise,
                      const SenseScratch& near) const;

  // How far from a robot's centre its proximity rays may reach: the largest sensor offset plus
  // ray length, padded for rounding (robots within it are those within it plus their radius).
  double proximityReach_m() const { return detail::padded(max_reach_m); }

  // Every box and robot a proximity ray of robot i may reach (the same hits as a grid query per
  // ray, in one query).
  void gatherNear(std::size_t i, SenseScratch& near) const;

  // Prefetch hints (vehicles/core/prefetch.h) for robot i's sensing and deciding, given while
  // earlier robots are worked on: in a large world each robot's percept, controller state,
  // grid cells and light bin are far from the previous robot's (docs/performance.md). Stage k (0,
  // 1, 2) comes one robot after stage k - 1 and reads only memory that stage k - 1 asked for, so
  // that a hint never waits itself: stage 0 three robots ahead, stage 2 one robot ahead
  // (prefetchAhead).
  void prefetchSense(std::size_t i, int stage) const;
  // What sensing robot i writes, its readings: their addresses are in group_slots, read in
  // order, so the hint needs no stages and is given kPrefetchWritesAhead robots ahead.
  void prefetchWrites(std::size_t i) const;
  void prefetchDecide(std::size_t i, int stage) const;

  // Sensing: every robot in parallel (senseAll), each from the frozen snapshot (senseRobot),
  // group by group: the stimulus of each sensor from the group's type (sensor_type.h; the
  // built-in ones in proximity_sensing.cpp, light_sensing.cpp and ground_sensing.cpp), then the
  // lookup table and noise.
  void senseAll();
  void senseRobot(std::size_t i);
  struct RobotSensing;
  // The built-in types' stimulus (the rays cast are counted in the context).
  void proximityStimulus(RobotSensing& r, double* stimulus) const;
  void lightStimulus(RobotSensing& r, double* stimulus);

  // The lamps robots carry (LampModel): lamp_robot lists the robots with one, in id order (kept
  // by addRobot), and lamps[k], placed where robot lamp_robot[k] is at the start of the tick's
  // sensing, lights every robot's sensors but its own.
  std::vector<Light> lamps;
  std::vector<std::uint32_t> lamp_robot;
  void placeLamps();
  // A light's (or lamp's) term at a point, its direct part removed when occlusion is on and a
  // box crosses the segment to it (segmentBlocked).
  double checkedTerm(const Light& light, double x, double y, double z, double nx, double ny,
                     bool occlusion) const;
  // The lamps' term of irradiance() at a sensor of robot `self`.
  double lampIrradiance(double x, double y, double z, double nx, double ny, bool occlusion,
                        std::size_t self) const;
  double floorGrey(double x, double y) const;
  // The irradiance of lights and lamps at any point, occlusion tested against the box grid
  // (SensingContext::irradiance).
  double irradianceAt(double x, double y, double z, double nx, double ny, bool occlusion,
                      std::size_t self) const;

  // The segment from (x, y) to light l, horizontally: unit direction (ux, uy) and length dh;
  // false when (x, y) is right below the light (no direction, and nothing can block it).
  bool towardLight(std::size_t l, double x, double y, double& ux, double& uy, double& dh) const;
  // Whether that segment, from (x, y), crosses the core of box b: then no sensor of a robot
  // centred there sees the light directly.
  bool coreCrossed(std::uint32_t b, double x, double y, double ux, double uy, double dh) const;
  // The first of the candidate boxes candidates[begin ..] whose core the segment crosses, or
  // kNoBox.
  std::uint32_t coreBlocker(double x, double y, double ux, double uy, double dh,
                            const std::vector<std::uint32_t>& candidates, std::size_t begin) const;

  // Irradiance at a sensor with axis (nx, ny): ambient_irradiance plus, over lights,
  // att * (ambient + intensity * max(0, N.L)); boxes among the robot's occluder candidates
  // (null: no occlusion) that cross the segment to a light remove its direct term. A box that
  // blocks one sensor moves to the front of its light's candidates, since it most likely
  // blocks the robot's next sensor too (the candidates are a set: their order changes
  // nothing but the number of tests; in a large world a far robot has a dozen).
  double irradiance(double x, double y, double z, double nx, double ny,
                    SenseScratch* occluders) const;

  // --- phase 3: deciding ------------------------------------------------------------------
  // Every controller on its percept, in parallel; the events merged in robot order.
  void decideAll();

  // --- phase 4: kinematics --------------------------------------------------------------
  // cos and sin of a robot's yaw, kept per robot and computed again only when the yaw's bits
  // change: the same values as calling std::cos and std::sin every time. Sensing and the
  // first integration sub-step read the same yaw; so does the next tick's sensing when the
  // wrap leaves the yaw unchanged.
  struct YawTrig {
    std::uint64_t yaw_bits = 0;
    double c = 1.0, s = 0.0;  // of yaw 0
  };
  std::vector<YawTrig> trig;

  void trigOf(std::size_t i, double yaw, double& c, double& s) {
    YawTrig& t = trig[i];
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(yaw);
    if (t.yaw_bits != bits) t = {bits, std::cos(yaw), std::sin(yaw)};
    c = t.c;
    s = t.s;
  }

  void integrate(std::size_t i);
  void integrateAll();  // every robot, its pose before kept in previous
  // From this many robots integration runs on the thread pool (docs/performance.md).
  static constexpr std::size_t kParallelKinematicsMinRobots = 256;

  // Pushes a robot out of walls and boxes; returns what it touched (-1 wall, -2 - box), or 0.
  int resolveStatic(RobotState& r) {
    int touched = 0;
    const double rad = r.model->body_radius_m;
    Pose& p = r.pose;
    const double x = std::clamp(p.x_m, rad, def.width_m - rad);
    const double y = std::clamp(p.y_m, rad, def.height_m - rad);
    if (x != p.x_m || y != p.y_m) touched = -1;
    p.x_m = x;
    p.y_m = y;
    box_grid.query(p.x_m - rad, p.y_m - rad, p.x_m + rad, p.y_m + rad, [&](std::uint32_t k) {
      double px, py;
      if (discBoxPush(p.x_m, p.y_m, rad, frames[k], px, py)) {
        p.x_m += px;
        p.y_m += py;
        touched = -2 - static_cast<int>(k);
      }
    });
    return touched;
  }

  // Largest overlap of robot i with anything (0 when clear).
  double overlap(std::size_t i) const;

  // --- phase 5: collisions --------------------------------------------------------------
  // collide(): what each robot first touched this step (Event::other codes), or kNothing.
  static constexpr int kNothing = std::numeric_limits<int>::min();
  std::vector<int> touched;
  std::vector<char> touching;                     // collide(): whether it touched anything
  std::vector<char> pinned;                       // collide(): pushed out of a wall or box
  std::vector<char> settled, marked, moved_flag;  // collide(): see there
  std::vector<std::uint32_t> active;

  void collide();

  // --- profiling: what the phases did this tick, and the sums (World::setProfiling) --------
  bool profiling = false;
  PhaseProfile profile;
  // Per robot, written by its sensing: proximity rays cast and occluder tests.
  struct SenseCounts {
    std::uint32_t rays = 0, occluder_tests = 0;
  };
  std::vector<SenseCounts> sense_counts;
  std::uint64_t delivered = 0;         // by the last deliver()
  std::uint64_t collision_passes = 0;  // by the last collide()
  void countPhases();                  // adds this tick's counts to the profile

  // --- the tick ----------------------------------------------------------------------------
  // Before the phases: the last tick's events cleared, the robot grid current (after addRobot
  // it may lack the latest robots; collide() keeps it current otherwise).
  void beginTick();
  // --- phase 6: observers: the tick counted, then every observer told.
  void notifyObservers(const World& world);
};

}  // namespace vehicles::sim
