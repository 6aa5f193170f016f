#include "vehicles/experiment/metric.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vehicles/core/document_plugins.h"
#include "vehicles/core/errors.h"

namespace vehicles::experiment {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number, or null when undefined.
Json orNull(double value) { return std::isnan(value) ? Json(nullptr) : Json(value); }

Json orNull(const std::vector<double>& values) {
  Json a = Json::array();
  for (double v : values) a.push_back(orNull(v));
  return a;
}

// The mean of the defined values (NaN when none).
double meanDefined(const std::vector<double>& values) {
  double sum = 0.0;
  int n = 0;
  for (double v : values) {
    if (!std::isnan(v)) {
      sum += v;
      ++n;
    }
  }
  return n ? sum / n : kNaN;
}

// --- mobbing -------------------------------------------------------------------------------

// Who switched to the mobbing state and when, who called first, and the radio traffic.
class MobbingMetric : public Metric {
 public:
  explicit MobbingMetric(const Params& p)
      : machine_(p.string("machine")), state_(p.string("state")), call_(p.string("call")) {}

  void begin(const sim::World& world) override {
    const std::size_t n = world.robotCount();
    // The names bound once: per robot, the (machine, state) pairs that mean "mobbing".
    targets_.assign(n, {});
    for (std::size_t i = 0; i < n; ++i) {
      const Controller& c = world.robot(static_cast<int>(i)).controller;
      for (NodeId m = 0; m < c.nodeNames().size(); ++m) {
        if (!machine_.empty() && c.nodeName(m) != machine_) continue;
        const auto& states = c.stateNames(m);
        for (std::size_t s = 0; s < states.size(); ++s) {
          if (states[s] == state_) targets_[i].push_back({m, s});
        }
      }
    }
    decided_s_.assign(n, kNaN);
    first_call_s_.assign(n, kNaN);
    sent_.assign(n, 0);
    received_.assign(n, 0);
    // A robot that starts in the mobbing state decided at time 0.
    for (std::size_t i = 0; i < n; ++i) {
      if (world.robot(static_cast<int>(i)).controller.state() == state_) decided_s_[i] = 0.0;
    }
  }

  void onStep(const sim::World& world) override {
    for (const sim::Event& e : world.events()) {
      const auto r = static_cast<std::size_t>(e.robot);
      switch (e.kind) {
        case sim::Event::Kind::StateChange:
          if (std::isnan(decided_s_[r]) &&
              std::find(targets_[r].begin(), targets_[r].end(), std::pair{e.machine, e.to}) !=
                  targets_[r].end()) {
            decided_s_[r] = e.time_s;
          }
          break;
        case sim::Event::Kind::Sent:
          ++sent_[r];
          if (e.payload == call_ && std::isnan(first_call_s_[r])) first_call_s_[r] = e.time_s;
          break;
        case sim::Event::Kind::Received:
          ++received_[r];
          break;
        case sim::Event::Kind::Collision:
          break;
      }
    }
  }

  MeasureValues finish(const sim::World&) const override {
    const std::size_t n = decided_s_.size();
    int switched = 0;
    double last_s = kNaN;
    for (double t : decided_s_) {
      if (!std::isnan(t)) {
        ++switched;
        last_s = std::isnan(last_s) ? t : std::max(last_s, t);
      }
    }
    double first_call = kNaN;
    for (double t : first_call_s_) {
      if (!std::isnan(t)) first_call = std::isnan(first_call) ? t : std::min(first_call, t);
    }
    long long sent = 0, received = 0;
    for (std::size_t i = 0; i < n; ++i) {
      sent += sent_[i];
      received += received_[i];
    }
    const char* outcome = switched == 0                     ? "failed"
                          : switched == static_cast<int>(n) ? "unanimous"
                                                            : "partial";
    MeasureValues v;
    v.scalars = {outcome,
                 switched == static_cast<int>(n) && n > 0 ? 1 : 0,
                 n ? Json(100.0 * switched / static_cast<double>(n)) : Json(),  // (none: blank)
                 switched,
                 static_cast<long long>(n),
                 orNull(first_call),
                 orNull(meanDefined(decided_s_)),
                 orNull(last_s),
                 sent,
                 received};
    v.details = {{"decision_time_s", orNull(decided_s_)},
                 {"first_call_s", orNull(first_call_s_)},
                 {"messages_sent", sent_},
                 {"messages_received", received_}};
    return v;
  }

 private:
  std::string machine_, state_;
  Symbol call_;
  std::vector<std::vector<std::pair<NodeId, std::size_t>>> targets_;
  std::vector<double> decided_s_, first_call_s_;
  std::vector<long long> sent_, received_;
};

// --- motion --------------------------------------------------------------------------------

// Generic measures every scenario gets: how far and fast robots moved, how long they spent
// near walls and boxes, how many collisions began, how close they came to the lights.
class MotionMetric : public Metric {
 public:
  explicit MotionMetric(const Params& p)
      : near_m_(p.number("near_m")), reach_m_(p.number("reach_m")) {}

  void begin(const sim::World& world) override {
    const std::size_t n = world.robotCount();
    distance_m_.assign(n, 0.0);
    near_s_.assign(n, 0.0);
    min_light_m_.assign(n, kNaN);
    reached_s_.assign(n, kNaN);
    collisions_ = 0;
    last_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      last_[i] = world.robot(static_cast<int>(i)).pose;
      observe(world, i, 0.0);
    }
  }

  void onStep(const sim::World& world) override {
    for (const sim::Event& e : world.events()) {
      if (e.kind == sim::Event::Kind::Collision) ++collisions_;
    }
    const double dt = world.def().dt_s;
    for (std::size_t i = 0; i < last_.size(); ++i) {
      const sim::Pose& p = world.robot(static_cast<int>(i)).pose;
      distance_m_[i] += std::hypot(p.x_m - last_[i].x_m, p.y_m - last_[i].y_m);
      last_[i] = p;
      if (observe(world, i, world.time_s())) near_s_[i] += dt;
    }
  }

  MeasureValues finish(const sim::World& world) const override {
    const double duration_s = world.time_s();
    double min_light = kNaN;
    int reached = 0;
    for (std::size_t i = 0; i < last_.size(); ++i) {
      if (!std::isnan(min_light_m_[i])) {
        min_light = std::isnan(min_light) ? min_light_m_[i] : std::min(min_light, min_light_m_[i]);
      }
      if (!std::isnan(reached_s_[i])) ++reached;
    }
    const double distance = meanOf(distance_m_);
    MeasureValues v;
    v.scalars = {orNull(distance),
                 orNull(duration_s > 0 ? distance / duration_s : kNaN),
                 orNull(meanOf(near_s_)),
                 collisions_,
                 orNull(min_light),
                 reached,
                 orNull(meanDefined(reached_s_))};
    v.details = {{"distance_m", distance_m_},
                 {"near_obstacle_s", near_s_},
                 {"min_light_distance_m", orNull(min_light_m_)},
                 {"time_to_light_s", orNull(reached_s_)}};
    return v;
  }

 private:
  static double meanOf(const std::vector<double>& v) {
    if (v.empty()) return kNaN;
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  }

  // Updates the light distances of robot i at time t; returns whether it is near an obstacle.
  bool observe(const sim::World& world, std::size_t i, double t) {
    const sim::RobotState& r = world.robot(static_cast<int>(i));
    const sim::WorldDef& def = world.def();
    const double x = r.pose.x_m, y = r.pose.y_m;
    for (const sim::Light& l : def.lights) {
      const double d = std::hypot(l.x_m - x, l.y_m - y);
      if (std::isnan(min_light_m_[i]) || d < min_light_m_[i]) min_light_m_[i] = d;
      if (d <= reach_m_ && std::isnan(reached_s_[i])) reached_s_[i] = t;
    }
    double gap = std::min({x, y, def.width_m - x, def.height_m - y});
    for (const sim::Box& b : def.boxes) gap = std::min(gap, sim::distanceToBox(x, y, b));
    return gap - r.model->body_radius_m <= near_m_;
  }

  double near_m_, reach_m_;
  std::vector<double> distance_m_, near_s_, min_light_m_, reached_s_;
  std::vector<sim::Pose> last_;
  long long collisions_ = 0;
};

// --- arbitration -----------------------------------------------------------------------------

// How the arbiters decided: per behaviour the share of robot-ticks it won (the largest share of
// the command) and the share it contributed to (share > 0); winner switches per minute
// (dithering, changes to and from "nothing active" included); the share of idle robot-ticks.
class ArbitrationMetric : public Metric {
 public:
  explicit ArbitrationMetric(const Params& p)
      : names_(p.json("behaviors").get<std::vector<std::string>>()) {}

  void begin(const sim::World& world) override {
    const std::size_t n = world.robotCount();
    // The names bound once: each listed behaviour's node in each robot's controller.
    nodes_.assign(n, {});
    for (std::size_t i = 0; i < n; ++i) {
      for (const auto& name : names_) {
        nodes_[i].push_back(world.robot(static_cast<int>(i)).controller.node(name));
      }
    }
    won_.assign(n, std::vector<long long>(names_.size(), 0));
    active_.assign(n, std::vector<long long>(names_.size(), 0));
    idle_.assign(n, 0);
    switches_.assign(n, 0);
    last_.assign(n, kNoNode);
    ticks_ = 0;
  }

  void onStep(const sim::World& world) override {
    for (std::size_t i = 0; i < won_.size(); ++i) {
      const Decision& d = world.robot(static_cast<int>(i)).decision;
      if (d.winner == kNoNode) ++idle_[i];
      for (std::size_t b = 0; b < names_.size(); ++b) {
        if (d.winner != kNoNode && d.winner == nodes_[i][b]) ++won_[i][b];
      }
      for (const Contribution& c : d.contributions) {
        if (c.weight <= 0) continue;
        for (std::size_t b = 0; b < names_.size(); ++b) {
          if (c.behavior == nodes_[i][b]) ++active_[i][b];
        }
      }
      if (ticks_ > 0 && d.winner != last_[i]) ++switches_[i];
      last_[i] = d.winner;
    }
    ++ticks_;
  }

  MeasureValues finish(const sim::World& world) const override {
    const std::size_t n = won_.size();
    const double robot_ticks = static_cast<double>(n) * static_cast<double>(ticks_);
    const double minutes = static_cast<double>(ticks_) * world.def().dt_s / 60.0;
    MeasureValues v;
    Json won = Json::object(), active = Json::object();
    for (std::size_t b = 0; b < names_.size(); ++b) {
      long long w = 0, a = 0;
      std::vector<long long> per_won, per_active;
      for (std::size_t i = 0; i < n; ++i) {
        w += won_[i][b];
        a += active_[i][b];
        per_won.push_back(won_[i][b]);
        per_active.push_back(active_[i][b]);
      }
      v.scalars.push_back(orNull(robot_ticks > 0 ? static_cast<double>(w) / robot_ticks : kNaN));
      v.scalars.push_back(orNull(robot_ticks > 0 ? static_cast<double>(a) / robot_ticks : kNaN));
      won[names_[b]] = per_won;
      active[names_[b]] = per_active;
    }
    long long switches = 0, idle = 0;
    for (std::size_t i = 0; i < n; ++i) {
      switches += switches_[i];
      idle += idle_[i];
    }
    v.scalars.push_back(
        orNull(n && minutes > 0 ? static_cast<double>(switches) / static_cast<double>(n) / minutes
                                : kNaN));
    v.scalars.push_back(orNull(robot_ticks > 0 ? static_cast<double>(idle) / robot_ticks : kNaN));
    v.details = {{"ticks_won", won},
                 {"ticks_contributed", active},
                 {"switches", switches_},
                 {"idle_ticks", idle_}};
    return v;
  }

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<long long>> won_, active_;
  std::vector<long long> idle_, switches_;
  std::vector<NodeId> last_;                // the winner of the previous tick
  std::vector<std::vector<NodeId>> nodes_;  // per robot, per listed behaviour
  std::uint64_t ticks_ = 0;
};

std::vector<MeasureSpec> arbitrationMeasures(const Params& p) {
  std::vector<MeasureSpec> out;
  for (const std::string& b : p.json("behaviors").get<std::vector<std::string>>()) {
    out.push_back(
        {"won_" + b, "share of robot-ticks " + b + " won (largest share of the command)"});
    out.push_back({"active_" + b, "share of robot-ticks " + b + " contributed to the command"});
  }
  out.push_back({"switches_per_min", "changes of winner per robot and minute (dithering)"});
  out.push_back({"idle_share", "share of robot-ticks with no active behaviour"});
  return out;
}

// The named behaviours of the scenario's vehicle, when the node lists none.
void arbitrationPrepare(Json& node, const Json& scenario, const Registry& registry) {
  if (node.contains("behaviors")) return;
  Json names = Json::array();
  if (scenario.is_object() && scenario.contains("vehicle") && scenario["vehicle"].is_object()) {
    const Json& v = scenario["vehicle"];
    const Json& c = v.contains("controller") ? v["controller"] : v;
    if (c.is_object() && c.contains("behaviors") && c["behaviors"].is_object()) {
      for (const auto& [name, behaviour] : c["behaviors"].items()) {
        if (!behaviour.is_object() || !behaviour.contains("type") || !behaviour["type"].is_string())
          continue;
        const TypeInfo* type = registry.find(behaviour["type"].get<std::string>());
        if (type && type->kind == NodeKind::Behavior) names.push_back(name);
      }
    }
  }
  node["behaviors"] = names;
}

}  // namespace

void MetricRegistry::add(MetricType type) {
  if (!type.make) throw std::logic_error("metric \"" + type.info.name + "\" has no factory");
  for (const ParamSpec& p : type.info.params) {
    if (p.name == kTypeKey || p.name == kDocKey || p.name == kPluginsKey) {
      throw std::logic_error("metric \"" + type.info.name + "\" declares the reserved key \"" +
                             p.name + "\"");
    }
  }
  const std::string name = type.info.name;
  if (!types_.emplace(name, std::move(type)).second) {
    throw std::logic_error("metric \"" + name + "\" registered twice");
  }
}

const MetricType* MetricRegistry::find(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

Params MetricRegistry::validate(const Json& node, const JsonPointer& where) const {
  std::vector<std::string> known;
  for (const auto& [name, unused] : types_) known.push_back(name);
  requireObject(node, where, "a metric object with a \"type\"");
  auto type_it = node.find("type");
  if (type_it == node.end() || !type_it->is_string()) {
    throw ConfigError("", (where / "type").to_string(),
                      "a metric type, one of: " + joinNames(known),
                      type_it == node.end() ? "no \"type\" key" : vehicles::describe(*type_it));
  }
  const std::string name = type_it->get<std::string>();
  const MetricType* type = find(name);
  if (!type) {
    const std::string found =
        "the unknown metric \"" + name + "\"" + didYouMeanOrPlugin(name, known);
    throw ConfigError("", (where / "type").to_string(),
                      "one of the known metrics: " + joinNames(known), found);
  }
  return validateParams(type->info, node, where, name);
}

Json MetricRegistry::schema() const {
  Json variants = Json::array();
  for (const auto& [name, type] : types_) {
    Json properties = {{"type", {{"const", name}}}, {"doc", {{"type", "string"}}}};
    for (const auto& p : type.info.params) properties[p.name] = paramSchema(p);
    variants.push_back({{"type", "object"},
                        {"description", type.info.doc},
                        {"required", {"type"}},
                        {"additionalProperties", false},
                        {"properties", properties}});
  }
  return {{"anyOf", variants}};
}

void registerArbitrationMetric(MetricRegistry& registry);

void registerMetrics(MetricRegistry& registry) {
  {
    MetricType t;
    t.info.name = "mobbing";
    t.info.doc =
        "who switched to the mobbing state and when, the first call, and the radio traffic; "
        "outcome unanimous (all switched), partial (some) or failed (none)";
    t.info.params = {
        param::string("state", "mob", "the state whose entry counts as the decision to mob"),
        param::string("call", "must mob", "the payload of the mobbing call"),
        param::string("machine", "", "the state machine's node name (\"\": any)")};
    t.measures = {{"outcome",
                   "unanimous: every robot switched; partial: some; failed: none",
                   {"unanimous", "partial", "failed"}},
                  {"unanimous", "1 when the outcome is unanimous, else 0 (for an ANOVA of it)"},
                  {"participation", "percent of the group that switched (0..100)"},
                  {"switched", "robots that switched"},
                  {"robots", "robots in the group"},
                  {"first_call_s", "time of the first call (s; blank when nobody called)"},
                  {"decision_time_mean_s", "mean switching time of the robots that switched (s)"},
                  {"decision_time_last_s", "switching time of the last robot that switched (s)"},
                  {"messages_sent", "messages sent by the group"},
                  {"messages_received", "messages received by the group"}};
    t.make = [](const Params& p) { return std::make_unique<MobbingMetric>(p); };
    registry.add(std::move(t));
  }
  {
    MetricType t;
    t.info.name = "motion";
    t.info.doc =
        "distance travelled, mean speed, time near walls and boxes, collisions, closest "
        "approach to a light and time to reach one (means over the robots)";
    t.info.params = {param::number("near_m", 0.01, 0.0, 1e3,
                                   "gap between body and a wall or box counted as near (m)"),
                     param::number("reach_m", 0.05, 0.0, 1e3,
                                   "horizontal distance to a light counted as reaching it (m)")};
    t.measures = {{"distance_m", "path length per robot, mean over robots (m)"},
                  {"mean_speed_m_s", "distance_m over the run's duration (m/s)"},
                  {"near_obstacle_s", "time within near_m of a wall or box per robot, mean (s)"},
                  {"collisions", "contacts that began (with walls, boxes or robots)"},
                  {"min_light_distance_m", "closest approach of any robot to a light (m)"},
                  {"light_reached", "robots that came within reach_m of a light"},
                  {"time_to_light_s", "first time within reach_m, mean over robots that did (s)"}};
    t.make = [](const Params& p) { return std::make_unique<MotionMetric>(p); };
    registry.add(std::move(t));
  }
  registerArbitrationMetric(registry);
}

void registerArbitrationMetric(MetricRegistry& registry) {
  MetricType t;
  t.info.name = "arbitration";
  t.info.doc =
      "per behaviour the share of robot-ticks it won and contributed to; winner switches per "
      "minute (dithering); the share of idle robot-ticks";
  t.info.params = {param::json(
      "behaviors", Json::array(), {{"type", "array"}, {"items", {{"type", "string"}}}},
      "behaviour names to report (default: the named behaviours of the scenario's vehicle)")};
  t.measures_for = arbitrationMeasures;
  t.prepare = arbitrationPrepare;
  t.make = [](const Params& p) { return std::make_unique<ArbitrationMetric>(p); };
  registry.add(std::move(t));
}

MetricRegistry& metricTypes() {
  static MetricRegistry registry = [] {
    MetricRegistry r;
    registerMetrics(r);
    return r;
  }();
  return registry;
}

}  // namespace vehicles::experiment
