// Braitenberg behaviours. The general one is a sensor->motor wiring; fear (2a), aggression (2b),
// love (3a) and explorer (3b) are presets of it. Also obstacle avoidance, cruise and wander.
// Each is a pure function of (percept, own state) -> proposal.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vehicles/core/behavior.h"
#include "vehicles/core/registry.h"

namespace vehicles::behaviors {

// Transfer from a normalised sensor value s in [0, 1] to a motor drive.
enum class Transfer {
  Linear,     // f(s) = s
  Threshold,  // f(s) = 1 if s >= center else 0
  Sigmoid,    // f(s) = 1 / (1 + exp(-slope (s - center)))
  Bell,       // f(s) = exp(-(s - center)^2 / (2 width^2)): Braitenberg's vehicle 4
};

double applyTransfer(Transfer transfer, double s, double center, double slope, double width);

struct WiringDef {
  std::string sensor = "light";  // sensor group read
  bool crossed = false;          // left sensors drive the right motor (and vice versa)
  bool excitatory = true;        // more stimulus -> faster (false: slower)
  double gain = 1.0;             // scales the weighted drive
  double bias = 0.0;             // drive with no stimulus, fraction of max wheel speed
  Transfer transfer = Transfer::Linear;
  double center = 0.5;  // threshold / sigmoid midpoint / bell peak, normalised stimulus
  double slope = 10.0;  // sigmoid steepness, 1 / normalised stimulus
  double width = 0.2;   // bell standard deviation, normalised stimulus
  double activation_threshold = 0.0;  // active only when the strongest stimulus exceeds it
  // Explicit 2 x n weights (row 0 left motor, row 1 right motor); when absent they come from
  // the sensor poses: each side's sensors (y > 0 left, y < 0 right, y = 0 half to each) are
  // averaged, signed by `excitatory` and routed by `crossed`.
  std::optional<std::vector<std::vector<double>>> weights;
};

// The general Braitenberg vehicle: motor_m = bias + gain * sum_j W[m][j] f(s_j), clamped to
// [-1, 1]; activation = the strongest normalised stimulus (0 at or below activation_threshold).
class Wiring : public Behavior {
 public:
  explicit Wiring(WiringDef def);
  Proposal step(const Percept& percept) override;
  std::vector<std::string> sensorGroups() const override { return {def_.sensor}; }
  std::optional<GroupMisfit> misfit(const std::string& group, std::size_t sensors) const override;
  const WiringDef& def() const { return def_; }

 private:
  WiringDef def_;
  Symbol group_;  // def_.sensor, bound when built
  // Cache of poseWeights() for the poses last seen (a pure function of them), in one array that
  // a tick reads in a row: the n sensors' y_m, then row 0 and row 1 of the weights; empty
  // before the first tick.
  std::vector<double> pose_cache_;
};

// The default weights for a group's sensor poses (see WiringDef::weights).
std::vector<std::vector<double>> poseWeights(const SensorGroup& group, bool crossed,
                                             bool excitatory, const std::string& group_name);

// Slightly over pi, so that side sensors whose yaw is given as +-1.5708 rad (just over pi / 2,
// as in the e-puck model) count as well as the whole front half.
inline constexpr double kDefaultFieldOfViewRad = 3.2;

struct AvoidObstaclesDef {
  std::string sensor = "proximity";
  double gain = 0.6;                   // turn per unit of left-right proximity difference
  double speed = 0.3;                  // forward speed with nothing ahead, fraction of max
  double activation_threshold = 0.05;  // ignore proximity at or below this
  double field_of_view_rad = kDefaultFieldOfViewRad;  // sensors with |yaw| <= fov / 2 count
  double slowdown = 1.0;                              // forward = speed * max(0, 1 - slowdown * F)
};

// Gentle obstacle avoidance: turns away from the nearer side and slows with the nearest
// obstacle ahead. L, R = strongest left / right proximity in view, F = strongest overall:
// turn = gain F away from the larger of L and R (to the right on a tie; the direction is kept
// until nothing is in view, so corners cannot make it dither), forward =
// speed max(0, 1 - slowdown F); activation = F (0 when F <= threshold).
class AvoidObstacles : public Behavior {
 public:
  explicit AvoidObstacles(AvoidObstaclesDef def) : def_(std::move(def)), group_(def_.sensor) {}
  Proposal step(const Percept& percept) override;
  void reset() override { turn_sign_ = 0; }
  std::vector<std::string> sensorGroups() const override { return {def_.sensor}; }

 private:
  AvoidObstaclesDef def_;
  Symbol group_;       // def_.sensor, bound when built
  int turn_sign_ = 0;  // +1 right, -1 left while an obstacle is in view; 0 when clear
};

// Constant forward speed with a constant activation.
class Cruise : public Behavior {
 public:
  Cruise(double speed, double activation) : speed_(speed), activation_(activation) {}
  Proposal step(const Percept&) override { return {{speed_, speed_}, activation_}; }

 private:
  double speed_, activation_;
};

struct WanderDef {
  double speed = 0.4;     // forward speed, fraction of max
  double max_turn = 0.3;  // turn amplitude, fraction of max wheel speed
  double period_s = 1.0;  // a new random turn target every period
  long long seed = 0;     // mixed with the run seed and the robot id
  double activation = 1.0;
};

// A random turn rate, reproducible for a seed: targets drawn per period from the stream
// (run seed, robot id, period index, "wander" + seed), linearly interpolated in between, so the
// proposal is a pure function of (seed, robot, time).
class Wander : public Behavior {
 public:
  explicit Wander(WanderDef def) : def_(def) {}
  Proposal step(const Percept& percept) override;

 private:
  double target(const Percept& percept, std::uint64_t period) const;
  WanderDef def_;
};

// Registers wiring, fear, aggression, love, explorer, avoid_obstacles, cruise and wander.
void registerBehaviors(Registry& registry);

}  // namespace vehicles::behaviors
