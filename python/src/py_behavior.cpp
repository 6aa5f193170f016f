// Behaviours written in Python: a registered type whose factory makes an instance of a Python
// class, called with the GIL held on every step (the slow path: a percept dict per call).
#include <pybind11/stl.h>

#include <cmath>
#include <utility>

#include "bindings.h"

namespace vehicles::python {

namespace {

double unitInterval(double v) { return std::isnan(v) ? 0.0 : std::clamp(v, 0.0, 1.0); }

// A proposal from what a Python step returned: (left, right, activation), or an object with
// left, right and activation attributes.
Proposal proposalFrom(py::handle result, const std::string& type) {
  double left = 0, right = 0, activation = 0;
  if (py::isinstance<py::tuple>(result) || py::isinstance<py::list>(result)) {
    const py::sequence s = result.cast<py::sequence>();
    if (s.size() != 3) {
      throw py::value_error("behaviour " + type +
                            ": step must return (left, right, activation), not " +
                            py::repr(result).cast<std::string>());
    }
    left = s[0].cast<double>();
    right = s[1].cast<double>();
    activation = s[2].cast<double>();
  } else if (py::hasattr(result, "activation")) {
    left = result.attr("left").cast<double>();
    right = result.attr("right").cast<double>();
    activation = result.attr("activation").cast<double>();
  } else {
    throw py::type_error("behaviour " + type +
                         ": step must return (left, right, activation) or a Proposal, not " +
                         py::repr(result).cast<std::string>());
  }
  return {clamped({left, right}), unitInterval(activation)};
}

class PyBehavior : public Behavior {
 public:
  PyBehavior(py::object instance, std::string type)
      : instance_(std::move(instance)), type_(std::move(type)) {}
  ~PyBehavior() override {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
  }
  Proposal step(const Percept& percept) override {
    py::gil_scoped_acquire gil;
    return proposalFrom(instance_.attr("step")(perceptToPython(percept)), type_);
  }
  void reset() override {
    py::gil_scoped_acquire gil;
    if (py::hasattr(instance_, "reset")) instance_.attr("reset")();
  }
  std::vector<std::string> sensorGroups() const override {
    py::gil_scoped_acquire gil;
    if (!py::hasattr(instance_, "sensor_groups")) return {};
    return instance_.attr("sensor_groups")().cast<std::vector<std::string>>();
  }

 private:
  py::object instance_;
  std::string type_;
};

// A parameter declared in Python: {"type": "number" (default) | "integer" | "boolean" |
// "string" | "numbers", "default", "min", "max", "doc"}; no default: required.
ParamSpec paramFrom(const std::string& name, py::handle declaration) {
  const py::dict d = declaration.cast<py::dict>();
  const std::string type = d.contains("type") ? d["type"].cast<std::string>() : "number";
  const double inf = std::numeric_limits<double>::infinity();
  const double min = d.contains("min") ? d["min"].cast<double>() : -inf;
  const double max = d.contains("max") ? d["max"].cast<double>() : inf;
  const std::string doc = d.contains("doc") ? d["doc"].cast<std::string>() : "";
  const bool has_default = d.contains("default") && !d["default"].is_none();
  ParamSpec spec;
  if (type == "number") {
    spec = param::number(name, has_default ? d["default"].cast<double>() : 0.0, min, max, doc);
  } else if (type == "integer") {
    spec = param::integer(name, has_default ? d["default"].cast<long long>() : 0, min, max, doc);
  } else if (type == "boolean") {
    spec = param::boolean(name, has_default && d["default"].cast<bool>(), doc);
  } else if (type == "string") {
    spec = param::string(name, has_default ? Json(d["default"].cast<std::string>()) : Json(), doc);
  } else if (type == "numbers") {
    spec = param::numbers(name, has_default ? fromPython(d["default"]) : Json(), min, max, doc);
  } else {
    throw py::value_error("parameter " + name + ": type \"" + type +
                          "\" is not one of number, integer, boolean, string, numbers");
  }
  if (!has_default) spec = std::move(spec).requiredKey();
  return spec;
}

py::object paramValue(const Params& p, const ParamSpec& spec) {
  const std::string& n = spec.name;
  if (!p.has(n)) return py::none();
  switch (spec.type) {
    case ParamType::Number:
      return py::float_(p.number(n));
    case ParamType::Integer:
      return py::int_(p.integer(n));
    case ParamType::Boolean:
      return py::bool_(p.boolean(n));
    case ParamType::String:
      return py::str(p.string(n));
    case ParamType::NumberList:
      return py::cast(p.numbers(n));
    default:
      return py::none();
  }
}

void registerBehavior(const std::string& name, py::object cls, py::dict params,
                      const std::string& doc) {
  TypeInfo type{.name = name, .kind = NodeKind::Behavior, .doc = doc};
  for (const auto& [key, declaration] : params) {
    type.params.push_back(paramFrom(py::str(key), declaration));
  }
  // (a reference kept for the process's life: the registry is never destroyed, and copies of
  // the factory need no GIL)
  PyObject* factory = cls.release().ptr();
  const std::vector<ParamSpec> specs = type.params;
  type.make_behavior = [factory, specs, name](const Params& p) -> std::unique_ptr<Behavior> {
    py::gil_scoped_acquire gil;
    py::dict values;
    for (const ParamSpec& spec : specs) values[py::str(spec.name)] = paramValue(p, spec);
    py::object instance = py::reinterpret_borrow<py::object>(factory)(values);
    py::setattr(instance, "node_name", py::str(p.nodeName()));
    return std::make_unique<PyBehavior>(std::move(instance), name);
  };
  try {
    registry().add(std::move(type));
  } catch (const std::logic_error& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace

void bindBehaviors(py::module_& m) {
  m.def("_register_behavior", &registerBehavior, py::arg("name"), py::arg("factory"),
        py::arg("params"), py::arg("doc"));
  m.def(
      "registered_types",
      [] {
        std::vector<std::string> names;
        for (const auto& [name, type] : registry().types()) names.push_back(name);
        return names;
      },
      "The type names documents may use (built-in and registered from Python).");
}

}  // namespace vehicles::python
