// "light_visits": how often each robot comes to the first light of the world, and for how long.
// A visit begins when the robot's centre comes within radius_m of the light (horizontally) and
// ends when it is farther than radius_m + exit_margin_m, so that a robot lingering on the rim
// does not count a visit per wobble. A robot that starts inside is on its first visit.
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include "curious/curious.h"
#include "vehicles/experiment/metric.h"

namespace curious {

namespace {

using vehicles::Json;
using vehicles::experiment::MeasureValues;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Json orNull(double value) { return std::isnan(value) ? Json(nullptr) : Json(value); }

class LightVisits : public vehicles::experiment::Metric {
 public:
  LightVisits(double radius_m, double exit_margin_m)
      : radius_m_(radius_m), exit_m_(radius_m + exit_margin_m) {}

  void begin(const vehicles::sim::World& world) override {
    const std::size_t n = world.robotCount();
    has_light_ = !world.def().lights.empty();
    visits_.assign(n, 0);
    inside_.assign(n, false);
    near_s_.assign(n, 0.0);
    first_visit_s_.assign(n, kNaN);
    for (std::size_t i = 0; i < n; ++i) observe(world, i, 0.0);
  }

  void onStep(const vehicles::sim::World& world) override {
    const double dt_s = world.def().dt_s;
    for (std::size_t i = 0; i < visits_.size(); ++i) observe(world, i, dt_s);
  }

  MeasureValues finish(const vehicles::sim::World& world) const override {
    const std::size_t n = visits_.size();
    const double duration_s = world.time_s();
    MeasureValues v;
    if (!has_light_ || n == 0) {
      v.scalars = {nullptr, nullptr, nullptr};
      return v;
    }
    double visits = 0.0, near_s = 0.0, first_s = 0.0;
    int visited = 0;
    for (std::size_t i = 0; i < n; ++i) {
      visits += static_cast<double>(visits_[i]);
      near_s += near_s_[i];
      if (!std::isnan(first_visit_s_[i])) {
        first_s += first_visit_s_[i];
        ++visited;
      }
    }
    const double robots = static_cast<double>(n);
    v.scalars = {visits / robots, orNull(duration_s > 0 ? near_s / robots / duration_s : kNaN),
                 orNull(visited ? first_s / visited : kNaN)};
    Json first = Json::array();
    for (double t : first_visit_s_) first.push_back(orNull(t));
    v.details = {{"light_visits", visits_}, {"near_light_s", near_s_}, {"first_visit_s", first}};
    return v;
  }

 private:
  // Robot i after a step of dt_s (0 for its starting pose).
  void observe(const vehicles::sim::World& world, std::size_t i, double dt_s) {
    if (!has_light_) return;
    const vehicles::sim::Light& light = world.def().lights.front();
    const vehicles::sim::Pose& pose = world.robot(static_cast<int>(i)).pose;
    const double d_m = std::hypot(pose.x_m - light.x_m, pose.y_m - light.y_m);
    if (!inside_[i] && d_m <= radius_m_) {
      inside_[i] = true;
      ++visits_[i];
      if (std::isnan(first_visit_s_[i])) first_visit_s_[i] = world.time_s();
    } else if (inside_[i] && d_m > exit_m_) {
      inside_[i] = false;
    }
    if (d_m <= radius_m_) near_s_[i] += dt_s;
  }

  double radius_m_, exit_m_;
  bool has_light_ = false;
  std::vector<long long> visits_;
  std::vector<bool> inside_;  // on a visit
  std::vector<double> near_s_, first_visit_s_;
};

}  // namespace

void registerLightVisitsMetric(vehicles::experiment::MetricRegistry& metrics) {
  namespace param = vehicles::param;
  vehicles::experiment::MetricType t;
  t.info.name = "light_visits";
  t.info.doc =
      "visits per robot to a disc of radius_m around the first light, the share of time spent "
      "within it and the time of the first visit (means over the robots)";
  t.info.params = {
      param::number("radius_m", 0.15, 1e-3, 1e3,
                    "horizontal distance from the first light within which a visit begins (m)"),
      param::number("exit_margin_m", 0.02, 0.0, 1e3,
                    "a visit ends farther than radius_m + exit_margin_m from the light (m)")};
  t.measures = {
      {"light_visits", "visits to the first light per robot, mean over robots (blank: no light)"},
      {"near_light_share",
       "share of the run's time within radius_m of the first light, mean over robots (0..1)"},
      {"first_visit_s", "time of the first visit, mean over the robots that visited (s)"}};
  t.make = [](const vehicles::Params& p) -> std::unique_ptr<vehicles::experiment::Metric> {
    return std::make_unique<LightVisits>(p.number("radius_m"), p.number("exit_margin_m"));
  };
  metrics.add(std::move(t));
}

}  // namespace curious
