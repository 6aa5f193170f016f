// "curious": Braitenberg's love (vehicle 3a) on a light sensor group, with an interest that
// wanes while the robot is close to the light and comes back while it is away from it.
//
// Each side's mean light reading slows the wheel on its own side (uncrossed inhibitory), so the
// robot turns toward the light and slows to face it. Its interest (1 at the start) decays as
// exp(-t / interest_s) over the time t it spends close (the strongest reading above
// close_above) and recovers toward 1 as 1 - (1 - interest) exp(-t / recovery_s) while it is
// not. Below bored_below the robot is bored: it proposes nothing (another behaviour takes it
// away) until its interest is back to curious_above. Its activation is the strongest reading
// times its interest.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "curious/curious.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"

namespace curious {

namespace {

using vehicles::Percept;
using vehicles::Proposal;

struct CuriousDef {
  std::string sensor;
  double speed = 1.0;  // each wheel's drive with no light, fraction of max wheel speed
  double gain = 1.0;   // slowing per unit of mean light reading on the wheel's side
  double close_above = 0.5;
  double interest_s = 5.0;
  double recovery_s = 20.0;
  double bored_below = 0.1;
  double curious_above = 0.9;
  double activation_threshold = 0.0;
};

class Curious : public vehicles::Behavior {
 public:
  explicit Curious(CuriousDef def) : def_(std::move(def)), group_(def_.sensor) {}

  Proposal step(const Percept& percept) override {
    const vehicles::SensorGroup& g = percept.group(group_);
    // Each side's mean reading: y > 0 is the left side, a centred sensor counts half to each.
    double left = 0.0, right = 0.0, n_left = 0.0, n_right = 0.0, strongest = 0.0;
    for (std::size_t j = 0; j < g.size(); ++j) {
      const double s = std::clamp(g.value[j], 0.0, 1.0);
      const double y = j < g.y_m.size() ? g.y_m[j] : 0.0;
      const double on_left = y > 0 ? 1.0 : (y < 0 ? 0.0 : 0.5);
      left += on_left * s;
      right += (1.0 - on_left) * s;
      n_left += on_left;
      n_right += 1.0 - on_left;
      strongest = std::max(strongest, s);
    }
    left = n_left > 0 ? left / n_left : 0.0;
    right = n_right > 0 ? right / n_right : 0.0;

    // The time since the last step, spent as the robot is now (close or not). A behaviour not
    // asked for a while (e.g. in another state of a state machine) catches up on its first step.
    const double dt_s = last_time_s_ ? std::max(0.0, percept.time_s - *last_time_s_) : 0.0;
    last_time_s_ = percept.time_s;
    if (strongest > def_.close_above) {
      interest_ *= std::exp(-dt_s / def_.interest_s);
    } else {
      interest_ = 1.0 - (1.0 - interest_) * std::exp(-dt_s / def_.recovery_s);
    }
    if (interest_ < def_.bored_below) bored_ = true;
    if (interest_ >= def_.curious_above) bored_ = false;

    if (bored_ || strongest <= def_.activation_threshold) return {};
    return {vehicles::clamped({def_.speed - def_.gain * left, def_.speed - def_.gain * right}),
            strongest * interest_};
  }

  void reset() override {
    interest_ = 1.0;
    bored_ = false;
    last_time_s_.reset();
  }

  std::vector<std::string> sensorGroups() const override { return {def_.sensor}; }

 private:
  CuriousDef def_;
  vehicles::Symbol group_;  // bound once, so that finding the group compares numbers
  double interest_ = 1.0;   // [0, 1]
  bool bored_ = false;
  std::optional<double> last_time_s_;  // the time of the last step, none before the first
};

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

void registerCuriousBehavior(vehicles::Registry& types) {
  namespace param = vehicles::param;
  types.add(
      {.name = "curious",
       .kind = vehicles::NodeKind::Behavior,
       .doc = "approaches a light (love, vehicle 3a) and loses interest with the time spent close "
              "to it; bored, it proposes nothing until its interest has recovered",
       .params = {param::string("sensor", "light", "sensor group read"),
                  param::number("speed", 1.0, -1.0, 1.0,
                                "each wheel's drive with no light, fraction of max wheel speed"),
                  param::number("gain", 1.0, 0.0, 10.0,
                                "slowing of each wheel per unit of mean light reading on its side, "
                                "fraction of max wheel speed"),
                  param::number(
                      "close_above", 0.5, 0.0, 1.0,
                      "strongest normalised light reading above which the robot is close"),
                  param::number("interest_s", 5.0, 1e-3, kInf,
                                "time constant of the loss of interest while close, s")
                      .typically(0.5, 600.0, "is it in milliseconds?"),
                  param::number("recovery_s", 20.0, 1e-3, kInf,
                                "time constant of the recovery of interest while not close, s")
                      .typically(0.5, 600.0, "is it in milliseconds?"),
                  param::number("bored_below", 0.1, 0.0, 1.0,
                                "interest below which it is bored and proposes nothing"),
                  param::number("curious_above", 0.9, 0.0, 1.0,
                                "interest at which a bored robot is curious again"),
                  param::number("activation_threshold", 0.0, 0.0, 1.0,
                                "active only when the strongest reading exceeds this")},
       .make_behavior = [](const vehicles::Params& p) -> std::unique_ptr<vehicles::Behavior> {
         if (p.number("curious_above") < p.number("bored_below")) {
           throw vehicles::ConfigError("", p.at("curious_above").to_string(),
                                       "a level at least bored_below (" +
                                           vehicles::Json(p.number("bored_below")).dump() + ")",
                                       vehicles::describe(p.number("curious_above")));
         }
         return std::make_unique<Curious>(
             CuriousDef{.sensor = p.string("sensor"),
                        .speed = p.number("speed"),
                        .gain = p.number("gain"),
                        .close_above = p.number("close_above"),
                        .interest_s = p.number("interest_s"),
                        .recovery_s = p.number("recovery_s"),
                        .bored_below = p.number("bored_below"),
                        .curious_above = p.number("curious_above"),
                        .activation_threshold = p.number("activation_threshold")});
       }});
}

}  // namespace curious
