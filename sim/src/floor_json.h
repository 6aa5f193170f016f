// The scenario's "floor" (a grey level and patches of other grey levels, which ground sensors
// read): what it may hold, reading and writing back (private to vehicles::sim).
#pragma once

#include "vehicles/core/params.h"
#include "vehicles/sim/world.h"

namespace vehicles::sim::detail {

// {"grey", "patches": [{"x_m", "y_m", "size_x_m", "size_y_m", "yaw_rad", "grey"} or
// {"x_m", "y_m", "radius_m", "grey"}]}.
ParamSpec floorSpec();
// Reads a floor checked against floorSpec, with its defaults; throws ConfigError at the pointer
// of a patch that is neither a disc nor a rectangle, or lies far outside the arena.
Floor readFloor(const Json& value, const JsonPointer& at, const WorldDef& world);
Json floorToJson(const Floor& floor);

}  // namespace vehicles::sim::detail
