#include "app.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "commands.h"
#include "data_dir.h"
#include "vehicles/core/errors.h"
#include "vehicles/sim/scenario.h"
#include "vehicles/version.h"

namespace vehicles::cli {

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
  return within(min, max, parseUnsigned, "an integer");
}
CLI::Validator numberIn(double min, double max) {
  return within(min, max, parseFinite, "a number");
}

constexpr std::uint64_t kMaxJobs = 4096;  // sweep --jobs

}  // namespace

struct CommandLine::Values {
  std::vector<std::string> files;  // validate
  std::string validate_robot;      // validate --robot
  bool list_json = false, list_markdown = false, list_reference = false;
  std::string list_name;     // list NAME
  std::string file, script;  // decide
  bool decide_json = false;
  RunOptions run_options;
  std::uint64_t seed = 0;
  double duration_s = 0;
  ViewOptions view_options;
  std::uint64_t view_seed = 0, view_run = 0;
  double view_duration_s = 0;
  SnapshotOptions snapshot_options;
  std::uint64_t snapshot_seed = 0, snapshot_run = 0;
  double trail_from_s = 0;
  SweepCommand sweep_command, compare_command;
  MergeCommand merge_command;
  AnalyzeOptions analyze_options;
  PlotOptions plot_options;
  std::vector<std::string> plugins;  // (main loads them before the parse: for --help only)
};

namespace {

// Each command's examples, one per line, for its --help.
const std::map<std::string, std::string> kExamples = {
    {"validate",
     "  vehicles validate configs/vehicles/fear_avoid.json configs/mobbing/world.json\n"
     "  vehicles validate configs/vehicles/fear_avoid.json --robot configs/robots/epuck.json"},
    {"list",
     "  vehicles list\n  vehicles list wander\n  vehicles list --json\n  vehicles list "
     "--reference"},
    {"schema", "  vehicles schema > schema/vehicles.schema.json"},
    {"decide",
     "  vehicles decide configs/mobbing/controller.json --percepts "
     "configs/percepts/mobbing_demo.json"},
    {"run",
     "  vehicles run configs/examples/braitenberg_2b.json --duration 10\n"
     "  vehicles run configs/mobbing/world.json --events events.jsonl --profile"},
    {"view",
     "  vehicles view configs/mobbing/world.json --out mobbing.html\n"
     "  vehicles view configs/mobbing/experiment.json --run 4 --out run4.html"},
    {"snapshot",
     "  vehicles snapshot configs/mobbing/experiment.json --run 4 --at 25 --trail-from 15 --out "
     "m.svg"},
    {"sweep",
     "  vehicles sweep configs/mobbing/experiment.json --jobs 2\n"
     "  vehicles sweep configs/mobbing/experiment.json --out part0 --shard 0/4"},
    {"compare",
     "  vehicles compare configs/compare/seeker_arbiters.json --jobs 2\n"
     "  vehicles compare EXPERIMENT.json --factor arbiter --baseline subsumption"},
    {"merge", "  vehicles merge configs/mobbing/experiment.json --out all part0 part1 part2 part3"},
    {"analyze",
     "  vehicles analyze results/mobbing/runs.csv --spec configs/mobbing/experiment.json\n"
     "  vehicles analyze runs.csv --dv participation --within range,group_size --subject world"},
    {"plot",
     "  vehicles plot runs.csv --out figures --measure participation --x range --lines "
     "group_size"},
};

}  // namespace

CommandLine::~CommandLine() = default;

// Each callback runs when the parse chose its subcommand and every check passed; it only
// stores the command (with what it read) in action_. The lambdas capture this and v, which
// outlive the app that owns them.
CommandLine::CommandLine(const Registry& registry, std::string command_line, bool terminal)
    : registry_(registry),
      terminal_(terminal),
      values_(std::make_unique<Values>()),
      app_("vehicles: behaviour-based control of Braitenberg-style robots") {
  Values* v = values_.get();
  CLI::App& app = app_;
  app.require_subcommand(1);
  // Two flags that print one line and exit 0 without a command. CLI11's version flag throws
  // CallForVersion from the parse, whose text main() prints (CLI::App::exit); --data-dir does the
  // same with the folder it found, and is a usage error naming both places when there is none.
  app.set_version_flag("--version", std::string("vehicles ") + VEHICLES_VERSION_STRING,
                       "print the version (vehicles X.Y.Z) and exit");
  app.add_flag_callback(
      "--data-dir",
      [] {
        if (const auto dir = dataDir()) throw CLI::CallForVersion(dir->string(), 0);
        struct NotFound : CLI::ParseError {
          NotFound() : ParseError("DataDirNotFound", dataDirNotFound(), 1) {}
        };
        throw NotFound();
      },
      "print the folder of the shipped data (configs/, schema/, examples/) and exit: "
      "PREFIX/share/vehicles for the command installed in PREFIX/bin, else the source tree it "
      "was built from");
  // (main() takes --plugin out of the command line and loads the libraries before the parse;
  // declared here for --help)
  app.add_option("--plugin", v->plugins,
                 "load a plug-in library (.so) first: repeatable, before or after the command "
                 "(docs/plugins.md)");

  auto* validate = app.add_subcommand(
      "validate", "check files of any kind (vehicles, robot models, scenarios, experiments, ...)");
  // (no existence check here: a file that cannot be read is reported with the others, each in
  // turn, and the exit status is 1)
  validate->add_option("FILE", v->files, "JSON files")->required();
  validate
      ->add_option("--robot", v->validate_robot,
                   "a robot model file: check that the vehicles read only its sensor groups")
      ->check(CLI::ExistingFile);
  validate->callback([this, v] {
    action_ = [this, v] {
      return vehicles::cli::validate(registry_, v->files, v->validate_robot, std::cout, std::cerr);
    };
  });

  auto* list = app.add_subcommand("list",
                                  "every kind with its parameters: behaviours, arbiters, metrics, "
                                  "sensors, conditions, actions");
  list->add_option("NAME", v->list_name, "only this kind (e.g. fear), with an example");
  auto* json_flag = list->add_flag("--json", v->list_json, "machine-readable output");
  auto* markdown_flag =
      list->add_flag("--markdown", v->list_markdown, "a Markdown table of every kind")
          ->excludes(json_flag);
  list->add_flag("--reference", v->list_reference,
                 "the whole of docs/reference.md (Markdown: every kind with its parameters)")
      ->excludes(json_flag)
      ->excludes(markdown_flag);
  list->callback([this, v] {
    action_ = [this, v] {
      const ListFormat format = v->list_json        ? ListFormat::Json
                                : v->list_markdown  ? ListFormat::Markdown
                                : v->list_reference ? ListFormat::Reference
                                                    : ListFormat::Text;
      return vehicles::cli::list(registry_, format, std::cout, v->list_name, std::cerr);
    };
  });

  auto* schema = app.add_subcommand("schema", "print the JSON Schema (draft-07) of configs");
  schema->callback(
      [this] { action_ = [this] { return vehicles::cli::schema(registry_, std::cout); }; });

  auto* decide = app.add_subcommand("decide", "run a controller on a scripted percept sequence");
  decide->add_option("FILE", v->file, "vehicle or controller JSON")
      ->required()
      ->check(CLI::ExistingFile);
  decide->add_option("--percepts", v->script, "percept script JSON")
      ->required()
      ->check(CLI::ExistingFile);
  decide->add_flag("--json", v->decide_json, "one JSON object per tick (JSON Lines)");
  decide->callback([this, v] {
    action_ = [this, v] {
      return vehicles::cli::decide(registry_, v->file, v->script, v->decide_json, std::cout,
                                   std::cerr);
    };
  });

  RunOptions& run_options = v->run_options;
  auto* run = app.add_subcommand("run", "run a scenario headless and print a summary");
  run->add_option("SCENARIO", run_options.scenario, "scenario JSON")
      ->required()
      ->check(CLI::ExistingFile);
  auto* seed_option = run->add_option("--seed", v->seed, "override the scenario's seed")
                          ->check(integerIn(0, sim::kMaxSeed));
  auto* duration_option = run->add_option("--duration", v->duration_s, "override the duration, s")
                              ->check(numberIn(0, sim::kMaxDuration_s));
  run->add_option("--trace", run_options.trace_file, "write the trace (JSON Lines) here");
  run->add_option("--trace-every", run_options.trace_every, "trace every k-th step (default 1)")
      ->check(integerIn(1, std::numeric_limits<std::uint64_t>::max()));
  run->add_option("--events", run_options.events_file, "write the event log (JSON Lines) here");
  run->add_option("--save-world", run_options.save_world,
                  "write the world with every object explicit (JSON) here");
  run->add_option("--threads", run_options.threads, "threads for sensing and deciding")
      ->check(integerIn(1, sim::kMaxThreads));
  run->add_flag("--profile", run_options.profile,
                "print the time of each phase of the step and what it did");
  run->callback([this, v, seed_option, duration_option] {
    if (*seed_option) v->run_options.seed = v->seed;
    if (*duration_option) v->run_options.duration_s = v->duration_s;
    v->run_options.progress = terminal_;
    action_ = [this, v] {
      return vehicles::cli::run(registry_, v->run_options, std::cout, std::cerr);
    };
  });

  ViewOptions& view_options = v->view_options;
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
  auto* view_seed_option = view->add_option("--seed", v->view_seed, "override the scenario's seed")
                               ->check(integerIn(0, sim::kMaxSeed));
  auto* view_duration_option =
      view->add_option("--duration", v->view_duration_s, "override the duration, s")
          ->check(numberIn(0, sim::kMaxDuration_s));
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
      view->add_option("--run", v->view_run, "an experiment's run id: replay that run")
          ->check(integerIn(0, sim::kMaxSeed));
  view->add_option("--threads", view_options.threads, "threads for sensing and deciding")
      ->check(integerIn(1, sim::kMaxThreads));
  view->callback([this, v, view_seed_option, view_duration_option, view_run_option] {
    if (*view_seed_option) v->view_options.seed = v->view_seed;
    if (*view_duration_option) v->view_options.duration_s = v->view_duration_s;
    if (*view_run_option) v->view_options.run_id = v->view_run;
    v->view_options.progress = terminal_;
    action_ = [this, v] {
      return vehicles::cli::view(registry_, v->view_options, std::cout, std::cerr);
    };
  });

  SnapshotOptions& snapshot_options = v->snapshot_options;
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
      ->check(numberIn(0, sim::kMaxDuration_s));
  auto* trail_option =
      snapshot->add_option("--trail-from", v->trail_from_s, "trails from this time, s (default 0)")
          ->check(numberIn(0, sim::kMaxDuration_s));
  auto* snapshot_run_option =
      snapshot->add_option("--run", v->snapshot_run, "an experiment's run id: that run's world")
          ->check(integerIn(0, sim::kMaxSeed));
  auto* snapshot_seed_option =
      snapshot->add_option("--seed", v->snapshot_seed, "override the scenario's seed")
          ->check(integerIn(0, sim::kMaxSeed));
  snapshot->add_option("--out", snapshot_options.out,
                       "the SVG file (default: the scenario's name with .svg, here)");
  snapshot->add_option("--title", snapshot_options.title, "a title above the picture");
  snapshot->add_option("--threads", snapshot_options.threads, "threads for sensing and deciding")
      ->check(integerIn(1, sim::kMaxThreads));
  snapshot->callback([this, v, trail_option, snapshot_seed_option, snapshot_run_option] {
    if (*trail_option) v->snapshot_options.trail_from_s = v->trail_from_s;
    if (*snapshot_seed_option) v->snapshot_options.seed = v->snapshot_seed;
    if (*snapshot_run_option) v->snapshot_options.run_id = v->snapshot_run;
    v->snapshot_options.progress = terminal_;
    action_ = [this, v] {
      return vehicles::cli::snapshot(registry_, v->snapshot_options, std::cout, std::cerr);
    };
  });

  // The options sweep and compare share.
  auto sweepOptions = [](CLI::App* command, SweepCommand& c) {
    command->add_option("EXPERIMENT", c.experiment, "experiment JSON")
        ->required()
        ->check(CLI::ExistingFile);
    command->add_option("--out", c.out_dir,
                        "output folder (default results/NAME, NAME the experiment file's name "
                        "without .json)");
    command->add_option("--jobs,-j", c.jobs, "worker threads (0: all cores; default 1)")
        ->check(integerIn(0, kMaxJobs));
    command->add_flag("--resume", c.resume, "continue the sweep recorded in the output folder");
    command->add_flag("--quiet,-q", c.quiet, "no progress or timing lines");
  };

  SweepCommand& sweep_command = v->sweep_command;
  sweep_command.command_line = command_line;
  auto* sweep =
      app.add_subcommand("sweep", "run an experiment's factorial sweep, print its tables");
  sweepOptions(sweep, sweep_command);
  sweep->add_option("--shard", sweep_command.shard,
                    "run only shard i of n (i/n); join the shards with merge");
  sweep->callback([this, v] {
    action_ = [this, v] {
      return vehicles::cli::sweep(registry_, v->sweep_command, std::cout, std::cerr);
    };
  });

  SweepCommand& compare_command = v->compare_command;
  compare_command.command_line = command_line;
  compare_command.compare = true;
  auto* compare = app.add_subcommand(
      "compare", "run an experiment that compares a factor's levels (e.g. arbiters) side by side");
  sweepOptions(compare, compare_command);
  compare->add_option("--factor", compare_command.compare_factor,
                      "the compared factor (default: the experiment's \"compare\" block)");
  compare->add_option("--baseline", compare_command.compare_baseline,
                      "the level the others are compared with (default: its first level)");
  compare->callback([this, v] {
    action_ = [this, v] {
      return vehicles::cli::sweep(registry_, v->compare_command, std::cout, std::cerr);
    };
  });

  MergeCommand& merge_command = v->merge_command;
  merge_command.command_line = std::move(command_line);
  auto* merge = app.add_subcommand("merge", "join the output folders of sweep shards");
  merge->add_option("EXPERIMENT", merge_command.experiment, "experiment JSON")
      ->required()
      ->check(CLI::ExistingFile);
  merge->add_option("--out", merge_command.out_dir,
                    "output folder (default results/NAME, NAME the experiment file's name "
                    "without .json, as for sweep)");
  merge->add_option("SHARD_DIR", merge_command.shards, "the shards' output folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  merge->callback([this, v] {
    action_ = [this, v] {
      return vehicles::cli::merge(registry_, v->merge_command, std::cout, std::cerr);
    };
  });

  AnalyzeOptions& analyze_options = v->analyze_options;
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
  analyze->callback([this, v] {
    action_ = [v] { return vehicles::cli::analyze(v->analyze_options, std::cout, std::cerr); };
  });

  PlotOptions& plot_options = v->plot_options;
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
  plot->callback([this, v] {
    action_ = [v] { return vehicles::cli::plot(v->plot_options, std::cout, std::cerr); };
  });
  // Every command's --help ends with examples, run from the repository's root (a check runs
  // the quick ones).
  for (CLI::App* sub : app.get_subcommands({})) {
    if (auto it = kExamples.find(sub->get_name()); it != kExamples.end()) {
      sub->footer("\nExamples:\n" + it->second);
    }
  }
}

std::string CommandLine::misspelling(int argc, const char* const* argv) const {
  if (argc < 2) return "";
  const std::string first = argv[1];
  std::vector<std::string> commands;
  const CLI::App* command = nullptr;
  for (const CLI::App* sub : app_.get_subcommands({})) {
    commands.push_back(sub->get_name());
    if (sub->get_name() == first) command = sub;
  }
  if (!command) {
    if (first.starts_with("-")) return "";
    return "error: there is no command \"" + first + "\"" + didYouMean(first, commands) +
           "; the commands are " + joinNames(commands) + ". Run with --help for more information.";
  }
  // The first option the command does not know, with the closest one it does.
  std::vector<std::string> options;
  for (const CLI::Option* o : command->get_options()) {
    for (const auto& name : o->get_lnames()) options.push_back("--" + name);
  }
  for (int i = 2; i < argc; ++i) {
    std::string word = argv[i];
    if (word == "--") break;
    if (!word.starts_with("--")) continue;
    word = word.substr(0, word.find('='));
    if (std::find(options.begin(), options.end(), word) != options.end()) continue;
    const std::string close = closestMatch(word, options);
    return "error: " + first + " has no option " + word +
           (close.empty() ? "" : " (did you mean " + close + "?)") + "; see vehicles " + first +
           " --help.";
  }
  return "";
}

}  // namespace vehicles::cli
