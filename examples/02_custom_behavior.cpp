// Tutorial 2: write your own behaviour, register it like the built-ins, use it from JSON next
// to them, and unit-test it with vehicles/testing.h.
#include <cstdio>

#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/testing.h"

namespace {

// Backs away from anything close in front: a reflex for the top of a subsumption stack.
class BackOff : public vehicles::Behavior {
 public:
  // The group's name is bound once, here, to a Symbol: looking it up each tick compares numbers.
  BackOff(const std::string& sensor, double level) : sensor_(sensor), level_(level) {}
  vehicles::Proposal step(const vehicles::Percept& percept) override {
    double nearest = 0.0;
    for (double v : percept.group(sensor_).value) nearest = std::max(nearest, v);
    if (nearest <= level_) return {};  // nothing to say
    return {{-0.5, -0.5}, 1.0};
  }
  std::vector<std::string> sensorGroups() const override { return {sensor_.text()}; }

 private:
  vehicles::Symbol sensor_;
  double level_;
};

}  // namespace

int main() {
  vehicles::Registry registry = vehicles::builtinRegistry();
  registry.add(
      {.name = "back_off",
       .kind = vehicles::NodeKind::Behavior,
       .doc = "reverses when any sensor of the group exceeds level",
       .params = {vehicles::param::string("sensor", "proximity", "sensor group read"),
                  vehicles::param::number("level", 0.8, 0.0, 1.0,
                                          "normalised proximity that triggers it")},
       .make_behavior = [](const vehicles::Params& p) -> std::unique_ptr<vehicles::Behavior> {
         return std::make_unique<BackOff>(p.string("sensor"), p.number("level"));
       }});

  auto controller = vehicles::Controller::fromJson(vehicles::Json::parse(R"({
    "behaviors": {"back_off": {"type": "back_off", "level": 0.7},
                  "cruise": {"type": "cruise", "speed": 0.4}},
    "arbiter": {"type": "subsumption", "layers": ["back_off", "cruise"]}})"),
                                                   registry);

  // A unit test of the composition: far, then very close.
  int failures = 0;
  auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "pass" : "FAIL", what);
    failures += !ok;
  };
  vehicles::testing::PerceptBuilder builder;
  builder.ring("proximity", {0.3, -0.3});
  builder.values("proximity", {0.1, 0.2});
  vehicles::Decision d = controller.step(builder.build());
  check(controller.nodeName(d.winner) == "cruise" && d.command.left == 0.4,
        "nothing close: cruise drives on");
  builder.values("proximity", {0.9, 0.2});
  d = controller.step(builder.build());
  check(controller.nodeName(d.winner) == "back_off" && d.command.left < 0,
        "obstacle close: back_off reverses");
  check(d.contributions.size() == 2 && d.contributions[1].weight == 0.0,
        "cruise is reported suppressed");
  return failures == 0 ? 0 : 1;
}
