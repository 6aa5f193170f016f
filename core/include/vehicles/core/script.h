// Scripted percept sequences: the way to try a controller without a world (`vehicles decide`).
//
//   {"dt_s": 0.032, "robot_id": 0, "seed": 0,
//    "groups": {"light": {"yaw_rad": [...], "y_m": [...], "x_m": [...]}},   // sensor poses
//    "ticks": [{"light": [0.1, ...], "inbox": ["must mob", {"payload": "ok", "sender": 3}],
//               "repeat": 5}, ...]}
//
// A tick sets the values of the groups it names (the others keep their previous values, 0 at
// first), and optionally "raw": {"light": [...]} (default: raw = value). Its inbox holds only in
// that tick. "repeat": n (an integer, at least 1) runs the same tick n times. Time is tick index
// x dt_s. What a script may hold is declared once (core/src/script_spec.cpp): the reader checks
// a script against it and the schema is generated from it.
#pragma once

#include <string>
#include <vector>

#include "vehicles/core/registry.h"
#include "vehicles/core/types.h"

namespace vehicles {

// Expands a script into one percept per tick. Throws ConfigError (ConfigError::all) of every
// mistake, each at its JSON pointer in file: a value of the wrong type or out of range, an
// unknown key (with the closest one suggested), a tick naming a group not declared, values not
// one per sensor of their group.
std::vector<Percept> perceptsFromScript(const Json& script, const std::string& file);

// The JSON Schema (draft-07) of a percept script.
Json perceptScriptSchema();

}  // namespace vehicles
