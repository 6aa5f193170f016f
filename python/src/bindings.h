// What the extension's source files share: the process's registry (the built-ins and the
// behaviours registered from Python) and the conversions between JSON, percepts and Python.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "vehicles/core/registry.h"
#include "vehicles/core/types.h"

namespace vehicles::python {

namespace py = pybind11;

// The registry every document of the module is read with. Never destroyed: the Python
// behaviours' factories hold Python objects, which may not be released after the interpreter.
Registry& registry();

// JSON to Python (dicts, lists, numbers, strings, None) and back.
py::object toPython(const Json& value);
Json fromPython(py::handle value);

// A percept as a dict: {"groups": {name: {"values", "raw", "x_m", "y_m", "yaw_rad"}}, "inbox":
// [{"channel", "payload", "sender", "distance_m"}], "time_s", "tick", "robot_id", "seed"}.
py::dict perceptToPython(const Percept& percept);
// A percept from such a dict; a group needs "values" (or "raw") and may give "yaw_rad" (then
// x_m, y_m on a circle of "radius_m", 0.035 m by default, as testing::PerceptBuilder::ring) or
// "x_m"/"y_m"; an inbox entry may be a payload string.
Percept perceptFromPython(py::handle percept);

// Adds the Python behaviours' functions (register_behavior) to the module.
void bindBehaviors(py::module_& m);
// Adds sweep and compare.
void bindSweeps(py::module_& m);

}  // namespace vehicles::python
