// The "light_visits" metric on a scripted world: robots driven with injected commands through a
// disc around the light, so that the visits and the time inside are known from the geometry.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "support.h"
#include "vehicles/sim/world.h"

using namespace vehicles;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using curious::testsupport::controller;
using curious::testsupport::registries;

namespace {

constexpr double kDt = 0.032;

// An e-puck body with no sensors: 0.02 m wheels at 6.28 rad/s, 0.12566 m/s at full speed.
std::shared_ptr<const sim::RobotModel> bareModel() {
  sim::RobotModel m;
  m.name = "bare e-puck";
  return std::make_shared<const sim::RobotModel>(m);
}

// A 2 m x 1 m arena with one light at (1, 0.5), and a second light elsewhere (not counted).
sim::World world() {
  sim::WorldDef def;
  def.width_m = 2.0;
  def.height_m = 1.0;
  def.dt_s = kDt;
  def.lights.push_back({.x_m = 1.0, .y_m = 0.5});
  def.lights.push_back({.x_m = 1.5, .y_m = 0.2});
  return sim::World(def);
}

Controller idle() {
  return controller(R"({"behaviors": {"c": {"type": "cruise", "speed": 0}}, "arbiter": "c"})");
}

std::unique_ptr<experiment::Metric> metric(const Json& node) {
  const Params p = registries().metrics.validate(node, JsonPointer());
  return registries().metrics.find("light_visits")->make(p);
}

// steps steps with robot i commanded command(i).
template <class Command>
void drive(sim::World& w, int steps, Command command) {
  for (int k = 0; k < steps; ++k) {
    w.sense();
    w.decide();
    for (int i = 0; i < static_cast<int>(w.robotCount()); ++i) w.setCommand(i, command(i));
    w.act();
  }
}

}  // namespace

TEST_CASE("light_visits counts a robot's passes through the disc and the time inside") {
  sim::World w = world();
  w.addRobot(bareModel(), {0.3, 0.5, 0.0}, idle());  // drives through the light twice
  w.addRobot(bareModel(), {0.3, 0.9, 0.0}, idle());  // passes 0.4 m from it: never visits
  auto m = metric({{"type", "light_visits"}, {"radius_m", 0.1}});
  w.addObserver(m.get());
  m->begin(w);
  const double speed_m_s = 6.28 * 0.02;
  // 1.2 m forward (0.3 -> 1.5), then 1.2 m back: each way 0.2 m inside the disc.
  const int steps = static_cast<int>(std::round(1.2 / (speed_m_s * kDt)));
  drive(w, steps, [](int) { return WheelCommand{1.0, 1.0}; });
  REQUIRE(w.robot(0).pose.x_m > 1.4);
  drive(w, steps, [](int) { return WheelCommand{-1.0, -1.0}; });
  REQUIRE(w.robot(0).pose.x_m < 0.4);
  const auto v = m->finish(w);
  REQUIRE(v.scalars.size() == 3);
  CHECK(v.scalars[0] == Json(1.0));  // (2 + 0) / 2 robots
  CHECK(v.details["light_visits"] == Json::array({2, 0}));
  // 0.4 m inside at full speed, within a step at each of the four crossings of the rim.
  const double inside_s = 0.4 / speed_m_s;
  CHECK_THAT(v.details["near_light_s"][0].get<double>(), WithinAbs(inside_s, 4 * kDt));
  CHECK(v.details["near_light_s"][1] == Json(0.0));
  CHECK_THAT(v.scalars[1].get<double>(),
             WithinAbs(inside_s / 2 / w.time_s(), 4 * kDt / w.time_s()));
  // The first visit began when it had driven 0.6 m; only robot 0 visited.
  CHECK_THAT(v.scalars[2].get<double>(), WithinAbs(0.6 / speed_m_s, 2 * kDt));
  CHECK(v.details["first_visit_s"][1].is_null());
}

TEST_CASE("light_visits counts one visit for a robot wobbling on the rim, within the margin") {
  // The robot drives 2 cm in and out across the rim of a 0.1 m disc, 5 times.
  auto wobble = [](double margin_m) {
    sim::World w = world();
    w.addRobot(bareModel(), {0.88, 0.5, 0.0}, idle());  // 0.12 m from the light
    auto m = metric({{"type", "light_visits"}, {"radius_m", 0.1}, {"exit_margin_m", margin_m}});
    w.addObserver(m.get());
    m->begin(w);
    const int steps = static_cast<int>(std::round(0.04 / (6.28 * 0.02 * kDt)));  // 4 cm
    for (int k = 0; k < 5; ++k) {
      drive(w, steps, [](int) { return WheelCommand{1.0, 1.0}; });    // in to 0.08 m
      drive(w, steps, [](int) { return WheelCommand{-1.0, -1.0}; });  // out to 0.12 m
    }
    return m->finish(w).details["light_visits"][0].get<int>();
  };
  CHECK(wobble(0.0) == 5);
  CHECK(wobble(0.01) == 5);  // out to 0.12 m, past 0.1 + 0.01
  CHECK(wobble(0.05) == 1);  // never past 0.15 m: one long visit
}

TEST_CASE("light_visits: a robot starting inside is on a visit; no light, no measures") {
  sim::World w = world();
  w.addRobot(bareModel(), {1.02, 0.5, 0.0}, idle());
  auto m = metric({{"type", "light_visits"}});  // radius_m 0.15 by default
  w.addObserver(m.get());
  m->begin(w);
  drive(w, 10, [](int) { return WheelCommand{0.0, 0.0}; });
  auto v = m->finish(w);
  CHECK(v.scalars[0] == Json(1.0));
  CHECK_THAT(v.scalars[1].get<double>(), WithinAbs(1.0, 1e-12));  // all the time inside
  CHECK(v.scalars[2] == Json(0.0));

  sim::WorldDef dark;
  sim::World d(dark);
  d.addRobot(bareModel(), {0.5, 0.5, 0.0}, idle());
  m->begin(d);
  d.addObserver(m.get());
  d.step();
  v = m->finish(d);
  CHECK(v.scalars == std::vector<Json>{nullptr, nullptr, nullptr});
}

TEST_CASE("light_visits declares its measures and checks its parameters") {
  const auto* type = registries().metrics.find("light_visits");
  REQUIRE(type);
  REQUIRE(type->measures.size() == 3);
  CHECK(type->measures[0].name == "light_visits");
  CHECK(type->measures[1].name == "near_light_share");
  CHECK_THAT(type->measures[2].doc, Contains("(s)"));
  for (const auto& p : type->info.params) CHECK_THAT(p.doc, Contains("(m)"));
  CHECK_THROWS_WITH(metric({{"type", "light_visits"}, {"radius_m", 0}}), Contains("/radius_m"));
  CHECK_THROWS_WITH(metric({{"type", "light_visits"}, {"radius", 0.2}}),
                    Contains("did you mean \"radius_m\"?"));
  CHECK_THROWS_WITH(registries().metrics.validate({{"type", "light_visit"}}, JsonPointer()),
                    Contains("did you mean \"light_visits\"?"));
}
