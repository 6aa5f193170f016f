#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>

#include "bindings.h"

namespace vehicles::python {

py::object toPython(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return py::none();
    case Json::value_t::boolean:
      return py::bool_(value.get<bool>());
    case Json::value_t::number_integer:
      return py::int_(value.get<std::int64_t>());
    case Json::value_t::number_unsigned:
      return py::int_(value.get<std::uint64_t>());
    case Json::value_t::number_float:
      return py::float_(value.get<double>());
    case Json::value_t::string:
      return py::str(value.get_ref<const std::string&>());
    case Json::value_t::array: {
      py::list list;
      for (const Json& item : value) list.append(toPython(item));
      return list;
    }
    case Json::value_t::object: {
      py::dict dict;
      for (const auto& [key, item] : value.items()) dict[py::str(key)] = toPython(item);
      return dict;
    }
    default:
      return py::none();
  }
}

Json fromPython(py::handle value) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) return value.cast<std::int64_t>();
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    Json object = Json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) {
      object[py::str(key).cast<std::string>()] = fromPython(item);
    }
    return object;
  }
  if (py::isinstance<py::sequence>(value)) {
    Json array = Json::array();
    for (const auto& item : value.cast<py::sequence>()) array.push_back(fromPython(item));
    return array;
  }
  // (NumPy scalars and the like)
  if (py::hasattr(value, "__float__")) return value.cast<double>();
  throw py::type_error("cannot convert " + py::repr(value).cast<std::string>() + " to JSON");
}

namespace {

py::list listOf(const PerSensor& values) {
  py::list list(values.size());
  for (std::size_t j = 0; j < values.size(); ++j) {
    PyList_SET_ITEM(list.ptr(), static_cast<Py_ssize_t>(j), PyFloat_FromDouble(values[j]));
  }
  return list;
}

PerSensor perSensor(py::handle values) {
  PerSensor out;
  for (const auto& v : values) out.push_back(v.cast<double>());
  return out;
}

}  // namespace

py::dict perceptToPython(const Percept& percept) {
  py::dict groups;
  for (const auto& [name, g] : percept.groups) {
    py::dict group;
    group["values"] = listOf(g.value);
    group["raw"] = listOf(g.raw);
    group["x_m"] = listOf(g.x_m);
    group["y_m"] = listOf(g.y_m);
    group["yaw_rad"] = listOf(g.yaw_rad);
    groups[py::str(name.text())] = std::move(group);
  }
  py::list inbox;
  for (const Message& m : percept.inbox) {
    py::dict message;
    message["channel"] = m.channel;
    message["payload"] = m.payload.text();
    message["sender"] = m.sender;
    message["distance_m"] = m.distance_m;
    inbox.append(std::move(message));
  }
  py::dict out;
  out["groups"] = std::move(groups);
  out["inbox"] = std::move(inbox);
  out["time_s"] = percept.time_s;
  out["tick"] = percept.tick;
  out["robot_id"] = percept.robot_id;
  out["seed"] = percept.seed;
  return out;
}

Percept perceptFromPython(py::handle object) {
  const py::dict percept = object.cast<py::dict>();
  Percept p;
  if (percept.contains("groups")) {
    for (const auto& [key, value] : percept["groups"].cast<py::dict>()) {
      const std::string name = py::str(key);
      const py::dict d = value.cast<py::dict>();
      SensorGroup g;
      if (d.contains("values")) g.value = perSensor(d["values"]);
      if (d.contains("raw")) g.raw = perSensor(d["raw"]);
      if (!d.contains("values")) g.value = g.raw;
      if (!d.contains("raw")) g.raw = g.value;
      const std::size_t n = g.value.size();
      if (g.raw.size() != n) {
        throw py::value_error("group \"" + name + "\": \"values\" and \"raw\" differ in length");
      }
      if (d.contains("yaw_rad")) g.yaw_rad = perSensor(d["yaw_rad"]);
      const double radius_m = d.contains("radius_m") ? d["radius_m"].cast<double>() : 0.035;
      if (d.contains("x_m")) {
        g.x_m = perSensor(d["x_m"]);
      } else {
        for (double yaw : g.yaw_rad) g.x_m.push_back(radius_m * std::cos(yaw));
      }
      if (d.contains("y_m")) {
        g.y_m = perSensor(d["y_m"]);
      } else {
        for (double yaw : g.yaw_rad) {
          const double y = radius_m * std::sin(yaw);
          g.y_m.push_back(std::abs(y) < 1e-12 ? 0.0 : y);  // (as PerceptBuilder::ring)
        }
      }
      for (const auto* list : {&g.yaw_rad, &g.x_m, &g.y_m}) {
        if (!list->empty() && list->size() != n) {
          throw py::value_error("group \"" + name +
                                "\": its poses (yaw_rad, x_m, y_m) and values differ in length");
        }
      }
      p.groups[Symbol(name)] = std::move(g);
    }
  }
  if (percept.contains("inbox")) {
    for (const auto& entry : percept["inbox"]) {
      Message m;
      if (py::isinstance<py::str>(entry)) {
        m.payload = Symbol(entry.cast<std::string>());
        m.sender = 1;
        m.distance_m = 0.1;
      } else {
        const py::dict d = entry.cast<py::dict>();
        m.payload = Symbol(d["payload"].cast<std::string>());
        m.channel = d.contains("channel") ? d["channel"].cast<int>() : 1;
        m.sender = d.contains("sender") ? d["sender"].cast<int>() : 1;
        m.distance_m = d.contains("distance_m") ? d["distance_m"].cast<double>() : 0.1;
      }
      p.inbox.push_back(m);
    }
  }
  if (percept.contains("time_s")) p.time_s = percept["time_s"].cast<double>();
  if (percept.contains("tick")) p.tick = percept["tick"].cast<std::uint64_t>();
  if (percept.contains("robot_id")) p.robot_id = percept["robot_id"].cast<int>();
  if (percept.contains("seed")) p.seed = percept["seed"].cast<std::uint64_t>();
  return p;
}

}  // namespace vehicles::python
