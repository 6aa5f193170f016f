// The world: construction, adding robots, the tick (World::step, the six phases in order) and
// phase 6, the observers. The phases are in their own files (see world_state.h).
#include "vehicles/sim/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "vehicles/core/errors.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/core/random.h"
#include "world_state.h"

namespace vehicles::sim {

using namespace detail;

namespace {

// Adds the time since the previous lap to a phase's total, when profiling (else does nothing).
class PhaseClock {
 public:
  explicit PhaseClock(PhaseProfile* profile) : profile_(profile) {
    if (profile_) last_ = std::chrono::steady_clock::now();
  }
  void lap(double PhaseProfile::*phase_s) {
    if (!profile_) return;
    const auto now = std::chrono::steady_clock::now();
    profile_->*phase_s += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  PhaseProfile* profile_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace

void World::step() {
  throwIfMemoryExhausted();
  Impl& s = *impl_;
  PhaseClock clock(s.profiling ? &s.profile : nullptr);
  s.beginTick();
  s.deliver();  // 1. radio delivery
  clock.lap(&PhaseProfile::radio_s);
  s.senseAll();  // 2. sensing
  clock.lap(&PhaseProfile::sensing_s);
  s.decideAll();  // 3. deciding
  clock.lap(&PhaseProfile::deciding_s);
  s.integrateAll();  // 4. kinematics
  clock.lap(&PhaseProfile::kinematics_s);
  s.collide();  // 5. collisions
  clock.lap(&PhaseProfile::collisions_s);
  s.notifyObservers(*this);  // 6. observers
  clock.lap(&PhaseProfile::observers_s);
  if (s.profiling) s.countPhases();
}

void World::Impl::countPhases() {
  ++profile.steps;
  profile.messages_delivered += delivered;
  profile.collision_passes += collision_passes;
  for (const SenseCounts& c : sense_counts) {
    profile.rays_cast += c.rays;
    profile.occluder_tests += c.occluder_tests;
  }
}

void World::setProfiling(bool on) {
  if (on) impl_->profile = PhaseProfile();
  impl_->profiling = on;
}
const PhaseProfile& World::profile() const { return impl_->profile; }

void World::act() {
  impl_->integrateAll();
  impl_->collide();
  impl_->notifyObservers(*this);
}

void World::Impl::beginTick() {
  events.clear();
  if (gridded != robots.size()) rebuildRobotGrid();
}

void World::Impl::notifyObservers(const World& world) {
  ++tick;
  for (Observer* o : observers) o->onStep(world);
}

void World::Impl::rebuildRobotGrid() {
  // The grid's cells follow the robot count (see Grid::setup), doubling when it is outgrown.
  if (robots.size() > grid_robots) {
    grid_robots = 2 * robots.size();
    robot_grid.setup(def.width_m, def.height_m, grid_cell_m, gridCells(grid_robots));
  }
  robot_grid.fillPoints(robots.size(), [&](std::size_t i) {
    return std::pair{robots[i].pose.x_m, robots[i].pose.y_m};
  });
  gridded = robots.size();
}

void World::Impl::buildBoxes() {
  // Boxes are static between edits: their grid has cells about the size of the largest box.
  double cell = 0.1;
  for (const Box& b : def.boxes) cell = std::max({cell, b.size_x_m, b.size_y_m});
  box_grid.setup(def.width_m, def.height_m, cell, gridCells(def.boxes.size()));
  box_grid.fill(def.boxes.size(), [&](std::size_t i, double& x0, double& y0, double& x1,
                                      double& y1) { boxBounds(def.boxes[i], x0, y0, x1, y1); });
  frames.clear();
  for (const Box& b : def.boxes) frames.push_back(frameOf(b));
}

World::World(WorldDef def) : impl_(std::make_unique<Impl>()) {
  if (!(def.width_m > 0) || !(def.height_m > 0)) {
    throw std::invalid_argument("the arena needs a positive width and height");
  }
  if (!(def.dt_s > 0)) throw std::invalid_argument("dt_s must be positive");
  impl_->def = std::move(def);
  impl_->pool = std::make_unique<ThreadPool>(std::max(1, impl_->def.threads));
  impl_->buildBoxes();
  impl_->buildLightIndex();
  impl_->robot_grid.setup(impl_->def.width_m, impl_->def.height_m, impl_->grid_cell_m,
                          gridCells(0));
  impl_->rebuildRobotGrid();
}

World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

int World::addRobot(std::shared_ptr<const RobotModel> model, Pose pose, Controller controller) {
  Impl& s = *impl_;
  if (!model) throw std::invalid_argument("addRobot: no robot model");
  for (const auto& g : model->groups) {
    if (!g.type) {
      throw std::invalid_argument("robot model \"" + model->name + "\": sensor group \"" + g.name +
                                  "\" has no sensor type (SensorGroupModel::type)");
    }
  }
  // The controller must read only groups the model has (buildWorld says so first, at the
  // mistake in the vehicle file: checkSensorGroups).
  if (const auto r = missingSensorGroup(controller, *model)) {
    const std::vector<std::string> have = groupNames(*model);
    throw std::invalid_argument("the controller reads sensor group \"" + r->group +
                                "\", which robot model \"" + model->name + "\" lacks (it has: " +
                                (have.empty() ? std::string("none") : joinNames(have)) + ")");
  }
  // The robot's per-sensor values in the world's store, a run starting on a cache line, in the
  // model's group order (value, raw and the poses of each group in turn).
  const SensorStore::Mark per_sensor_before = s.per_sensor.mark();
  s.per_sensor.alignNext();
  RobotState r{model, std::move(controller), pose, {}, {}, {}, {}, false};
  for (const auto& g : model->groups) {
    const std::size_t n = g.sensors.size();
    std::pmr::memory_resource* const store = &s.per_sensor;
    SensorGroup out{PerSensor(n, 0.0, store), PerSensor(n, g.raw_none, store),
                    PerSensor(n, 0.0, store), PerSensor(n, 0.0, store), PerSensor(n, 0.0, store)};
    for (std::size_t k = 0; k < n; ++k) {
      out.x_m[k] = g.sensors[k].x_m;
      out.y_m[k] = g.sensors[k].y_m;
      out.yaw_rad[k] = g.sensors[k].yaw_rad;
    }
    r.percept.groups.emplace(Symbol(g.name), std::move(out));  // (a move keeps the store)
  }
  s.robots.push_back(std::move(r));
  if (model->lamp) s.lamp_robot.push_back(static_cast<std::uint32_t>(s.robots.size() - 1));
  s.previous.push_back(pose);
  s.trig.emplace_back();
  s.blocker.resize(s.robots.size() * s.def.lights.size(), Impl::kNoBox);
  s.has_events.push_back(0);
  auto& consts = s.constants[model.get()];
  if (consts.empty()) {
    for (const auto& g : model->groups) {
      Impl::GroupConstants k;
      for (const auto& sp : g.sensors) {
        k.x.push_back(sp.x_m);
        k.y.push_back(sp.y_m);
        k.z.push_back(sp.z_m);
        k.cos_yaw.push_back(std::cos(sp.yaw_rad));
        k.sin_yaw.push_back(std::sin(sp.yaw_rad));
      }
      const double elevation_rad = g.number("elevation_rad", 0.0);
      k.cos_elevation = std::cos(elevation_rad);
      k.tan_elevation = std::tan(elevation_rad);
      k.occlusion = g.flag("occlusion", true);
      k.purpose = purposeKey(g.name);
      k.raw_min = std::min(g.table.value().front(), g.table.value().back());
      k.raw_max = std::max(g.table.value().front(), g.table.value().back());
      k.inverse_span = g.inverseSpan();
      k.ray_m = g.rayLength_m();
      k.ray_horizontal_m = k.ray_m * k.cos_elevation;
      consts.push_back(std::move(k));
    }
  }
  s.robot_constants.push_back(&consts);
  for (const auto& g : model->groups) {
    SensorGroup& out = s.robots.back().percept.groups.find(Symbol(g.name))->second;
    s.group_slots.push_back({&out, out.raw.data(), out.value.data(), out.size()});
  }
  s.group_begin.push_back(s.group_slots.size());
  // Grids sized for the largest robot and sensor reach.
  s.max_radius_m = std::max(s.max_radius_m, model->body_radius_m);
  const double offset_before = s.max_sensor_offset_m;
  for (const auto& g : model->groups) {
    for (const auto& sp : g.sensors) {
      s.max_sensor_offset_m = std::max(s.max_sensor_offset_m, std::hypot(sp.x_m, sp.y_m));
      if (g.type && g.type->reach_m) {
        s.max_reach_m = std::max(s.max_reach_m, std::hypot(sp.x_m, sp.y_m) + g.type->reach_m(g));
      }
    }
  }
  if (s.max_sensor_offset_m > offset_before) s.buildLightIndex();
  // A new cell size (a larger robot or reach) needs a new grid; otherwise the robot joins the
  // grid at the next rebuild, which comes once more than 4 sqrt(N) robots (at least 64) are
  // left out. Each rebuild takes time in N and each left-out robot is tested on its own, so
  // that adding N robots takes time in N^1.5 rather than N^2.
  const double cell_m = std::max(2 * s.max_radius_m, s.max_reach_m + s.max_radius_m);
  if (cell_m != s.grid_cell_m) {
    s.grid_cell_m = cell_m;
    s.robot_grid.setup(s.def.width_m, s.def.height_m, cell_m, gridCells(s.grid_robots));
    s.rebuildRobotGrid();
  }
  const std::size_t id = s.robots.size() - 1;
  if (s.overlap(id) > s.def.tolerance_m) {
    s.robots.pop_back();
    if (model->lamp) s.lamp_robot.pop_back();
    s.trig.pop_back();
    s.blocker.resize(s.robots.size() * s.def.lights.size());
    s.previous.pop_back();
    s.has_events.pop_back();
    s.robot_constants.pop_back();
    s.group_begin.pop_back();
    s.group_slots.resize(s.group_begin.back());
    s.per_sensor.release(per_sensor_before);
    if (s.gridded > s.robots.size()) s.rebuildRobotGrid();
    throw std::invalid_argument("robot " + std::to_string(id) + " at (" + std::to_string(pose.x_m) +
                                ", " + std::to_string(pose.y_m) +
                                ") overlaps a wall, a box or another robot");
  }
  if (static_cast<double>(s.robots.size() - s.gridded) >
      std::max(64.0, 4 * std::sqrt(static_cast<double>(s.robots.size())))) {
    s.rebuildRobotGrid();
  }
  return static_cast<int>(id);
}

void World::setCommand(int robot, WheelCommand command) {
  impl_->robots.at(static_cast<std::size_t>(robot)).command = command;
}

void World::addObserver(Observer* observer) { impl_->observers.push_back(observer); }
const WorldDef& World::def() const { return impl_->def; }
std::size_t World::robotCount() const { return impl_->robots.size(); }
const RobotState& World::robot(int id) const {
  return impl_->robots.at(static_cast<std::size_t>(id));
}
std::uint64_t World::tick() const { return impl_->tick; }
double World::time_s() const { return impl_->time_s(); }
const std::vector<Event>& World::events() const { return impl_->events; }

}  // namespace vehicles::sim
