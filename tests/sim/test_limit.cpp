// The limit (bench/limit.h), the hand-fused reference step of the simulator benchmark, does the
// library's work: on the benchmark world it reaches the library's poses, bit for bit.
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include "../../bench/bench_world.h"
#include "../../bench/limit.h"
#include "vehicles/builtins.h"
#include "vehicles/sim/scenario.h"

namespace {

using namespace vehicles;

// FNV-1a over the bytes of every pose (as test_kinematics.cpp's).
std::uint64_t poseHash(const sim::World& w) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < w.robotCount(); ++i) {
    const sim::Pose& p = w.robot(static_cast<int>(i)).pose;
    for (double v : {p.x_m, p.y_m, p.yaw_rad}) {
      unsigned char bytes[sizeof v];
      std::memcpy(bytes, &v, sizeof v);
      for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
    }
  }
  return h;
}

}  // namespace

TEST_CASE("the limit steps the benchmark world to the library's poses", "[limit]") {
  const std::string root = VEHICLES_SOURCE_DIR;
  const Json vehicle = Json::parse(std::ifstream(root + "/configs/vehicles/fear_avoid.json"));
  for (const int robots : {10, 100}) {
    INFO(robots << " robots");
    sim::World world = sim::buildWorld(
        sim::scenarioFromJson(bench::benchScenario(robots, root), root + "/bench/scene.json"),
        builtinRegistry());
    bench::LimitWorld limit(world, vehicle);
    const std::uint64_t initial = poseHash(world);
    REQUIRE(limit.poseHash() == initial);
    for (int k = 0; k < 1000; ++k) world.step();
    for (int k = 0; k < 1000; ++k) limit.step();
    CHECK(poseHash(world) != initial);
    CHECK(limit.poseHash() == poseHash(world));
  }
}
