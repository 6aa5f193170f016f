// Scenario files: the seeded generator (reproducible, clear of everything), the exact JSON round
// trip, errors with JSON pointers, the shipped examples and validateFile on every config.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "sim_support.h"
#include "vehicles/core/errors.h"
#include "vehicles/sim/documents.h"
#include "vehicles/sim/scenario.h"

using namespace vehicles;
using namespace vehicles::sim;
using namespace vehicles::simtest;
using Catch::Contains;
using Catch::Matchers::WithinAbs;
namespace fs = std::filesystem;

namespace {

const std::string kEpuck = kSource + "/configs/robots/epuck.json";

// A 1 m arena with a generator: 10 robots, 3 boxes (0.12 x 0.06, random yaw), 2 lights.
Json generated(std::uint64_t seed) {
  Json doc = Json::parse(R"({
    "arena": {"width_m": 1.0, "height_m": 0.8},
    "generate": {"robots": 10, "boxes": 3, "lights": 2, "clearance_m": 0.05,
                 "wall_clearance_m": 0.04,
                 "box": {"size_x_m": 0.12, "size_y_m": 0.06, "height_m": 0.1},
                 "light": {"z_m": 0.05, "intensity": 2, "attenuation": [1, 0, 1]}}})");
  doc["seed"] = seed;
  doc["robot"] = kEpuck;
  doc["vehicle"] = Json::parse(kIdleController);
  return doc;
}

ConfigError scenarioError(const std::string& text) {
  try {
    const Scenario s = scenarioFromJson(Json::parse(text), kInlineFile);
    buildWorld(s, registry());
  } catch (const ConfigError& e) {
    return e;
  }
  FAIL("no ConfigError for " << text);
  throw std::logic_error("unreachable");
}

void checkSameWorld(const WorldDef& a, const WorldDef& b) {
  CHECK(a.width_m == b.width_m);
  CHECK(a.height_m == b.height_m);
  CHECK(a.wall_height_m == b.wall_height_m);
  CHECK(a.ambient_irradiance == b.ambient_irradiance);
  CHECK(a.dt_s == b.dt_s);
  CHECK(a.seed == b.seed);
  CHECK(a.threads == b.threads);
  CHECK(a.boxes == b.boxes);
  CHECK(a.lights == b.lights);
  CHECK(a.floor == b.floor);
}

}  // namespace

TEST_CASE("scenario generator: the same seed gives the same placements, bit for bit",
          "[scenario]") {
  const Scenario a = scenarioFromJson(generated(7), kInlineFile);
  const Scenario b = scenarioFromJson(generated(7), kInlineFile);
  REQUIRE(a.robots.size() == 10);
  REQUIRE(a.world.boxes.size() == 3);
  REQUIRE(a.world.lights.size() == 2);
  REQUIRE(b.robots.size() == 10);
  for (std::size_t i = 0; i < a.robots.size(); ++i) CHECK(a.robots[i].pose == b.robots[i].pose);
  CHECK(a.world.boxes == b.world.boxes);
  CHECK(a.world.lights == b.world.lights);
  // Generated objects copy the templates: box size, light settings, robot model and vehicle.
  for (const Box& box : a.world.boxes) {
    CHECK(box.size_x_m == 0.12);
    CHECK(box.size_y_m == 0.06);
  }
  for (const Light& l : a.world.lights) {
    CHECK(l.z_m == 0.05);
    CHECK(l.intensity == 2);
    CHECK(l.attenuation == std::array<double, 3>{1, 0, 1});
  }
  for (const RobotSpec& r : a.robots) {
    CHECK(fs::path(r.model).filename() == "epuck.json");
    CHECK(r.vehicle_json == Json::parse(kIdleController));
  }

  SECTION("a different seed (in the file or overridden) gives different placements") {
    const Scenario c = scenarioFromJson(generated(8), kInlineFile);
    const Scenario d = scenarioFromJson(generated(7), kInlineFile, 8);
    CHECK(d.world.seed == 8);
    REQUIRE(c.robots.size() == 10);
    for (std::size_t i = 0; i < a.robots.size(); ++i) {
      CHECK(a.robots[i].pose != c.robots[i].pose);
      CHECK(c.robots[i].pose == d.robots[i].pose);
    }
    CHECK(a.world.boxes != c.world.boxes);
    CHECK(a.world.lights != c.world.lights);
    CHECK(c.world.boxes == d.world.boxes);
  }
}

TEST_CASE("scenario generator: no overlaps, clearances respected", "[scenario]") {
  // Robot radius r = 0.037 (the default robot_radius_m), clearance c = 0.05, walls 0.04.
  const double r = 0.037, c = 0.05, wc = 0.04;
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    INFO("seed " << seed);
    const Scenario s = scenarioFromJson(generated(seed), kInlineFile);
    const WorldDef& w = s.world;
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      const Pose& p = s.robots[i].pose;
      CHECK(p.x_m >= r + wc);
      CHECK(p.y_m >= r + wc);
      CHECK(p.x_m <= w.width_m - r - wc);
      CHECK(p.y_m <= w.height_m - r - wc);
      for (std::size_t j = i + 1; j < s.robots.size(); ++j) {
        const Pose& q = s.robots[j].pose;
        CHECK(std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) > 2 * r + c);
      }
      for (const Box& b : w.boxes) CHECK(pointBoxDistance(p.x_m, p.y_m, b) > r + c);
    }
    for (std::size_t i = 0; i < w.boxes.size(); ++i) {
      const Box& b = w.boxes[i];
      // Circumscribed radius of a 0.12 x 0.06 box: 0.5 * sqrt(0.12^2 + 0.06^2) = 0.0670820.
      const double br = 0.5 * std::hypot(0.12, 0.06);
      CHECK(b.x_m >= br + wc);
      CHECK(b.y_m >= br + wc);
      CHECK(b.x_m <= w.width_m - br - wc);
      CHECK(b.y_m <= w.height_m - br - wc);
      for (std::size_t j = i + 1; j < w.boxes.size(); ++j) {
        CHECK(std::hypot(b.x_m - w.boxes[j].x_m, b.y_m - w.boxes[j].y_m) > 2 * br + c);
      }
    }
    for (const Light& l : w.lights) {
      CHECK(l.x_m >= wc);
      CHECK(l.y_m >= wc);
      CHECK(l.x_m <= w.width_m - wc);
      CHECK(l.y_m <= w.height_m - wc);
      for (const Box& b : w.boxes) CHECK(pointBoxDistance(l.x_m, l.y_m, b) > c);
    }
    // The world accepts every robot (addRobot rejects overlaps).
    const World world = buildWorld(s, registry());
    CHECK(world.robotCount() == 10);
  }
}

TEST_CASE("scenario round trip: scenarioToJson then scenarioFromJson gives the same world",
          "[scenario]") {
  Json doc = generated(3);
  doc["ambient_irradiance"] = 1.0;
  doc["dt_s"] = 0.016;
  doc["duration_s"] = 12.5;
  doc["boxes"] = Json::parse(R"([{"x_m": 0.5, "y_m": 0.4, "yaw_rad": 0.1, "size_x_m": 0.1,
                                  "size_y_m": 0.2, "height_m": 0.03}])");
  doc["lights"] = Json::parse(R"([{"x_m": 0.1, "y_m": 0.1, "intensity": 0.3}])");
  doc["floor"] = Json::parse(R"({"grey": 0.9, "patches": [
    {"x_m": 0.3, "y_m": 0.3, "radius_m": 0.05, "grey": 0.1},
    {"x_m": 0.6, "y_m": 0.2, "size_x_m": 0.2, "size_y_m": 0.1, "yaw_rad": 0.4, "grey": 0.5}]})");
  const Scenario s = scenarioFromJson(doc, kInlineFile);
  REQUIRE(s.robots.size() == 10);
  REQUIRE(s.world.floor.patches.size() == 2);
  REQUIRE(s.world.boxes.size() == 4);

  auto checkSame = [&](const Scenario& t) {
    checkSameWorld(s.world, t.world);
    CHECK(t.duration_s == s.duration_s);
    REQUIRE(t.robots.size() == s.robots.size());
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      CHECK(t.robots[i].pose == s.robots[i].pose);
      CHECK(fs::weakly_canonical(t.robots[i].model) == fs::weakly_canonical(s.robots[i].model));
      CHECK(t.robots[i].vehicle_json == s.robots[i].vehicle_json);
    }
    // Built worlds: the same robots in the same places.
    const World wa = buildWorld(s, registry());
    const World wb = buildWorld(t, registry());
    REQUIRE(wa.robotCount() == wb.robotCount());
    for (int i = 0; i < static_cast<int>(wa.robotCount()); ++i) {
      CHECK(wa.robot(i).pose == wb.robot(i).pose);
      CHECK(wa.robot(i).model->name == wb.robot(i).model->name);
    }
    checkSameWorld(wa.def(), wb.def());
  };

  SECTION("absolute paths, through text") {
    const Json out = scenarioToJson(s);
    CHECK_FALSE(out.contains("generate"));
    checkSame(scenarioFromJson(Json::parse(out.dump()), kInlineFile));
  }
  SECTION("paths relative to the file's directory") {
    const std::string dir = kSource + "/configs/examples";
    const Json out = scenarioToJson(s, dir);
    CHECK(out["robots"][0]["robot"] == "../robots/epuck.json");
    checkSame(scenarioFromJson(Json::parse(out.dump(2)), dir + "/round_trip.json"));
  }
}

TEST_CASE("scenario generator: a crowded arena is a ConfigError at /generate", "[scenario]") {
  // 0.3 m x 0.3 m with wall clearance 0.05: centres within 0.126 x 0.126 m, yet 20 robots need
  // 0.124 m between centres; at most 4 fit.
  Json doc = Json::parse(R"({"arena": {"width_m": 0.3, "height_m": 0.3},
      "generate": {"robots": 20, "clearance_m": 0.05}})");
  doc["robot"] = kEpuck;
  doc["vehicle"] = Json::parse(kIdleController);
  try {
    scenarioFromJson(doc, kInlineFile);
    FAIL("no error for a crowded arena");
  } catch (const ConfigError& e) {
    CHECK(e.pointer() == "/generate");
    CHECK(e.file() == kInlineFile);
    CHECK_THAT(e.found(), Contains("cannot place robot"));
    CHECK_THAT(e.found(), Contains("too crowded"));
  }
  // generate() itself throws std::runtime_error.
  GeneratorDef gen;
  gen.robots = 20;
  WorldDef w = worldDef(0.3, 0.3);
  std::vector<RobotSpec> robots;
  CHECK_THROWS_AS(generate(gen, 1, w, robots, RobotSpec{}, 0.037), std::runtime_error);
}

TEST_CASE("scenario errors carry JSON pointers", "[scenario]") {
  SECTION("an unknown key, with a suggestion") {
    const ConfigError e = scenarioError(R"({"arena": {"width_m": 1}, "lihgts": []})");
    CHECK(e.pointer() == "/lihgts");
    CHECK(e.file() == kInlineFile);
    CHECK_THAT(e.found(), Contains("did you mean \"lights\""));
  }
  SECTION("an unknown key in the arena") {
    const ConfigError e = scenarioError(R"({"arena": {"width_m": 1, "hieght_m": 1}})");
    CHECK(e.pointer() == "/arena/hieght_m");
    CHECK_THAT(e.found(), Contains("did you mean \"height_m\""));
  }
  SECTION("a missing arena") {
    const ConfigError e = scenarioError(R"({"lights": []})");
    CHECK(e.pointer() == "/arena");
    CHECK(e.found() == "no such key");
  }
  SECTION("attenuation [0, 0, 0]") {
    const ConfigError e = scenarioError(
        R"({"arena": {}, "lights": [{"x_m": 0.5, "y_m": 0.5}, {"x_m": 0.5, "y_m": 0.5,
            "attenuation": [0, 0, 0]}]})");
    CHECK(e.pointer() == "/lights/1/attenuation");
  }
  SECTION("a box centred outside the arena (a slip of units: it would touch nothing)") {
    const ConfigError e = scenarioError(
        R"({"arena": {"width_m": 2, "height_m": 1}, "boxes": [{"x_m": 2, "y_m": 0.5},
            {"x_m": 0.5, "y_m": 50}]})");
    CHECK(e.pointer() == "/boxes/1/y_m");
    CHECK_THAT(e.expected(), Contains("[0, 1]"));
  }
  SECTION("a box without a position") {
    const ConfigError e = scenarioError(R"({"arena": {}, "boxes": [{"x_m": 0.5}]})");
    CHECK(e.pointer() == "/boxes/0/y_m");
  }
  SECTION("a robot overlapping a box") {
    // Box 0.1 x 0.1 at (0.5, 0.5); robot 1 at (0.52, 0.5) sits inside it.
    Json doc = Json::parse(R"({"arena": {}, "boxes": [{"x_m": 0.5, "y_m": 0.5}],
        "robots": [{"x_m": 0.2, "y_m": 0.2}, {"x_m": 0.52, "y_m": 0.5}]})");
    doc["robot"] = kEpuck;
    doc["vehicle"] = Json::parse(kIdleController);
    const ConfigError e = scenarioError(doc.dump());
    CHECK(e.pointer() == "/robots/1");
    CHECK_THAT(e.found(), Contains("overlaps"));
  }
  SECTION("a robot outside the walls") {
    Json doc = Json::parse(R"({"arena": {}, "robots": [{"x_m": 0.02, "y_m": 0.5}]})");
    doc["robot"] = kEpuck;
    doc["vehicle"] = Json::parse(kIdleController);
    CHECK(scenarioError(doc.dump()).pointer() == "/robots/0");
  }
  SECTION("a robot without a vehicle") {
    Json doc = Json::parse(R"({"arena": {}, "robots": [{"x_m": 0.5, "y_m": 0.5}]})");
    doc["robot"] = kEpuck;
    CHECK(scenarioError(doc.dump()).pointer() == "/robots/0");
  }
}

TEST_CASE("scenario: the braitenberg_2b example builds one robot and one light", "[scenario]") {
  const std::string path = kSource + "/configs/examples/braitenberg_2b.json";
  const Scenario s = loadScenario(path);
  CHECK(s.file == path);
  CHECK(s.duration_s == 30);
  CHECK(s.world.seed == 1);
  CHECK(s.world.ambient_irradiance == 1.0);
  REQUIRE(s.world.lights.size() == 1);
  CHECK(s.world.lights[0].x_m == 0.5);
  CHECK(s.world.lights[0].intensity == 0.01);
  CHECK(s.world.lights[0].attenuation == std::array<double, 3>{0, 0, 1});
  REQUIRE(s.robots.size() == 1);
  CHECK(fs::path(s.robots[0].vehicle).filename() == "aggression_2b.json");
  World world = buildWorld(s, registry());
  REQUIRE(world.robotCount() == 1);
  CHECK(world.def().lights.size() == 1);
  CHECK(world.robot(0).pose == Pose{0.25, 0.35, 0.5});
  CHECK(world.robot(0).model->name == "e-puck");
  // Overrides of seed and duration, within the ranges of the fields they replace.
  const Scenario o = loadScenario(path, 99, 2.0);
  CHECK(o.world.seed == 99);
  CHECK(o.duration_s == 2.0);
  const std::uint64_t max_seed = std::uint64_t{1} << 53;
  CHECK(loadScenario(path, max_seed, 0.0).world.seed == max_seed);
  CHECK(loadScenario(path, 1, 1e9).duration_s == 1e9);
  CHECK_THROWS_AS(loadScenario(path, max_seed + 1), std::invalid_argument);
  CHECK_THROWS_AS(loadScenario(path, {}, std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(loadScenario(path, {}, 1e300), std::invalid_argument);
  CHECK_THROWS_AS(loadScenario(path, {}, -1e-9), std::invalid_argument);
  // It runs.
  world.step();
  CHECK(world.tick() == 1);
}

TEST_CASE("validateFile accepts every shipped config and documentKind names its kind",
          "[scenario]") {
  const Registry& reg = registry();
  const std::pair<const char*, DocumentKind> folders[] = {{"robots", DocumentKind::RobotModel},
                                                          {"vehicles", DocumentKind::Vehicle},
                                                          {"percepts", DocumentKind::PerceptScript},
                                                          {"examples", DocumentKind::Scenario}};
  int count = 0;
  for (const auto& [folder, kind] : folders) {
    int in_folder = 0;
    for (const auto& entry : fs::directory_iterator(fs::path(kSource) / "configs" / folder)) {
      if (entry.path().extension() != ".json") continue;
      const std::string path = entry.path().string();
      INFO(path);
      const Json doc = loadJsonFile(path);
      DocumentKind expected = kind;
      // A bare controller is accepted wherever a vehicle is.
      if (kind == DocumentKind::Vehicle && !doc.contains("controller")) {
        expected = DocumentKind::Controller;
      }
      CHECK(documentKind(doc, path) == expected);
      std::string summary;
      CHECK_NOTHROW(summary = validateFile(path, reg));
      CHECK_FALSE(summary.empty());
      ++in_folder;
    }
    INFO(folder);
    CHECK(in_folder >= 1);
    count += in_folder;
  }
  CHECK(count >= 8);
  // Summaries name the kind.
  CHECK_THAT(validateFile(kSource + "/configs/examples/braitenberg_2b.json", reg),
             Contains("scenario, 1 robots, 0 boxes, 1 lights"));
  CHECK_THAT(validateFile(kEpuck, reg), Contains("robot model \"e-puck\""));
  CHECK_THAT(validateFile(kEpuck, reg), Contains("proximity[8]"));
}

TEST_CASE("documentKind recognises each kind by its keys and rejects the rest", "[scenario]") {
  CHECK(documentKind(Json::parse(R"({"arena": {}})"), "") == DocumentKind::Scenario);
  CHECK(documentKind(Json::parse(R"({"controller": {}})"), "") == DocumentKind::Vehicle);
  CHECK(documentKind(Json::parse(kIdleController), "") == DocumentKind::Controller);
  CHECK(documentKind(Json::parse(R"({"ticks": []})"), "") == DocumentKind::PerceptScript);
  CHECK(documentKind(Json::parse(R"({"sensors": {}})"), "") == DocumentKind::RobotModel);
  try {
    documentKind(Json::parse(R"({"foo": 1})"), "x.json");
    FAIL("no error for an unknown document");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "x.json");
    CHECK(e.pointer().empty());
  }
  CHECK_THROWS_AS(documentKind(Json::parse("[1, 2]"), ""), ConfigError);
}

TEST_CASE("scenario generator: generated boxes keep clear of the explicit robots", "[scenario]") {
  // 16 explicit robots on a 4 x 4 grid (pitch 0.23 m from 0.15) and 5 generated boxes
  // (0.1 x 0.1): each box must keep r + c = 0.037 + 0.05 = 0.087 from every robot centre, as
  // the generated robots keep from boxes; the world must then build.
  Json doc = Json::parse(R"({"arena": {"width_m": 1, "height_m": 1}, "seed": 0,
      "generate": {"boxes": 5, "clearance_m": 0.05}})");
  doc["robot"] = kEpuck;
  doc["vehicle"] = Json::parse(kIdleController);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j)
      doc["robots"].push_back({{"x_m", 0.15 + 0.23 * i}, {"y_m", 0.15 + 0.23 * j}});
  }
  for (const std::uint64_t seed : {0u, 1u, 2u}) {
    INFO("seed " << seed);
    Scenario s;
    try {
      s = scenarioFromJson(doc, kInlineFile, seed);
    } catch (const ConfigError& e) {
      // Too crowded is an acceptable answer; overlapping is not.
      CHECK(e.pointer() == "/generate");
      continue;
    }
    REQUIRE(s.robots.size() == 16);
    int too_close = 0;
    double nearest = 1e9;
    for (const Box& b : s.world.boxes) {
      for (const RobotSpec& r : s.robots) {
        const double d = pointBoxDistance(r.pose.x_m, r.pose.y_m, b);
        nearest = std::min(nearest, d);
        too_close += d <= 0.037 + 0.05;
      }
    }
    INFO("nearest robot centre to a generated box: " << nearest << " m");
    CHECK(too_close == 0);
    CHECK_NOTHROW(buildWorld(s, registry()));
  }
}

TEST_CASE("scenario generator: fewer robots give the same world with the later robots removed",
          "[scenario]") {
  const Scenario ten = scenarioFromJson(generated(11), kInlineFile);
  Json doc = generated(11);
  doc["generate"]["robots"] = 3;
  const Scenario three = scenarioFromJson(doc, kInlineFile);
  checkSameWorld(ten.world, three.world);
  REQUIRE(three.robots.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) CHECK(three.robots[i].pose == ten.robots[i].pose);
}

TEST_CASE("scenario: world_seed places the objects, seed alone drives the noise", "[scenario]") {
  Json doc = generated(5);
  doc["world_seed"] = 40;
  const Scenario a = scenarioFromJson(doc, kInlineFile);
  const Scenario b = scenarioFromJson(doc, kInlineFile, 6);  // another run seed, same world
  const Scenario c = scenarioFromJson(generated(40), kInlineFile);
  CHECK(a.world_seed == 40);
  CHECK(a.world.seed == 5);
  CHECK(b.world.seed == 6);
  CHECK(a.world.boxes == b.world.boxes);
  CHECK(a.world.boxes == c.world.boxes);
  CHECK(a.world.lights == c.world.lights);
  REQUIRE(a.robots.size() == c.robots.size());
  for (std::size_t i = 0; i < a.robots.size(); ++i) CHECK(a.robots[i].pose == c.robots[i].pose);
  // Without world_seed the seed places them, and saving writes the world seed explicitly.
  const Scenario d = scenarioFromJson(generated(5), kInlineFile);
  CHECK(d.world_seed == 5);
  CHECK(scenarioToJson(a)["world_seed"] == 40);
}

TEST_CASE("scenario: an inline robot model works like its file and errors point into it",
          "[scenario]") {
  Json doc = generated(2);
  Json model = loadJsonFile(kEpuck);
  model["radio"]["range_m"] = 0.25;
  doc["robot"] = model;
  const Scenario s = scenarioFromJson(doc, kInlineFile);
  const World w = buildWorld(s, registry());
  REQUIRE(w.robotCount() == 10);
  CHECK(w.robot(0).model->radio.range_m == 0.25);
  // All ten robots share one parsed model.
  CHECK(w.robot(0).model == w.robot(9).model);
  // The round trip keeps it inline.
  const Scenario t = scenarioFromJson(Json::parse(scenarioToJson(s).dump()), kInlineFile);
  CHECK(buildWorld(t, registry()).robot(3).model->radio.range_m == 0.25);

  doc["robot"]["radio"]["range_m"] = "far";
  try {
    buildWorld(scenarioFromJson(doc, kInlineFile), registry());
    FAIL("no error for a bad inline model");
  } catch (const ConfigError& e) {
    CHECK(e.file() == kInlineFile);
    CHECK(e.pointer() == "/robot/radio/range_m");
  }
  doc["robot"] = 3;
  try {
    scenarioFromJson(doc, kInlineFile);
    FAIL("no error for a robot that is a number");
  } catch (const ConfigError& e) {
    CHECK(e.pointer() == "/robot");
  }
}

TEST_CASE("scenario: errors in an inline vehicle point into the scenario", "[scenario]") {
  // (they pointed into the vehicle, "/arbiter/type", which names nothing in the scenario file)
  Json doc = generated(2);
  doc["vehicle"]["arbiter"] = {{"type", "cruse"}};
  ConfigError e = scenarioError(doc.dump());
  CHECK(e.file() == kInlineFile);
  CHECK(e.pointer() == "/vehicle/arbiter/type");
  CHECK_THAT(e.what(), Catch::Contains("did you mean \"cruise\""));

  // A robot's own inline vehicle, and the robot model an inline vehicle names.
  doc = generated(2);
  doc.erase("generate");
  doc["robots"] = Json::parse(R"([{"x_m": 0.5, "y_m": 0.4},
    {"x_m": 0.2, "y_m": 0.2, "vehicle": {"controller": {"arbiter": "c"}}}])");
  e = scenarioError(doc.dump());
  CHECK(e.pointer() == "/robots/1/vehicle/controller/arbiter");
  doc["robots"][1]["vehicle"] = Json::parse(kIdleController);
  doc["robots"][1]["vehicle"] = {{"robot", "missing.json"},
                                 {"controller", doc["robots"][1]["vehicle"]}};
  doc.erase("robot");
  e = scenarioError(doc.dump());
  CHECK(e.pointer() == "/robots/0");  // the first robot has no model at all
  doc["robots"].erase(0);
  e = scenarioError(doc.dump());
  CHECK(e.pointer() == "/robots/0/vehicle/robot");
  CHECK_THAT(e.what(), Catch::Contains("missing.json"));
}

namespace {

// FNV-1a over the bytes of the given doubles, continuing from h.
std::uint64_t fnv(std::uint64_t h, std::initializer_list<double> values) {
  for (double v : values) {
    unsigned char bytes[sizeof v];
    std::memcpy(bytes, &v, sizeof v);
    for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
  }
  return h;
}

// A crowded 3 x 2.5 m arena: 2 explicit boxes (one turned) and 3 explicit robots, then 3
// generated lights, 70 boxes of random yaw and 400 robots, so that many draws are rejected
// against walls, boxes, lights and robots.
Json crowded(std::uint64_t seed) {
  Json doc = Json::parse(R"({
    "arena": {"width_m": 3.0, "height_m": 2.5},
    "boxes": [{"x_m": 1.0, "y_m": 1.0, "size_x_m": 0.4, "size_y_m": 0.05, "yaw_rad": 0.7},
              {"x_m": 2.2, "y_m": 0.6, "size_x_m": 0.3, "size_y_m": 0.3}],
    "robots": [{"x_m": 0.5, "y_m": 0.5}, {"x_m": 0.62, "y_m": 0.5}, {"x_m": 2.7, "y_m": 2.2}],
    "generate": {"robots": 400, "boxes": 70, "lights": 3, "clearance_m": 0.02,
                 "wall_clearance_m": 0.03,
                 "box": {"size_x_m": 0.12, "size_y_m": 0.05}}})");
  doc["seed"] = seed;
  doc["robot"] = kEpuck;
  doc["vehicle"] = Json::parse(kIdleController);
  return doc;
}

std::uint64_t placementHash(const Scenario& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const Light& l : s.world.lights) h = fnv(h, {l.x_m, l.y_m});
  for (const Box& b : s.world.boxes) h = fnv(h, {b.x_m, b.y_m, b.yaw_rad});
  for (const RobotSpec& r : s.robots) h = fnv(h, {r.pose.x_m, r.pose.y_m, r.pose.yaw_rad});
  return h;
}

}  // namespace

TEST_CASE("scenario generator: crowded worlds keep their placements and every clearance",
          "[scenario]") {
  const double r = 0.037, c = 0.02, wc = 0.03;
  // Committed values, from the generator that tested every draw against every object placed
  // before it (b71746c); they change only when the generated worlds change on purpose.
  const std::pair<std::uint64_t, std::uint64_t> expected[] = {{1, 0x46dba7e732f42f69ull},
                                                              {2, 0xde220bb7332b9cbfull}};
  for (const auto& [seed, hash] : expected) {
    INFO("seed " << seed);
    const Scenario s = scenarioFromJson(crowded(seed), kInlineFile);
    REQUIRE(s.robots.size() == 403);
    REQUIRE(s.world.boxes.size() == 72);
    REQUIRE(s.world.lights.size() == 3);
    CHECK(placementHash(s) == hash);
    // Every pair, the slow way.
    int violations = 0;
    for (std::size_t i = 3; i < s.robots.size(); ++i) {
      const Pose& p = s.robots[i].pose;
      violations +=
          !(p.x_m >= r + wc && p.y_m >= r + wc && p.x_m <= 3.0 - r - wc && p.y_m <= 2.5 - r - wc);
      for (std::size_t j = 0; j < i; ++j) {
        const Pose& q = s.robots[j].pose;
        violations += std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) <= 2 * r + c;
      }
      for (const Box& b : s.world.boxes) violations += pointBoxDistance(p.x_m, p.y_m, b) <= r + c;
    }
    for (std::size_t i = 2; i < s.world.boxes.size(); ++i) {
      const Box& b = s.world.boxes[i];
      const double br = 0.5 * std::hypot(b.size_x_m, b.size_y_m);
      for (std::size_t j = 0; j < i; ++j) {
        const Box& o = s.world.boxes[j];
        violations += std::hypot(o.x_m - b.x_m, o.y_m - b.y_m) <=
                      br + 0.5 * std::hypot(o.size_x_m, o.size_y_m) + c;
      }
      for (const Light& l : s.world.lights) violations += pointBoxDistance(l.x_m, l.y_m, b) <= c;
      for (std::size_t k = 0; k < 3; ++k) {
        const Pose& p = s.robots[k].pose;
        violations += pointBoxDistance(p.x_m, p.y_m, b) <= r + c;
      }
    }
    for (const Light& l : s.world.lights) {
      for (std::size_t k = 0; k < 2; ++k)
        violations += pointBoxDistance(l.x_m, l.y_m, s.world.boxes[k]) <= c;
    }
    CHECK(violations == 0);
  }
}

TEST_CASE("scenario: a large sparse arena costs what its contents do", "[scenario]") {
  // The grids were sized by the arena's area: 10^4 m asked for 2.5e9 cells and died of
  // std::bad_alloc; now their cells grow with the arena when it holds little.
  for (double side_m : {1e4, 1e6}) {
    INFO("arena " << side_m << " m");
    Json doc = generated(5);
    doc["arena"] = {{"width_m", side_m}, {"height_m", side_m}};
    doc["vehicle"] =
        Json::parse(R"({"behaviors": {"c": {"type": "cruise", "speed": 1}}, "arbiter": "c"})");
    World world = buildWorld(scenarioFromJson(doc, kInlineFile), registry());
    REQUIRE(world.robotCount() == 10);
    for (int k = 0; k < 200; ++k) world.step();
    for (std::size_t i = 0; i < world.robotCount(); ++i) {
      const Pose& p = world.robot(static_cast<int>(i)).pose;
      CHECK(p.x_m >= 0);
      CHECK(p.x_m <= side_m);
      CHECK(std::isfinite(p.yaw_rad));
    }
    // A ray across the empty arena meets the far wall.
    CHECK_THAT(world.castRay(1.0, side_m / 2, 0.0, 2 * side_m, 0.01, 0.0, -1),
               WithinAbs(side_m - 1.0, 1e-6 * side_m));
  }
}

TEST_CASE("scenario: a world past its memory budget is refused before it runs", "[scenario]") {
  // 100,000 mobbing robots of infinite range validated, then failed after 22 s and 6 GB with
  // std::bad_alloc. The same shape, smaller, with a smaller budget: 1500 robots that may each
  // hear 1499 messages a tick.
  Json doc = generated(2);
  doc["arena"] = {{"width_m", 20.0}, {"height_m", 20.0}};
  doc["generate"]["robots"] = 1500;
  doc["memory_budget_mb"] = 64;
  doc["vehicle"] = kSource + "/configs/mobbing/controller.json";  // (sends a message a tick)
  Json model = loadJsonFile(kEpuck);
  model["radio"]["range_m"] = -1;
  model["radio"]["buffer_size"] = -1;
  doc["robot"] = model;
  const auto error = [&](const Json& d) -> std::string {
    try {
      buildWorld(scenarioFromJson(d, kInlineFile), registry());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  const std::string refused = error(doc);
  CHECK_THAT(refused, Catch::Contains("inline_test.json") &&
                          Catch::Contains("memory budget of 64 MB (\"memory_budget_mb\")") &&
                          Catch::Contains("the radio: up to 2.25e+06 messages delivered a tick") &&
                          Catch::Contains("\"buffer_size\"") && Catch::Contains("\"range_m\""));
  // Each knob the message names brings it within the budget.
  Json buffered = doc;
  buffered["robot"]["radio"]["buffer_size"] = 16;
  CHECK(error(buffered).empty());
  Json near = doc;
  near["robot"]["radio"]["range_m"] = 0.5;
  CHECK(error(near).empty());
  Json larger = doc;
  larger["memory_budget_mb"] = 8192;
  CHECK(error(larger).empty());
  // The estimate itself: robots, and deliveries bounded by the buffer.
  const World world = buildWorld(scenarioFromJson(buffered, kInlineFile), registry());
  const MemoryEstimate m = estimateMemory(world);
  CHECK(m.deliveries_per_tick == 1500.0 * 16);
  CHECK(m.robots_bytes == 1500.0 * 8192);
  // Robots whose controllers send nothing deliver nothing (10,000 fear + avoid robots of
  // infinite range were refused while every robot was assumed to send).
  Json silent = doc;
  silent["vehicle"] = Json::parse(kIdleController);
  const World quiet = buildWorld(scenarioFromJson(silent, kInlineFile), registry());
  CHECK(estimateMemory(quiet).deliveries_per_tick == 0);
}
