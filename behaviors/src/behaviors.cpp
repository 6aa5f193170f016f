#include "vehicles/behaviors/behaviors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vehicles/core/errors.h"
#include "vehicles/core/random.h"

namespace vehicles::behaviors {

double applyTransfer(Transfer transfer, double s, double center, double slope, double width) {
  switch (transfer) {
    case Transfer::Linear:
      return s;
    case Transfer::Threshold:
      return s >= center ? 1.0 : 0.0;
    case Transfer::Sigmoid:
      return 1.0 / (1.0 + std::exp(-slope * (s - center)));
    case Transfer::Bell:
      return std::exp(-(s - center) * (s - center) / (2.0 * width * width));
  }
  return s;
}

std::vector<std::vector<double>> poseWeights(const SensorGroup& group, bool crossed,
                                             bool excitatory, const std::string& group_name) {
  const std::size_t n = group.size();
  if (group.y_m.size() != n) {
    throw PerceptError("sensor group \"" + group_name + "\" has no sensor poses (y_m) for its " +
                       std::to_string(n) +
                       " values; they are needed to tell left from right (or give \"weights\")");
  }
  // Side membership: 1 for the side the sensor is on, 0.5 to each for a centred sensor.
  std::vector<double> left(n), right(n);
  double n_left = 0, n_right = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double y = group.y_m[j];
    left[j] = y > 0 ? 1.0 : (y < 0 ? 0.0 : 0.5);
    right[j] = 1.0 - left[j];
    n_left += left[j];
    n_right += right[j];
  }
  const double sign = excitatory ? 1.0 : -1.0;
  std::vector<std::vector<double>> w(2, std::vector<double>(n, 0.0));
  for (std::size_t j = 0; j < n; ++j) {
    const double from_left = n_left > 0 ? sign * left[j] / n_left : 0.0;
    const double from_right = n_right > 0 ? sign * right[j] / n_right : 0.0;
    w[0][j] = crossed ? from_right : from_left;  // left motor
    w[1][j] = crossed ? from_left : from_right;  // right motor
  }
  return w;
}

Wiring::Wiring(WiringDef def) : def_(std::move(def)), group_(def_.sensor) {}

std::optional<Behavior::GroupMisfit> Wiring::misfit(const std::string& group,
                                                    std::size_t sensors) const {
  if (group != def_.sensor || !def_.weights) return std::nullopt;
  const auto& weights = *def_.weights;
  if (weights.size() == 2 && weights[0].size() == sensors && weights[1].size() == sensors) {
    return std::nullopt;
  }
  // "2 rows of 2", or "2 rows of 3, 2" when they differ
  std::string shape =
      std::to_string(weights.size()).append(weights.size() == 1 ? " row of " : " rows of ");
  const bool same = std::all_of(weights.begin(), weights.end(),
                                [&](const auto& row) { return row.size() == weights[0].size(); });
  for (std::size_t r = 0; r < (same ? std::min<std::size_t>(1, weights.size()) : weights.size());
       ++r) {
    shape.append(r ? ", " : "").append(std::to_string(weights[r].size()));
  }
  return GroupMisfit{"weights",
                     "2 rows of " + std::to_string(sensors) +
                         " weights (the size of sensor group \"" + def_.sensor + "\")",
                     shape};
}

Proposal Wiring::step(const Percept& percept) {
  const SensorGroup& g = percept.group(group_);
  const std::size_t n = g.size();
  const double* w0;  // the weights' rows: left motor, right motor
  const double* w1;
  if (def_.weights) {
    const auto& weights = *def_.weights;
    if (weights.size() != 2 || weights[0].size() != n || weights[1].size() != n) {
      // (said as validate says it, with no file: a host that did not check the model first)
      const auto m = misfit(def_.sensor, n);
      throw PerceptError(std::string("behaviour ")
                             .append(m->key)
                             .append(" must be ")
                             .append(m->expected)
                             .append(", not ")
                             .append(m->found));
    }
    w0 = weights[0].data();
    w1 = weights[1].data();
  } else {
    // Pose weights are recomputed only when the poses change (normally never after tick 0).
    const bool same_poses = pose_cache_.size() == 3 * n && g.y_m.size() == n &&
                            std::equal(g.y_m.begin(), g.y_m.end(), pose_cache_.begin());
    if (!same_poses) {
      const auto weights = poseWeights(g, def_.crossed, def_.excitatory, def_.sensor);
      pose_cache_.assign(g.y_m.begin(), g.y_m.end());
      pose_cache_.insert(pose_cache_.end(), weights[0].begin(), weights[0].end());
      pose_cache_.insert(pose_cache_.end(), weights[1].begin(), weights[1].end());
    }
    w0 = pose_cache_.data() + n;
    w1 = pose_cache_.data() + 2 * n;
  }
  double drive[2] = {0.0, 0.0};
  double stimulus = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double s = std::clamp(g.value[j], 0.0, 1.0);
    stimulus = std::max(stimulus, s);
    const double f = applyTransfer(def_.transfer, s, def_.center, def_.slope, def_.width);
    drive[0] += w0[j] * f;
    drive[1] += w1[j] * f;
  }
  Proposal p;
  p.command = clamped({def_.bias + def_.gain * drive[0], def_.bias + def_.gain * drive[1]});
  p.activation = stimulus > def_.activation_threshold ? stimulus : 0.0;
  return p;
}

Proposal AvoidObstacles::step(const Percept& percept) {
  const SensorGroup& g = percept.group(group_);
  double left = 0, right = 0, front = 0;
  for (std::size_t j = 0; j < g.size(); ++j) {
    const double yaw = j < g.yaw_rad.size() ? g.yaw_rad[j] : 0.0;
    if (std::abs(yaw) > def_.field_of_view_rad / 2 + 1e-9) continue;
    const double s = std::clamp(g.value[j], 0.0, 1.0);
    const double y = j < g.y_m.size() ? g.y_m[j] : 0.0;
    if (y > 0) left = std::max(left, s);
    if (y < 0) right = std::max(right, s);
    front = std::max(front, s);
  }
  if (front <= def_.activation_threshold) {
    turn_sign_ = 0;
    return {};
  }
  // Turn away from the nearer side, harder the nearer the obstacle (a tie turns right), and
  // keep that direction until the way is clear, so that corners do not make it dither.
  if (turn_sign_ == 0) turn_sign_ = right > left ? -1 : 1;
  const double turn = def_.gain * front * turn_sign_;
  const double forward = def_.speed * std::max(0.0, 1.0 - def_.slowdown * front);
  // turn > 0 turns right (away from an obstacle on the left): left wheel faster.
  return {clamped({forward + turn, forward - turn}), front};
}

double Wander::target(const Percept& percept, std::uint64_t period) const {
  RandomStream stream(percept.seed, static_cast<std::uint64_t>(percept.robot_id), period,
                      purposeKey("wander") + static_cast<std::uint64_t>(def_.seed));
  return stream.uniform(-def_.max_turn, def_.max_turn);
}

Proposal Wander::step(const Percept& percept) {
  const double phase = std::max(0.0, percept.time_s) / def_.period_s;
  const auto k = static_cast<std::uint64_t>(std::floor(phase));
  const double frac = phase - std::floor(phase);
  const double turn = (1.0 - frac) * target(percept, k) + frac * target(percept, k + 1);
  return {clamped({def_.speed - turn, def_.speed + turn}), def_.activation};
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Transfer transferFromName(const std::string& name) {
  if (name == "threshold") return Transfer::Threshold;
  if (name == "sigmoid") return Transfer::Sigmoid;
  if (name == "bell") return Transfer::Bell;
  return Transfer::Linear;
}

std::vector<ParamSpec> wiringParams(bool general, double bias) {
  std::vector<ParamSpec> p = {
      param::string("sensor", "light", "sensor group read"),
      param::number("gain", 1.0, -10.0, 10.0, "scales the weighted sensor drive"),
      param::number("bias", bias, -1.0, 1.0, "drive with no stimulus, fraction of max wheel speed"),
      param::choice("transfer", "linear", {"linear", "threshold", "sigmoid", "bell"},
                    "sensor transfer: linear, threshold, sigmoid, or bell (vehicle 4)"),
      param::number("center", 0.5, 0.0, 1.0,
                    "threshold level, sigmoid midpoint or bell peak, normalised stimulus"),
      param::number("slope", 10.0, 0.0, 1000.0, "sigmoid steepness, per normalised stimulus"),
      param::number("width", 0.2, 1e-3, 10.0, "bell standard deviation, normalised stimulus"),
      param::number("activation_threshold", 0.0, 0.0, 1.0,
                    "active only when the strongest stimulus exceeds this"),
      param::matrix("weights", 2, -100.0, 100.0,
                    "explicit 2 x n weights, row 0 left motor, row 1 right motor (default: from "
                    "the sensor poses)"),
  };
  if (general) {
    p.insert(p.begin() + 1,
             {param::boolean("crossed", false, "left sensors drive the right motor"),
              param::boolean("excitatory", true, "more stimulus means faster (false: slower)")});
  }
  return p;
}

void addWiring(Registry& registry, const std::string& name, const std::string& doc,
               std::optional<std::pair<bool, bool>> preset, double bias) {
  registry.add({.name = name,
                .kind = NodeKind::Behavior,
                .doc = doc,
                .params = wiringParams(!preset, bias),
                .make_behavior = [preset](const Params& p) -> std::unique_ptr<Behavior> {
                  WiringDef d;
                  d.sensor = p.string("sensor");
                  d.crossed = preset ? preset->first : p.boolean("crossed");
                  d.excitatory = preset ? preset->second : p.boolean("excitatory");
                  d.gain = p.number("gain");
                  d.bias = p.number("bias");
                  d.transfer = transferFromName(p.string("transfer"));
                  d.center = p.number("center");
                  d.slope = p.number("slope");
                  d.width = p.number("width");
                  d.activation_threshold = p.number("activation_threshold");
                  if (p.has("weights")) d.weights = p.matrix("weights");
                  return std::make_unique<Wiring>(std::move(d));
                }});
}

}  // namespace

void registerBehaviors(Registry& registry) {
  addWiring(registry, "wiring",
            "general Braitenberg vehicle: 2 x n sensor->motor weights, bias and transfer", {}, 0.0);
  addWiring(registry, "fear", "vehicle 2a: uncrossed excitatory, turns away from the stimulus",
            std::pair{false, true}, 0.0);
  addWiring(registry, "aggression",
            "vehicle 2b: crossed excitatory, turns toward the stimulus and speeds up",
            std::pair{true, true}, 0.0);
  addWiring(registry, "love",
            "vehicle 3a: uncrossed inhibitory, approaches and slows to face the stimulus",
            std::pair{false, false}, 1.0);
  addWiring(registry, "explorer",
            "vehicle 3b: crossed inhibitory, slows near the stimulus and turns away to explore",
            std::pair{true, false}, 1.0);

  registry.add(
      {.name = "avoid_obstacles",
       .kind = NodeKind::Behavior,
       .doc = "gentle proximity-driven avoidance: turns from the nearer side, slows ahead",
       .params = {param::string("sensor", "proximity", "sensor group read"),
                  param::number("gain", 0.6, 0.0, 10.0,
                                "turn per unit of left-right proximity difference"),
                  param::number("speed", 0.3, -1.0, 1.0,
                                "forward speed with nothing ahead, fraction of max"),
                  param::number("activation_threshold", 0.05, 0.0, 1.0,
                                "proximity at or below this is ignored"),
                  param::number("slowdown", 1.0, 0.0, 1000.0,
                                "forward = speed * max(0, 1 - slowdown * nearest proximity)"),
                  param::number("field_of_view_rad", kDefaultFieldOfViewRad, 0.0,
                                2 * std::numbers::pi,
                                "sensors with |yaw| <= fov / 2 count, rad (default: the front "
                                "half and the side sensors at +-90 deg)")},
       .make_behavior = [](const Params& p) -> std::unique_ptr<Behavior> {
         return std::make_unique<AvoidObstacles>(
             AvoidObstaclesDef{p.string("sensor"), p.number("gain"), p.number("speed"),
                               p.number("activation_threshold"), p.number("field_of_view_rad"),
                               p.number("slowdown")});
       }});

  registry.add({.name = "cruise",
                .kind = NodeKind::Behavior,
                .doc = "constant forward speed",
                .params = {param::number("speed", 0.5, -1.0, 1.0, "fraction of max wheel speed"),
                           param::number("activation", 1.0, 0.0, 1.0, "constant activation")},
                .make_behavior = [](const Params& p) -> std::unique_ptr<Behavior> {
                  return std::make_unique<Cruise>(p.number("speed"), p.number("activation"));
                }});

  registry.add(
      {.name = "wander",
       .kind = NodeKind::Behavior,
       .doc = "forward with a seeded random turn rate, smooth between periods",
       .params = {param::number("speed", 0.4, -1.0, 1.0, "forward speed, fraction of max"),
                  param::number("max_turn", 0.3, 0.0, 1.0,
                                "turn amplitude, fraction of max wheel speed"),
                  param::number("period_s", 1.0, 1e-3, kInf, "time between turn targets, s")
                      .typically(0.5, 60.0, "is it in milliseconds?"),
                  param::integer("seed", 0, 0, 9.0e15, "mixed with the run seed and robot id"),
                  param::number("activation", 1.0, 0.0, 1.0, "constant activation")},
       .make_behavior = [](const Params& p) -> std::unique_ptr<Behavior> {
         return std::make_unique<Wander>(WanderDef{p.number("speed"), p.number("max_turn"),
                                                   p.number("period_s"), p.integer("seed"),
                                                   p.number("activation")});
       }});
}

}  // namespace vehicles::behaviors
