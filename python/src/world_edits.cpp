// Changing a world from Python between steps: a robot's pose, a light's position, a new box
// (sim::World::setPose, moveLight, addBox: the world then steps as one built that way), and the
// lights and boxes as they are now.
#include <pybind11/stl.h>

#include <optional>

#include "py_world.h"

namespace vehicles::python {

namespace {

namespace py = pybind11;

// The simulator refuses a change with std::invalid_argument: a ValueError here.
template <class F>
auto refusedAsValueError(F f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace

void bindEdits(py::class_<PyWorld>& world) {
  world
      .def(
          "set_pose",
          [](PyWorld& w, int robot, double x_m, double y_m, double yaw_rad) {
            refusedAsValueError([&] { w.world.setPose(robot, {x_m, y_m, yaw_rad}); });
          },
          py::arg("robot"), py::arg("x_m"), py::arg("y_m"), py::arg("yaw_rad"),
          "Moves a robot between steps; a pose on a wall, a box or another robot is a ValueError "
          "(and changes nothing).")
      .def(
          "move_light",
          [](PyWorld& w, std::size_t light, double x_m, double y_m, std::optional<double> z_m) {
            refusedAsValueError([&] {
              const auto& lights = w.world.def().lights;
              const double z = z_m ? *z_m : light < lights.size() ? lights[light].z_m : 0.0;
              w.world.moveLight(light, x_m, y_m, z);
            });
          },
          py::arg("light"), py::arg("x_m"), py::arg("y_m"), py::arg("z_m") = py::none(),
          "Moves a light between steps (z_m: its height, unchanged by default).")
      .def(
          "add_box",
          [](PyWorld& w, double x_m, double y_m, double size_x_m, double size_y_m, double yaw_rad,
             double height_m) {
            return refusedAsValueError([&] {
              return w.world.addBox({.x_m = x_m,
                                     .y_m = y_m,
                                     .yaw_rad = yaw_rad,
                                     .size_x_m = size_x_m,
                                     .size_y_m = size_y_m,
                                     .height_m = height_m});
            });
          },
          py::arg("x_m"), py::arg("y_m"), py::arg("size_x_m"), py::arg("size_y_m"),
          py::arg("yaw_rad") = 0.0, py::arg("height_m") = 0.1,
          "Adds a box between steps and returns its index; outside the arena or on a robot is a "
          "ValueError.")
      .def_property_readonly(
          "lights",
          [](const PyWorld& w) {
            py::list out;
            for (const sim::Light& l : w.world.def().lights) {
              out.append(py::dict(py::arg("x_m") = l.x_m, py::arg("y_m") = l.y_m,
                                  py::arg("z_m") = l.z_m, py::arg("intensity") = l.intensity));
            }
            return out;
          },
          "The lights as they are now: x_m, y_m, z_m, intensity.")
      .def_property_readonly(
          "boxes",
          [](const PyWorld& w) {
            py::list out;
            for (const sim::Box& b : w.world.def().boxes) {
              out.append(py::dict(py::arg("x_m") = b.x_m, py::arg("y_m") = b.y_m,
                                  py::arg("yaw_rad") = b.yaw_rad, py::arg("size_x_m") = b.size_x_m,
                                  py::arg("size_y_m") = b.size_y_m,
                                  py::arg("height_m") = b.height_m));
            }
            return out;
          },
          "The boxes as they are now: x_m, y_m, yaw_rad, size_x_m, size_y_m, height_m.");
}

}  // namespace vehicles::python
