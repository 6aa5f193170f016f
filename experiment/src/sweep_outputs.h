// The output folder of a complete sweep (private to the experiment module): runs.csv,
// runs.jsonl, events.jsonl, timing.csv, the summary, comparison and analyses with their
// figures, and the manifest, written by reading each run's record back from its journal.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "journal.h"
#include "vehicles/experiment/sweep.h"

namespace vehicles::experiment {

// Where each run is read from, in run-id order: its record and its events.
struct RunSource {
  std::function<journal::Record(std::size_t)> record;
  std::function<std::string(std::size_t)> events;
};

// Writes every output file (each atomically). write_events: whether events.jsonl is written
// (not when the folder's event log is already in run-id order, nor when none are recorded).
// Memory: the runs' values (for the summary and the comparison) and the analysed columns.
SweepOutcome writeOutputs(const Experiment& e, const RunSource& runs, bool write_events,
                          const std::string& out_dir, const Json& manifest);

}  // namespace vehicles::experiment
