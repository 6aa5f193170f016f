// The e-puck's sensor ring, for tests that build percepts by hand.
#pragma once

#include <vector>

namespace vehicles::testsupport {

// e-puck light / proximity sensor yaws ps0..ps7, rad (cyberbotics/webots
// projects/robots/gctronic/e-puck/protos/E-puck.proto, R2022b text): ps0..ps3 on the right
// (y < 0), ps4..ps7 on the left (y > 0).
inline const std::vector<double> kEpuckYaws = {-0.3008, -0.8008, -1.5708, -2.6440,
                                               2.6392,  1.5708,  0.7992,  0.2992};

}  // namespace vehicles::testsupport
