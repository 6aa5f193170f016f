#include "vehicles/sim/world.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "vehicles/core/errors.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/core/prefetch.h"
#include "vehicles/core/random.h"

namespace vehicles::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Sensing and deciding prefetch a robot's memory in this many stages, the first this many
// robots ahead (see prefetchSense).
constexpr int kPrefetchStages = 3;
// ... in worlds of at least this many robots (about 1.3 MB of robot state at 5 KB of heap per
// robot, more than a core's 1 MB second-level cache here). In smaller worlds the hints only
// cost instructions: about 230 of a robot-step's 10,200 at 10 robots, by callgrind; at 100
// robots, 621 ns per robot-step with them against 611 without (best of 5).
constexpr std::size_t kPrefetchMinRobots = 256;
// Sensing asks for the lines it will write this many robots ahead (see prefetchWrites): with 8
// instead of 3, sensing at 10,000 robots took 559-569 against 576-593 ns, the fast runs of
// alternating ones.
constexpr std::size_t kPrefetchWritesAhead = 8;

// Before robot i of [.., end) is worked on: stage k of the prefetch for robot
// i + kPrefetchStages - k, for each stage k.
template <class Prefetch>
void prefetchAhead(std::size_t i, std::size_t end, Prefetch prefetch) {
  for (int stage = 0; stage < kPrefetchStages; ++stage) {
    const std::size_t j = i + static_cast<std::size_t>(kPrefetchStages - stage);
    if (j < end) prefetch(j, stage);
  }
}

// --- a fixed pool of worker threads for the parallel phases ---------------------------------

// Runs fn(begin, end) over [0, n) split into one contiguous chunk per thread. Each robot's work
// only reads the frozen snapshot and writes its own slot, so the split never changes results.
class ThreadPool {
 public:
  explicit ThreadPool(int threads) {
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { work(i); });
  }
  ~ThreadPool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
      ++generation_;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  void run(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn) {
    if (workers_.empty() || n < 2) {
      fn(0, n);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      job_ = &fn;
      n_ = n;
      pending_ = static_cast<int>(workers_.size());
      ++generation_;
    }
    wake_.notify_all();
    chunk(0, fn);
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  void chunk(int index, const std::function<void(std::size_t, std::size_t)>& fn) {
    const std::size_t parts = static_cast<std::size_t>(size());
    const std::size_t begin = n_ * static_cast<std::size_t>(index) / parts;
    const std::size_t end = n_ * (static_cast<std::size_t>(index) + 1) / parts;
    fn(begin, end);
  }
  void work(int index) {
    std::uint64_t seen = 0;
    for (;;) {
      const std::function<void(std::size_t, std::size_t)>* job;
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (stop_) return;
        job = job_;
      }
      try {
        chunk(index, *job);
      } catch (...) {
        std::lock_guard lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
      std::lock_guard lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t, std::size_t)>* job_ = nullptr;
  std::size_t n_ = 0;
  int pending_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// A new event at the end of log, built in place (an Event holds four strings: building one
// aside and moving it in costs more than the message it records).
Event& appendEvent(std::vector<Event>& log, Event::Kind kind, std::uint64_t tick, double time_s,
                   int robot, int other = -1) {
  Event& e = log.emplace_back();
  e.kind = kind;
  e.tick = tick;
  e.time_s = time_s;
  e.robot = robot;
  e.other = other;
  return e;
}

// --- geometry -------------------------------------------------------------------------------

// A distance widened by a margin for rounding (relative and absolute), for tests that must
// not miss anything at their bound.
inline double padded(double m) { return m * (1 + 1e-9) + 1e-9; }

// sqrt(x^2 + y^2) without std::hypot's overflow care (the values here are metres).
inline double length(double x, double y) { return std::sqrt(x * x + y * y); }

// Entry distance t >= 0 of the ray (ox, oy) + t (dx, dy) into the disc, or +inf. Written as
// selects rather than early returns: whether a ray meets a disc is data that no branch
// predictor guesses well.
inline double rayDisc(double ox, double oy, double dx, double dy, double cx, double cy, double r) {
  const double fx = ox - cx, fy = oy - cy;
  const double b = fx * dx + fy * dy;
  const double c = fx * fx + fy * fy - r * r;
  const double disc = b * b - c;
  namespace bl = branchless;
  const double t = -b - std::sqrt(bl::max(disc, 0.0));
  const double outside = bl::select(disc < 0.0 || b > 0.0, kInf, t);
  return bl::select(c <= 0.0, 0.0, outside);  // c <= 0: starts inside
}

// best, or t when a ray rising by `rise` per metre from height z hits at t, nearer than best and
// at or below the obstacle's top (a select, see branchless.h). The && here and the || in
// rayDisc are branches on purpose: with & and | instead, sensing took 3.9% longer at 10 robots
// (paired runs; this processor predicts them).
inline double nearerHit(double best, double t, double z, double rise, double top) {
  return branchless::select(t < best && z + t * rise <= top, t, best);
}

// A box with its orientation's cosine and sine precomputed.
struct BoxFrame {
  double x, y, c, s, hx, hy, top;
};

BoxFrame frameOf(const Box& b) {
  return {b.x_m,
          b.y_m,
          std::cos(b.yaw_rad),
          std::sin(b.yaw_rad),
          0.5 * b.size_x_m,
          0.5 * b.size_y_m,
          b.height_m};
}

// Entry distance t >= 0 of the ray into the oriented box, or +inf (slab method in box frame).
double rayBox(double ox, double oy, double dx, double dy, const BoxFrame& b) {
  const double c = b.c, s = b.s;
  const double px = c * (ox - b.x) + s * (oy - b.y);
  const double py = -s * (ox - b.x) + c * (oy - b.y);
  const double qx = c * dx + s * dy, qy = -s * dx + c * dy;
  const double hx = b.hx, hy = b.hy;
  double t0 = 0.0, t1 = kInf;
  // Each axis narrows [t0, t1] to its slab; a ray parallel to a slab is inside it everywhere
  // or nowhere. Selects, not branches (see rayDisc), except for the parallel case: it is rare
  // (a ray along the box's axis to the last bit), so that its branch is predicted, and the
  // selects it needed cost a third of the instructions.
  const auto slab = [&](double p, double q, double h) {
    namespace bl = branchless;
    double lo, hi;
    if (std::abs(q) < 1e-300) [[unlikely]] {
      const bool inside = !((p < -h) | (p > h));
      lo = inside ? -kInf : kInf;
      hi = inside ? kInf : -kInf;
    } else {
      const double inv_q = 1.0 / q;
      const double a = (-h - p) * inv_q, z = (h - p) * inv_q;
      lo = bl::min(a, z);
      hi = bl::max(a, z);
    }
    t0 = bl::max(t0, lo);
    t1 = bl::min(t1, hi);
  };
  slab(px, qx, hx);
  slab(py, qy, hy);
  return branchless::select(t0 > t1, kInf, t0);
}

// Squared distance from (x, y) to the box (0 inside it).
double boxDistance2(double x, double y, const BoxFrame& b) {
  const double lx = b.c * (x - b.x) + b.s * (y - b.y);
  const double ly = -b.s * (x - b.x) + b.c * (y - b.y);
  const double ex = std::max(std::abs(lx) - b.hx, 0.0), ey = std::max(std::abs(ly) - b.hy, 0.0);
  return ex * ex + ey * ey;
}

// Closest point of the box to (x, y): returns the push-out vector needed to keep a disc of
// radius r outside the box (zero when it already is).
bool discBoxPush(double x, double y, double r, const BoxFrame& b, double& push_x, double& push_y) {
  const double c = b.c, s = b.s;
  const double lx = c * (x - b.x) + s * (y - b.y);
  const double ly = -s * (x - b.x) + c * (y - b.y);
  const double hx = b.hx, hy = b.hy;
  double nx, ny;  // push in the box frame
  if (std::abs(lx) < hx && std::abs(ly) < hy) {
    // Centre inside: leave through the nearest face.
    const double ex = hx - std::abs(lx), ey = hy - std::abs(ly);
    if (ex < ey) {
      nx = std::copysign(ex + r, lx == 0.0 ? 1.0 : lx);
      ny = 0.0;
    } else {
      nx = 0.0;
      ny = std::copysign(ey + r, ly == 0.0 ? 1.0 : ly);
    }
  } else {
    const double cx = std::clamp(lx, -hx, hx), cy = std::clamp(ly, -hy, hy);
    const double ex = lx - cx, ey = ly - cy;
    const double d = length(ex, ey);
    if (d >= r) return false;
    nx = ex / d * (r - d);
    ny = ey / d * (r - d);
  }
  push_x = c * nx - s * ny;
  push_y = s * nx + c * ny;
  return true;
}

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

// A uniform grid over the arena holding item indices per cell (compressed rows).
struct Grid {
  double cell_m = 1.0;
  int nx = 1, ny = 1;
  std::vector<std::uint32_t> start;  // per cell, into items; size nx * ny + 1
  std::vector<std::uint32_t> items;
  std::vector<std::uint32_t> count;      // scratch
  std::vector<std::uint32_t> item_cell;  // scratch of fillPoints

  // cell_m_min: the smallest useful cell. At most about max_cells cells: in a large arena the
  // cells grow past cell_m_min, so that the grid's memory and the time to refill it follow what
  // it holds, not the arena's area (a 10^4 m arena asked for 2.5e9 cells of 0.2 m and failed).
  void setup(double width_m, double height_m, double cell_m_min, std::size_t max_cells) {
    cell_m = std::max(
        {cell_m_min, 1e-3, std::sqrt(width_m * height_m / static_cast<double>(max_cells))});
    nx = std::max(1, static_cast<int>(std::ceil(width_m / cell_m)));
    ny = std::max(1, static_cast<int>(std::ceil(height_m / cell_m)));
    start.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
    count.assign(static_cast<std::size_t>(nx) * ny, 0);
  }
  // The cell column / row of a coordinate, clamped to the grid. Truncation toward zero equals
  // floor here: the two differ only for negative quotients, which clamp to 0 either way.
  int cx(double x) const { return std::clamp(static_cast<int>(x / cell_m), 0, nx - 1); }
  int cy(double y) const { return std::clamp(static_cast<int>(y / cell_m), 0, ny - 1); }
  std::size_t cell(int x, int y) const { return static_cast<std::size_t>(y) * nx + x; }

  // Fills the grid from items given as AABBs (each item lands in every cell it overlaps).
  template <class Bounds>
  void fill(std::size_t n, Bounds bounds) {
    std::fill(count.begin(), count.end(), 0);
    auto each = [&](std::size_t i, auto&& f) {
      double x0, y0, x1, y1;
      bounds(i, x0, y0, x1, y1);
      for (int y = cy(y0); y <= cy(y1); ++y) {
        for (int x = cx(x0); x <= cx(x1); ++x) f(cell(x, y));
      }
    };
    for (std::size_t i = 0; i < n; ++i) each(i, [&](std::size_t c) { ++count[c]; });
    start[0] = 0;
    for (std::size_t c = 0; c < count.size(); ++c) start[c + 1] = start[c] + count[c];
    items.resize(start.back());
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      each(i, [&](std::size_t c) { items[start[c] + count[c]++] = static_cast<std::uint32_t>(i); });
    }
  }
  // fill() for points: one cell per item, computed once (a counting sort by cell).
  template <class Position>
  void fillPoints(std::size_t n, Position position) {
    std::fill(count.begin(), count.end(), 0);
    item_cell.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto [x, y] = position(i);
      item_cell[i] = static_cast<std::uint32_t>(cell(cx(x), cy(y)));
      ++count[item_cell[i]];
    }
    start[0] = 0;
    for (std::size_t c = 0; c < count.size(); ++c) start[c + 1] = start[c] + count[c];
    items.resize(n);
    for (std::size_t i = n; i-- > 0;)
      items[start[item_cell[i]] + --count[item_cell[i]]] = static_cast<std::uint32_t>(i);
  }
  // Calls f(k) for the positions k in items of the cells overlapping [x0, x1] x [y0, y1].
  template <class F>
  void queryIndex(double x0, double y0, double x1, double y1, F f) const {
    // A row's cells are consecutive, so their items are one range of items.
    const int xa = cx(x0), xb = cx(x1), ya = cy(y0), yb = cy(y1);
    for (int y = ya; y <= yb; ++y) {
      const std::uint32_t end = start[cell(xb, y) + 1];
      for (std::uint32_t k = start[cell(xa, y)]; k < end; ++k) f(k);
    }
  }
  // Calls f(item) for items of the cells overlapping [x0, x1] x [y0, y1] (items may repeat).
  template <class F>
  void query(double x0, double y0, double x1, double y1, F f) const {
    queryIndex(x0, y0, x1, y1, [&](std::uint32_t k) { f(items[k]); });
  }
};

// The most cells a grid of `items` items gets: 4 per item, at least 1024. It binds only in
// large, sparse arenas (0.2 m cells hold 4 per robot when there is a robot per 0.16 m^2).
std::size_t gridCells(std::size_t items) { return std::max<std::size_t>(1024, 4 * items); }

void boxBounds(const Box& b, double& x0, double& y0, double& x1, double& y1) {
  const double c = std::abs(std::cos(b.yaw_rad)), s = std::abs(std::sin(b.yaw_rad));
  const double ex = 0.5 * (c * b.size_x_m + s * b.size_y_m);
  const double ey = 0.5 * (s * b.size_x_m + c * b.size_y_m);
  x0 = b.x_m - ex;
  x1 = b.x_m + ex;
  y0 = b.y_m - ey;
  y1 = b.y_m + ey;
}

// Storage lent to the robots' per-sensor values (PerSensor::lend): each robot's readings and
// sensor poses in one run of doubles, the robots in order, each robot's starting on a cache
// line, in blocks that never move (so that adding robots moves none of them).
class SensorStore {
 public:
  // Room for n doubles after those taken before.
  double* take(std::size_t n) {
    if (blocks_.empty() || used_ + n > capacity_) {
      capacity_ = std::max(kBlockDoubles, n);
      blocks_.emplace_back(new (std::align_val_t(kCacheLineBytes)) double[capacity_]);
      used_ = 0;
    }
    double* p = blocks_.back().get() + used_;
    used_ += n;
    return p;
  }
  // Starts the next robot's values on a cache line.
  void alignNext() { used_ = std::min(capacity_, (used_ + kLine - 1) / kLine * kLine); }
  struct Mark {
    std::size_t blocks, used, capacity;
  };
  Mark mark() const { return {blocks_.size(), used_, capacity_}; }
  // Forgets what was taken since the mark.
  void release(Mark m) {
    blocks_.resize(m.blocks);
    used_ = m.used;
    capacity_ = m.capacity;
  }

 private:
  static constexpr std::size_t kLine = kCacheLineBytes / sizeof(double);  // doubles a line
  static constexpr std::size_t kBlockDoubles = 1 << 13;                   // 64 KiB
  struct AlignedDelete {
    void operator()(double* p) const { ::operator delete[](p, std::align_val_t(kCacheLineBytes)); }
  };
  std::vector<std::unique_ptr<double[], AlignedDelete>> blocks_;
  std::size_t used_ = 0, capacity_ = 0;  // in the last block
};

}  // namespace

struct World::Impl {
  WorldDef def;
  std::vector<RobotState> robots;
  std::vector<Observer*> observers;
  std::vector<Event> events;
  std::vector<std::vector<Event>> robot_events;  // per robot, merged in id order
  std::vector<Pose> previous;                    // poses before the last integration
  std::uint64_t tick = 0;
  Grid box_grid, robot_grid;
  double grid_cell_m = 0.2;   // robot_grid's cell size as asked for (see addRobot)
  double max_radius_m = 0.0;  // over all robots
  double max_reach_m = 0.0;   // sensor offset + ray length, over all robots
  std::unique_ptr<ThreadPool> pool;
  std::vector<BoxFrame> frames;  // def.boxes with precomputed orientation
  double max_sensor_offset_m = 0.0;
  // Per-model constants of each sensor group: sensor axes, tilt and noise-stream purpose.
  struct GroupConstants {
    std::vector<double> x, y, z, cos_yaw, sin_yaw;  // per sensor
    double cos_elevation = 1.0, tan_elevation = 0.0;
    double raw_min = 0.0, raw_max = 0.0;         // the table's value range, to clamp noisy readings
    double inverse_span = 1.0;                   // SensorGroupModel::inverseSpan()
    double ray_m = 0.0, ray_horizontal_m = 0.0;  // proximity: ray length, slant and horizontal
    std::uint64_t purpose = 0;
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
  SensorStore per_sensor;  // lent to every robot's percept groups (readings and poses)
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
  std::vector<BoxFrame> cores;
  std::vector<char> has_core;
  // Per robot and light (robot * lights + light): the box whose core cut the robot off from
  // the light when it was last sensed, or kNoBox. A hint only: sensing tests it again.
  static constexpr std::uint32_t kNoBox = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> blocker;

  void buildLightIndex() {
    light_index.clear();
    cores.clear();
    has_core.clear();
    const double shrink_m = padded(max_sensor_offset_m);
    for (BoxFrame core : frames) {
      core.hx -= shrink_m;
      core.hy -= shrink_m;
      has_core.push_back(core.hx > 0 && core.hy > 0);
      cores.push_back(core);
    }
    for (const Light& light : def.lights) {
      LightIndex li;
      li.x = light.x_m;
      li.y = light.y_m;
      std::vector<std::vector<LightIndex::Entry>> bins(LightIndex::kBins);
      for (std::size_t k = 0; k < def.boxes.size(); ++k) {
        const Box& b = def.boxes[k];
        const double r = padded(0.5 * std::hypot(b.size_x_m, b.size_y_m) + max_sensor_offset_m);
        const double wx = b.x_m - li.x, wy = b.y_m - li.y;
        const double d = std::hypot(wx, wy);
        LightIndex::Entry e{0.0, b.x_m, b.y_m, r * r, static_cast<std::uint32_t>(k)};
        if (d <= r * (1 + 1e-9)) {  // about the light: every direction
          for (auto& bin : bins) bin.push_back(e);
          continue;
        }
        e.min_d = std::max(0.0, (d - r) * (1 - 1e-12) - 1e-12);
        // The tangent directions, the circle's angular extent seen from the light.
        const double sin_a = r / d, cos_a = std::sqrt(1 - sin_a * sin_a);
        const double ux = wx / d, uy = wy / d;
        const double lo = LightIndex::pseudoAngle(ux * cos_a + uy * sin_a, uy * cos_a - ux * sin_a);
        const double hi = LightIndex::pseudoAngle(ux * cos_a - uy * sin_a, uy * cos_a + ux * sin_a);
        const int b0 = LightIndex::binOf(lo) - 1;
        int b1 = LightIndex::binOf(hi) + 1;
        if (hi < lo) b1 += LightIndex::kBins;  // across the pseudo-angle's zero
        for (int bi = b0; bi <= b1; ++bi) {
          bins[static_cast<std::size_t>((bi + LightIndex::kBins) % LightIndex::kBins)].push_back(e);
        }
      }
      li.start.assign(1, 0);
      for (auto& bin : bins) {
        std::stable_sort(bin.begin(), bin.end(),
                         [](const auto& p, const auto& q) { return p.min_d < q.min_d; });
        li.entries.insert(li.entries.end(), bin.begin(), bin.end());
        li.start.push_back(static_cast<std::uint32_t>(li.entries.size()));
      }
      light_index.push_back(std::move(li));
    }
  }

  // Boxes that may occlude light `l` from any sensor of a robot centred at (x, y), appended to
  // out (nearest to the light first).
  void occluderCandidates(std::size_t l, double x, double y,
                          std::vector<std::uint32_t>& out) const {
    const LightIndex& li = light_index[l];
    const double vx = x - li.x, vy = y - li.y;
    const double d2 = vx * vx + vy * vy;
    const double d = std::sqrt(d2);
    const int bin = li.bin(x, y);
    for (std::uint32_t k = li.start[bin]; k < li.start[bin + 1]; ++k) {
      const LightIndex::Entry& e = li.entries[k];
      if (e.min_d > d) break;
      // Does the segment from the light to (x, y) come within the circle's radius?
      const double wx = e.cx - li.x, wy = e.cy - li.y;
      const double t = d2 > 0 ? std::clamp((wx * vx + wy * vy) / d2, 0.0, 1.0) : 0.0;
      const double ex = wx - t * vx, ey = wy - t * vy;
      if (ex * ex + ey * ey <= e.r2) out.push_back(e.box);
    }
  }

  // Visits the grid cells the segment crosses (Amanatides and Woo) until f returns true.
  template <class F>
  static void walk(const Grid& g, double x0, double y0, double x1, double y1, F f) {
    const double dx = x1 - x0, dy = y1 - y0;
    int cx = g.cx(x0), cy = g.cy(y0);
    const int ex = g.cx(x1), ey = g.cy(y1);
    const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    double tx = dx != 0 ? ((cx + (sx > 0)) * g.cell_m - x0) / dx : inf;
    double ty = dy != 0 ? ((cy + (sy > 0)) * g.cell_m - y0) / dy : inf;
    const double stepx = dx != 0 ? g.cell_m / std::abs(dx) : inf;
    const double stepy = dy != 0 ? g.cell_m / std::abs(dy) : inf;
    for (int guard = 0; guard < g.nx + g.ny + 2; ++guard) {
      if (f(g.cell(cx, cy))) return;
      if (cx == ex && cy == ey) return;
      if (tx < ty) {
        cx += sx;
        tx += stepx;
      } else {
        cy += sy;
        ty += stepy;
      }
      if (cx < 0 || cy < 0 || cx >= g.nx || cy >= g.ny) return;
    }
  }

  double time_s() const { return static_cast<double>(tick) * def.dt_s; }

  // Robots [0, gridded) are in robot_grid. addRobot leaves the robots it adds since the last
  // rebuild out of it (rebuilding for each robot made adding N robots take time in N^2);
  // sense() and collide() rebuild it, and queryRobots tests the ones left out as well.
  std::size_t gridded = 0;
  std::size_t grid_robots = 0;  // the robot count robot_grid's cells were sized for

  void rebuildRobotGrid() {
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
                 int ignore) const {
    return castRayDir(x, y, std::cos(yaw), std::sin(yaw), max_m, z, std::tan(elevation), ignore);
  }

  // Distance along the unit direction (dx, dy) from (x, y) at which a ray leaves the arena
  // [0, W] x [0, H] (0 for a start on or outside a wall it heads through).
  double wallExit(double x, double y, double dx, double dy) const {
    // The wall ahead on each axis, none when the ray is parallel to it (selects, not branches).
    namespace bl = branchless;
    const double tx = (bl::select(dx > 0, def.width_m, 0.0) - x) / dx;
    const double ty = (bl::select(dy > 0, def.height_m, 0.0) - y) / dy;
    return bl::max(bl::min(bl::select(dx != 0, tx, kInf), bl::select(dy != 0, ty, kInf)), 0.0);
  }

  // castRay along the unit direction (dx, dy), rising by `rise` per metre.
  double castRayDir(double x, double y, double dx, double dy, double max_m, double z, double rise,
                    int ignore) const {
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

  bool segmentBlocked(double x0, double y0, double x1, double y1) const {
    if (def.boxes.empty()) return false;
    const double dx = x1 - x0, dy = y1 - y0;
    const double length = std::hypot(dx, dy);
    if (length == 0.0) return false;
    const double ux = dx / length, uy = dy / length;
    bool blocked = false;
    walk(box_grid, x0, y0, x1, y1, [&](std::size_t cell) {
      for (std::uint32_t k = box_grid.start[cell]; k < box_grid.start[cell + 1]; ++k) {
        if (rayBox(x0, y0, ux, uy, frames[box_grid.items[k]]) <= length) blocked = true;
      }
      return blocked;
    });
    return blocked;
  }

  // --- phase 1: radio --------------------------------------------------------------------
  // Every receiver hears senders in id order (the inbox order, and the order of its loss
  // draws). Senders of infinite range may reach anyone; those of finite range only receivers
  // within the largest such range, which the robot grid finds: then a receiver goes through
  // those senders and the infinite-range ones, sorted, instead of every sender. The same
  // messages in the same order, in time proportional to the senders in reach rather than to
  // senders x receivers. (The grid is used when the cells within that range are fewer than
  // the finite-range senders; otherwise every sender is tried, as before.)
  void deliver() {
    senders.clear();
    unlimited_senders.clear();
    finite_sender.assign(robots.size(), 0);
    double max_range_m = 0.0;  // over finite-range senders
    for (std::size_t s = 0; s < robots.size(); ++s) {
      if (robots[s].outbox.empty()) continue;
      const RadioModel& radio = robots[s].model->radio;
      if (!radio.enabled) {
        robots[s].outbox.clear();  // sent into a disabled radio: lost
        continue;
      }
      senders.push_back(int(s));
      if (radio.range_m < 0) {
        unlimited_senders.push_back(int(s));
      } else {
        finite_sender[s] = 1;
        max_range_m = std::max(max_range_m, radio.range_m);
      }
    }
    // Nothing sent and every inbox already empty: nothing to do (in a world without radio
    // traffic, this saves going through every robot's state once more).
    if (senders.empty() && !inboxes_filled) return;
    inboxes_filled = false;
    const std::size_t limited = senders.size() - unlimited_senders.size();
    const double window_m = padded(max_range_m);
    const double window_cells = std::pow(2 * window_m / robot_grid.cell_m + 2, 2);
    const bool by_grid = limited > 0 && window_cells < static_cast<double>(limited);
    if (by_grid && in_reach.capacity() < senders.size()) in_reach.reserve(senders.size());
    for (std::size_t r = 0; r < robots.size(); ++r) {
      RobotState& rx = robots[r];
      rx.percept.inbox.clear();
      const RadioModel& rr = rx.model->radio;
      if (!rr.enabled || senders.empty()) continue;
      RandomStream loss(def.seed, r, tick, "radio-loss");
      if (by_grid) {
        in_reach.assign(unlimited_senders.begin(), unlimited_senders.end());
        const double x = rx.pose.x_m, y = rx.pose.y_m;
        robot_grid.query(x - window_m, y - window_m, x + window_m, y + window_m,
                         [&](std::uint32_t j) {
                           if (finite_sender[j]) in_reach.push_back(static_cast<int>(j));
                         });
        std::sort(in_reach.begin(), in_reach.end());
      }
      const std::size_t buffer = rr.buffer_size >= 0 ? static_cast<std::size_t>(rr.buffer_size)
                                                     : std::numeric_limits<std::size_t>::max();
      for (int s : by_grid ? in_reach : senders) {
        // A full receive buffer takes no more (the later senders' loss draws would decide only
        // messages it drops): the work stays in the buffer's size, not in the senders'.
        if (rx.percept.inbox.size() >= buffer) break;
        if (s == static_cast<int>(r)) continue;  // never hears itself
        const RobotState& tx = robots[s];
        const RadioModel& tr = tx.model->radio;
        const double dx = rx.pose.x_m - tx.pose.x_m, dy = rx.pose.y_m - tx.pose.y_m;
        const double d = length(dx, dy);
        if (tr.range_m >= 0 && d > tr.range_m) continue;
        if (tr.aperture_rad >= 0 && d > 0 &&
            std::abs(wrapAngle(std::atan2(dy, dx) - tx.pose.yaw_rad)) > tr.aperture_rad / 2) {
          continue;
        }
        if (rr.aperture_rad >= 0 && d > 0 &&
            std::abs(wrapAngle(std::atan2(-dy, -dx) - rx.pose.yaw_rad)) > rr.aperture_rad / 2) {
          continue;
        }
        if (tr.blocked_by_boxes &&
            segmentBlocked(tx.pose.x_m, tx.pose.y_m, rx.pose.x_m, rx.pose.y_m)) {
          continue;
        }
        for (const auto& m : tx.outbox) {
          if (rr.channel != -1 && m.channel != rr.channel) continue;
          if (tr.loss_probability > 0 && loss.uniform() < tr.loss_probability) continue;
          if (rx.percept.inbox.size() >= buffer) continue;
          // (braced: clang 14 has no parenthesized aggregate initialization for emplace_back)
          rx.percept.inbox.push_back(Message{m.channel, m.payload, s, d});
          inboxes_filled = true;
          Event& e = appendEvent(events, Event::Kind::Received, tick, time_s(), int(r), s);
          e.channel = m.channel;
          e.payload = m.payload;
          e.distance_m = d;
        }
      }
    }
    for (int s : senders) robots[s].outbox.clear();  // (the others' are empty)
  }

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
    std::vector<BoxFrame> boxes;
    std::vector<Disc> discs;
    bool walls = true;  // whether a wall is within reach (else no ray can reach one)
    // Boxes that may occlude a light from the robot: for light l, occluders[end[l-1] .. end[l]).
    std::vector<std::uint32_t> occluders;
    std::vector<std::size_t> end;
    std::vector<char> shadowed;    // per light: every sensor is cut off from it (see blocker)
    std::vector<double> stimulus;  // per sensor of the group being read
  };

  // castRayDir against the walls and the given boxes and discs only.
  double castRayLocal(double x, double y, double dx, double dy, double max_m, double z, double rise,
                      const SenseScratch& near) const {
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

  // How far from a robot's centre its proximity rays may reach: the largest sensor offset plus
  // ray length, padded for rounding (robots within it are those within it plus their radius).
  double proximityReach_m() const { return padded(max_reach_m); }

  // Every box and robot a proximity ray of robot i may reach (the same hits as a grid query per
  // ray, in one query).
  void gatherNear(std::size_t i, SenseScratch& near) const {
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

  // Prefetch hints (vehicles/core/prefetch.h) for robot i's sensing and deciding, given while
  // earlier robots are worked on: in a large world each robot's percept, controller state,
  // grid cells and light bin are far from the previous robot's (with the hints, 1432 -> 1127
  // ns per robot-step at 10,000 robots). Stage k (0, 1, 2) comes one robot after stage k - 1
  // and reads only memory that stage k - 1 asked for, so that a hint never waits itself:
  // stage 0 three robots ahead, stage 2 one robot ahead (prefetchAhead).
  void prefetchSense(std::size_t i, int stage) const {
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
  // What sensing robot i writes, its readings: their addresses are in group_slots, read in
  // order, so the hint needs no stages and is given kPrefetchWritesAhead robots ahead.
  void prefetchWrites(std::size_t i) const {
    for (std::size_t k = 0; k < groupCount(i); ++k) {
      const GroupSlot& slot = groupsOf(i)[k];
      prefetchForWrite(slot.raw, slot.count * sizeof(double));
      prefetchForWrite(slot.value, slot.count * sizeof(double));
    }
  }
  void prefetchDecide(std::size_t i, int stage) const {
    const RobotState& r = robots[i];
    r.controller.prefetch(stage);
    if (stage == 1) {
      for (std::size_t k = 0; k < groupCount(i); ++k) {
        prefetchBytes(groupsOf(i)[k].group, sizeof(SensorGroup));
      }
    } else if (stage == 2) {
      for (std::size_t k = 0; k < groupCount(i); ++k) {
        const SensorGroup* g = groupsOf(i)[k].group;
        for (const double* v : {g->value.data(), g->y_m.data(), g->yaw_rad.data()}) {
          prefetchBytes(v, 0);
        }
      }
      prefetchBytes(r.decision.contributions.data(), 0);
    }
  }

  void senseRobot(std::size_t i) {
    RobotState& r = robots[i];
    Percept& p = r.percept;
    p.time_s = time_s();
    p.tick = tick;
    p.robot_id = static_cast<int>(i);
    p.seed = def.seed;
    double c, s;
    trigOf(i, r.pose.yaw_rad, c, s);
    const double px = r.pose.x_m, py = r.pose.y_m;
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
    bool near_ready = false, occluders_ready = false;
    for (std::size_t gi = 0; gi < groups.size(); ++gi) {
      const SensorGroupModel& g = groups[gi];
      const GroupConstants& k = consts[gi];
      const std::size_t count = g.sensors.size();
      if (near.stimulus.size() < count) near.stimulus.resize(count);
      double* const stimulus = near.stimulus.data();
      // The sensors' positions and axes: the robot's pose applied to their own.
      const double* const sx = k.x.data();
      const double* const sy = k.y.data();
      const double* const sz = k.z.data();
      const double* const cy = k.cos_yaw.data();
      const double* const sn = k.sin_yaw.data();
      if (g.kind == SensorKind::Proximity) {
        if (!near_ready) gatherNear(i, near);
        near_ready = true;
        // Slant distance along the tilted ray; a miss reads the ray's full length. With
        // nothing within reach every ray misses, and the casts are skipped.
        const bool clear = !near.walls && near.boxes.empty() && near.discs.empty();
        if (clear) {
          std::fill_n(stimulus, count, std::min(k.ray_horizontal_m / k.cos_elevation, k.ray_m));
        }
        for (std::size_t n = 0; !clear && n < count; ++n) {
          const double h = castRayLocal(px + c * sx[n] - s * sy[n], py + s * sx[n] + c * sy[n],
                                        c * cy[n] - s * sn[n], s * cy[n] + c * sn[n],
                                        k.ray_horizontal_m, sz[n], k.tan_elevation, near);
          stimulus[n] = std::min(h / k.cos_elevation, k.ray_m);
        }
      } else {
        if (g.occlusion && !occluders_ready) {
          near.occluders.clear();
          near.end.clear();
          near.shadowed.clear();
          for (std::size_t l = 0; l < def.lights.size(); ++l) {
            // The box whose core cut this robot off from the light last tick most likely
            // still does (robots move millimetres per tick): then there is no need for the
            // candidates (gathering them took about 150 of a robot's 900 ns of sensing in the
            // benchmark at 10,000 robots, where most robots are in some box's shadow).
            std::uint32_t& hint = blocker[i * def.lights.size() + l];
            double ux = 0.0, uy = 0.0, dh = 0.0;
            const bool aside = towardLight(l, px, py, ux, uy, dh);
            const bool kept = aside && hint != kNoBox && coreCrossed(hint, px, py, ux, uy, dh);
            if (!kept) {
              const std::size_t begin = near.occluders.size();
              occluderCandidates(l, px, py, near.occluders);
              hint = aside ? coreBlocker(px, py, ux, uy, dh, near.occluders, begin) : kNoBox;
            }
            near.end.push_back(near.occluders.size());
            near.shadowed.push_back(hint != kNoBox);
          }
          occluders_ready = true;
        }
        for (std::size_t n = 0; n < count; ++n) {
          stimulus[n] = irradiance(px + c * sx[n] - s * sy[n], py + s * sx[n] + c * sy[n], sz[n],
                                   c * cy[n] - s * sn[n], s * cy[n] + c * sn[n],
                                   g.occlusion ? &near : nullptr);
        }
      }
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
  }

  // The segment from (x, y) to light l, horizontally: unit direction (ux, uy) and length dh;
  // false when (x, y) is right below the light (no direction, and nothing can block it).
  bool towardLight(std::size_t l, double x, double y, double& ux, double& uy, double& dh) const {
    const double lx = def.lights[l].x_m - x, ly = def.lights[l].y_m - y;
    dh = length(lx, ly);
    if (!(dh > 0)) return false;
    ux = lx / dh;
    uy = ly / dh;
    return true;
  }
  // Whether that segment, from (x, y), crosses the core of box b: then no sensor of a robot
  // centred there sees the light directly.
  bool coreCrossed(std::uint32_t b, double x, double y, double ux, double uy, double dh) const {
    return has_core[b] && rayBox(x, y, ux, uy, cores[b]) <= dh;
  }
  // The first of the candidate boxes candidates[begin ..] whose core the segment crosses, or
  // kNoBox.
  std::uint32_t coreBlocker(double x, double y, double ux, double uy, double dh,
                            const std::vector<std::uint32_t>& candidates, std::size_t begin) const {
    for (std::size_t k = begin; k < candidates.size(); ++k) {
      if (coreCrossed(candidates[k], x, y, ux, uy, dh)) return candidates[k];
    }
    return kNoBox;
  }

  // Irradiance at a sensor with axis (nx, ny): ambient_irradiance plus, over lights,
  // att * (ambient + intensity * max(0, N.L)); boxes among the robot's occluder candidates
  // (null: no occlusion) that cross the segment to a light remove its direct term. A box that
  // blocks one sensor moves to the front of its light's candidates, since it most likely
  // blocks the robot's next sensor too (the candidates are a set: their order changes
  // nothing but the number of tests; in a large world a far robot has a dozen).
  double irradiance(double x, double y, double z, double nx, double ny,
                    SenseScratch* occluders) const {
    double e = def.ambient_irradiance;
    for (std::size_t li = 0; li < def.lights.size(); ++li) {
      const Light& light = def.lights[li];
      const double lx = light.x_m - x, ly = light.y_m - y, lz = light.z_m - z;
      const double d = std::sqrt(lx * lx + ly * ly + lz * lz);
      const auto& a = light.attenuation;
      const double att = 1.0 / branchless::max(a[0] + a[1] * d + a[2] * d * d, 1e-12);
      double direct = branchless::select(
          d > 0, light.intensity * branchless::max((nx * lx + ny * ly) / d, 0.0), 0.0);
      const std::size_t begin = li && occluders ? occluders->end[li - 1] : 0;
      const bool occludable =
          occluders && (occluders->shadowed[li] || begin < occluders->end[li]) && direct > 0;
      double ux = 0.0, uy = 0.0, dh = 0.0;
      // (a sensor right below the light has no segment to it, and nothing blocks it)
      if (occludable && towardLight(li, x, y, ux, uy, dh)) {
        auto& boxes = occluders->occluders;
        if (occluders->shadowed[li]) direct = 0.0;
        for (std::size_t k = begin; direct > 0 && k < occluders->end[li]; ++k) {
          if (rayBox(x, y, ux, uy, frames[boxes[k]]) <= dh) {
            direct = 0.0;
            std::swap(boxes[begin], boxes[k]);
          }
        }
      }
      e += att * (light.ambient + direct);
    }
    return e;
  }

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

  void integrate(std::size_t i) {
    RobotState& r = robots[i];
    const RobotModel& m = *r.model;
    const double wl = std::clamp(r.command.left, -1.0, 1.0) * m.max_wheel_speed_rad_s;
    const double wr = std::clamp(r.command.right, -1.0, 1.0) * m.max_wheel_speed_rad_s;
    const double v = 0.5 * m.wheel_radius_m * (wl + wr);              // m/s
    const double w = m.wheel_radius_m * (wr - wl) / m.axle_length_m;  // rad/s
    // Sub-steps keep each move below a quarter of the body radius, so nothing tunnels.
    const int steps =
        std::max(1, static_cast<int>(std::ceil(std::abs(v) * def.dt_s / (0.25 * m.body_radius_m))));
    const double h = def.dt_s / steps;
    for (int k = 0; k < steps; ++k) {
      Pose& p = r.pose;
      double c0, s0;
      trigOf(i, p.yaw_rad, c0, s0);
      if (std::abs(w) < 1e-12) {
        p.x_m += v * h * c0;
        p.y_m += v * h * s0;
      } else {
        // Exact arc of radius v / w.
        const double yaw1 = p.yaw_rad + w * h;
        double c1, s1;
        trigOf(i, yaw1, c1, s1);
        p.x_m += v / w * (s1 - s0);
        p.y_m -= v / w * (c1 - c0);
        p.yaw_rad = yaw1;
      }
      if (steps > 1 && k + 1 < steps) resolveStatic(r);
    }
    r.pose.yaw_rad = wrapAngle(r.pose.yaw_rad);
  }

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
  double overlap(std::size_t i) const {
    const RobotState& r = robots[i];
    const double rad = r.model->body_radius_m;
    const Pose& p = r.pose;
    double worst = std::max(
        {rad - p.x_m, p.x_m + rad - def.width_m, rad - p.y_m, p.y_m + rad - def.height_m, 0.0});
    box_grid.query(p.x_m - rad, p.y_m - rad, p.x_m + rad, p.y_m + rad, [&](std::uint32_t k) {
      double px, py;
      if (discBoxPush(p.x_m, p.y_m, rad, frames[k], px, py)) {
        worst = std::max(worst, length(px, py));
      }
    });
    const double reach = rad + max_radius_m;
    queryRobots(p.x_m - reach, p.y_m - reach, p.x_m + reach, p.y_m + reach, [&](std::size_t j) {
      if (j == i) return;
      const RobotState& o = robots[j];
      const double d = length(o.pose.x_m - p.x_m, o.pose.y_m - p.y_m);
      worst = std::max(worst, rad + o.model->body_radius_m - d);
    });
    return worst;
  }

  // --- phase 5: collisions --------------------------------------------------------------
  // collide(): what each robot first touched this step (Event::other codes), or kNothing.
  static constexpr int kNothing = std::numeric_limits<int>::min();
  std::vector<int> touched;
  std::vector<char> touching;                     // collide(): whether it touched anything
  std::vector<char> pinned;                       // collide(): pushed out of a wall or box
  std::vector<char> settled, marked, moved_flag;  // collide(): see there
  std::vector<std::uint32_t> active;
  // deliver(): robots with messages to send, those of them with infinite range, whether each
  // robot sends with a finite range, and the senders that may reach one receiver.
  std::vector<int> senders, unlimited_senders, in_reach;
  std::vector<char> finite_sender;
  bool inboxes_filled = false;  // whether the last delivery put any message in an inbox

  void collide() {
    const std::size_t n = robots.size();
    touched.assign(n, kNothing);
    touching.assign(n, 0);
    pinned.assign(n, 0);
    // Passes of static push-out and pairwise separation; a pass that moves nobody proves the
    // state clear, so the check below can be skipped. Work that provably changes nothing is
    // skipped, so that the poses are those of doing every push-out and pair test each pass:
    // - A robot whose last static push-out left its pose unchanged, and which nothing has
    //   moved since, is settled: pushing it out again gives the same result.
    // - A pair whose two poses are unchanged since the previous pass's pair tests began was
    //   tested there with those poses and found apart (a push would have changed them), so it
    //   is apart now. After pass 0 only robots near a robot moved since then (`active`) are
    //   marked for their pair tests; a robot pushed during the tests marks itself and its
    //   neighbours at once, for the pairs still to come.
    // A pass that changes no pose is a fixed point: no pair overlaps and no push-out is larger
    // than rounding, so it is clear.
    settled.assign(n, 0);
    marked.assign(n, 1);
    moved_flag.assign(n, 0);
    active.clear();
    active.reserve(n);                  // each robot at most once
    events.reserve(events.size() + n);  // at most one collision event per robot
    bool clear = false;
    const double near_m = padded(2 * max_radius_m);
    auto markAround = [&](std::size_t k) {
      marked[k] = 1;
      const Pose& q = robots[k].pose;
      robot_grid.query(q.x_m - near_m, q.y_m - near_m, q.x_m + near_m, q.y_m + near_m,
                       [&](std::uint32_t j) { marked[j] = 1; });
    };
    auto noteMoved = [&](std::size_t k) {
      if (!moved_flag[k]) {
        moved_flag[k] = 1;
        active.push_back(static_cast<std::uint32_t>(k));
      }
    };
    for (int pass = 0; pass < 8 && !clear; ++pass) {
      bool pushed = false, moved = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (settled[i]) continue;
        const Pose before = robots[i].pose;
        if (const int t = resolveStatic(robots[i])) {
          if (touched[i] == kNothing) touched[i] = t;
          touching[i] = 1;
          pinned[i] = 1;
        }
        settled[i] = robots[i].pose == before;
        if (!settled[i]) {
          moved = true;
          noteMoved(i);
        }
      }
      rebuildRobotGrid();
      if (pass > 0) {
        // active: moved since the previous pass's pair tests began (the grid is current).
        std::fill(marked.begin(), marked.end(), 0);
        for (std::uint32_t k : active) markAround(k);
      }
      for (std::uint32_t k : active) moved_flag[k] = 0;
      active.clear();
      for (std::size_t i = 0; i < n; ++i) {
        if (!marked[i]) continue;
        RobotState& a = robots[i];
        const double reach = a.model->body_radius_m + max_radius_m;
        robot_grid.query(
            a.pose.x_m - reach, a.pose.y_m - reach, a.pose.x_m + reach, a.pose.y_m + reach,
            [&](std::uint32_t j) {
              if (j <= i) return;
              RobotState& b = robots[j];
              double dx = b.pose.x_m - a.pose.x_m, dy = b.pose.y_m - a.pose.y_m;
              double d = length(dx, dy);
              const double gap = a.model->body_radius_m + b.model->body_radius_m - d;
              if (gap <= 0) return;
              if (d == 0) {
                dx = 1;
                dy = 0;
                d = 1;
              }
              // A robot a wall or box has pushed out this step stays put and the other
              // takes the whole push (a wall does not yield; pushing the held robot into
              // it would undo the push-out pass after pass). Otherwise each moves half.
              const double full = gap + def.tolerance_m;
              const double push_a = pinned[i] == pinned[j] ? 0.5 * full : pinned[i] ? 0.0 : full;
              const double push_b = full - push_a;
              a.pose.x_m -= dx / d * push_a;
              a.pose.y_m -= dy / d * push_a;
              b.pose.x_m += dx / d * push_b;
              b.pose.y_m += dy / d * push_b;
              settled[i] = settled[j] = 0;
              noteMoved(i);
              noteMoved(j);
              markAround(j);  // for the pairs (i', j), i < i' < j, and (j, k)
              if (touched[i] == kNothing) touched[i] = static_cast<int>(j);
              if (touched[j] == kNothing) touched[j] = static_cast<int>(i);
              touching[i] = touching[j] = 1;
              pushed = true;
            });
      }
      clear = !pushed && !moved;
    }
    if (!clear) {
      for (std::size_t i = 0; i < n; ++i) resolveStatic(robots[i]);
      rebuildRobotGrid();
    }
    // Whoever still overlaps beyond the tolerance goes back to its previous pose, which was
    // clear; repeat until nobody does (at worst everybody is back where the step began).
    for (bool reverted = !clear; reverted;) {
      reverted = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (robots[i].pose == previous[i] || overlap(i) <= def.tolerance_m) continue;
        robots[i].pose = previous[i];
        reverted = true;
      }
      if (reverted) rebuildRobotGrid();
    }
    for (std::size_t i = 0; i < n; ++i) {
      RobotState& r = robots[i];
      const bool now = touching[i];
      if (now && !r.in_contact) {
        appendEvent(events, Event::Kind::Collision, tick, time_s(), int(i), touched[i]);
      }
      r.in_contact = now;
    }
  }
};

World::World(WorldDef def) : impl_(std::make_unique<Impl>()) {
  if (!(def.width_m > 0) || !(def.height_m > 0)) {
    throw std::invalid_argument("the arena needs a positive width and height");
  }
  if (!(def.dt_s > 0)) throw std::invalid_argument("dt_s must be positive");
  impl_->def = std::move(def);
  impl_->pool = std::make_unique<ThreadPool>(std::max(1, impl_->def.threads));
  // Boxes are static: their grid is built once, with cells about the size of the largest box.
  double cell = 0.1;
  for (const Box& b : impl_->def.boxes) cell = std::max({cell, b.size_x_m, b.size_y_m});
  impl_->box_grid.setup(impl_->def.width_m, impl_->def.height_m, cell,
                        gridCells(impl_->def.boxes.size()));
  impl_->box_grid.fill(impl_->def.boxes.size(),
                       [&](std::size_t i, double& x0, double& y0, double& x1, double& y1) {
                         boxBounds(impl_->def.boxes[i], x0, y0, x1, y1);
                       });
  for (const Box& b : impl_->def.boxes) impl_->frames.push_back(frameOf(b));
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
  // The controller must read only groups the model has.
  for (const auto& name : controller.sensorGroups()) {
    if (!model->group(name)) {
      std::vector<std::string> have;
      for (const auto& g : model->groups) have.push_back(g.name);
      throw std::invalid_argument(
          "the controller reads sensor group \"" + name + "\", which robot model \"" + model->name +
          "\" lacks (it has: " + (have.empty() ? std::string("none") : joinNames(have)) + ")");
    }
  }
  RobotState r{model, std::move(controller), pose, {}, {}, {}, {}, false};
  for (const auto& g : model->groups) {
    SensorGroup out;
    for (const auto& sp : g.sensors) {
      out.x_m.push_back(sp.x_m);
      out.y_m.push_back(sp.y_m);
      out.yaw_rad.push_back(sp.yaw_rad);
    }
    out.value.assign(g.sensors.size(), 0.0);
    out.raw.assign(g.sensors.size(), g.raw_none);
    r.percept.groups[g.name] = std::move(out);
  }
  s.robots.push_back(std::move(r));
  s.previous.push_back(pose);
  s.trig.emplace_back();
  s.blocker.resize(s.robots.size() * s.def.lights.size(), Impl::kNoBox);
  s.robot_events.emplace_back();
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
      k.cos_elevation = std::cos(g.elevation_rad);
      k.tan_elevation = std::tan(g.elevation_rad);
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
  const SensorStore::Mark per_sensor_before = s.per_sensor.mark();
  s.per_sensor.alignNext();
  for (const auto& g : model->groups) {
    SensorGroup& out = s.robots.back().percept.groups[g.name];
    for (PerSensor* v : {&out.value, &out.raw, &out.x_m, &out.y_m, &out.yaw_rad}) {
      v->lend(s.per_sensor.take(v->size()));
    }
    s.group_slots.push_back({&out, out.raw.data(), out.value.data(), out.size()});
  }
  s.group_begin.push_back(s.group_slots.size());
  // Grids sized for the largest robot and sensor reach.
  s.max_radius_m = std::max(s.max_radius_m, model->body_radius_m);
  const double offset_before = s.max_sensor_offset_m;
  for (const auto& g : model->groups) {
    for (const auto& sp : g.sensors) {
      s.max_sensor_offset_m = std::max(s.max_sensor_offset_m, std::hypot(sp.x_m, sp.y_m));
      if (g.kind == SensorKind::Proximity) {
        s.max_reach_m = std::max(s.max_reach_m, std::hypot(sp.x_m, sp.y_m) + g.rayLength_m());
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
    s.trig.pop_back();
    s.blocker.resize(s.robots.size() * s.def.lights.size());
    s.previous.pop_back();
    s.robot_events.pop_back();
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

void World::sense() {
  Impl& s = *impl_;
  s.events.clear();
  // The robot grid is current after collide(), which rebuilds it whenever poses change; after
  // addRobot it may lack the latest robots.
  if (s.gridded != s.robots.size()) s.rebuildRobotGrid();
  s.deliver();
  // Each robot as a disc, in grid order, so that gathering a robot's neighbours reads them in a
  // row.
  s.grid_discs.resize(s.robots.size());
  s.disc_of.resize(s.robots.size());
  for (std::size_t k = 0; k < s.robots.size(); ++k) {
    const std::uint32_t i = s.robot_grid.items[k];
    const RobotState& o = s.robots[i];
    s.grid_discs[k] = {o.pose.x_m, o.pose.y_m, o.model->body_radius_m, o.model->height_m};
    s.disc_of[i] = static_cast<std::uint32_t>(k);
  }
  const bool hints = s.robots.size() >= kPrefetchMinRobots;
  s.pool->run(s.robots.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (hints) {
        prefetchAhead(i, end, [&](std::size_t j, int stage) { s.prefetchSense(j, stage); });
        if (i + kPrefetchWritesAhead < end) s.prefetchWrites(i + kPrefetchWritesAhead);
      }
      s.senseRobot(i);
    }
  });
}

void World::decide() {
  Impl& s = *impl_;
  const bool hints = s.robots.size() >= kPrefetchMinRobots;
  s.pool->run(s.robots.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      RobotState& r = s.robots[i];
      if (hints)
        prefetchAhead(i, end, [&](std::size_t j, int stage) { s.prefetchDecide(j, stage); });
      r.controller.step(r.percept, r.decision);  // reuses the decision's storage
      r.command = r.decision.command;
      r.outbox = r.decision.outbox;
      auto& ev = s.robot_events[i];
      ev.clear();
      for (const auto& c : r.decision.state_changes) {
        Event& e =
            appendEvent(ev, Event::Kind::StateChange, s.tick, s.time_s(), static_cast<int>(i));
        e.machine = c.machine;
        e.from = c.from;
        e.to = c.to;
      }
      for (const auto& m : r.outbox) {
        Event& e = appendEvent(ev, Event::Kind::Sent, s.tick, s.time_s(), static_cast<int>(i));
        e.channel = m.channel;
        e.payload = m.payload;
      }
    }
  });
  // Merge in robot order, so the log never depends on the thread count.
  for (auto& ev : s.robot_events) {
    for (auto& e : ev) s.events.push_back(std::move(e));
  }
}

void World::setCommand(int robot, WheelCommand command) {
  impl_->robots.at(static_cast<std::size_t>(robot)).command = command;
}

void World::act() {
  Impl& s = *impl_;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    s.previous[i] = s.robots[i].pose;
    s.integrate(i);
  }
  s.collide();
  ++s.tick;
  for (Observer* o : s.observers) o->onStep(*this);
}

void World::step() {
  throwIfMemoryExhausted();
  sense();
  decide();
  act();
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

double World::castRay(double x_m, double y_m, double yaw_rad, double max_m, double z_m,
                      double elevation_rad, int ignore) const {
  return impl_->castRay(x_m, y_m, yaw_rad, max_m, z_m, elevation_rad, ignore);
}

bool World::segmentBlocked(double x0_m, double y0_m, double x1_m, double y1_m) const {
  return impl_->segmentBlocked(x0_m, y0_m, x1_m, y1_m);
}

}  // namespace vehicles::sim
