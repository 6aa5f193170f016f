// The radio model: next-tick delivery, range, channels, aperture, loss, blocking, buffers and
// the Received events, against hand-computed expectations.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "sim_support.h"
#include "vehicles/core/random.h"
#include "vehicles/sim/world.h"

using namespace vehicles;
using namespace vehicles::sim;
using namespace vehicles::simtest;
using Catch::Matchers::WithinAbs;

namespace {

constexpr double kPi = std::numbers::pi;

struct Radio {
  World world;
  explicit Radio(WorldDef def = worldDef()) : world(std::move(def)) {}
  int sender(const Json& radio, Pose pose, int channel = -1) {
    return world.addRobot(makeModel(radioModel(radio)), pose, senderController("hi", channel));
  }
  int listener(const Json& radio, Pose pose) {
    return world.addRobot(makeModel(radioModel(radio)), pose, idleController());
  }
  // Runs tick 0 (everybody sends) and the delivery + sensing of tick 1.
  void sendOnce() {
    world.step();
    world.sense();
  }
  const std::vector<Message>& inbox(int robot) const { return world.robot(robot).percept.inbox; }
};

const Json kDefault = Json::object();

}  // namespace

TEST_CASE("radio: messages arrive in the next tick, with the sender's id and distance", "[radio]") {
  // Sender at (0.25, 0.5), receiver at (0.75, 0.5): distance exactly 0.5.
  Radio r;
  const int s = r.sender(kDefault, {0.25, 0.5, 0.0});
  const int l = r.listener(kDefault, {0.75, 0.5, 0.0});
  r.world.sense();
  CHECK(r.inbox(l).empty());  // tick 0: nothing was sent before
  CHECK(r.world.events().empty());
  r.world.decide();
  REQUIRE(r.world.robot(s).outbox.size() == 1);
  CHECK(r.inbox(l).empty());  // still tick 0
  r.world.act();
  r.world.sense();  // tick 1: delivered
  REQUIRE(r.inbox(l).size() == 1);
  const Message& m = r.inbox(l)[0];
  CHECK(m.payload == "hi");
  CHECK(m.sender == s);
  CHECK(m.channel == 1);
  CHECK_THAT(m.distance_m, WithinAbs(0.5, 1e-15));
  CHECK(r.world.robot(l).percept.tick == 1);
}

TEST_CASE("radio: a robot never hears itself", "[radio]") {
  // Two senders: each hears only the other.
  Radio r;
  r.sender(kDefault, {0.25, 0.5, 0.0});
  r.sender(kDefault, {0.75, 0.5, 0.0});
  r.sendOnce();
  REQUIRE(r.inbox(0).size() == 1);
  REQUIRE(r.inbox(1).size() == 1);
  CHECK(r.inbox(0)[0].sender == 1);
  CHECK(r.inbox(1)[0].sender == 0);
  // A lone sender hears nothing.
  Radio alone;
  alone.sender(kDefault, {0.5, 0.5, 0.0});
  alone.sendOnce();
  CHECK(alone.inbox(0).empty());
}

TEST_CASE("radio: range is inclusive", "[radio]") {
  // Distance 0.5 (0.25 -> 0.75, exact in binary); range 0.5: heard.
  {
    Radio r;
    r.sender({{"range_m", 0.5}}, {0.25, 0.5, 0.0});
    r.listener(kDefault, {0.75, 0.5, 0.0});
    r.sendOnce();
    CHECK(r.inbox(1).size() == 1);
  }
  // Distance 0.5 + 1e-6: not heard.
  {
    Radio r;
    r.sender({{"range_m", 0.5}}, {0.25, 0.5, 0.0});
    r.listener(kDefault, {0.75 + 1e-6, 0.5, 0.0});
    r.sendOnce();
    CHECK(r.inbox(1).empty());
  }
  // Range -1 (infinite): heard across the whole diagonal of a 10 m arena (12.6 m).
  {
    Radio r(worldDef(10, 10));
    r.sender({{"range_m", -1}}, {0.1, 0.1, 0.0});
    r.listener(kDefault, {9.0, 9.0, 0.0});
    r.sendOnce();
    REQUIRE(r.inbox(1).size() == 1);
    CHECK_THAT(r.inbox(1)[0].distance_m, WithinAbs(8.9 * std::sqrt(2.0), 1e-12));
  }
}

TEST_CASE("radio: channels filter what a receiver hears", "[radio]") {
  SECTION("receiver on channel 2 does not hear channel 1") {
    Radio r;
    r.sender(kDefault, {0.25, 0.5, 0.0});
    r.listener({{"channel", 2}}, {0.75, 0.5, 0.0});
    r.sendOnce();
    CHECK(r.inbox(1).empty());
  }
  SECTION("receiver on channel 2 hears a message sent on channel 2") {
    Radio r;
    r.sender(kDefault, {0.25, 0.5, 0.0}, 2);
    r.listener({{"channel", 2}}, {0.75, 0.5, 0.0});
    r.sendOnce();
    REQUIRE(r.inbox(1).size() == 1);
    CHECK(r.inbox(1)[0].channel == 2);
  }
  SECTION("receiver on channel -1 hears every channel") {
    Radio r;
    r.sender(kDefault, {0.25, 0.5, 0.0}, 1);
    r.sender(kDefault, {0.25, 0.25, 0.0}, 2);
    r.sender(kDefault, {0.25, 0.75, 0.0}, 7);
    r.listener({{"channel", -1}}, {0.75, 0.5, 0.0});
    r.sendOnce();
    REQUIRE(r.inbox(3).size() == 3);
    CHECK(r.inbox(3)[0].channel == 1);
    CHECK(r.inbox(3)[1].channel == 2);
    CHECK(r.inbox(3)[2].channel == 7);
  }
}

TEST_CASE("radio: an emitter aperture is a cone about the robot's heading", "[radio]") {
  // Emitter at (0.5, 0.5) facing +x with a 90 degree cone (half angle 45 degrees).
  //   (0.8, 0.5): bearing 0, inside;  (0.2, 0.5): bearing 180, outside;
  //   (0.7, 0.65): bearing atan(0.15 / 0.2) = 36.9 deg, inside;
  //   (0.6, 0.8): bearing atan(0.3 / 0.1) = 71.6 deg, outside.
  Radio r;
  r.sender({{"aperture_rad", kPi / 2}}, {0.5, 0.5, 0.0});
  const int front = r.listener(kDefault, {0.8, 0.5, 0.0});
  const int behind = r.listener(kDefault, {0.2, 0.5, 0.0});
  const int inside = r.listener(kDefault, {0.7, 0.65, 0.0});
  const int outside = r.listener(kDefault, {0.6, 0.8, 0.0});
  r.sendOnce();
  CHECK(r.inbox(front).size() == 1);
  CHECK(r.inbox(behind).empty());
  CHECK(r.inbox(inside).size() == 1);
  CHECK(r.inbox(outside).empty());
  SECTION("the cone turns with the emitter") {
    // The same layout with the emitter facing -x: only the robot behind hears it.
    Radio t;
    t.sender({{"aperture_rad", kPi / 2}}, {0.5, 0.5, kPi});
    const int a = t.listener(kDefault, {0.8, 0.5, 0.0});
    const int b = t.listener(kDefault, {0.2, 0.5, 0.0});
    t.sendOnce();
    CHECK(t.inbox(a).empty());
    CHECK(t.inbox(b).size() == 1);
  }
}

TEST_CASE("radio: loss probability 0.3 drops about 30 % of messages, reproducibly", "[radio]") {
  // One sender, one receiver, 3000 messages. Received count ~ Binomial(3000, 0.7): mean 2100,
  // SD sqrt(3000 * 0.7 * 0.3) = 25.10; allow 4 SD = 100.4.
  constexpr int n = 3000;
  auto run = [](std::uint64_t seed) {
    WorldDef def = worldDef();
    def.seed = seed;
    Radio r(def);
    r.sender({{"loss_probability", 0.3}}, {0.25, 0.5, 0.0});
    r.listener(kDefault, {0.75, 0.5, 0.0});
    std::vector<int> got;
    r.world.step();  // tick 0 sends the first message
    for (int k = 0; k < n; ++k) {
      r.world.step();  // delivers the message of the previous tick
      got.push_back(static_cast<int>(r.inbox(1).size()));
    }
    return got;
  };
  const auto a = run(11);
  int received = 0;
  for (int g : a) {
    REQUIRE(g <= 1);
    received += g;
  }
  const double expected = 0.7 * n, sd = std::sqrt(n * 0.7 * 0.3);
  CHECK(std::abs(received - expected) < 4 * sd);
  CHECK(run(11) == a);
  CHECK(run(12) != a);
}

TEST_CASE("radio: blocked_by_boxes (infra-red) needs a clear line of sight", "[radio]") {
  // Sender (0.2, 0.5), receiver (0.8, 0.5), a 0.1 m box at (0.5, 0.5) in between.
  auto heard = [](bool blocked_by_boxes, double box_y) {
    Box box;
    box.x_m = 0.5;
    box.y_m = box_y;
    Radio r(worldDef(1, 1, {box}));
    r.sender({{"blocked_by_boxes", blocked_by_boxes}}, {0.2, 0.5, 0.0});
    r.listener(kDefault, {0.8, 0.5, 0.0});
    r.sendOnce();
    return r.inbox(1).size();
  };
  CHECK(heard(true, 0.5) == 0);   // infra-red, box between: blocked
  CHECK(heard(false, 0.5) == 1);  // radio ignores obstacles
  CHECK(heard(true, 0.8) == 1);   // infra-red, box off the line (y 0.75..0.85): clear
}

TEST_CASE("radio: a buffer of 2 keeps the messages of the two lowest sender ids", "[radio]") {
  // Senders 0, 2, 3 and the receiver 1 (buffer_size 2): it gets the messages of 0 and 2.
  Radio r;
  r.sender(kDefault, {0.2, 0.2, 0.0});
  const int l = r.listener({{"buffer_size", 2}}, {0.5, 0.5, 0.0});
  r.sender(kDefault, {0.8, 0.2, 0.0});
  r.sender(kDefault, {0.8, 0.8, 0.0});
  r.sendOnce();
  REQUIRE(r.inbox(l).size() == 2);
  CHECK(r.inbox(l)[0].sender == 0);
  CHECK(r.inbox(l)[1].sender == 2);
  // Without a buffer limit the same layout delivers all three.
  Radio u;
  u.sender(kDefault, {0.2, 0.2, 0.0});
  u.listener(kDefault, {0.5, 0.5, 0.0});
  u.sender(kDefault, {0.8, 0.2, 0.0});
  u.sender(kDefault, {0.8, 0.8, 0.0});
  u.sendOnce();
  CHECK(u.inbox(1).size() == 3);
}

TEST_CASE("radio: the Received events of a tick match the inboxes", "[radio]") {
  // Three senders in a row on y = 0.5 at x 0.2, 0.5, 0.8 (distances 0.3 and 0.6) and a
  // listener on channel 2 that hears none of them.
  Radio r;
  r.sender(kDefault, {0.2, 0.5, 0.0});
  r.sender(kDefault, {0.5, 0.5, 0.0});
  r.sender(kDefault, {0.8, 0.5, 0.0});
  r.listener({{"channel", 2}}, {0.5, 0.2, 0.0});
  r.world.step();
  // Tick 0's events: three Sent, no Received.
  int sent = 0;
  for (const Event& e : r.world.events()) {
    CHECK(e.kind != Event::Kind::Received);
    sent += e.kind == Event::Kind::Sent;
  }
  CHECK(sent == 3);
  r.world.sense();
  std::vector<Event> received;
  for (const Event& e : r.world.events()) {
    if (e.kind == Event::Kind::Received) received.push_back(e);
  }
  REQUIRE(received.size() == 6);  // each sender hears the two others
  std::size_t k = 0;
  for (int robot = 0; robot < 4; ++robot) {
    for (const Message& m : r.inbox(robot)) {
      REQUIRE(k < received.size());
      const Event& e = received[k++];
      CHECK(e.robot == robot);
      CHECK(e.other == m.sender);
      CHECK(e.payload == m.payload);
      CHECK(e.channel == m.channel);
      CHECK(e.distance_m == m.distance_m);
      CHECK(e.tick == 1);
    }
  }
  CHECK(k == received.size());
  CHECK(r.inbox(3).empty());
  // Hand-computed distances for robot 0: from 1 (0.3) and 2 (0.6).
  REQUIRE(r.inbox(0).size() == 2);
  CHECK_THAT(r.inbox(0)[0].distance_m, WithinAbs(0.3, 1e-12));
  CHECK_THAT(r.inbox(0)[1].distance_m, WithinAbs(0.6, 1e-12));
}

TEST_CASE("radio: a receiver aperture is a cone about the receiver's heading", "[radio]") {
  // Receivers with a 90 degree cone at (0.75, 0.5); the sender at (0.25, 0.5) lies at bearing
  // 180 deg from them. Facing the sender (yaw pi): heard; facing away (yaw 0): not;
  // yaw pi - 0.7 (40 deg off): heard; yaw pi - 0.9 (52 deg off): not.
  const std::pair<double, std::size_t> cases[] = {
      {kPi, 1}, {0.0, 0}, {kPi - 0.7, 1}, {kPi - 0.9, 0}};
  for (const auto& [yaw, expected] : cases) {
    INFO("receiver yaw " << yaw);
    Radio r;
    r.sender(kDefault, {0.25, 0.5, 0.0});
    r.listener({{"aperture_rad", kPi / 2}}, {0.75, 0.5, yaw});
    r.sendOnce();
    CHECK(r.inbox(1).size() == expected);
  }
}

TEST_CASE("radio: a disabled radio neither sends nor receives", "[radio]") {
  {
    Radio r;
    r.sender({{"enabled", false}}, {0.25, 0.5, 0.0});
    r.listener(kDefault, {0.75, 0.5, 0.0});
    r.sendOnce();
    CHECK(r.inbox(1).empty());
  }
  {
    Radio r;
    r.sender(kDefault, {0.25, 0.5, 0.0});
    r.listener({{"enabled", false}}, {0.75, 0.5, 0.0});
    r.sendOnce();
    CHECK(r.inbox(1).empty());
  }
}

TEST_CASE("radio: several messages of one sender arrive in order, each tick afresh", "[radio]") {
  // A sender of two messages per tick: the inbox holds both, in order, and is replaced (not
  // appended to) every tick.
  Json config = Json::parse(R"({"behaviors": {"c": {"type": "cruise", "speed": 0}},
      "arbiter": {"type": "state_machine", "initial": "a",
                  "states": {"a": {"arbiter": "c", "while": [{"send": ["one", "two"]}]}}}})");
  World world(worldDef());
  world.addRobot(makeModel(radioModel()), {0.25, 0.5, 0.0},
                 Controller::fromJson(config, registry()));
  world.addRobot(makeModel(radioModel()), {0.75, 0.5, 0.0}, idleController());
  for (int k = 0; k < 3; ++k) world.step();
  const auto& inbox = world.robot(1).percept.inbox;
  REQUIRE(inbox.size() == 2);
  CHECK(inbox[0].payload == "one");
  CHECK(inbox[1].payload == "two");
}

TEST_CASE("radio: receivers hear the same messages whether or not the grid finds the senders",
          "[radio]") {
  // Delivery looks up finite-range senders in the robot grid when the cells within the largest
  // range are fewer than those senders (300 robots in 4 x 4 m, ranges up to 0.3 m: about 100
  // cells against about 230 senders), and tries every sender otherwise (ranges up to 3 m).
  // Either way each receiver must get what trying every sender in id order gives: range,
  // channel, loss draws from its own stream in that order, and the buffer keeping the first.
  RandomStream rng(5, 0, 0, "radio-grid-test");
  int compared = 0, lost = 0, out_of_range = 0, buffered_out = 0;
  for (const double max_range_m : {0.3, 3.0}) {
    for (int trial = 0; trial < 3; ++trial) {
      WorldDef def = worldDef(4.0, 4.0);
      def.seed = static_cast<std::uint64_t>(trial + 1);
      World world(def);
      std::vector<RadioModel> radio;  // per robot
      std::vector<int> sends_on;      // per robot: the channel it sends on, or -2: silent
      for (int k = 0; k < 300; ++k) {
        const double u = rng.uniform();
        Json settings = {{"range_m", u < 0.1   ? -1.0
                                     : u < 0.5 ? max_range_m / 2
                                               : max_range_m},
                         {"channel", rng.uniform() < 0.2 ? -1 : 1 + static_cast<int>(k % 2)},
                         {"loss_probability", rng.uniform() < 0.3 ? 0.25 : 0.0},
                         {"buffer_size", rng.uniform() < 0.3 ? 3 : -1},
                         {"enabled", rng.uniform() < 0.95}};
        const int channel = 1 + static_cast<int>(rng.uniform() * 2);  // 1 or 2
        const bool silent = rng.uniform() < 0.2;
        const Pose pose{rng.uniform(0.04, 3.96), rng.uniform(0.04, 3.96), 0.0};
        const auto model = makeModel(radioModel(settings));
        try {
          world.addRobot(model, pose, silent ? idleController() : senderController("m", channel));
        } catch (const std::invalid_argument&) {
          continue;  // overlaps another robot
        }
        radio.push_back(model->radio);
        sends_on.push_back(silent || !model->radio.enabled ? -2 : channel);
      }
      const int n = static_cast<int>(radio.size());
      world.step();  // tick 0: the senders send
      for (int tick = 1; tick <= 3; ++tick) {
        world.sense();  // delivers what tick - 1 sent
        for (int r = 0; r < n; ++r) {
          std::vector<Message> expected;
          if (radio[r].enabled) {
            RandomStream loss(def.seed, static_cast<std::uint64_t>(r),
                              static_cast<std::uint64_t>(tick), "radio-loss");
            const Pose& rp = world.robot(r).pose;
            for (int s = 0; s < n; ++s) {
              if (s == r || sends_on[s] == -2) continue;
              const Pose& sp = world.robot(s).pose;
              const double dx = rp.x_m - sp.x_m, dy = rp.y_m - sp.y_m;
              const double d = std::sqrt(dx * dx + dy * dy);
              if (radio[s].range_m >= 0 && d > radio[s].range_m) {
                ++out_of_range;
                continue;
              }
              if (radio[r].channel != -1 && sends_on[s] != radio[r].channel) continue;
              if (radio[s].loss_probability > 0 && loss.uniform() < radio[s].loss_probability) {
                ++lost;
                continue;
              }
              if (radio[r].buffer_size >= 0 &&
                  expected.size() >= static_cast<std::size_t>(radio[r].buffer_size)) {
                ++buffered_out;
                continue;
              }
              expected.push_back({sends_on[s], "m", s, d});
            }
          }
          const auto& got = world.robot(r).percept.inbox;
          bool same = got.size() == expected.size();
          for (std::size_t m = 0; same && m < got.size(); ++m) {
            same = got[m].sender == expected[m].sender && got[m].channel == expected[m].channel &&
                   got[m].payload == expected[m].payload &&
                   got[m].distance_m == expected[m].distance_m;
          }
          if (!same) {
            UNSCOPED_INFO("range " << max_range_m << " trial " << trial << " tick " << tick
                                   << " robot " << r << ": " << got.size() << " messages, "
                                   << expected.size() << " expected");
          }
          CHECK(same);
          compared += static_cast<int>(expected.size());
        }
        world.decide();
        world.act();
      }
    }
  }
  CHECK(compared > 20000);
  CHECK(lost > 1000);
  CHECK(out_of_range > 100000);
  CHECK(buffered_out > 1000);
}

TEST_CASE("radio: an inbox empties in the tick after its sender falls silent", "[radio]") {
  // The sender talks while in state "talk" and moves to the silent "quiet" once it has been
  // there 0.05 s (dt 0.032 s: it sends in ticks 0 and 1, not from tick 2 on). A robot whose
  // radio is off sends into it every tick, and nobody ever hears that.
  Json config = Json::parse(R"({"behaviors": {"c": {"type": "cruise", "speed": 0}},
      "arbiter": {"type": "state_machine", "initial": "talk",
                  "states": {"talk": {"arbiter": "c", "while": [{"send": "hi"}]},
                             "quiet": {"arbiter": "c"}},
                  "transitions": [{"from": "talk", "to": "quiet",
                                   "when": {"in_state_for_s": 0.05}}]}})");
  Radio r;
  r.world.addRobot(makeModel(radioModel()), {0.25, 0.5, 0.0},
                   Controller::fromJson(config, registry()));
  const int listener = r.listener(kDefault, {0.75, 0.5, 0.0});
  r.sender({{"enabled", false}}, {0.5, 0.25, 0.0});
  std::vector<std::size_t> heard;  // inbox sizes in ticks 0 .. 5
  for (int tick = 0; tick < 6; ++tick) {
    r.world.sense();
    heard.push_back(r.inbox(listener).size());
    r.world.decide();
    r.world.act();
  }
  CHECK(heard == std::vector<std::size_t>{0, 1, 1, 0, 0, 0});
  REQUIRE(r.world.robot(2).outbox.size() == 1);  // given to the silent radio in tick 5
  r.world.sense();
  CHECK(r.world.robot(2).outbox.empty());  // and gone with delivery, unheard
  CHECK(r.inbox(listener).empty());
}
