// Phase 2, sensing: every robot's sensors from the frozen snapshot of the world, in parallel
// (each robot writes only its own readings, so the thread count never changes them). A group's
// stimulus comes from its sensor type (sensor_type.h: proximity_sensing.cpp, light_sensing.cpp,
// ground_sensing.cpp, or a type registered elsewhere); the lookup table, the noise and
// normalisation are the same for every type.
#include "prefetch_ahead.h"
#include "robot_sensing.h"
#include "vehicles/core/prefetch.h"
#include "vehicles/core/random.h"

namespace vehicles::sim {

using namespace detail;

void World::sense() {
  impl_->beginTick();
  impl_->deliver();
  impl_->senseAll();
}

void World::Impl::senseAll() {
  // Each robot as a disc, in grid order, so that gathering a robot's neighbours reads them in a
  // row.
  sense_counts.resize(robots.size());
  grid_discs.resize(robots.size());
  disc_of.resize(robots.size());
  placeLamps();
  for (std::size_t k = 0; k < robots.size(); ++k) {
    const std::uint32_t i = robot_grid.items[k];
    const RobotState& o = robots[i];
    grid_discs[k] = {o.pose.x_m, o.pose.y_m, o.model->body_radius_m, o.model->height_m};
    disc_of[i] = static_cast<std::uint32_t>(k);
  }
  const bool hints = robots.size() >= kPrefetchMinRobots;
  pool->run(robots.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (hints) {
        prefetchAhead(i, end, [&](std::size_t j, int stage) { prefetchSense(j, stage); });
        if (i + kPrefetchWritesAhead < end) prefetchWrites(i + kPrefetchWritesAhead);
      }
      senseRobot(i);
    }
  });
}

void World::Impl::prefetchSense(std::size_t i, int stage) const {
  const RobotState& r = robots[i];
  const double x = r.pose.x_m, y = r.pose.y_m;
  if (stage == 0) {
    // The rows of the grid cells gatherNear reads, and the light's bin.
    const double reach = proximityReach_m() + max_radius_m;
    for (const Grid* g : {&box_grid, &robot_grid}) {
      const int xa = g->cx(x - reach), ya = g->cy(y - reach), yb = g->cy(y + reach);
      for (int row = ya; row <= yb; ++row) prefetchBytes(&g->start[g->cell(xa, row)], 0);
    }
    for (const LightIndex& li : light_index) prefetchBytes(&li.start[li.bin(x, y)], 0);
  } else if (stage == 1) {
    for (const LightIndex& li : light_index) {
      prefetchBytes(li.entries.data() + li.start[li.bin(x, y)], 0);  // (empty: past the end)
    }
  } else {
    const double reach = proximityReach_m();
    box_grid.queryIndex(x - reach, y - reach, x + reach, y + reach,
                        [&](std::uint32_t k) { prefetchBytes(&frames[box_grid.items[k]], 0); });
    const double rreach = reach + max_radius_m;
    const Grid& g = robot_grid;
    for (int row = g.cy(y - rreach); row <= g.cy(y + rreach); ++row) {
      const std::uint32_t begin = g.start[g.cell(g.cx(x - rreach), row)];
      const std::uint32_t end = g.start[g.cell(g.cx(x + rreach), row) + 1];
      if (begin < end) prefetchBytes(&grid_discs[begin], (end - begin) * sizeof(Disc));
    }
    for (const LightIndex& li : light_index) {
      const int bin = li.bin(x, y);
      const std::uint32_t count = std::min<std::uint32_t>(li.start[bin + 1] - li.start[bin], 12);
      if (count > 0) prefetchBytes(&li.entries[li.start[bin]], count * sizeof(LightIndex::Entry));
    }
  }
}

void World::Impl::prefetchWrites(std::size_t i) const {
  for (std::size_t k = 0; k < groupCount(i); ++k) {
    const GroupSlot& slot = groupsOf(i)[k];
    prefetchForWrite(slot.raw, slot.count * sizeof(double));
    prefetchForWrite(slot.value, slot.count * sizeof(double));
  }
}

void World::Impl::senseRobot(std::size_t i) {
  RobotState& r = robots[i];
  Percept& p = r.percept;
  p.time_s = time_s();
  p.tick = tick;
  p.robot_id = static_cast<int>(i);
  p.seed = def.seed;
  double c, s;
  trigOf(i, r.pose.yaw_rad, c, s);
  const auto& groups = r.model->groups;
  const auto& consts = *robot_constants[i];
  thread_local SenseScratch near;
  // Capacity for the most any robot can gather, so that sensing allocates only on a thread's
  // first use (or when the world grows).
  if (near.boxes.capacity() < def.boxes.size()) {
    near.box_ids.reserve(def.boxes.size());
    near.boxes.reserve(def.boxes.size());
    near.occluders.reserve(def.boxes.size() * def.lights.size());
  }
  if (near.discs.capacity() < robots.size()) near.discs.reserve(robots.size());
  if (near.end.capacity() < def.lights.size()) {
    near.end.reserve(def.lights.size());
    near.shadowed.reserve(def.lights.size());
  }
  near.occluder_tests = 0;
  RobotSensing context(*this, i, c, s, near);
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const SensorGroupModel& g = groups[gi];
    const GroupConstants& k = consts[gi];
    const std::size_t count = g.sensors.size();
    if (near.stimulus.size() < count) near.stimulus.resize(count);
    double* const stimulus = near.stimulus.data();
    context.group = &g;
    context.k = &k;
    g.type->stimulus(context, g, stimulus);
    // The lookup table, multiplicative noise, clamping to the table's range and
    // normalisation (g.normalise(raw), with the span's inverse kept per group).
    RandomStream noise(def.seed, i, tick, k.purpose);
    double* const raw_out = groupsOf(i)[gi].raw;
    double* const value_out = groupsOf(i)[gi].value;
    const bool noisy = g.noise;
    for (std::size_t n = 0; n < count; ++n) {
      const LookupTable::Sample t = g.table.at(stimulus[n]);
      double raw = t.value;
      if (noisy && t.sigma > 0) raw *= 1.0 + t.sigma * noise.normal();
      raw = branchless::clamp(raw, k.raw_min, k.raw_max);
      raw_out[n] = raw;
      value_out[n] = SensorGroupModel::normaliseWith(raw, g.raw_none, k.inverse_span);
    }
  }
  sense_counts[i] = {context.rays, near.occluder_tests};
}

}  // namespace vehicles::sim
