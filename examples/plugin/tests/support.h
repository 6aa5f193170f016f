// What the tests share: the built-in types with the plug-in's registered beside them (as the
// `vehicles` command has them once it loaded the plug-in), and controllers built from JSON.
#pragma once

#include <string>
#include <vector>

#include "curious/curious.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/experiment/metric.h"

namespace curious::testsupport {

struct Registries {
  vehicles::Registry types = vehicles::builtinRegistry();
  vehicles::experiment::MetricRegistry metrics;
  Registries() { curious::registerTypes(types, metrics); }
};

inline const Registries& registries() {
  static const Registries r;
  return r;
}

inline vehicles::Controller controller(const std::string& json) {
  return vehicles::Controller::fromJson(vehicles::Json::parse(json), registries().types);
}

// The yaws of the e-puck's eight light sensors (rad, counter-clockwise from forward).
inline const std::vector<double> kEpuckYaws = {-0.3008, -0.8008, -1.5708, -2.6440,
                                               2.6392,  1.5708,  0.7992,  0.2992};

}  // namespace curious::testsupport
