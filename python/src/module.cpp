// The extension _vehicles: documents and their errors, scenarios, worlds (their state as NumPy
// arrays), controllers on percepts; Python behaviours (py_behavior.cpp) and sweeps (sweep.cpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "py_world.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/documents.h"
#include "vehicles/experiment/metric.h"
#include "vehicles/sim/observers.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/sim/world.h"
#include "vehicles/version.h"

namespace vehicles::python {

Registry& registry() {
  static Registry* const registry = new Registry(builtinRegistry());
  return *registry;
}

namespace {

PyObject* config_error_type = nullptr;
PyObject* percept_error_type = nullptr;

py::tuple errorFields(const ConfigError& e) {
  return py::make_tuple(e.file(), e.pointer(), e.expected(), e.found());
}

void translateErrors(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const ConfigError& e) {
    py::object error = py::reinterpret_borrow<py::object>(config_error_type)(e.what());
    error.attr("file") = e.file();
    error.attr("pointer") = e.pointer();
    error.attr("expected") = e.expected();
    error.attr("found") = e.found();
    py::list more;
    for (const ConfigError& m : e.more()) more.append(errorFields(m));
    error.attr("more") = more;
    PyErr_SetObject(config_error_type, error.ptr());
  } catch (const PerceptError& e) {
    PyErr_SetString(percept_error_type, e.what());
  }
}

std::string validate(const std::string& path, const std::string& robot) {
  std::vector<ConfigWarning> warnings;
  const std::string kind =
      experiment::validateAnyFile(path, registry(), experiment::metricTypes(), robot, &warnings);
  for (const ConfigWarning& w : warnings) {
    if (PyErr_WarnEx(PyExc_UserWarning, w.text().c_str(), 1) != 0) throw py::error_already_set();
  }
  return path + ": ok (" + kind + ")";
}

std::unique_ptr<PyWorld> buildWorld(const sim::Scenario& scenario, std::optional<int> threads) {
  sim::Scenario s = scenario;
  if (threads) s.world.threads = *threads;
  return std::make_unique<PyWorld>(sim::buildWorld(s, registry()));
}

// n steps with the GIL released, looking for signals (Ctrl-C) about 10 times a second: a
// KeyboardInterrupt leaves the world between two steps.
void stepWorld(PyWorld& w, std::uint64_t n) {
  using Clock = std::chrono::steady_clock;
  py::gil_scoped_release release;
  auto last = Clock::now();
  for (std::uint64_t k = 0; k < n; ++k) {
    w.world.step();
    if ((k & 15) != 15 || Clock::now() - last < std::chrono::milliseconds(100)) continue;
    last = Clock::now();
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
}

// A read-only (N, fields) view of doubles at one offset in every robot's state: robots are kept
// in one array, so a stride of one robot state reaches the next (checked).
py::array robotView(py::object owner, const PyWorld& w, const double* first, const double* second,
                    std::size_t fields) {
  const std::size_t n = w.world.robotCount();
  const auto stride =
      n > 1 ? reinterpret_cast<const char*>(second) - reinterpret_cast<const char*>(first)
            : static_cast<std::ptrdiff_t>(sizeof(sim::RobotState));
  py::array array(py::dtype::of<double>(),
                  {static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(fields)},
                  {static_cast<py::ssize_t>(stride), static_cast<py::ssize_t>(sizeof(double))},
                  n > 0 ? first : nullptr, owner);
  array.attr("setflags")(py::arg("write") = false);
  return array;
}

bool evenlySpaced(const PyWorld& w, const auto& field) {
  const std::size_t n = w.world.robotCount();
  if (n < 3) return true;
  const auto at = [&](std::size_t i) {
    return reinterpret_cast<const char*>(&field(w.world.robot(static_cast<int>(i))));
  };
  const auto stride = at(1) - at(0);
  for (std::size_t i = 2; i < n; ++i) {
    if (at(i) - at(i - 1) != stride) return false;
  }
  return true;
}

py::array poses(py::object self) {
  const PyWorld& w = self.cast<const PyWorld&>();
  const std::size_t n = w.world.robotCount();
  static_assert(sizeof(sim::Pose) == 3 * sizeof(double));
  const auto pose = [](const sim::RobotState& r) -> const sim::Pose& { return r.pose; };
  if (evenlySpaced(w, pose)) {
    return robotView(self, w, n ? &w.world.robot(0).pose.x_m : nullptr,
                     n > 1 ? &w.world.robot(1).pose.x_m : nullptr, 3);
  }
  py::array_t<double> copy({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  auto a = copy.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const sim::Pose& p = w.world.robot(static_cast<int>(i)).pose;
    a(i, 0) = p.x_m, a(i, 1) = p.y_m, a(i, 2) = p.yaw_rad;
  }
  return copy;
}

py::array commands(py::object self) {
  const PyWorld& w = self.cast<const PyWorld&>();
  const std::size_t n = w.world.robotCount();
  static_assert(sizeof(WheelCommand) == 2 * sizeof(double));
  const auto command = [](const sim::RobotState& r) -> const WheelCommand& { return r.command; };
  if (evenlySpaced(w, command)) {
    return robotView(self, w, n ? &w.world.robot(0).command.left : nullptr,
                     n > 1 ? &w.world.robot(1).command.left : nullptr, 2);
  }
  py::array_t<double> copy({static_cast<py::ssize_t>(n), py::ssize_t{2}});
  auto a = copy.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const WheelCommand& c = w.world.robot(static_cast<int>(i)).command;
    a(i, 0) = c.left, a(i, 1) = c.right;
  }
  return copy;
}

// (N, sensors) readings of a group (a copy): normalised values, or raw.
py::array_t<double> sensors(const PyWorld& w, const std::string& group, bool raw) {
  const std::size_t n = w.world.robotCount();
  const Symbol name(group);
  std::size_t width = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Percept& p = w.world.robot(static_cast<int>(i)).percept;
    const auto it = p.groups.find(name);
    if (it == p.groups.end()) {
      std::vector<std::string> present;
      for (const auto& [g, _] : p.groups) present.push_back(g.text());
      throw py::key_error("robot " + std::to_string(i) + " has no sensor group \"" + group +
                          "\" (it has: " + joinNames(present) +
                          "; groups are read once the world has stepped)");
    }
    if (i > 0 && it->second.size() != width) {
      throw py::value_error("the robots' groups \"" + group + "\" differ in size");
    }
    width = it->second.size();
  }
  py::array_t<double> out({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(width)});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const SensorGroup& g = w.world.robot(static_cast<int>(i)).percept.groups.find(name)->second;
    const PerSensor& v = raw ? g.raw : g.value;
    for (std::size_t j = 0; j < width; ++j) a(i, j) = v[j];
  }
  return out;
}

py::dict decisionToPython(const Controller& c, const Decision& d) {
  py::dict out;
  out["left"] = d.command.left;
  out["right"] = d.command.right;
  out["activation"] = d.activation;
  out["winner"] = d.winner == kNoNode ? py::object(py::none()) : py::str(c.nodeName(d.winner));
  out["state"] = c.state();
  py::list contributions;
  for (const auto& x : d.contributions) {
    py::dict e;
    e["behavior"] = c.nodeName(x.behavior);
    e["activation"] = x.activation;
    e["weight"] = x.weight;
    contributions.append(e);
  }
  out["contributions"] = contributions;
  py::list sent;
  for (const auto& m : d.outbox) {
    py::dict e;
    e["channel"] = m.channel;
    e["payload"] = m.payload.text();
    sent.append(e);
  }
  out["sent"] = sent;
  py::list transitions;
  for (const auto& s : d.state_changes) {
    py::dict e;
    e["machine"] = c.nodeName(s.machine);
    e["from"] = c.stateName(s.machine, s.from);
    e["to"] = c.stateName(s.machine, s.to);
    transitions.append(e);
  }
  out["transitions"] = transitions;
  return out;
}

}  // namespace

}  // namespace vehicles::python

PYBIND11_MODULE(_vehicles, m) {
  using namespace vehicles;
  using namespace vehicles::python;
  m.doc() = "The vehicles framework (C++): documents, worlds, controllers, sweeps";
  m.attr("__version__") = VEHICLES_VERSION_STRING;
  // The source tree the module was built from (data_dir() in the build tree).
  m.attr("_source_dir") = VEHICLES_PYTHON_SOURCE_DIR;

  config_error_type = PyErr_NewException("vehicles.ConfigError", PyExc_ValueError, nullptr);
  percept_error_type = PyErr_NewException("vehicles.PerceptError", PyExc_ValueError, nullptr);
  m.add_object("ConfigError", py::handle(config_error_type));
  m.add_object("PerceptError", py::handle(percept_error_type));
  py::register_exception_translator(&translateErrors);

  m.def("validate", &validate, py::arg("path"), py::arg("robot") = "",
        "What `vehicles validate PATH` prints for the file (\"PATH: ok (KIND)\"); its warnings "
        "as UserWarning; ConfigError when it is not valid.");
  m.def(
      "schema", [] { return toPython(experiment::fullSchema(registry())); },
      "The JSON Schema of every document kind (`vehicles schema`).");

  py::class_<sim::Scenario>(m, "Scenario")
      .def_readonly("file", &sim::Scenario::file)
      .def_readonly("duration_s", &sim::Scenario::duration_s)
      .def_property_readonly("dt_s", [](const sim::Scenario& s) { return s.world.dt_s; })
      .def_property_readonly("seed", [](const sim::Scenario& s) { return s.world.seed; })
      .def_property_readonly("robot_count", [](const sim::Scenario& s) { return s.robots.size(); })
      .def_property_readonly(
          "steps",
          [](const sim::Scenario& s) {
            return static_cast<std::uint64_t>(std::llround(s.duration_s / s.world.dt_s));
          },
          "The steps of its duration (as `vehicles run` takes them).")
      .def_property_readonly(
          "arena",
          [](const sim::Scenario& s) { return py::make_tuple(s.world.width_m, s.world.height_m); })
      .def(
          "to_json",
          [](const sim::Scenario& s, const std::string& relative_to) {
            return toPython(sim::scenarioToJson(s, relative_to));
          },
          py::arg("relative_to") = "",
          "Every object explicit (as `vehicles run --save-world`), as a dict.")
      .def("build", &buildWorld, py::arg("threads") = py::none(), "A World of this scenario.");

  m.def(
      "load_scenario",
      [](const std::string& path, std::optional<std::uint64_t> seed,
         std::optional<double> duration_s) { return sim::loadScenario(path, seed, duration_s); },
      py::arg("path"), py::arg("seed") = py::none(), py::arg("duration_s") = py::none());

  py::class_<PyWorld> world(m, "World");
  world.def(py::init(&buildWorld), py::arg("scenario"), py::arg("threads") = py::none())
      .def(
          "step", [](PyWorld& w, std::uint64_t n) { stepWorld(w, n); }, py::arg("n") = 1,
          "n steps, with the GIL released; Ctrl-C (KeyboardInterrupt) stops it between two "
          "steps.")
      .def_property_readonly("time_s", [](const PyWorld& w) { return w.world.time_s(); })
      .def_property_readonly("tick", [](const PyWorld& w) { return w.world.tick(); })
      .def_property_readonly("dt_s", [](const PyWorld& w) { return w.world.def().dt_s; })
      .def_property_readonly("robot_count", [](const PyWorld& w) { return w.world.robotCount(); })
      .def_property_readonly("poses", &poses,
                             "(N, 3) x_m, y_m, yaw_rad: a read-only live view of the robots' "
                             "poses (no copy; .copy() keeps a snapshot).")
      .def_property_readonly("commands", &commands,
                             "(N, 2) left, right: a read-only live view of the commands "
                             "integrated in the last step.")
      .def("sensors", &sensors, py::arg("group"), py::arg("raw") = false,
           "(N, sensors) readings of a sensor group in the last step (a copy).")
      .def_property_readonly(
          "states",
          [](const PyWorld& w) {
            std::vector<std::string> out;
            for (std::size_t i = 0; i < w.world.robotCount(); ++i) {
              out.push_back(w.world.robot(static_cast<int>(i)).controller.state());
            }
            return out;
          })
      .def_property_readonly("winners",
                             [](const PyWorld& w) {
                               std::vector<std::string> out;
                               for (std::size_t i = 0; i < w.world.robotCount(); ++i) {
                                 const auto& r = w.world.robot(static_cast<int>(i));
                                 out.push_back(r.controller.nodeName(r.decision.winner));
                               }
                               return out;
                             })
      .def_property(
          "keep_events", [](const PyWorld& w) { return w.collector.keep; },
          [](PyWorld& w, bool keep) {
            w.collector.keep = keep;
            if (!keep) w.collector.events.clear();
          },
          "Whether events() gives every event since its last call (True) or the last step's "
          "(False, the default: keeping them costs a busy world's speed).")
      .def(
          "events",
          [](PyWorld& w) {
            py::list out;
            if (!w.collector.keep) {
              for (const sim::Event& e : w.world.events()) {
                out.append(toPython(sim::eventToJson(w.world, e)));
              }
              return out;
            }
            for (const sim::Event& e : w.collector.events) {
              out.append(toPython(sim::eventToJson(w.world, e)));
            }
            w.collector.events.clear();
            return out;
          },
          "The events, as the event log writes them, of the last step, or with keep_events of "
          "every step since the last call.")
      .def(
          "robot",
          [](const PyWorld& w, int i) {
            if (i < 0 || static_cast<std::size_t>(i) >= w.world.robotCount()) {
              throw py::index_error("no robot " + std::to_string(i));
            }
            return toPython(sim::traceRobot(w.world, i));
          },
          py::arg("i"), "Robot i's state as the trace writes it (a dict).");

  py::class_<Controller>(m, "Controller")
      .def_static(
          "from_file",
          [](const std::string& path) {
            return controllerFromDocument(loadJsonFile(path), registry(), path);
          },
          py::arg("path"), "A vehicle or controller file's controller.")
      .def_static(
          "from_json",
          [](py::handle document) {
            return controllerFromDocument(fromPython(document), registry(), "");
          },
          py::arg("document"))
      .def(
          "step",
          [](Controller& c, py::handle percept) {
            return decisionToPython(c, c.step(perceptFromPython(percept)));
          },
          py::arg("percept"),
          "One tick on a percept dict; the decision as a dict (left, right, activation, winner, "
          "state, contributions, sent, transitions).")
      .def("reset", &Controller::reset)
      .def_property_readonly("state", &Controller::state)
      .def_property_readonly("sensor_groups", &Controller::sensorGroups)
      .def_property_readonly("node_names", &Controller::nodeNames);

  bindReplay(world);
  bindEdits(world);
  bindBehaviors(m);
  bindSweeps(m);
}
