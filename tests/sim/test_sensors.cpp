// Proximity (IR) and light sensors of the simulator against hand-computed values.
//
// Constants used throughout (e-puck facts from cyberbotics/webots, E-puckDistanceSensor.proto:
// the inner DistanceSensor tilted 0.16 rad upward; E-puck.proto R2022b, commit 01310723):
//   IR tilt 0.16 rad: cos(0.16) = 0.98722728, tan(0.16) = 0.16137946;
//   slant distance = horizontal / cos(0.16); the ray is 0.07 m long (slant), so it reaches
//   0.07 * cos(0.16) = 0.0691059 m horizontally and rises 0.16138 m per horizontal metre.
//   IR table rows (slant m -> value): 0 4095, 0.005 2133.33, 0.01 1465.73, 0.015 601.46,
//   0.02 383.84, 0.03 234.93, 0.04 158.03, 0.05 120, 0.06 104.09, 0.07 67.19.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "sim_support.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/random.h"
#include "vehicles/sim/robot_model.h"
#include "vehicles/sim/world.h"

using namespace vehicles;
using namespace vehicles::sim;
using namespace vehicles::simtest;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

const double kCosTilt = std::cos(0.16);
constexpr double kPi = std::numbers::pi;

// Linear interpolation between two table rows (d0, v0) and (d1, v1), written out by hand.
double lerp(double d, double d0, double v0, double d1, double v1) {
  return v0 + (d - d0) / (d1 - d0) * (v1 - v0);
}

// An IR probe: one e-puck proximity sensor at the centre of a tiny robot (radius 2 mm, so it
// can stand close to things), z = 0.033 m, facing forward, elevation 0.16 rad, no noise.
Json irProbe(double sensor_x_m = 0.0, double body_radius_m = 0.002, bool noise = false) {
  Json m = oneSensorModel("proximity", "proximity", epuckProximityTable(), sensor_x_m, 0.033,
                          body_radius_m);
  m["sensors"]["proximity"]["elevation_rad"] = 0.16;
  m["sensors"]["proximity"]["noise"] = noise;
  return m;
}

// A light probe: one sensor at the centre, z = 0.0329 m, facing forward, with a given table
// (identity [[0, 0, 0], [100, 100, 0]] by default, so raw == irradiance), no noise.
Json lightProbe(const Json& table = Json::parse("[[0, 0, 0], [100, 100, 0]]"),
                bool occlusion = true) {
  Json m = oneSensorModel("light", "light", table, 0.0, 0.0329, 0.002);
  m["sensors"]["light"]["occlusion"] = occlusion;
  return m;
}

// The single world used by most cases: the probe at `pose`, optionally more robots.
struct Rig {
  World world;
  explicit Rig(WorldDef def) : world(std::move(def)) {}
  int add(const Json& model, Pose pose) {
    return world.addRobot(makeModel(model), pose, idleController());
  }
  const SensorGroup& sense(const std::string& group, int robot = 0) {
    world.sense();
    return world.robot(robot).percept.group(Symbol(group));
  }
};

// Raw IR reading of a probe whose sensor is `horizontal_m` in front of the east wall (x = 1).
double irAtWallDistance(double horizontal_m) {
  Rig rig(worldDef());
  rig.add(irProbe(), {1.0 - horizontal_m, 0.5, 0.0});
  return rig.sense("proximity").raw[0];
}

Light lightAt(double x, double y, double z, double intensity,
              std::array<double, 3> attenuation = {1, 0, 0}, double ambient = 0.0) {
  Light l;
  l.x_m = x;
  l.y_m = y;
  l.z_m = z;
  l.intensity = intensity;
  l.attenuation = attenuation;
  l.ambient = ambient;
  return l;
}

Box boxAt(double x, double y, double size, double height, double yaw = 0.0) {
  Box b;
  b.x_m = x;
  b.y_m = y;
  b.yaw_rad = yaw;
  b.size_x_m = size;
  b.size_y_m = size;
  b.height_m = height;
  return b;
}

// The shipped e-puck model (configs/robots/epuck.json) with every group's noise off.
RobotModel epuckWithoutNoise() {
  RobotModel m = robotModelFromJson(
      loadJsonFile(std::string(VEHICLES_SOURCE_DIR) + "/configs/robots/epuck.json"), "epuck.json");
  for (auto& g : m.groups) g.noise = false;
  return m;
}

}  // namespace

TEST_CASE("IR reads the lookup table at the slant distance to a wall", "[sensors]") {
  // Horizontal distances chosen so that the slant distance lands on table rows:
  // h = d * cos(0.16) -> slant d -> the row's value.
  CHECK_THAT(irAtWallDistance(0.01 * kCosTilt), WithinAbs(1465.73, 1e-6));
  CHECK_THAT(irAtWallDistance(0.02 * kCosTilt), WithinAbs(383.84, 1e-6));
  CHECK_THAT(irAtWallDistance(0.05 * kCosTilt), WithinAbs(120.0, 1e-6));
  CHECK_THAT(irAtWallDistance(0.06 * kCosTilt), WithinAbs(104.09, 1e-6));
}

TEST_CASE("IR interpolates linearly between table rows", "[sensors]") {
  // Slant 0.025, half-way between 0.02 (383.84) and 0.03 (234.93): (383.84 + 234.93) / 2.
  CHECK_THAT(irAtWallDistance(0.025 * kCosTilt), WithinAbs(309.385, 1e-6));
  // Slant 0.0075, half-way between 0.005 (2133.33) and 0.01 (1465.73): 1799.53.
  CHECK_THAT(irAtWallDistance(0.0075 * kCosTilt), WithinAbs(1799.53, 1e-6));
  // Slant 0.0125, half-way between 0.01 (1465.73) and 0.015 (601.46): 1033.595.
  CHECK_THAT(irAtWallDistance(0.0125 * kCosTilt), WithinAbs(1033.595, 1e-6));
  // Horizontal 0.002: slant 0.002 / 0.98722728 = 0.00202588, 40.5 % of the way from 0 (4095)
  // to 0.005 (2133.33): 4095 - 0.405175 * 1961.67 = 3300.18.
  CHECK_THAT(irAtWallDistance(0.002), WithinAbs(3300.18, 0.01));
  // Horizontal 0.063: slant 0.0638151, 38.15 % from 0.06 (104.09) to 0.07 (67.19): 90.012.
  CHECK_THAT(irAtWallDistance(0.063), WithinAbs(90.0123, 1e-3));
}

TEST_CASE("IR reads the tilted ray: slant range and height above the floor", "[sensors]") {
  SECTION("a wall at horizontal 0.069 m is within the slant range") {
    // slant 0.069 / 0.98722728 = 0.0698927 < 0.07: hit, 98.93 % of the way from 0.06 (104.09)
    // to 0.07 (67.19): 104.09 - 0.989272 * 36.9 = 67.5859, not the no-hit 67.19.
    const double raw = irAtWallDistance(0.069);
    CHECK_THAT(raw, WithinAbs(lerp(0.069 / kCosTilt, 0.06, 104.09, 0.07, 67.19), 1e-9));
    CHECK_THAT(raw, WithinAbs(67.5859, 1e-3));
  }
  SECTION("a wall at horizontal 0.0692 m is beyond it (0.07 * cos 0.16 = 0.069106)") {
    CHECK_THAT(irAtWallDistance(0.0692), WithinAbs(67.19, 1e-9));
  }
  SECTION("the ray passes above a low wall far away but hits it close by") {
    // Wall height 0.035: at horizontal 0.02 the ray is at 0.033 + 0.02 * 0.16138 = 0.03623,
    // above the wall (miss); at horizontal 0.01 it is at 0.03461, below the top (hit, slant
    // 0.0101294 -> 1465.73 + 0.025877 * (601.46 - 1465.73) = 1443.37).
    WorldDef def = worldDef();
    def.wall_height_m = 0.035;
    {
      Rig rig(def);
      rig.add(irProbe(), {1.0 - 0.02, 0.5, 0.0});
      CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(67.19, 1e-9));
    }
    {
      Rig rig(def);
      rig.add(irProbe(), {1.0 - 0.01, 0.5, 0.0});
      CHECK_THAT(rig.sense("proximity").raw[0],
                 WithinAbs(lerp(0.01 / kCosTilt, 0.01, 1465.73, 0.015, 601.46), 1e-6));
      CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(1443.37, 0.01));
    }
  }
  SECTION("a box of height 0.01 m is below the sensor (z 0.033): missed") {
    // Box face at horizontal 0.03 (centre 0.58, half size 0.05 -> face 0.53; probe at 0.5).
    Rig rig(worldDef(1, 1, {boxAt(0.58, 0.5, 0.1, 0.01)}));
    rig.add(irProbe(), {0.5, 0.5, 0.0});
    CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(67.19, 1e-9));
  }
  SECTION("a box of height 0.04 m: missed at horizontal 0.05, hit at 0.02") {
    // At 0.05 the ray is at 0.033 + 0.05 * 0.16138 = 0.04107 > 0.04 (miss); at 0.02 it is at
    // 0.03623 < 0.04 (hit, slant 0.0202588 -> 383.84 - 0.025877 * 148.91 = 379.987).
    {
      Rig rig(worldDef(1, 1, {boxAt(0.6, 0.5, 0.1, 0.04)}));
      rig.add(irProbe(), {0.5, 0.5, 0.0});
      CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(67.19, 1e-9));
    }
    {
      Rig rig(worldDef(1, 1, {boxAt(0.57, 0.5, 0.1, 0.04)}));
      rig.add(irProbe(), {0.5, 0.5, 0.0});
      CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(379.987, 1e-3));
    }
  }
}

TEST_CASE("IR hits boxes, axis-aligned and rotated", "[sensors]") {
  SECTION("axis-aligned: the near face of a 0.1 m box centred 0.1 m ahead is 0.05 m away") {
    // Probe at x 0.5, box centre 0.6, face 0.55: horizontal 0.05, slant 0.0506467,
    // 6.467 % from 0.05 (120) to 0.06 (104.09): 120 - 0.064673 * 15.91 = 118.971.
    Rig rig(worldDef(1, 1, {boxAt(0.6, 0.5, 0.1, 0.1)}));
    rig.add(irProbe(), {0.5, 0.5, 0.0});
    const double raw = rig.sense("proximity").raw[0];
    CHECK_THAT(raw, WithinAbs(lerp(0.05 / kCosTilt, 0.05, 120, 0.06, 104.09), 1e-9));
    CHECK_THAT(raw, WithinAbs(118.971, 1e-3));
  }
  SECTION("rotated 30 degrees: a ray through the centre meets the face at 0.05 / cos 30") {
    // Box centre 0.6, half size 0.05, yaw pi/6: the face is 0.05 / cos(30 deg) = 0.0577350
    // from the centre along the ray, at x = 0.5422650. Probe at 0.52: horizontal 0.0222650,
    // slant 0.0225530 -> 383.84 + 0.25530 * (234.93 - 383.84) = 345.822.
    Rig rig(worldDef(1, 1, {boxAt(0.6, 0.5, 0.1, 0.1, kPi / 6)}));
    rig.add(irProbe(), {0.52, 0.5, 0.0});
    CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(345.822, 1e-3));
  }
  SECTION("rotated 45 degrees: the corner points at the probe") {
    // Corner at 0.6 - 0.05 * sqrt(2) = 0.5292893; probe at 0.5: horizontal 0.0292893,
    // slant 0.0296683 -> 383.84 + 0.966827 * (234.93 - 383.84) = 239.870.
    Rig rig(worldDef(1, 1, {boxAt(0.6, 0.5, 0.1, 0.1, kPi / 4)}));
    rig.add(irProbe(), {0.5, 0.5, 0.0});
    const double h = 0.1 - 0.05 * std::sqrt(2.0);
    CHECK_THAT(rig.sense("proximity").raw[0],
               WithinAbs(lerp(h / kCosTilt, 0.02, 383.84, 0.03, 234.93), 1e-6));
    CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(239.870, 1e-3));
  }
}

TEST_CASE("IR hits another robot's disc", "[sensors]") {
  const Json target = radioModel();  // body radius 0.037, height 0.045, no sensors
  SECTION("head-on: the surface is the centre distance minus the radius") {
    // Target centre 0.1 ahead: surface at 0.1 - 0.037 = 0.063, slant 0.0638151 -> 90.0123.
    // The ray is at 0.033 + 0.063 * 0.16138 = 0.04317 there, below the robot's top 0.045.
    Rig rig(worldDef());
    rig.add(irProbe(), {0.5, 0.5, 0.0});
    rig.add(target, {0.6, 0.5, 0.0});
    CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(90.0123, 1e-3));
  }
  SECTION("off-axis: the chord's entry point") {
    // Target centre (0.58, 0.52), ray along y = 0.5: entry at 0.58 - sqrt(0.037^2 - 0.02^2)
    // = 0.58 - 0.0311288 = 0.5488712, horizontal 0.0488712, slant 0.0495033
    // -> 158.03 + 0.95033 * (120 - 158.03) = 121.889.
    Rig rig(worldDef());
    rig.add(irProbe(), {0.5, 0.5, 0.0});
    rig.add(target, {0.58, 0.52, 0.0});
    CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(121.889, 1e-3));
  }
  SECTION("a robot passed by (0.04 m to the side) is not hit") {
    Rig rig(worldDef());
    rig.add(irProbe(), {0.5, 0.5, 0.0});
    rig.add(target, {0.55, 0.54, 0.0});
    CHECK_THAT(rig.sense("proximity").raw[0], WithinAbs(67.19, 1e-9));
  }
}

TEST_CASE("IR with nothing in range reads 67.19, normalised 0", "[sensors]") {
  Rig rig(worldDef());
  rig.add(irProbe(), {0.5, 0.5, 0.3});
  const SensorGroup& g = rig.sense("proximity");
  CHECK_THAT(g.raw[0], WithinAbs(67.19, 1e-12));
  CHECK_THAT(g.value[0], WithinAbs(0.0, 1e-12));
}

TEST_CASE("a lookup table checks its rows when built, and a default one is the identity",
          "[sensors]") {
  // The rows are private behind this constructor, so that the slopes it stores always agree
  // with them and no table is empty.
  const LookupTable identity;
  CHECK(identity.at(0.25).value == 0.25);
  CHECK(identity.at(2.0).value == 1.0);
  CHECK(identity.at(0.5).sigma == 0.0);
  CHECK_THROWS_AS(LookupTable({0.0}, {1.0}, {0.0}), std::invalid_argument);
  CHECK_THROWS_AS(LookupTable({0.0, 1.0}, {1.0, 2.0}, {0.0}), std::invalid_argument);
  CHECK_THROWS_AS(LookupTable({0.0, 1.0, 1.0}, {1.0, 2.0, 3.0}, {0, 0, 0}), std::invalid_argument);
  const LookupTable t({0.0, 2.0}, {10.0, 0.0}, {0.1, 0.3});
  CHECK(t.at(0.5).value == 7.5);
  CHECK_THAT(t.at(1.0).sigma, WithinAbs(0.2, 1e-15));
}

TEST_CASE("IR clamps at the table ends", "[sensors]") {
  SECTION("the lookup table clamps outside its inputs") {
    const RobotModel m = robotModelFromJson(irProbe(), "");
    const LookupTable& t = m.groups.at(0).table;
    CHECK(t.at(-1.0).value == 4095);
    CHECK(t.at(-1.0).sigma == 0.002);
    CHECK(t.at(0.0).value == 4095);
    CHECK(t.at(0.07).value == 67.19);
    CHECK(t.at(5.0).value == 67.19);
    CHECK(t.at(5.0).sigma == 0.04897);
    // Between rows the noise sigma interpolates too: slant 0.025 -> (0.01472 + 0.0241) / 2.
    CHECK_THAT(t.at(0.025).sigma, WithinAbs(0.01941, 1e-12));
  }
  SECTION("a sensor inside a box reads distance 0: 4095, normalised 1") {
    // Sensor 0.02 ahead of a robot of radius 0.005; the box face is 0.01 ahead of the centre.
    Rig rig(worldDef(1, 1, {boxAt(0.56, 0.5, 0.1, 0.1)}));
    rig.add(irProbe(0.02, 0.005), {0.5, 0.5, 0.0});
    const SensorGroup& g = rig.sense("proximity");
    CHECK_THAT(g.raw[0], WithinAbs(4095, 1e-9));
    CHECK_THAT(g.value[0], WithinAbs(1.0, 1e-12));
  }
  SECTION("with noise, normalised values stay in [0, 1] at both ends") {
    for (const bool inside : {false, true}) {
      Rig rig(worldDef(1, 1, {boxAt(0.56, 0.5, 0.1, 0.1)}));
      rig.add(irProbe(0.02, 0.005, true), {inside ? 0.5 : 0.2, 0.5, 0.0});
      for (int k = 0; k < 200; ++k) {
        rig.world.step();
        const SensorGroup& g = rig.world.robot(0).percept.group("proximity");
        REQUIRE(g.value[0] >= 0.0);
        REQUIRE(g.value[0] <= 1.0);
      }
    }
  }
}

TEST_CASE("IR normalisation maps 4095 to 1 and 67.19 to 0", "[sensors]") {
  const RobotModel m = robotModelFromJson(irProbe(), "");
  const SensorGroupModel& g = m.groups.at(0);
  CHECK(g.raw_none == 67.19);
  CHECK(g.raw_full == 4095);
  CHECK_THAT(g.normalise(4095), WithinAbs(1.0, 1e-12));
  CHECK_THAT(g.normalise(67.19), WithinAbs(0.0, 1e-12));
  // (2000 - 67.19) / (4095 - 67.19) = 1932.81 / 4027.81 = 0.479866.
  CHECK_THAT(g.normalise(2000), WithinAbs(0.479866, 1e-6));
  CHECK(g.normalise(5000) == 1.0);
  CHECK(g.normalise(10) == 0.0);
  // In the world: horizontal 0.02 * cos(0.16) reads 383.84 -> (383.84 - 67.19) / 4027.81.
  Rig rig(worldDef());
  rig.add(irProbe(), {1.0 - 0.02 * kCosTilt, 0.5, 0.0});
  CHECK_THAT(rig.sense("proximity").value[0], WithinAbs(316.65 / 4027.81, 1e-9));
}

TEST_CASE("the e-puck model facing a wall: ps0 and ps7 read alike, more than ps2 and ps5",
          "[sensors]") {
  const RobotModel m = epuckWithoutNoise();
  // Robot at x 0.94 facing the wall x = 1: ps0 sits at x 0.97 (0.03 from the wall) with yaw
  // -0.3008, so its ray runs 0.03 / cos(0.3008) = 0.0314103 horizontally, slant 0.0318167
  // -> 234.93 + 0.18167 * (158.03 - 234.93) = 220.960; ps7 (yaw 0.2992): 0.0318010 -> 221.080.
  // ps1 (x 0.962, yaw -0.8008): 0.038 / cos(0.8008) = 0.0545876, slant 0.0552936 -> 111.58.
  // ps2 and ps5 face the side walls 0.469 m away: 67.19.
  Rig rig(worldDef());
  rig.world.addRobot(std::make_shared<const RobotModel>(m), {0.94, 0.5, 0.0}, idleController());
  const SensorGroup& ps = rig.sense("proximity");
  REQUIRE(ps.size() == 8);
  CHECK_THAT(ps.raw[0], WithinRel(ps.raw[7], 1e-3));
  CHECK_THAT(ps.raw[0], WithinAbs(220.960, 0.01));
  CHECK_THAT(ps.raw[7], WithinAbs(221.080, 0.01));
  CHECK_THAT(ps.raw[1], WithinAbs(111.58, 0.01));
  CHECK_THAT(ps.raw[6], WithinRel(ps.raw[1], 1e-2));
  CHECK(ps.raw[0] > ps.raw[2]);
  CHECK(ps.raw[7] > ps.raw[5]);
  CHECK_THAT(ps.raw[2], WithinAbs(67.19, 1e-9));
  CHECK_THAT(ps.raw[5], WithinAbs(67.19, 1e-9));
  CHECK(ps.value[0] > 0.0);
  CHECK(ps.value[2] == 0.0);
}

TEST_CASE("IR noise: mean and relative SD match the table", "[sensors]") {
  // Slant 0.03 (horizontal 0.03 * cos 0.16 = 0.0296168): table value 234.93, sigma 0.0241,
  // so SD = 234.93 * 0.0241 = 5.6618 and the mean of 4000 readings has SE 5.6618 / sqrt(4000)
  // = 0.0895. The clamp to [67.19, 4095] is 29 SD away and never acts.
  WorldDef def = worldDef();
  def.seed = 42;
  Rig rig(def);
  rig.add(irProbe(0.0, 0.002, true), {1.0 - 0.03 * kCosTilt, 0.5, 0.0});
  constexpr int n = 4000;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < n; ++k) {
    rig.world.step();
    const double raw = rig.world.robot(0).percept.group("proximity").raw[0];
    sum += raw;
    sum2 += raw * raw;
  }
  const double mean = sum / n;
  const double sd = std::sqrt((sum2 - n * mean * mean) / (n - 1));
  const double se = 234.93 * 0.0241 / std::sqrt(double(n));
  CHECK(std::abs(mean - 234.93) < 3 * se);
  // The sample SD of 4000 normals is within about 1.1 % (1 SE) of sigma; allow 10 %.
  CHECK_THAT(sd / mean, WithinRel(0.0241, 0.10));
}

TEST_CASE("IR noise is reproducible with the seed and differs between seeds", "[sensors]") {
  auto readings = [](std::uint64_t seed) {
    WorldDef def = worldDef();
    def.seed = seed;
    Rig rig(def);
    rig.add(irProbe(0.0, 0.002, true), {1.0 - 0.03 * kCosTilt, 0.5, 0.0});
    std::vector<double> out;
    for (int k = 0; k < 50; ++k) {
      rig.world.step();
      out.push_back(rig.world.robot(0).percept.group("proximity").raw[0]);
    }
    return out;
  };
  const auto a = readings(7), b = readings(7), c = readings(8);
  CHECK(a == b);
  CHECK(a != c);
  // Noise is on: the readings vary from tick to tick.
  CHECK(a[0] != a[1]);
  int equal = 0;
  for (std::size_t k = 0; k < a.size(); ++k) equal += a[k] == c[k];
  CHECK(equal == 0);
}

TEST_CASE("light: the identity table reads the irradiance", "[sensors]") {
  SECTION("ambient irradiance alone") {
    WorldDef def = worldDef();
    def.ambient_irradiance = 0.7;
    Rig rig(def);
    rig.add(lightProbe(), {0.5, 0.5, 0.0});
    const SensorGroup& g = rig.sense("light");
    CHECK_THAT(g.raw[0], WithinAbs(0.7, 1e-12));
    // Normalised over [0, 100]: 0.007.
    CHECK_THAT(g.value[0], WithinAbs(0.007, 1e-12));
  }
  SECTION("a light ahead, at 60 degrees and at 100 degrees (behind the sensor's plane)") {
    // In the sensor's plane (z 0.0329) at d = 0.2 with attenuation [1, 0, 1], intensity 2,
    // light ambient 0.3: att = 1 / (1 + 0.04) = 0.961538.
    //   0 deg:   att * (0.3 + 2 * 1)   = 2.211538
    //   60 deg:  att * (0.3 + 2 * 0.5) = 1.25
    //   100 deg: cos < 0, direct 0: att * 0.3 = 0.288462
    const double att = 1.0 / (1.0 + 0.04);
    const std::pair<double, double> cases[] = {
        {0.0, att * 2.3}, {60.0, att * 1.3}, {100.0, att * 0.3}};
    for (const auto& [deg, expected] : cases) {
      INFO("bearing " << deg << " deg");
      const double a = deg * kPi / 180;
      Rig rig(worldDef(1, 1, {},
                       {lightAt(0.5 + 0.2 * std::cos(a), 0.5 + 0.2 * std::sin(a), 0.0329, 2.0,
                                {1, 0, 1}, 0.3)}));
      rig.add(lightProbe(), {0.5, 0.5, 0.0});
      CHECK_THAT(rig.sense("light").raw[0], WithinAbs(expected, 1e-9));
    }
    CHECK_THAT(att * 2.3, WithinAbs(2.211538, 1e-6));
    CHECK_THAT(att * 1.3, WithinAbs(1.25, 1e-12));
  }
  SECTION("a light on the floor, below the sensor: direct scaled by d_h / d") {
    // Light 0.1 ahead at z 0, sensor at z 0.0329: d = sqrt(0.1^2 + 0.0329^2) = 0.1052730,
    // direct = 1 * 0.1 / d = 0.9499109, att = 1 / (1 + d^2) = 0.9890391: E = 0.9394990.
    Rig rig(worldDef(1, 1, {}, {lightAt(0.6, 0.5, 0.0, 1.0, {1, 0, 1})}));
    rig.add(lightProbe(), {0.5, 0.5, 0.0});
    CHECK_THAT(rig.sense("light").raw[0], WithinAbs(0.9394990, 1e-7));
  }
  SECTION("linear attenuation") {
    // [0.5, 2, 0] at d = 0.25 (in plane): att = 1 / (0.5 + 0.5) = 1, intensity 3: E = 3.
    Rig rig(worldDef(1, 1, {}, {lightAt(0.75, 0.5, 0.0329, 3.0, {0.5, 2, 0})}));
    rig.add(lightProbe(), {0.5, 0.5, 0.0});
    CHECK_THAT(rig.sense("light").raw[0], WithinAbs(3.0, 1e-12));
  }
  SECTION("several lights add up, with the background ambient") {
    // Ambient 0.5; light A ahead at 0.2 ([1, 0, 1], I 1): 1 / 1.04 = 0.961538;
    // light B at 90 deg, 0.1 away, ambient 0.2, ([1, 0, 0], I 5): direct 5 * cos 90 = 0, + 0.2;
    // light C behind-left at 135 deg, ambient 0.1: + 0.1.  E = 0.5 + 0.961538 + 0.2 + 0.1.
    WorldDef def = worldDef(
        1, 1, {},
        {lightAt(0.7, 0.5, 0.0329, 1.0, {1, 0, 1}), lightAt(0.5, 0.6, 0.0329, 5.0, {1, 0, 0}, 0.2),
         lightAt(0.4, 0.6, 0.0329, 5.0, {1, 0, 0}, 0.1)});
    def.ambient_irradiance = 0.5;
    Rig rig(def);
    rig.add(lightProbe(), {0.5, 0.5, 0.0});
    CHECK_THAT(rig.sense("light").raw[0], WithinAbs(0.5 + 1.0 / 1.04 + 0.2 + 0.1, 1e-9));
  }
}

TEST_CASE("light: a box between sensor and light blocks the direct term only", "[sensors]") {
  // Probe at (0.3, 0.5) facing the light at (0.7, 0.5) in its plane, intensity 1, no
  // attenuation, light ambient 0.25; background 0.5; a box at (0.5, 0.5) in between.
  //   occluded:      0.5 + 0.25          = 0.75
  //   not occluded:  0.5 + 0.25 + 1 * 1  = 1.75
  auto reading = [](bool with_box, bool occlusion) {
    WorldDef def = worldDef(1, 1, {}, {lightAt(0.7, 0.5, 0.0329, 1.0, {1, 0, 0}, 0.25)});
    if (with_box) def.boxes.push_back(boxAt(0.5, 0.5, 0.1, 0.1));
    def.ambient_irradiance = 0.5;
    Rig rig(def);
    rig.add(lightProbe(Json::parse("[[0, 0, 0], [100, 100, 0]]"), occlusion), {0.3, 0.5, 0.0});
    return rig.sense("light").raw[0];
  };
  CHECK_THAT(reading(true, true), WithinAbs(0.75, 1e-12));
  CHECK_THAT(reading(false, true), WithinAbs(1.75, 1e-12));
  SECTION("occlusion off in the model: not blocked") {
    CHECK_THAT(reading(true, false), WithinAbs(1.75, 1e-12));
  }
  SECTION("a box beside the line of sight does not block") {
    WorldDef def = worldDef(1, 1, {boxAt(0.5, 0.65, 0.1, 0.1)},
                            {lightAt(0.7, 0.5, 0.0329, 1.0, {1, 0, 0}, 0.25)});
    def.ambient_irradiance = 0.5;
    Rig rig(def);
    rig.add(lightProbe(), {0.3, 0.5, 0.0});
    CHECK_THAT(rig.sense("light").raw[0], WithinAbs(1.75, 1e-12));
  }
}

TEST_CASE("light: the e-puck R2022b table with ambient 1 and direct 0.5 reads 2047.5",
          "[sensors]") {
  // Table [1, 4095; 2, 0]: E = 1 + 0.5 = 1.5 -> 4095 * (1 - (1.5 - 1)) = 2047.5; normalised
  // (2047.5 - 4095) / (0 - 4095) = 0.5. E = 1 alone reads 4095 (normalised 0).
  const Json table = Json::parse("[[1, 4095, 0.01], [2, 0, 0.01]]");
  {
    WorldDef def = worldDef(1, 1, {}, {lightAt(0.8, 0.5, 0.0329, 0.5)});
    def.ambient_irradiance = 1.0;
    Rig rig(def);
    rig.add(lightProbe(table), {0.5, 0.5, 0.0});
    const SensorGroup& g = rig.sense("light");
    CHECK_THAT(g.raw[0], WithinAbs(2047.5, 1e-9));
    CHECK_THAT(g.value[0], WithinAbs(0.5, 1e-12));
  }
  {
    WorldDef def = worldDef();
    def.ambient_irradiance = 1.0;
    Rig rig(def);
    rig.add(lightProbe(table), {0.5, 0.5, 0.0});
    const SensorGroup& g = rig.sense("light");
    CHECK_THAT(g.raw[0], WithinAbs(4095, 1e-9));
    CHECK_THAT(g.value[0], WithinAbs(0.0, 1e-12));
  }
}

TEST_CASE("light occlusion agrees with an exact segment-box test", "[sensors]") {
  // segmentBlocked (which blocks the direct term) walks the box grid; compare it with a
  // separating-axis test of the segment against every box, over random worlds and segments.
  RandomStream rng(5, 0, 0, "occlusion-test");
  auto exact = [](double x0, double y0, double x1, double y1, const std::vector<Box>& boxes) {
    for (const Box& b : boxes) {
      const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
      const double ax = c * (x0 - b.x_m) + s * (y0 - b.y_m),
                   ay = -s * (x0 - b.x_m) + c * (y0 - b.y_m);
      const double bx = c * (x1 - b.x_m) + s * (y1 - b.y_m),
                   by = -s * (x1 - b.x_m) + c * (y1 - b.y_m);
      const double hx = 0.5 * b.size_x_m, hy = 0.5 * b.size_y_m;
      if (std::max(ax, bx) < -hx || std::min(ax, bx) > hx || std::max(ay, by) < -hy ||
          std::min(ay, by) > hy) {
        continue;
      }
      const double nx = ay - by, ny = bx - ax;  // normal of the segment
      if (std::abs(nx * ax + ny * ay) > hx * std::abs(nx) + hy * std::abs(ny)) continue;
      return true;
    }
    return false;
  };
  int blocked = 0, mismatches = 0;
  for (int trial = 0; trial < 100; ++trial) {
    WorldDef def = worldDef(2.0, 1.5);
    for (int i = 0; i < 1 + trial % 6; ++i) {
      def.boxes.push_back(boxAt(rng.uniform(0, 2), rng.uniform(0, 1.5), rng.uniform(0.02, 0.3), 0.1,
                                rng.uniform(-kPi, kPi)));
    }
    const World world(def);
    for (int q = 0; q < 100; ++q) {
      const double x0 = rng.uniform(0, 2), y0 = rng.uniform(0, 1.5);
      double x1 = rng.uniform(0, 2), y1 = rng.uniform(0, 1.5);
      if (q % 4 == 0) x1 = x0;  // vertical and horizontal segments too
      if (q % 4 == 1) y1 = y0;
      const bool got = world.segmentBlocked(x0, y0, x1, y1);
      blocked += got;
      if (got != exact(x0, y0, x1, y1, def.boxes)) {
        ++mismatches;
        UNSCOPED_INFO("segment (" << x0 << ", " << y0 << ") - (" << x1 << ", " << y1 << ")");
      }
    }
  }
  CHECK(mismatches == 0);
  CHECK(blocked > 1000);  // the sample exercises both answers
  CHECK(blocked < 9000);
}

TEST_CASE("light occlusion of offset sensors agrees with testing every box", "[sensors]") {
  // The world finds a robot's possible occluders through a per-light index (by direction from
  // the light, boxes inflated by the sensor offset); compare every reading with the direct term
  // summed over lights that segmentBlocked (itself checked against an exact test above) leaves
  // in sight. Sensors 0.03 m ahead of the robot's centre; lights in the sensors' plane, some on
  // a box or next to one, so that all the index's cases are exercised. Over 30 ticks (robots
  // drive up to 12 cm, into shadows and out):
  // a robot whose centre is cut off from a light by a box's core (the box shrunk by the sensor
  // offset) skips the per-sensor tests, and the box is kept as a hint for its next tick.
  RandomStream rng(7, 0, 0, "occluder-index-test");
  const Json model = oneSensorModel("light", "light", Json::parse("[[0, 0, 0], [100, 100, 0]]"),
                                    0.03, 0.0329, 0.002);
  int checked = 0, blocked_terms = 0, open_terms = 0, mismatches = 0;
  for (int trial = 0; trial < 60; ++trial) {
    WorldDef def = worldDef(2.0, 1.5);
    for (int i = 0; i < 1 + trial % 10; ++i) {
      def.boxes.push_back(boxAt(rng.uniform(0, 2), rng.uniform(0, 1.5), rng.uniform(0.02, 0.3), 0.1,
                                rng.uniform(-kPi, kPi)));
    }
    for (int l = 0; l < 1 + trial % 3; ++l) {
      double x = rng.uniform(0, 2), y = rng.uniform(0, 1.5);
      if (l == 0 && trial % 4 == 0) {  // on a box, or just beside one
        const Box& b = def.boxes[static_cast<std::size_t>(trial) % def.boxes.size()];
        x = b.x_m + (trial % 8 == 0 ? 0.0 : 0.6 * b.size_x_m);
        y = b.y_m;
      }
      def.lights.push_back(lightAt(x, y, 0.0329, 1.0));
    }
    Rig rig(def);
    std::vector<Pose> poses;
    for (int k = 0; k < 40; ++k) {
      const Pose pose{rng.uniform(0.05, 1.95), rng.uniform(0.05, 1.45), rng.uniform(-kPi, kPi)};
      try {
        rig.add(model, pose);
        poses.push_back(pose);
      } catch (const std::invalid_argument&) {
        // overlaps a box or another robot: skip it
      }
    }
    // Several ticks, the robots driving on, so that the hint kept from one tick to the next
    // (the box that cut a robot off last tick) is both kept and dropped.
    for (int tick = 0; tick < 30; ++tick) {
      rig.world.sense();
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const Pose& p = rig.world.robot(static_cast<int>(k)).pose;
        const double ax = std::cos(p.yaw_rad), ay = std::sin(p.yaw_rad);
        const double sx = p.x_m + 0.03 * ax, sy = p.y_m + 0.03 * ay;
        double expected = 0.0;
        for (const Light& light : def.lights) {
          const double lx = light.x_m - sx, ly = light.y_m - sy;
          const double d = std::sqrt(lx * lx + ly * ly);
          const double direct = d > 0 ? std::max(0.0, (ax * lx + ay * ly) / d) : 0.0;
          if (direct <= 0) continue;
          if (rig.world.segmentBlocked(sx, sy, light.x_m, light.y_m)) {
            ++blocked_terms;
          } else {
            ++open_terms;
            expected += direct;
          }
        }
        const double got = rig.world.robot(static_cast<int>(k)).percept.group("light").raw[0];
        ++checked;
        if (std::abs(got - expected) > 1e-9) {
          ++mismatches;
          UNSCOPED_INFO("trial " << trial << " tick " << tick << " robot " << k << ": " << got
                                 << " vs " << expected);
        }
      }
      rig.world.decide();
      // Straight on or turning (up to 4 mm per tick, as in any run).
      for (std::size_t k = 0; k < poses.size(); ++k) {
        rig.world.setCommand(static_cast<int>(k), {1.0, k % 3 == 0 ? 1.0 : -0.5});
      }
      rig.world.act();
    }
  }
  CHECK(mismatches == 0);
  CHECK(checked > 40000);
  CHECK(blocked_terms > 300);  // the sample exercises both answers
  CHECK(open_terms > 300);
}

TEST_CASE("proximity readings agree with casting every ray through the whole world", "[sensors]") {
  // Sensing gathers once per robot the boxes and robots its rays can reach and casts its eight
  // rays against those only (skipping the casts when there are none); castRay looks each ray up
  // in the grids on its own. e-pucks without noise crowded among boxes, over 30 ticks of
  // driving, so that rays hit walls, boxes and other robots, and many hit nothing.
  const RobotModel model = epuckWithoutNoise();
  const auto shared = std::make_shared<const RobotModel>(model);
  const SensorGroupModel& ir = *model.group("proximity");
  const double no_hit = ir.table.value().back();
  RandomStream rng(11, 0, 0, "proximity-gather-test");
  int checked = 0, hits = 0, mismatches = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Box> boxes;
    for (int b = 0; b < 2 + trial % 4; ++b) {
      boxes.push_back(boxAt(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0.02, 0.2),
                            rng.uniform(0.02, 0.1), rng.uniform(-kPi, kPi)));
    }
    Rig rig(worldDef(1.0, 1.0, boxes));
    int robots = 0;
    for (int k = 0; k < 60; ++k) {
      const Pose pose{rng.uniform(0.04, 0.96), rng.uniform(0.04, 0.96), rng.uniform(-kPi, kPi)};
      try {
        rig.world.addRobot(shared, pose, idleController());
        ++robots;
      } catch (const std::invalid_argument&) {
        // overlaps a box or another robot: skip it
      }
    }
    for (int tick = 0; tick < 30; ++tick) {
      rig.world.sense();
      for (int i = 0; i < robots; ++i) {
        const RobotState& r = rig.world.robot(i);
        const SensorGroup& got = r.percept.group("proximity");
        for (std::size_t n = 0; n < ir.sensors.size(); ++n) {
          const SensorPose& sp = ir.sensors[n];
          const double c = std::cos(r.pose.yaw_rad), s = std::sin(r.pose.yaw_rad);
          const double elevation_rad = ir.number("elevation_rad", 0.0);
          const double h = rig.world.castRay(
              r.pose.x_m + c * sp.x_m - s * sp.y_m, r.pose.y_m + s * sp.x_m + c * sp.y_m,
              r.pose.yaw_rad + sp.yaw_rad, ir.rayLength_m() * std::cos(elevation_rad), sp.z_m,
              elevation_rad, i);
          const double slant = std::min(h / std::cos(elevation_rad), ir.rayLength_m());
          const double expected = ir.table.at(slant).value;
          ++checked;
          if (expected != no_hit) ++hits;
          if (std::abs(got.raw[n] - expected) > 1e-6) {
            ++mismatches;
            UNSCOPED_INFO("trial " << trial << " tick " << tick << " robot " << i << " sensor " << n
                                   << ": " << got.raw[n] << " vs " << expected);
          }
        }
      }
      rig.world.decide();
      for (int i = 0; i < robots; ++i) rig.world.setCommand(i, {1.0, i % 3 == 0 ? 1.0 : -0.5});
      rig.world.act();
    }
  }
  CHECK(mismatches == 0);
  CHECK(checked > 100000);
  CHECK(hits > 10000);  // the sample exercises both answers
  CHECK(checked - hits > 10000);
}

TEST_CASE("every robot's readings are where its percept reads them, after refused robots too",
          "[sensors]") {
  // The world keeps each robot's per-sensor lists (readings and sensor poses) in one run of its
  // store (PerSensor's memory resource), and takes back what a refused robot took. The same
  // e-pucks (with noise) sensed in a world where every third robot followed a refused one, and
  // in one without the refused robots: the same readings, bit for bit, each list in storage of
  // its own, a robot's lists one after the other, and the poses of the model.
  const auto model =
      makeModel(loadJsonFile(std::string(VEHICLES_SOURCE_DIR) + "/configs/robots/epuck.json"));
  WorldDef def = worldDef(2.0, 2.0, {boxAt(1.0, 1.7, 0.2, 0.05)});
  def.lights.push_back(lightAt(0.3, 0.3, 0.1, 0.02, {0, 0, 1}));
  def.seed = 5;
  const auto at = [](int k) {
    return Pose{0.12 + 0.09 * (k % 20), 0.12 + 0.3 * (k / 20), 0.1 * k};
  };
  World plain(def), refusing(def);
  int refused = 0;
  for (int k = 0; k < 100; ++k) {
    plain.addRobot(model, at(k), idleController());
    refusing.addRobot(model, at(k), idleController());
    if (k % 3 == 0) {
      try {
        refusing.addRobot(model, {at(k).x_m + 0.01, at(k).y_m, 0.0}, idleController());
      } catch (const std::invalid_argument&) {
        ++refused;
      }
    }
  }
  REQUIRE(refused == 34);
  REQUIRE(plain.robotCount() == 100);
  REQUIRE(refusing.robotCount() == 100);
  const Percept before = refusing.robot(7).percept;  // a copy owns its values
  std::vector<std::pair<const double*, const double*>> ranges;
  int differing = 0, adjacent = 0, compared = 0;
  for (int tick = 0; tick < 3; ++tick) {
    plain.step();
    refusing.step();
    ranges.clear();
    for (int i = 0; i < 100; ++i) {
      for (const auto& [name, g] : refusing.robot(i).percept.groups) {
        const SensorGroup& p = plain.robot(i).percept.group(name);
        const double* last_end = nullptr;
        for (const PerSensor* r : {&g.value, &g.raw, &g.x_m, &g.y_m, &g.yaw_rad}) {
          adjacent += r->data() == last_end;
          last_end = r->data() + r->size();
          ranges.emplace_back(r->data(), r->data() + r->size());
        }
        for (std::size_t n = 0; n < g.size(); ++n) {
          ++compared;
          differing += g.raw[n] != p.raw[n] || g.value[n] != p.value[n];
        }
      }
    }
  }
  for (const SensorGroupModel& g : model->groups) {
    const SensorGroup& got = refusing.robot(99).percept.group(Symbol(g.name));
    for (std::size_t n = 0; n < g.sensors.size(); ++n) {
      CHECK(got.x_m[n] == g.sensors[n].x_m);
      CHECK(got.y_m[n] == g.sensors[n].y_m);
      CHECK(got.yaw_rad[n] == g.sensors[n].yaw_rad);
    }
  }
  CHECK(compared == 3 * 100 * 16);
  CHECK(differing == 0);
  CHECK(adjacent == 3 * 100 * 2 * 4);  // each group's five lists in a row
  std::sort(ranges.begin(), ranges.end());
  int overlapping = 0;
  for (std::size_t k = 1; k < ranges.size(); ++k)
    overlapping += ranges[k].first < ranges[k - 1].second;
  CHECK(overlapping == 0);
  // The copy kept the values of before the first step (the light reads dark, not 0).
  for (double v : before.group("light").raw) CHECK(v == model->group("light")->raw_none);
  CHECK(refusing.robot(7).percept.group("light").raw != before.group("light").raw);
}
