// Tutorial 1: build Braitenberg's vehicle 2a (fear) from JSON and watch it turn away from a
// light placed around it, using the percept builder of vehicles/testing.h (no world needed).
#include <cstdio>
#include <numbers>

#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/testing.h"

int main() {
  const vehicles::Registry registry = vehicles::builtinRegistry();
  // The same JSON a config file holds; here inline.
  auto controller = vehicles::Controller::fromJson(vehicles::Json::parse(R"({
    "behaviors": {"fear": {"type": "fear", "sensor": "light", "gain": 1.0}},
    "arbiter": "fear"})"),
                                                   registry);

  // Eight light sensors at the e-puck's yaws (rad; cyberbotics/webots
  // projects/robots/gctronic/e-puck/protos/E-puck.proto, R2022b text).
  const std::vector<double> yaw_rad = {-0.3008, -0.8008, -1.5708, -2.6440,
                                       2.6392,  1.5708,  0.7992,  0.2992};
  std::printf("bearing_deg  left   right  turn\n");
  for (int bearing_deg : {90, 45, 0, -45, -90}) {
    const double bearing_rad = bearing_deg * std::numbers::pi / 180.0;
    const vehicles::Percept percept = vehicles::testing::PerceptBuilder()
                                          .ring("light", yaw_rad)
                                          .stimulus("light", bearing_rad, 0.8)
                                          .build();
    const vehicles::Decision d = controller.step(percept);
    // Fear turns away: a light on the left (bearing > 0) makes the left wheel faster.
    const char* turn = d.command.left > d.command.right   ? "right (away)"
                       : d.command.left < d.command.right ? "left (away)"
                                                          : "straight";
    std::printf("%11d  %+.3f %+.3f  %s\n", bearing_deg, d.command.left, d.command.right, turn);
  }
  return 0;
}
