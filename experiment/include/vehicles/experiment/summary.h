// The tables a reader of a paper expects from a sweep: for each categorical measure (e.g. the
// mobbing outcome) the percent of runs in each category by level of every factor, by cell and
// overall; for each numeric measure (e.g. participation, decision time) mean, SD (n - 1) and n
// of the runs where it is defined, by cell, by level of every factor and overall. With two
// factors the numeric tables are crossed (rows: first factor, columns: second, margins "all").
#pragma once

#include <string>
#include <vector>

#include "vehicles/experiment/experiment.h"

namespace vehicles::experiment {

struct Summary {
  std::string text;  // plain text for the terminal
  Json json;         // the same numbers (null where undefined)
};

// rows: every run's values in runColumns() order.
Summary summarize(const Experiment& experiment, const std::vector<std::vector<Json>>& rows);

}  // namespace vehicles::experiment
