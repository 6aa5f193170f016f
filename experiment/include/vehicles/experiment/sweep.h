// Sweeps: every run of an experiment on N threads, recorded durably as it completes, then the
// output folder:
//
//   runs.csv, runs.jsonl  one row per run in run-id order (deterministic fields only)
//   events.jsonl          the runs' event logs as the experiment's "record" keeps them, "run"
//                         in each line: appended as runs finish, in run-id order once complete
//   summary.txt/.json     the summary tables (see summary.h)
//   compare.txt/.json/.svg  the comparison, when the experiment has one (see compare.h)
//   analysis.txt/.json    the experiment's ANOVAs, when it declares them (see stats.h), and
//   *.svg                 their figures (stacked outcome bars, interaction plots; plot.h)
//   timing.csv            wall seconds per run (not deterministic)
//   manifest.json         config hash, version, command line, start/end, jobs, runs/s
//   journal.jsonl         the durable record: a header naming the config hash, then one line
//                         per finished run (values, details, its events' size and hash, wall
//                         time, a checksum), appended after the run's events as each run ends
//                         and synced to disk, the events first, at least once a second
//
// An interrupted sweep loses at most the runs in flight (a torn last journal line, and events
// of a run not journaled, are dropped; runs whose events are not on disk run again); `resume`
// skips the runs already journaled, and the final files are byte-identical to those of an
// uninterrupted sweep with any number of jobs. A journal written for another config (hash
// mismatch) is refused. Shards: shard i of n runs the ids with id % n == i and writes only its
// journal and events; mergeShards joins them and writes what one machine would have. The
// outputs are written by reading the records back from disk: memory does not hold the runs'
// details or events.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "vehicles/core/registry.h"
#include "vehicles/experiment/experiment.h"
#include "vehicles/experiment/files.h"

namespace vehicles::experiment {

struct SweepOptions {
  std::string out_dir;
  int jobs = 1;           // worker threads (0: the machine's cores)
  bool resume = false;    // continue the journal in out_dir
  bool progress = false;  // a progress line (done/total, runs/s, ETA) on the progress stream
  std::size_t shard_index = 0, shard_count = 1;
  std::string command_line;  // recorded in the manifest
};

struct SweepOutcome {
  std::size_t total = 0;             // runs of this sweep (of this shard)
  std::size_t recorded = 0;          // journaled before this session
  std::size_t ran = 0;               // run in this session
  double wall_s = 0.0;               // this session's wall time
  int jobs = 1;                      // worker threads used
  bool complete = false;             // every run of the experiment recorded and the outputs written
  std::string summary_text;          // when complete: the summary tables (summary.txt)
  std::string compare_text;          // when complete: the comparison ("" without)
  std::string analysis_text;         // when complete: the ANOVA tables ("" without)
  std::vector<std::string> figures;  // when complete: the figure files written
};

// Runs (the missing runs of) an experiment into options.out_dir. Throws std::runtime_error for
// an output folder that holds another sweep (without resume, or with another config hash) or a
// sweep's output files without its journal, and
// rethrows the first error of a run after the runs in flight have been recorded.
SweepOutcome runSweep(const Experiment& experiment, const Registry& registry,
                      const SweepOptions& options, std::ostream& progress);

// Joins the journals of shard folders into out_dir (which gets the full outputs). Every shard
// must belong to this experiment (same hash); the union must cover every run. out_dir may not
// be a shard, may not hold output files without a journal, and may hold a journal only of this
// experiment whose runs agree with the shards' (std::runtime_error otherwise).
SweepOutcome mergeShards(const Experiment& experiment, const std::vector<std::string>& shard_dirs,
                         const std::string& out_dir, const std::string& command_line);

// The line of runs.jsonl for a run's values (in runColumns() order) and details.
std::string runsJsonlRow(const std::vector<std::string>& columns, const std::vector<Json>& values,
                         const Json& details);

// The text of a value in runs.csv: strings as they are, null as an empty field, numbers as
// JSON writes them (shortest round-trip form).
std::string csvValue(const Json& value);

}  // namespace vehicles::experiment
