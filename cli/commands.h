// The `vehicles` subcommands. Each returns the process exit code: 0 success, 1 a problem with
// the input (printed to err), 2 a usage error.
#pragma once

#include <cstdint>
#include <exception>
#include <iosfwd>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles::sim {
class World;
struct Scenario;
}  // namespace vehicles::sim

namespace vehicles::cli {

// Strict readers of numbers given on the command line: the whole text as a decimal number, or
// nullopt. parseUnsigned takes digits only (std::from_chars reads no sign for an unsigned type,
// so "-1" never wraps around, and reports values past 2^64 - 1 rather than saturating);
// parseFinite takes a finite decimal number (no "nan", no "inf").
std::optional<std::uint64_t> parseUnsigned(std::string_view text);
std::optional<double> parseFinite(std::string_view text);

// The text of an error for the user: what() of most, and for an allocation failure what ran
// out and what to do (alone, "std::bad_alloc" says neither). It allocates nothing: out of
// memory, a message made of new strings could fail in the handler and end the process.
const char* errorText(const std::exception& error);

// A file given on the command line, named by its option ("--trace") or argument ("SCENARIO").
struct NamedPath {
  std::string name;
  std::string path;  // "" when not given
};
// The text of a usage error when an output would replace an input or another output (the same
// file, also through another spelling or a link); "" when every given path is distinct.
std::string sameFileConflict(const std::vector<NamedPath>& outputs,
                             const std::vector<NamedPath>& inputs);

// Checks every file (a vehicle also against robot_model, when given; see sim::validateFile).
int validate(const Registry& registry, const std::vector<std::string>& files,
             const std::string& robot_model, std::ostream& out, std::ostream& err);
enum class ListFormat { Text, Json, Markdown, Reference };
// Every kind, or only the one named (with an example node); an unknown name is an error on err
// with the nearest one (exit 1). Reference: the whole of docs/reference.md (see cli/list.cpp).
int list(const Registry& registry, ListFormat format, std::ostream& out,
         const std::string& name = "", std::ostream& err = std::cerr);
int schema(const Registry& registry, std::ostream& out);
struct RunOptions {
  std::string scenario;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::string trace_file;  // "" for none
  std::uint64_t trace_every = 1;
  std::string events_file;  // "" for none
  std::string save_world;   // "" for none: writes the world (all objects explicit) as JSON
  int threads = 0;          // 0: the scenario's setting
  bool progress = false;    // a progress line on err (a terminal) for runs over a second
  bool profile = false;     // time and count the phases, and print them after the summary
};
int run(const Registry& registry, const RunOptions& options, std::ostream& out, std::ostream& err);

// The scenario file and the robot model and vehicle files it reads, as inputs no output may
// replace.
std::vector<NamedPath> scenarioInputs(const std::string& path, const sim::Scenario& scenario);
// Steps the world `steps` times, with a progress line on err (when progress is on and the run
// takes more than a second).
void stepWorld(sim::World& world, std::uint64_t steps, bool progress, std::ostream& err);

// `vehicles view`: the replay page of a scenario's run, of a trace with its world, of one run
// of an experiment, or of an experiment's compared levels side by side (see cli/view.cpp).
struct ViewOptions {
  std::string input;  // SCENARIO or EXPERIMENT; "" with --trace
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::uint64_t every = 1;  // a frame every k steps
  std::string out;          // "" for <input stem>.html (and _run<ID>, _world<I>) here
  std::string trace;        // a trace file (with world: the run's --save-world file)
  std::string world;        // with trace: a world file; else a comparison's world index
  std::optional<std::size_t> run_id;
  int threads = 0;
  bool progress = false;
};
int view(const Registry& registry, const ViewOptions& options, std::ostream& out,
         std::ostream& err);

// `vehicles snapshot`: an SVG of a scenario's world (or of an experiment's run) at a time, with
// trails.
struct SnapshotOptions {
  std::string input;                  // SCENARIO, or EXPERIMENT with run_id
  std::optional<std::size_t> run_id;  // an experiment's run
  std::optional<std::uint64_t> seed;
  double at_s = 0.0;
  std::optional<double> trail_from_s;  // default 0: trails from the start
  std::string out;                     // "" for <input stem>.svg here
  std::string title;
  int threads = 0;
  bool progress = false;
};
int snapshot(const Registry& registry, const SnapshotOptions& options, std::ostream& out,
             std::ostream& err);

int decide(const Registry& registry, const std::string& file, const std::string& script,
           bool as_json, std::ostream& out, std::ostream& err);

struct SweepCommand {
  std::string experiment;
  std::string out_dir;  // "" for results/<experiment file stem>
  int jobs = 1;
  bool resume = false;
  bool quiet = false;
  std::string shard;  // "i/n" or ""
  std::string command_line;
  // vehicles compare: the experiment must compare (a "compare" block, or these set one up).
  bool compare = false;
  std::string compare_factor, compare_baseline;
};
// Runs an experiment's sweep, prints the summary tables (progress on err when it is a terminal)
// and, when the experiment compares, the comparison.
int sweep(const Registry& registry, const SweepCommand& command, std::ostream& out,
          std::ostream& err);

struct MergeCommand {
  std::string experiment;
  std::string out_dir;
  std::vector<std::string> shards;
  std::string command_line;
};
// Joins shard folders into one output folder, as one machine would have written it.
int merge(const Registry& registry, const MergeCommand& command, std::ostream& out,
          std::ostream& err);

// `vehicles analyze`: repeated-measures ANOVA tables of a runs table (see cli/analyze.cpp).
struct AnalyzeOptions {
  std::string runs;                    // the long-format CSV
  std::string dv, subject;             // columns
  std::vector<std::string> within;     // factor columns
  std::vector<std::string> levels;     // "FACTOR=LEVEL,LEVEL,..." explicit level orders
  std::vector<std::string> contrasts;  // experiment::parseContrast syntax
  std::string spec_file;               // "" or a JSON file with the analyses (instead of the above)
  std::string json_file;               // "" for none: the results as JSON
};
int analyze(const AnalyzeOptions& options, std::ostream& out, std::ostream& err);

// `vehicles plot`: the SVG figures of a runs table.
struct PlotOptions {
  std::string runs, out_dir;
  std::string measure, x, lines;        // interaction plot
  std::string outcome = "outcome";      // stacked bars of this column ...
  std::vector<std::string> by;          // ... by each of these factors
  std::vector<std::string> categories;  // stacking order, bottom first
  std::vector<std::string> levels;      // "FACTOR=LEVEL,LEVEL,..."
};
int plot(const PlotOptions& options, std::ostream& out, std::ostream& err);

}  // namespace vehicles::cli
