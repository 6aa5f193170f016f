// The phases of reading an experiment document that live in files of their own (private to
// vehicles::experiment; experiment_file.cpp runs them in order).
#pragma once

#include <string>

#include "vehicles/core/params.h"
#include "vehicles/experiment/experiment.h"
#include "vehicles/experiment/metric.h"

namespace vehicles::experiment::detail {

// What an experiment document may hold (experiment_spec.cpp).
ParamSpec experimentSpec(const MetricRegistry& metrics);

// The summary, the comparison and the analyses, checked against the metrics' measures and the
// factors already read into e.
void readOutputs(Experiment& e, const Json& document, const std::string& file);

}  // namespace vehicles::experiment::detail
