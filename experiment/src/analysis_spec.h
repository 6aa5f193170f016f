// The spec of an analysis (core/params.h): what an experiment's "analysis" entries, and the file
// `vehicles analyze --spec` reads, may hold. anovaSpecFromJson checks a value against it; the
// experiment's schema is generated from it.
#pragma once

#include <string>

#include "vehicles/core/errors.h"
#include "vehicles/core/params.h"
#include "vehicles/experiment/experiment.h"

namespace vehicles::experiment::detail {

// One analysis: {"dv", "within", "subject", "levels", "contrasts"}.
const ParamSpec& analysisSpec();

// An "analysis" entry called name: one analysis, or a non-empty array of them.
ParamSpec analysesSpec(std::string name);

// The checks of an analysis read from an experiment file (anovaSpecFromJson) against that
// experiment, each mistake added to errors at its pointer in a.file, with the closest name
// suggested: dv a numeric measure of the metrics, subject a column of runs.csv, within the
// experiment's factors (or replicate), the labels of a level order, a contrast's control and the
// number of its weights those of the factor's levels.
void checkAnalysisAgainst(const AnovaSpec& a, const Experiment& e, ErrorList& errors);

// The checks of a contrast's term read from a document (term.pointer not "") against the levels
// of its factor (as source says: "" for the experiment's, " in runs.csv" for the data's): a
// vs_control's control among them, one weight per level; each mistake added to errors at the
// term's pointer in file.
void checkTermLevels(const std::string& file, const ContrastTerm& term,
                     const std::vector<std::string>& levels, const std::string& source,
                     ErrorList& errors);

}  // namespace vehicles::experiment::detail
