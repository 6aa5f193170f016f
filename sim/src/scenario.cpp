#include "vehicles/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "json_read.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/core/random.h"

namespace vehicles::sim {

namespace fs = std::filesystem;
using detail::kInf;

namespace {

std::string resolve(const std::string& base_file, const std::string& path) {
  fs::path p(path);
  if (p.is_relative()) p = fs::path(base_file).parent_path() / p;
  return fs::absolute(p).lexically_normal().string();
}

// A box; its centre is read when arena is given, and must lie in it (a box centred outside
// touches nothing: most likely a slip of units).
Box readBox(const Json& v, const JsonPointer& at, const Box& def, const WorldDef* arena) {
  requireObject(v, at, "a box object");
  rejectUnknownKeys(v, at, {"x_m", "y_m", "yaw_rad", "size_x_m", "size_y_m", "height_m", "doc"},
                    "a box");
  Box b = def;
  if (arena) {
    b.x_m = detail::requiredNumber(v, at, "x_m", 0.0, arena->width_m);
    b.y_m = detail::requiredNumber(v, at, "y_m", 0.0, arena->height_m);
  }
  b.yaw_rad =
      detail::number(v, at, "yaw_rad", def.yaw_rad, -4 * std::numbers::pi, 4 * std::numbers::pi);
  b.size_x_m = detail::number(v, at, "size_x_m", def.size_x_m, 1e-4, kInf);
  b.size_y_m = detail::number(v, at, "size_y_m", def.size_y_m, 1e-4, kInf);
  b.height_m = detail::number(v, at, "height_m", def.height_m, 0.0, kInf);
  return b;
}

Light readLight(const Json& v, const JsonPointer& at, const Light& def, bool position) {
  requireObject(v, at, "a light object");
  rejectUnknownKeys(v, at, {"x_m", "y_m", "z_m", "intensity", "attenuation", "ambient", "doc"},
                    "a light");
  Light l = def;
  if (position) {
    l.x_m = detail::requiredNumber(v, at, "x_m", -kInf, kInf);
    l.y_m = detail::requiredNumber(v, at, "y_m", -kInf, kInf);
  }
  l.z_m = detail::number(v, at, "z_m", def.z_m, -kInf, kInf);
  l.intensity = detail::number(v, at, "intensity", def.intensity, 0.0, kInf);
  l.ambient = detail::number(v, at, "ambient", def.ambient, 0.0, kInf);
  if (v.contains("attenuation")) {
    const Json& a = v["attenuation"];
    if (!a.is_array() || a.size() != 3) {
      throw ConfigError("", (at / "attenuation").to_string(), "[a0, a1, a2]", describe(a));
    }
    for (std::size_t k = 0; k < 3; ++k) {
      l.attenuation[k] = readNumber(a[k], at / "attenuation" / k, 0.0, kInf);
    }
    if (l.attenuation[0] == 0 && l.attenuation[1] == 0 && l.attenuation[2] == 0) {
      throw ConfigError("", (at / "attenuation").to_string(),
                        "attenuation with a positive coefficient", "[0, 0, 0]");
    }
  }
  return l;
}

bool inside(const WorldDef& w, double x, double y, double margin) {
  return x >= margin && y >= margin && x <= w.width_m - margin && y <= w.height_m - margin;
}

double boxRadius(const Box& b) { return 0.5 * std::hypot(b.size_x_m, b.size_y_m); }

// A "robot" entry: a model file name or an inline model object.
void readModelRef(const Json& v, const JsonPointer& at, const std::string& file, RobotSpec& spec) {
  if (v.is_object()) {
    spec.model.clear();
    spec.model_json = v;
    spec.model_at = at.to_string();
  } else if (v.is_string()) {
    spec.model = resolve(file, v.get<std::string>());
    spec.model_json = nullptr;
    spec.model_at = at.to_string();
  } else {
    throw ConfigError("", at.to_string(), "a robot model file name or an inline robot model",
                      describe(v));
  }
}

}  // namespace

double distanceToBox(double x, double y, const Box& b) {
  const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
  const double lx = c * (x - b.x_m) + s * (y - b.y_m);
  const double ly = -s * (x - b.x_m) + c * (y - b.y_m);
  const double dx = std::max(std::abs(lx) - 0.5 * b.size_x_m, 0.0);
  const double dy = std::max(std::abs(ly) - 0.5 * b.size_y_m, 0.0);
  return std::hypot(dx, dy);
}

namespace {

// The objects placed so far, by a uniform grid of buckets over the arena, so that a draw is
// tested only against the objects near it. The answers are those of testing every object:
// everything outside the square a query visits is farther from its centre than the square's
// half-width, which each caller chooses so that such objects pass the test anyway.
class Buckets {
 public:
  // cell_m: the preferred bucket size; expected: about how many objects will be added (the
  // grid has at most about 4 buckets per object, however large the arena).
  Buckets(const WorldDef& w, double cell_m, std::size_t expected) {
    const double most = 4.0 * static_cast<double>(expected) + 1024;
    cell_m_ = std::max({cell_m, 1e-3, std::sqrt(w.width_m * w.height_m / most),
                        std::max(w.width_m, w.height_m) / most});
    nx_ = static_cast<int>(std::ceil(w.width_m / cell_m_));
    ny_ = static_cast<int>(std::ceil(w.height_m / cell_m_));
    head_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), kNone);
  }
  void add(double x, double y) {
    const std::size_t b = bucket(column(x), row(y));
    next_.push_back(head_[b]);
    head_[b] = static_cast<std::uint32_t>(next_.size() - 1);
  }
  // Whether clear(k) holds for every object k (numbered from 0 in the order added) within the
  // square of half-width half_m around (x, y); it may be asked of objects outside it, too.
  template <class Clear>
  bool allClear(double x, double y, double half_m, Clear clear) const {
    for (int j = row(y - half_m); j <= row(y + half_m); ++j) {
      for (int i = column(x - half_m); i <= column(x + half_m); ++i) {
        for (std::uint32_t k = head_[bucket(i, j)]; k != kNone; k = next_[k]) {
          if (!clear(k)) return false;
        }
      }
    }
    return true;
  }

 private:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  // Anything outside the arena (explicit objects may be) counts in the nearest bucket: the
  // clamp keeps a coordinate's bucket monotone in it.
  int column(double x) const {
    return static_cast<int>(std::clamp(std::floor(x / cell_m_), 0.0, nx_ - 1.0));
  }
  int row(double y) const {
    return static_cast<int>(std::clamp(std::floor(y / cell_m_), 0.0, ny_ - 1.0));
  }
  std::size_t bucket(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(i);
  }
  double cell_m_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> head_;  // per bucket: the last object added to it, or kNone
  std::vector<std::uint32_t> next_;  // per object: the one added before it to its bucket
};

// The half-width of a query square for a test that passes beyond distance d_m, widened for
// rounding in the coordinates and in the distance functions.
double reach(double d_m) { return d_m * 1.001 + 1e-6; }

}  // namespace

void generate(const GeneratorDef& gen, std::uint64_t seed, WorldDef& world,
              std::vector<RobotSpec>& robots, const RobotSpec& robot_template,
              double robot_radius_m) {
  RandomStream rng(seed, 0, 0, "world-generation");
  constexpr int kAttempts = 100000;
  auto fail = [](const std::string& what, int index) {
    throw std::runtime_error("cannot place " + what + " " + std::to_string(index) + " after " +
                             std::to_string(kAttempts) +
                             " attempts: the arena is too crowded for these clearances");
  };
  const double c = gen.clearance_m;
  const double rr = robot_radius_m;
  // Each draw is tested only against the objects in the buckets near it (see Buckets), so that
  // generation takes time in proportion to the objects placed rather than to their square.
  double box_radius_m = gen.boxes > 0 ? boxRadius(gen.box) : 0.0;  // the largest of any box
  for (const Box& b : world.boxes) box_radius_m = std::max(box_radius_m, boxRadius(b));
  const auto count = [](std::size_t placed, int generated) {
    return placed + static_cast<std::size_t>(generated);
  };
  Buckets box_buckets(world, 2 * box_radius_m + c, count(world.boxes.size(), gen.boxes));
  for (const Box& b : world.boxes) box_buckets.add(b.x_m, b.y_m);
  Buckets light_buckets(world, box_radius_m + c, count(world.lights.size(), gen.lights));
  for (const Light& l : world.lights) light_buckets.add(l.x_m, l.y_m);
  Buckets robot_buckets(world, 2 * rr + c, count(robots.size(), gen.robots));
  for (const RobotSpec& o : robots) robot_buckets.add(o.pose.x_m, o.pose.y_m);

  // Lights: points on the floor, clear of the walls and of every box (a box whose centre is
  // farther than its radius plus the clearance is clear).
  for (int k = 0; k < gen.lights; ++k) {
    int attempt = 0;
    for (; attempt < kAttempts; ++attempt) {
      const double x = rng.uniform(0, world.width_m), y = rng.uniform(0, world.height_m);
      if (!inside(world, x, y, gen.wall_clearance_m)) continue;
      const bool clear = box_buckets.allClear(x, y, reach(box_radius_m + c), [&](std::size_t b) {
        return distanceToBox(x, y, world.boxes[b]) > c;
      });
      if (!clear) continue;
      Light l = gen.light;
      l.x_m = x;
      l.y_m = y;
      world.lights.push_back(l);
      light_buckets.add(x, y);
      break;
    }
    if (attempt == kAttempts) fail("light", k);
  }
  // Boxes: their circumscribed circles keep clearance from walls and boxes; they keep clearance
  // from lights and from robots given explicitly, too.
  for (int k = 0; k < gen.boxes; ++k) {
    int attempt = 0;
    for (; attempt < kAttempts; ++attempt) {
      Box b = gen.box;
      b.x_m = rng.uniform(0, world.width_m);
      b.y_m = rng.uniform(0, world.height_m);
      b.yaw_rad = gen.random_box_yaw ? rng.uniform(-std::numbers::pi, std::numbers::pi) : 0.0;
      const double r = boxRadius(b);
      if (!inside(world, b.x_m, b.y_m, r + gen.wall_clearance_m)) continue;
      const bool clear =
          box_buckets.allClear(b.x_m, b.y_m, reach(r + box_radius_m + c),
                               [&](std::size_t j) {
                                 const Box& o = world.boxes[j];
                                 return std::hypot(o.x_m - b.x_m, o.y_m - b.y_m) >
                                        r + boxRadius(o) + c;
                               }) &&
          light_buckets.allClear(b.x_m, b.y_m, reach(r + c),
                                 [&](std::size_t j) {
                                   const Light& l = world.lights[j];
                                   return distanceToBox(l.x_m, l.y_m, b) > c;
                                 }) &&
          // Robots given explicitly are already in place.
          robot_buckets.allClear(b.x_m, b.y_m, reach(r + rr + c), [&](std::size_t j) {
            const Pose& o = robots[j].pose;
            return distanceToBox(o.x_m, o.y_m, b) > rr + c;
          });
      if (!clear) continue;
      world.boxes.push_back(b);
      box_buckets.add(b.x_m, b.y_m);
      break;
    }
    if (attempt == kAttempts) fail("box", k);
  }
  // Robots: discs clear of walls, boxes and each other; uniform random headings.
  for (int k = 0; k < gen.robots; ++k) {
    int attempt = 0;
    for (; attempt < kAttempts; ++attempt) {
      Pose pose;
      pose.x_m = rng.uniform(0, world.width_m);
      pose.y_m = rng.uniform(0, world.height_m);
      pose.yaw_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double x = pose.x_m, y = pose.y_m;
      if (!inside(world, x, y, rr + gen.wall_clearance_m)) continue;
      const bool clear = box_buckets.allClear(x, y, reach(rr + box_radius_m + c),
                                              [&](std::size_t b) {
                                                return distanceToBox(x, y, world.boxes[b]) > rr + c;
                                              }) &&
                         robot_buckets.allClear(x, y, reach(2 * rr + c), [&](std::size_t j) {
                           const Pose& o = robots[j].pose;
                           return std::hypot(o.x_m - x, o.y_m - y) > 2 * rr + c;
                         });
      if (!clear) continue;
      throwIfMemoryExhausted();
      RobotSpec spec = robot_template;  // (copied once placed: it holds JSON documents)
      spec.pose = pose;
      robots.push_back(std::move(spec));
      robot_buckets.add(x, y);
      break;
    }
    if (attempt == kAttempts) fail("robot", k);
  }
}

Scenario scenarioFromJson(const Json& document, const std::string& file,
                          std::optional<std::uint64_t> seed, std::optional<double> duration_s) {
  try {
    const JsonPointer root;
    requireObject(document, root, "a scenario object");
    rejectUnknownKeys(document, root,
                      {"$schema", "description", "arena", "ambient_irradiance", "dt_s",
                       "duration_s", "seed", "world_seed", "threads", "memory_budget_mb", "robot",
                       "vehicle", "boxes", "lights", "robots", "generate"},
                      "a scenario");
    Scenario s;
    s.file = file;
    WorldDef& w = s.world;
    if (!document.contains("arena")) {
      throw ConfigError("", "/arena", "the scenario's arena {\"width_m\", \"height_m\"}",
                        "no such key");
    }
    {
      const Json& a = document["arena"];
      const JsonPointer at("/arena");
      requireObject(a, at, "an arena object {width_m, height_m}");
      rejectUnknownKeys(a, at, {"width_m", "height_m", "wall_height_m", "doc"}, "an arena");
      w.width_m = detail::number(a, at, "width_m", 1.0, 1e-3, 1e6);
      w.height_m = detail::number(a, at, "height_m", 1.0, 1e-3, 1e6);
      w.wall_height_m = detail::number(a, at, "wall_height_m", 0.1, 0.0, kInf);
    }
    w.dt_s = detail::number(document, root, "dt_s", 0.032, 1e-6, 10.0);
    w.ambient_irradiance = detail::number(document, root, "ambient_irradiance", 0.0, 0.0, kInf);
    // The overrides take the ranges of the fields they replace, so that a world saved with them
    // loads back (and a NaN or a duration of 1e300 s never reaches the step count).
    if (duration_s && !(*duration_s >= 0.0 && *duration_s <= kMaxDuration_s)) {
      std::ostringstream text;  // (1e+09, 1e+300, nan: not std::to_string's 301 digits)
      text << "the duration override must be a number of seconds in [0, " << kMaxDuration_s
           << "], not " << *duration_s;
      throw std::invalid_argument(text.str());
    }
    if (seed && *seed > kMaxSeed) {
      throw std::invalid_argument(std::string("the seed override must be an integer in [0, ")
                                      .append(std::to_string(kMaxSeed))
                                      .append("], not ")
                                      .append(std::to_string(*seed)));
    }
    s.duration_s = duration_s
                       ? *duration_s
                       : detail::number(document, root, "duration_s", 60.0, 0.0, kMaxDuration_s);
    w.seed = seed ? *seed
                  : static_cast<std::uint64_t>(detail::integer(document, root, "seed", 0, 0,
                                                               static_cast<long long>(kMaxSeed)));
    s.world_seed = document.contains("world_seed")
                       ? static_cast<std::uint64_t>(detail::integer(
                             document, root, "world_seed", 0, 0, static_cast<long long>(kMaxSeed)))
                       : w.seed;
    w.threads = static_cast<int>(detail::integer(document, root, "threads", 1, 1, kMaxThreads));
    s.memory_budget_mb = static_cast<std::uint64_t>(detail::integer(
        document, root, "memory_budget_mb", kDefaultMemoryBudget_MB, 1, 1'000'000'000));
    RobotSpec base;
    if (document.contains("robot"))
      readModelRef(document["robot"], JsonPointer("/robot"), file, base);
    if (document.contains("vehicle")) {
      const Json& v = document["vehicle"];
      if (v.is_string()) {
        base.vehicle = resolve(file, v.get<std::string>());
        base.vehicle_at = "/vehicle";
      } else if (v.is_object()) {
        base.vehicle_json = v;
        base.vehicle_at = "/vehicle";
      } else {
        throw ConfigError("", "/vehicle", "a vehicle file name or an inline vehicle object",
                          describe(v));
      }
    }
    for (const char* key : {"boxes", "lights", "robots"}) {
      if (document.contains(key) && !document[key].is_array()) {
        throw ConfigError("", std::string("/") + key, "an array", describe(document[key]));
      }
    }
    if (document.contains("boxes")) {
      for (std::size_t i = 0; i < document["boxes"].size(); ++i) {
        w.boxes.push_back(readBox(document["boxes"][i], JsonPointer("/boxes") / i, Box{}, &w));
      }
    }
    if (document.contains("lights")) {
      for (std::size_t i = 0; i < document["lights"].size(); ++i) {
        w.lights.push_back(
            readLight(document["lights"][i], JsonPointer("/lights") / i, Light{}, true));
      }
    }
    if (document.contains("robots")) {
      for (std::size_t i = 0; i < document["robots"].size(); ++i) {
        const Json& r = document["robots"][i];
        const JsonPointer at = JsonPointer("/robots") / i;
        requireObject(r, at, "a robot object {x_m, y_m, yaw_rad}");
        rejectUnknownKeys(r, at, {"x_m", "y_m", "yaw_rad", "robot", "vehicle", "doc"}, "a robot");
        RobotSpec spec = base;
        spec.pose = {
            detail::requiredNumber(r, at, "x_m", -kInf, kInf),
            detail::requiredNumber(r, at, "y_m", -kInf, kInf),
            detail::number(r, at, "yaw_rad", 0.0, -4 * std::numbers::pi, 4 * std::numbers::pi)};
        if (r.contains("robot")) readModelRef(r["robot"], at / "robot", file, spec);
        if (r.contains("vehicle")) {
          if (r["vehicle"].is_object()) {
            spec.vehicle.clear();
            spec.vehicle_json = r["vehicle"];
            spec.vehicle_at = (at / "vehicle").to_string();
          } else {
            spec.vehicle =
                resolve(file, readString(r["vehicle"], at / "vehicle", "a vehicle file"));
            spec.vehicle_json = nullptr;
            spec.vehicle_at = (at / "vehicle").to_string();
          }
        }
        throwIfMemoryExhausted();
        s.robots.push_back(std::move(spec));
      }
    }
    if (document.contains("generate")) {
      const Json& g = document["generate"];
      const JsonPointer at("/generate");
      requireObject(g, at, "a generator object");
      rejectUnknownKeys(g, at,
                        {"robots", "boxes", "lights", "clearance_m", "wall_clearance_m", "box",
                         "random_box_yaw", "light", "robot_radius_m", "doc"},
                        "a generator");
      GeneratorDef gen;
      gen.robots = static_cast<int>(detail::integer(g, at, "robots", 0, 0, 1000000));
      gen.boxes = static_cast<int>(detail::integer(g, at, "boxes", 0, 0, 1000000));
      gen.lights = static_cast<int>(detail::integer(g, at, "lights", 0, 0, 100000));
      gen.clearance_m = detail::number(g, at, "clearance_m", 0.05, 0.0, kInf);
      gen.wall_clearance_m = detail::number(g, at, "wall_clearance_m", 0.05, 0.0, kInf);
      gen.random_box_yaw = detail::boolean(g, at, "random_box_yaw", true);
      if (g.contains("box")) gen.box = readBox(g["box"], at / "box", Box{}, nullptr);
      if (g.contains("light")) gen.light = readLight(g["light"], at / "light", Light{}, false);
      const double radius = detail::number(g, at, "robot_radius_m", 0.037, 1e-4, kInf);
      try {
        generate(gen, s.world_seed, w, s.robots, base, radius);
      } catch (const std::runtime_error& e) {
        throw ConfigError("", at.to_string(), "objects that fit in the arena", e.what());
      }
    }
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      if (s.robots[i].vehicle.empty() && s.robots[i].vehicle_json.is_null()) {
        throw ConfigError("", (JsonPointer("/robots") / i).to_string(),
                          "a vehicle for every robot (\"vehicle\" here or at the top)", "none");
      }
    }
    return s;
  } catch (const ConfigError& e) {
    throw e.file().empty() ? e.inFile(file) : e;
  }
}

Scenario loadScenario(const std::string& path, std::optional<std::uint64_t> seed,
                      std::optional<double> duration_s) {
  return scenarioFromJson(loadJsonFile(path), path, seed, duration_s);
}

namespace {

// Reads a file that a document names at `pointer`; when it cannot be read (missing, not a
// regular file, too large), the error is the naming document's, at that key. (Errors inside the
// file name the file itself.)
Json loadReferenced(const std::string& path, const std::string& referrer,
                    const std::string& pointer, const std::string& what) {
  try {
    return loadJsonFile(path);
  } catch (const ConfigError& e) {
    if (e.file() != path || !e.pointer().empty() || e.expected().rfind("a JSON file", 0) != 0) {
      throw;
    }
    throw ConfigError(referrer, pointer, what + " (" + path + ")", e.found());
  }
}

}  // namespace

MemoryEstimate estimateMemory(const World& world) {
  MemoryEstimate m;
  const std::size_t n = world.robotCount();
  const double area_m2 = world.def().width_m * world.def().height_m;
  // A robot's state: its record, controller and readings (measured: about 4 KB for the e-puck
  // with the mobbing controller; twice that, to be safe).
  m.robots_bytes = 8192.0 * static_cast<double>(n);
  // Messages in reach of a receiver: every other robot's for an infinite range, else those of
  // the robots in a disc of the range, at the world's mean density; each robot sending the most
  // its controller may send in a tick.
  double sent_in_reach = 0.0;
  std::size_t senders = 0;
  bool unlimited_range = false;
  for (std::size_t s = 0; s < n; ++s) {
    const RobotState& robot = world.robot(static_cast<int>(s));
    const RadioModel& r = robot.model->radio;
    const auto sends = static_cast<double>(robot.controller.messagesPerTick());
    if (!r.enabled || sends == 0) continue;
    senders += 1;
    unlimited_range = unlimited_range || r.range_m < 0;
    sent_in_reach +=
        sends * (r.range_m < 0 ? 1.0 : std::min(1.0, 3.14159 * r.range_m * r.range_m / area_m2));
  }
  bool unbuffered = false;
  for (std::size_t r = 0; r < n; ++r) {
    const RadioModel& radio = world.robot(static_cast<int>(r)).model->radio;
    if (!radio.enabled) continue;
    unbuffered = unbuffered || radio.buffer_size < 0;
    const double heard = std::max(0.0, sent_in_reach - 1.0);  // (about: never itself)
    m.deliveries_per_tick +=
        radio.buffer_size < 0 ? heard : std::min(heard, static_cast<double>(radio.buffer_size));
  }
  // Each delivery is an inbox message and a "received" event, with their payload strings.
  m.radio_bytes = m.deliveries_per_tick * static_cast<double>(sizeof(Message) + sizeof(Event) + 64);
  std::ostringstream cause;
  cause.precision(3);
  if (m.radio_bytes > m.robots_bytes) {
    cause << "the radio: up to " << m.deliveries_per_tick << " messages delivered a tick ("
          << senders << " of " << n << " robots may send, as many as their controllers can"
          << (unlimited_range ? ", some of infinite range" : "") << "); bound them with the robot "
          << "model's radio \"buffer_size\" (messages kept per receiver and tick"
          << (unbuffered ? "; now unlimited" : "") << ") or a finite \"range_m\"";
  } else {
    cause << n << " robots of about 8 KB each";
  }
  m.cause = cause.str();
  return m;
}

World buildWorld(const Scenario& scenario, const Registry& registry) {
  World world(scenario.world);
  std::map<std::string, std::shared_ptr<const RobotModel>> models;
  std::vector<std::pair<const Json*, std::shared_ptr<const RobotModel>>> inline_models;
  std::map<std::string, Json> vehicles;
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
    throwIfMemoryExhausted();  // (where unwinding is safe; see memory_reserve.h)
    const RobotSpec& spec = scenario.robots[i];
    const std::string where = (JsonPointer("/robots") / i).to_string();
    // The vehicle (a file or inline) may name its robot model; the scenario's takes precedence.
    // (read in place, not copied for every robot)
    const Json* vehicle = &spec.vehicle_json;
    std::string vehicle_file = spec.vehicle.empty() ? scenario.file : spec.vehicle;
    if (!spec.vehicle.empty()) {
      auto it = vehicles.find(spec.vehicle);
      if (it == vehicles.end())
        it = vehicles
                 .emplace(spec.vehicle, loadReferenced(spec.vehicle, scenario.file, spec.vehicle_at,
                                                       "a vehicle file"))
                 .first;
      vehicle = &it->second;
    }
    const Json& doc = *vehicle;
    std::shared_ptr<const RobotModel> model;
    if (!spec.model_json.is_null()) {
      // Inline models are parsed once per distinct content.
      for (const auto& [json, parsed] : inline_models) {
        if (*json == spec.model_json) model = parsed;
      }
      if (!model) {
        try {
          model = std::make_shared<const RobotModel>(robotModelFromJson(spec.model_json, ""));
        } catch (const ConfigError& e) {
          // Found in the scenario (top-level or per robot): point into it.
          throw ConfigError(scenario.file, spec.model_at + e.pointer(), e.expected(), e.found());
        }
        inline_models.emplace_back(&spec.model_json, model);
      }
    } else {
      std::string model_file = spec.model;
      std::string named_in = scenario.file, named_at = spec.model_at;
      if (model_file.empty() && doc.is_object() && doc.contains("robot") &&
          doc["robot"].is_string()) {
        model_file = resolve(vehicle_file, doc["robot"].get<std::string>());
        named_in = vehicle_file;
        named_at = (spec.vehicle.empty() ? spec.vehicle_at : std::string()) + "/robot";
      }
      if (model_file.empty()) {
        throw ConfigError(scenario.file, where,
                          "a robot model (\"robot\" in the scenario, the robot or its vehicle)",
                          "none");
      }
      auto m = models.find(model_file);
      if (m == models.end()) {
        m = models
                .emplace(model_file,
                         std::make_shared<const RobotModel>(robotModelFromJson(
                             loadReferenced(model_file, named_in, named_at, "a robot model file"),
                             model_file)))
                .first;
      }
      model = m->second;
    }
    Controller controller = [&] {
      if (!spec.vehicle.empty()) return controllerFromDocument(doc, registry, vehicle_file);
      try {
        return controllerFromDocument(doc, registry, scenario.file);
      } catch (const ConfigError& e) {
        // Found in the scenario (top-level or per robot): point into it, as for a model.
        throw ConfigError(scenario.file, spec.vehicle_at + e.pointer(), e.expected(), e.found());
      }
    }();
    try {
      world.addRobot(model, spec.pose, std::move(controller));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(scenario.file, where, "a robot that fits its world", e.what());
    }
  }
  // Refused before it runs, rather than failing with std::bad_alloc after minutes.
  const MemoryEstimate m = estimateMemory(world);
  const double budget = static_cast<double>(scenario.memory_budget_mb) * 1048576.0;
  if (m.total() > budget) {
    std::ostringstream found;
    found.precision(3);
    const double gib = m.total() / 1073741824.0;
    found << "a world estimated at " << (gib >= 1024 ? gib / 1024 : gib)
          << (gib >= 1024 ? " TiB" : " GiB") << " in a tick, mostly " << m.cause
          << "; or raise \"memory_budget_mb\"";
    throw ConfigError(scenario.file, "",
                      "a world within its memory budget of " +
                          std::to_string(scenario.memory_budget_mb) + " MB (\"memory_budget_mb\")",
                      found.str());
  }
  return world;
}

Json scenarioToJson(const Scenario& s, const std::string& relative_to) {
  auto path = [&](const std::string& p) {
    return relative_to.empty() ? p : fs::relative(p, relative_to).string();
  };
  const WorldDef& w = s.world;
  Json boxes = Json::array(), lights = Json::array(), robots = Json::array();
  for (const Box& b : w.boxes) {
    boxes.push_back({{"x_m", b.x_m},
                     {"y_m", b.y_m},
                     {"yaw_rad", b.yaw_rad},
                     {"size_x_m", b.size_x_m},
                     {"size_y_m", b.size_y_m},
                     {"height_m", b.height_m}});
  }
  for (const Light& l : w.lights) {
    lights.push_back({{"x_m", l.x_m},
                      {"y_m", l.y_m},
                      {"z_m", l.z_m},
                      {"intensity", l.intensity},
                      {"attenuation", l.attenuation},
                      {"ambient", l.ambient}});
  }
  for (const RobotSpec& r : s.robots) {
    Json j = {{"x_m", r.pose.x_m}, {"y_m", r.pose.y_m}, {"yaw_rad", r.pose.yaw_rad}};
    if (!r.model.empty()) j["robot"] = path(r.model);
    if (!r.model_json.is_null()) j["robot"] = r.model_json;
    if (!r.vehicle.empty()) {
      j["vehicle"] = path(r.vehicle);
    } else {
      j["vehicle"] = r.vehicle_json;
    }
    robots.push_back(j);
  }
  return {{"arena",
           {{"width_m", w.width_m}, {"height_m", w.height_m}, {"wall_height_m", w.wall_height_m}}},
          {"ambient_irradiance", w.ambient_irradiance},
          {"dt_s", w.dt_s},
          {"duration_s", s.duration_s},
          {"seed", w.seed},
          {"world_seed", s.world_seed},
          {"threads", w.threads},
          {"memory_budget_mb", s.memory_budget_mb},
          {"boxes", boxes},
          {"lights", lights},
          {"robots", robots}};
}

Json scenarioSchema() {
  const Json number = {{"type", "number"}};
  const Json nonneg = {{"type", "number"}, {"minimum", 0}};
  const Json positive = {{"type", "number"}, {"exclusiveMinimum", 0}};
  const Json doc = {{"type", "string"}};
  const Json box_props = {
      {"x_m", number},        {"y_m", number},      {"yaw_rad", number}, {"size_x_m", positive},
      {"size_y_m", positive}, {"height_m", nonneg}, {"doc", doc}};
  const Json light_props = {
      {"x_m", number},
      {"y_m", number},
      {"z_m", number},
      {"intensity", nonneg},
      {"attenuation", {{"type", "array"}, {"minItems", 3}, {"maxItems", 3}, {"items", nonneg}}},
      {"ambient", nonneg},
      {"doc", doc}};
  auto object = [](Json props, Json required) {
    return Json{{"type", "object"},
                {"additionalProperties", false},
                {"properties", std::move(props)},
                {"required", std::move(required)}};
  };
  const Json vehicle = {{"anyOf",
                         {{{"type", "string"}},
                          {{"$ref", "#/definitions/vehicle"}},
                          {{"$ref", "#/definitions/controller"}}}}};
  const Json count = {{"type", "integer"}, {"minimum", 0}};
  const Json model = {{"anyOf", {{{"type", "string"}}, {{"$ref", "#/definitions/robot_model"}}}}};
  return object(
      {{"$schema", doc},
       {"description", doc},
       {"arena", object({{"width_m", positive},
                         {"height_m", positive},
                         {"wall_height_m", nonneg},
                         {"doc", doc}},
                        Json::array())},
       {"ambient_irradiance", nonneg},
       {"dt_s", positive},
       {"duration_s", nonneg},
       {"seed", count},
       {"threads", {{"type", "integer"}, {"minimum", 1}}},
       {"memory_budget_mb", {{"type", "integer"}, {"minimum", 1}, {"maximum", 1'000'000'000}}},
       {"world_seed", count},
       {"robot", model},
       {"vehicle", vehicle},
       {"boxes", {{"type", "array"}, {"items", object(box_props, {"x_m", "y_m"})}}},
       {"lights", {{"type", "array"}, {"items", object(light_props, {"x_m", "y_m"})}}},
       {"robots",
        {{"type", "array"},
         {"items", object({{"x_m", number},
                           {"y_m", number},
                           {"yaw_rad", number},
                           {"world_seed", count},
                           {"robot", model},
                           {"vehicle", vehicle},
                           {"doc", doc}},
                          {"x_m", "y_m"})}}},
       {"generate", object({{"robots", count},
                            {"boxes", count},
                            {"lights", count},
                            {"clearance_m", nonneg},
                            {"wall_clearance_m", nonneg},
                            {"random_box_yaw", {{"type", "boolean"}}},
                            {"robot_radius_m", positive},
                            {"box", object(box_props, Json::array())},
                            {"light", object(light_props, Json::array())},
                            {"doc", doc}},
                           Json::array())}},
      Json::array({"arena"}));
}

}  // namespace vehicles::sim
