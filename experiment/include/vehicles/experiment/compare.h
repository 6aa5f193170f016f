// The side-by-side report of a comparison (see CompareSpec): one column per level of the
// compared factor (e.g. per arbiter) and one row per measure with mean, SD and 95% CI; then
// each level's paired differences from the baseline (paired t and Wilcoxon signed-rank, their
// p values Bonferroni-corrected over the non-baseline levels); and an SVG chart (one panel per
// measure, a bar per level with its 95% CI).
//
// Units of pairing: the runs that share world, replicate and every other factor's level. Pairs
// where either value is undefined (blank) are dropped; the n of each test says how many were
// used.
#pragma once

#include <string>
#include <vector>

#include "vehicles/experiment/experiment.h"

namespace vehicles::experiment {

struct CompareReport {
  std::string text;
  Json json;
  std::string svg;
};

// rows: every run's values in runColumns() order. Throws std::runtime_error when a run has no
// partner at some level (an incomplete sweep).
CompareReport compareRuns(const Experiment& experiment, const CompareSpec& spec,
                          const std::vector<std::vector<Json>>& rows);

}  // namespace vehicles::experiment
