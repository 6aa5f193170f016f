// Scenario files: an arena, boxes, lights and robots (given, or placed by a seeded generator),
// with robot-model and vehicle references resolved relative to the scenario file.
//
//   {"arena": {"width_m": 1, "height_m": 1}, "dt_s": 0.032, "duration_s": 60, "seed": 7,
//    "robot": "../robots/epuck.json", "vehicle": "../vehicles/fear_2a.json",
//    (both "robot" and "vehicle" may also be given inline as objects)
//    "boxes": [{"x_m": 0.3, "y_m": 0.7, "yaw_rad": 0.4, "size_x_m": 0.1, "size_y_m": 0.1}],
//    "lights": [{"x_m": 0.5, "y_m": 0.5, "intensity": 2}],
//    "robots": [{"x_m": 0.2, "y_m": 0.2, "yaw_rad": 0}],
//    "generate": {"robots": 10, "boxes": 3, "lights": 1, "clearance_m": 0.05}}
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vehicles/core/params.h"
#include "vehicles/sim/world.h"

namespace vehicles::sim {

// The ranges of a scenario's seed (seeds stay exact as JSON numbers), duration and threads,
// which their overrides (scenarioFromJson's, the command line's) keep too, so that a world
// saved with them loads back.
inline constexpr std::uint64_t kMaxSeed = std::uint64_t{1} << 53;
inline constexpr double kMaxDuration_s = 1e9;
inline constexpr int kMaxThreads = 256;

struct RobotSpec {
  Pose pose;
  std::string model;       // robot model file (absolute or relative to the working directory)
  Json model_json;         // an inline robot model (null when from a file)
  std::string model_at;    // JSON pointer in the scenario file of the inline model, or of the key
                           // that names the model's file (for errors)
  std::string vehicle;     // vehicle or controller file; "" when vehicle_json is used
  Json vehicle_json;       // an inline vehicle/controller document (null when from a file)
  std::string vehicle_at;  // JSON pointer in the scenario file of the inline vehicle, or of the
                           // key naming the vehicle file (for errors)
  std::optional<LampModel> lamp;  // the robot's own lamp, instead of its model's
};

// What the generator places, after the scenario's explicit objects.
struct GeneratorDef {
  int robots = 0;
  int boxes = 0;
  int lights = 0;
  double clearance_m = 0.05;       // between any two placed objects
  double wall_clearance_m = 0.05;  // from the walls
  Box box;                         // size and height of generated boxes (position drawn)
  bool random_box_yaw = true;
  Light light;  // generated lights copy this (position drawn)
};

// The memory a world may take by default, MB ("memory_budget_mb" in a scenario; see
// estimateMemory).
inline constexpr std::uint64_t kDefaultMemoryBudget_MB = 4096;

struct Scenario {
  std::string file;  // where it was loaded from ("" inline)
  WorldDef world;
  std::uint64_t memory_budget_mb = kDefaultMemoryBudget_MB;  // buildWorld refuses more
  // Seeds the generator ("world_seed" in the file; the run's seed when absent), so that runs
  // with different noise seeds can share one world.
  std::uint64_t world_seed = 0;
  double duration_s = 60.0;
  std::vector<RobotSpec> robots;  // explicit and generated
  // Its own numbers outside their typical ranges (dt_s, ...), found as it was read; given with
  // the others by scenarioWarnings.
  std::vector<ConfigWarning> typical_warnings;
};

// Parses a scenario; seed and duration_s may be overridden. The generator uses "world_seed"
// when the file has one, else the (possibly overridden) seed.
// Throws ConfigError naming file and pointer, also for unplaceable generated objects, and
// std::invalid_argument for an override outside its field's range (seed in [0, 2^53],
// duration_s in [0, 1e9] s).
Scenario scenarioFromJson(const Json& document, const std::string& file,
                          std::optional<std::uint64_t> seed = {},
                          std::optional<double> duration_s = {});
Scenario loadScenario(const std::string& path, std::optional<std::uint64_t> seed = {},
                      std::optional<double> duration_s = {});

// Places objects with the generator; the same seed gives the same placements. Appends to
// world.boxes / world.lights / robots. Throws std::runtime_error when the arena is too crowded.
void generate(const GeneratorDef& gen, std::uint64_t seed, WorldDef& world,
              std::vector<RobotSpec>& robots, const RobotSpec& robot_template,
              double robot_radius_m);

// What a world will hold at most in one tick, estimated before it runs: its robots' state and
// the radio's deliveries (every robot sending the most messages its controller can send in a
// tick, each receiver hearing every sender in range, up to its receive buffer).
struct MemoryEstimate {
  double robots_bytes = 0.0;
  double deliveries_per_tick = 0.0;
  double radio_bytes = 0.0;  // a tick's inboxes and received-message events
  double total() const { return robots_bytes + radio_bytes; }
  std::string cause;  // what dominates, with the knobs that bound it
};
MemoryEstimate estimateMemory(const World& world);

// Builds the world: loads every robot model and vehicle once (cached by path). Throws
// ConfigError naming the scenario when the world's estimated memory exceeds its budget.
World buildWorld(const Scenario& scenario, const Registry& registry);

// The scenario with every object explicit (no generator), doubles written exactly; loading it
// back (from relative_to) gives the same world.
// Paths are written relative to directory relative_to ("" keeps them absolute).
Json scenarioToJson(const Scenario& scenario, const std::string& relative_to = "");

// JSON Schema (draft-07) of a scenario document.
Json scenarioSchema();

}  // namespace vehicles::sim
