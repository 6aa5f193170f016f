// Scripted percept sequences: the way to try a controller without a world (`vehicles decide`).
//
//   {"dt_s": 0.032, "robot_id": 0, "seed": 0,
//    "groups": {"light": {"yaw_rad": [...], "y_m": [...], "x_m": [...]}},   // sensor poses
//    "ticks": [{"light": [0.1, ...], "inbox": ["must mob", {"payload": "ok", "sender": 3}],
//               "repeat": 5}, ...]}
//
// A tick sets the values of the groups it names (the others keep their previous values, 0 at
// first), and optionally "raw": {"light": [...]} (default: raw = value). Its inbox holds only in
// that tick. "repeat": n runs the same tick n times. Time is tick index x dt_s.
#pragma once

#include <string>
#include <vector>

#include "vehicles/core/registry.h"
#include "vehicles/core/types.h"

namespace vehicles {

// Expands a script into one percept per tick. Throws ConfigError naming file and pointer.
std::vector<Percept> perceptsFromScript(const Json& script, const std::string& file);

// The JSON Schema (draft-07) of a percept script.
Json perceptScriptSchema();

}  // namespace vehicles
