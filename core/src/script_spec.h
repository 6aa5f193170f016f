// The spec of a percept script (core/params.h): what perceptsFromScript checks a script against
// and perceptScriptSchema generates the JSON Schema from.
#pragma once

#include <string>
#include <vector>

#include "vehicles/core/params.h"

namespace vehicles::detail {

// The whole percept script, whose ticks may set the values (and raw values) of the given
// groups (those the script declares under "groups"). With no groups: the part the schema shows
// (it adds the groups' values as additionalProperties).
ParamSpec perceptScriptSpec(const std::vector<std::string>& groups);

// A group's values in a tick (normalised, in [0, 1]), and its raw values (any finite numbers).
ParamSpec groupValuesSpec(std::string name);
ParamSpec groupRawSpec(std::string name);

}  // namespace vehicles::detail
