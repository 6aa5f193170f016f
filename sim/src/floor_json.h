// The scenario's "floor" (a grey level and patches of other grey levels, which ground sensors
// read): reading, writing back and its schema (private to vehicles::sim).
#pragma once

#include "vehicles/sim/world.h"

namespace vehicles::sim::detail {

// Reads {"grey", "patches": [{"x_m", "y_m", "size_x_m", "size_y_m", "yaw_rad", "grey"} or
// {"x_m", "y_m", "radius_m", "grey"}]}; throws ConfigError at its pointer.
Floor readFloor(const Json& value, const JsonPointer& at, const WorldDef& world);
Json floorToJson(const Floor& floor);
Json floorSchema();

}  // namespace vehicles::sim::detail
