// vehicles: the command-line front end.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <iostream>
#include <limits>

#include "commands.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/sim/builtins.h"
#include "vehicles/sim/scenario.h"

namespace {

// A check of a numeric option: its text, read by parse (a strict reader: nullopt unless the
// whole text is a number), must lie in [min, max]; the message names the option, the kind of
// number (what), the range and the text. (CLI11's NonNegativeNumber and PositiveNumber let
// "nan" through and print their range up to 1.8e308; its integer conversion wraps "-1" around
// and saturates past 2^64 - 1.)
template <class T, class Parse>
CLI::Validator within(T min, T max, Parse parse, const char* what) {
  return CLI::Validator(
      [=](std::string& text) {
        const auto value = parse(text);
        if (value && *value >= min && *value <= max) return std::string();
        return fmt::format("expected {} in [{}, {}], found \"{}\"", what, min, max, text);
      },
      fmt::format("[{}, {}]", min, max));
}
CLI::Validator integerIn(std::uint64_t min, std::uint64_t max) {
  return within(min, max, vehicles::cli::parseUnsigned, "an integer");
}
CLI::Validator numberIn(double min, double max) {
  return within(min, max, vehicles::cli::parseFinite, "a number");
}

constexpr std::uint64_t kMaxJobs = 4096;  // sweep --jobs

}  // namespace

int main(int argc, char** argv) {
  vehicles::installMemoryReserve(16u << 20);
  CLI::App app{"vehicles: behaviour-based control of Braitenberg-style robots"};
  app.require_subcommand(1);
  const vehicles::Registry registry = vehicles::builtinRegistry();
  int code = 0;
  const bool terminal = ::isatty(STDERR_FILENO);  // progress lines go to stderr

  std::vector<std::string> files;
  auto* validate = app.add_subcommand("validate", "check vehicle or controller files");
  validate->add_option("FILE", files, "JSON files")->required()->check(CLI::ExistingFile);
  validate->callback(
      [&] { code = vehicles::cli::validate(registry, files, std::cout, std::cerr); });

  bool list_json = false, list_markdown = false;
  auto* list = app.add_subcommand("list", "the behaviour and arbiter types with their parameters");
  auto* json_flag = list->add_flag("--json", list_json, "machine-readable output");
  list->add_flag("--markdown", list_markdown, "a Markdown table (the README's)")
      ->excludes(json_flag);
  list->callback([&] {
    using vehicles::cli::ListFormat;
    code = vehicles::cli::list(
        registry,
        list_json ? ListFormat::Json : (list_markdown ? ListFormat::Markdown : ListFormat::Text),
        std::cout);
  });

  auto* schema = app.add_subcommand("schema", "print the JSON Schema (draft-07) of configs");
  schema->callback([&] { code = vehicles::cli::schema(registry, std::cout); });

  std::string file, script;
  bool decide_json = false;
  auto* decide = app.add_subcommand("decide", "run a controller on a scripted percept sequence");
  decide->add_option("FILE", file, "vehicle or controller JSON")
      ->required()
      ->check(CLI::ExistingFile);
  decide->add_option("--percepts", script, "percept script JSON")
      ->required()
      ->check(CLI::ExistingFile);
  decide->add_flag("--json", decide_json, "one JSON object per tick (JSON Lines)");
  decide->callback([&] {
    code = vehicles::cli::decide(registry, file, script, decide_json, std::cout, std::cerr);
  });

  vehicles::cli::RunOptions run_options;
  std::uint64_t seed = 0;
  double duration_s = 0;
  auto* run = app.add_subcommand("run", "run a scenario headless and print a summary");
  run->add_option("SCENARIO", run_options.scenario, "scenario JSON")
      ->required()
      ->check(CLI::ExistingFile);
  auto* seed_option = run->add_option("--seed", seed, "override the scenario's seed")
                          ->check(integerIn(0, vehicles::sim::kMaxSeed));
  auto* duration_option = run->add_option("--duration", duration_s, "override the duration, s")
                              ->check(numberIn(0, vehicles::sim::kMaxDuration_s));
  run->add_option("--trace", run_options.trace_file, "write the trace (JSON Lines) here");
  run->add_option("--trace-every", run_options.trace_every, "trace every k-th step (default 1)")
      ->check(integerIn(1, std::numeric_limits<std::uint64_t>::max()));
  run->add_option("--events", run_options.events_file, "write the event log (JSON Lines) here");
  run->add_option("--save-world", run_options.save_world,
                  "write the world with every object explicit (JSON) here");
  run->add_option("--threads", run_options.threads, "threads for sensing and deciding")
      ->check(integerIn(1, vehicles::sim::kMaxThreads));
  run->callback([&] {
    if (*seed_option) run_options.seed = seed;
    if (*duration_option) run_options.duration_s = duration_s;
    run_options.progress = terminal;
    code = vehicles::cli::run(registry, run_options, std::cout, std::cerr);
  });

  vehicles::cli::ViewOptions view_options;
  std::uint64_t view_seed = 0, view_run = 0;
  double view_duration_s = 0;
  auto* view = app.add_subcommand(
      "view", "write a self-contained HTML replay of a run (open it in any browser, offline)");
  view->footer(
      "\nExamples:\n"
      "  vehicles view configs/mobbing/world.json --out mobbing.html\n"
      "  vehicles run S.json --trace t.jsonl --save-world w.json && "
      "vehicles view --trace t.jsonl --world w.json\n"
      "  vehicles view configs/mobbing/experiment.json --run 7\n"
      "  vehicles view configs/compare/mobbing_arbiters.json --world 0   (levels side by side)");
  view->add_option("INPUT", view_options.input, "scenario or experiment JSON")
      ->check(CLI::ExistingFile);
  auto* view_seed_option = view->add_option("--seed", view_seed, "override the scenario's seed")
                               ->check(integerIn(0, vehicles::sim::kMaxSeed));
  auto* view_duration_option =
      view->add_option("--duration", view_duration_s, "override the duration, s")
          ->check(numberIn(0, vehicles::sim::kMaxDuration_s));
  view->add_option("--every", view_options.every, "a frame every k-th step (default 1)")
      ->check(integerIn(1, 1000000));
  view->add_option("--out", view_options.out,
                   "the HTML file (default: the input's name with .html, here)");
  view->add_option("--trace", view_options.trace, "a trace written by run --trace")
      ->check(CLI::ExistingFile);
  view->add_option("--world", view_options.world,
                   "with --trace: the run's --save-world file; with a comparison: the world "
                   "index I, one panel per compared level");
  auto* view_run_option =
      view->add_option("--run", view_run, "an experiment's run id: replay that run")
          ->check(integerIn(0, vehicles::sim::kMaxSeed));
  view->add_option("--threads", view_options.threads, "threads for sensing and deciding")
      ->check(integerIn(1, vehicles::sim::kMaxThreads));
  view->callback([&] {
    if (*view_seed_option) view_options.seed = view_seed;
    if (*view_duration_option) view_options.duration_s = view_duration_s;
    if (*view_run_option) view_options.run_id = view_run;
    view_options.progress = terminal;
    code = vehicles::cli::view(registry, view_options, std::cout, std::cerr);
  });

  vehicles::cli::SnapshotOptions snapshot_options;
  std::uint64_t snapshot_seed = 0;
  double trail_from_s = 0;
  auto* snapshot = app.add_subcommand(
      "snapshot", "write an SVG picture of a scenario's world at a time, with trails");
  snapshot->footer(
      "\nExamples:\n  vehicles snapshot configs/mobbing/world.json --at 20 --trail-from 10 "
      "--out mobbing.svg\n  vehicles snapshot configs/mobbing/experiment.json --run 4 --at 30");
  snapshot->add_option("INPUT", snapshot_options.input, "scenario JSON, or experiment with --run")
      ->required()
      ->check(CLI::ExistingFile);
  snapshot->add_option("--at", snapshot_options.at_s, "the time shown, s")
      ->required()
      ->check(numberIn(0, vehicles::sim::kMaxDuration_s));
  auto* trail_option =
      snapshot->add_option("--trail-from", trail_from_s, "trails from this time, s (default 0)")
          ->check(numberIn(0, vehicles::sim::kMaxDuration_s));
  std::uint64_t snapshot_run = 0;
  auto* snapshot_run_option =
      snapshot->add_option("--run", snapshot_run, "an experiment's run id: that run's world")
          ->check(integerIn(0, vehicles::sim::kMaxSeed));
  auto* snapshot_seed_option =
      snapshot->add_option("--seed", snapshot_seed, "override the scenario's seed")
          ->check(integerIn(0, vehicles::sim::kMaxSeed));
  snapshot->add_option("--out", snapshot_options.out,
                       "the SVG file (default: the scenario's name with .svg, here)");
  snapshot->add_option("--title", snapshot_options.title, "a title above the picture");
  snapshot->add_option("--threads", snapshot_options.threads, "threads for sensing and deciding")
      ->check(integerIn(1, vehicles::sim::kMaxThreads));
  snapshot->callback([&] {
    if (*trail_option) snapshot_options.trail_from_s = trail_from_s;
    if (*snapshot_seed_option) snapshot_options.seed = snapshot_seed;
    if (*snapshot_run_option) snapshot_options.run_id = snapshot_run;
    snapshot_options.progress = terminal;
    code = vehicles::cli::snapshot(registry, snapshot_options, std::cout, std::cerr);
  });

  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line.append(i ? " " : "").append(argv[i]);

  // The options sweep and compare share.
  auto sweepOptions = [](CLI::App* command, vehicles::cli::SweepCommand& c) {
    command->add_option("EXPERIMENT", c.experiment, "experiment JSON")
        ->required()
        ->check(CLI::ExistingFile);
    command->add_option("--out", c.out_dir, "output folder (default results/<experiment name>)");
    command->add_option("--jobs,-j", c.jobs, "worker threads (0: all cores; default 1)")
        ->check(integerIn(0, kMaxJobs));
    command->add_flag("--resume", c.resume, "continue the sweep recorded in the output folder");
    command->add_flag("--quiet,-q", c.quiet, "no progress or timing lines");
  };

  vehicles::cli::SweepCommand sweep_command;
  sweep_command.command_line = command_line;
  auto* sweep =
      app.add_subcommand("sweep", "run an experiment's factorial sweep, print its tables");
  sweepOptions(sweep, sweep_command);
  sweep->add_option("--shard", sweep_command.shard,
                    "run only shard i of n (i/n); join the shards with merge");
  sweep->callback(
      [&] { code = vehicles::cli::sweep(registry, sweep_command, std::cout, std::cerr); });

  vehicles::cli::SweepCommand compare_command;
  compare_command.command_line = command_line;
  compare_command.compare = true;
  auto* compare = app.add_subcommand(
      "compare", "run an experiment that compares a factor's levels (e.g. arbiters) side by side");
  sweepOptions(compare, compare_command);
  compare->add_option("--factor", compare_command.compare_factor,
                      "the compared factor (default: the experiment's \"compare\" block)");
  compare->add_option("--baseline", compare_command.compare_baseline,
                      "the level the others are compared with (default: its first level)");
  compare->callback(
      [&] { code = vehicles::cli::sweep(registry, compare_command, std::cout, std::cerr); });

  vehicles::cli::MergeCommand merge_command;
  merge_command.command_line = command_line;
  auto* merge = app.add_subcommand("merge", "join the output folders of sweep shards");
  merge->add_option("EXPERIMENT", merge_command.experiment, "experiment JSON")
      ->required()
      ->check(CLI::ExistingFile);
  merge->add_option("--out", merge_command.out_dir, "output folder");
  merge->add_option("SHARD_DIR", merge_command.shards, "the shards' output folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->callback(
      [&] { code = vehicles::cli::merge(registry, merge_command, std::cout, std::cerr); });

  vehicles::cli::AnalyzeOptions analyze_options;
  auto* analyze = app.add_subcommand("analyze", "repeated-measures ANOVA of a runs table");
  analyze->add_option("RUNS", analyze_options.runs, "runs CSV (long format)")
      ->required()
      ->check(CLI::ExistingFile);
  analyze->add_option("--dv", analyze_options.dv, "dependent variable column");
  analyze->add_option("--within", analyze_options.within, "within-subject factor columns")
      ->delimiter(',');
  analyze->add_option("--subject", analyze_options.subject, "subject column");
  analyze->add_option("--levels", analyze_options.levels, "level order: FACTOR=L1,L2,...");
  analyze->add_option("--contrast", analyze_options.contrasts,
                      "[NAME=]FACTOR:KIND[*FACTOR:KIND][@FAMILY], KIND helmert, adjacent, "
                      "vs_control[(LEVEL)] or weights w1,w2,...");
  analyze
      ->add_option("--spec", analyze_options.spec_file,
                   "JSON with the analyses (an experiment file's \"analysis\")")
      ->check(CLI::ExistingFile);
  analyze->add_option("--json", analyze_options.json_file, "also write the results as JSON here");
  analyze->callback([&] { code = vehicles::cli::analyze(analyze_options, std::cout, std::cerr); });

  vehicles::cli::PlotOptions plot_options;
  auto* plot = app.add_subcommand("plot", "SVG figures of a runs table");
  plot->add_option("RUNS", plot_options.runs, "runs CSV (long format)")
      ->required()
      ->check(CLI::ExistingFile);
  plot->add_option("--out", plot_options.out_dir, "directory for the SVG files")->required();
  plot->add_option("--measure", plot_options.measure, "interaction plot: numeric column");
  plot->add_option("--x", plot_options.x, "interaction plot: factor on the x axis");
  plot->add_option("--lines", plot_options.lines, "interaction plot: one line per level");
  plot->add_option("--outcome", plot_options.outcome, "stacked bars: category column")
      ->capture_default_str();
  plot->add_option("--by", plot_options.by, "stacked bars: one panel per factor")->delimiter(',');
  plot->add_option("--categories", plot_options.categories, "stacking order, bottom first")
      ->delimiter(',');
  plot->add_option("--levels", plot_options.levels, "level order: FACTOR=L1,L2,...");
  plot->callback([&] { code = vehicles::cli::plot(plot_options, std::cout, std::cerr); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a usage error exits 2, as the subcommands do,
    // rather than with CLI11's own codes (105 for a failed check, 106 for a failed conversion).
    return app.exit(e) == 0 ? 0 : 2;
  }
  return code;
}
