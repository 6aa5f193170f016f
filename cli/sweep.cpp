// vehicles sweep / merge: factorial experiments.
#include "vehicles/experiment/sweep.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "commands.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/experiment.h"

namespace vehicles::cli {

namespace {

std::string defaultOut(const std::string& experiment_file) {
  return (std::filesystem::path("results") / std::filesystem::path(experiment_file).stem())
      .string();
}

void printOutcome(const experiment::Experiment& e, const experiment::SweepOutcome& s,
                  const std::string& out_dir, std::ostream& out) {
  // The texts finalize wrote to summary.txt, compare.txt and analysis.txt.
  out << s.summary_text << s.compare_text << s.analysis_text;
  out << "\nwritten to " << out_dir << " (runs.csv, runs.jsonl, events.jsonl, summary.txt, "
      << "summary.json, " << (e.compare ? "compare.txt, compare.json, compare.svg, " : "")
      << (e.analyses.empty() ? "" : "analysis.txt, analysis.json, ");
  for (const std::string& f : s.figures) {
    out << std::filesystem::path(f).filename().string() << ", ";
  }
  out << "timing.csv, manifest.json)\n";
}

}  // namespace

int sweep(const Registry& registry, const SweepCommand& command, std::ostream& out,
          std::ostream& err) {
  try {
    Json document = loadJsonFile(command.experiment);
    if (command.compare) {
      if (!document.is_object()) {
        err << command.experiment << ": an experiment object is expected\n";
        return 1;
      }
      if (!command.compare_factor.empty()) document["compare"]["factor"] = command.compare_factor;
      if (!command.compare_baseline.empty()) {
        document["compare"]["baseline"] = command.compare_baseline;
      }
      if (!document.contains("compare")) {
        err << "vehicles compare: " << command.experiment
            << " has no \"compare\" block; add one or give --factor (and --baseline)\n";
        return 2;
      }
    }
    std::optional<experiment::Experiment> loaded;
    try {
      loaded = experiment::experimentFromJson(document, command.experiment, registry);
    } catch (const ConfigError& ex) {
      // A value given on the command line is the option's mistake, not the file's.
      const std::pair<const char*, const std::string*> options[] = {
          {"factor", &command.compare_factor}, {"baseline", &command.compare_baseline}};
      for (const auto& [name, value] : options) {
        if (command.compare && !value->empty() && ex.pointer() == std::string("/compare/") + name) {
          err << "vehicles compare: --" << name << ": expected " << ex.expected() << ", found "
              << ex.found() << "\n";
          return 2;
        }
      }
      throw;
    }
    const experiment::Experiment& e = *loaded;
    experiment::SweepOptions o;
    o.out_dir = command.out_dir.empty() ? defaultOut(command.experiment) : command.out_dir;
    o.jobs = command.jobs;
    o.resume = command.resume;
    o.progress = !command.quiet && ::isatty(STDERR_FILENO);
    o.command_line = command.command_line;
    if (!command.shard.empty()) {
      // (strictly: sscanf's %zu would read "1/-1" as shard 1 of 2^64 - 1)
      const std::string_view text = command.shard;
      const std::size_t slash = text.find('/');
      const auto i = slash == text.npos ? std::nullopt : parseUnsigned(text.substr(0, slash));
      const auto n = slash == text.npos ? std::nullopt : parseUnsigned(text.substr(slash + 1));
      if (!i || !n || *n == 0 || *i >= *n) {
        err << "vehicles sweep: --shard expects i/n with 0 <= i < n (e.g. 0/4), not \""
            << command.shard << "\"\n";
        return 2;
      }
      o.shard_index = *i;
      o.shard_count = *n;
    }
    const experiment::SweepOutcome s = experiment::runSweep(e, registry, o, err);
    if (!s.complete) {
      if (!command.quiet) {
        err << "ran " << s.ran << " runs in " << s.wall_s << " s\n";
      }
      out << "shard " << o.shard_index << "/" << o.shard_count << ": " << s.total
          << " runs recorded in " << o.out_dir << "; join the shards with: vehicles merge "
          << command.experiment << " --out DIR SHARD_DIR...\n";
      return 0;
    }
    printOutcome(e, s, o.out_dir, out);
    if (!command.quiet) {
      char line[200];
      std::snprintf(
          line, sizeof line, "ran %zu of %zu runs in %.3f s (%.1f runs/s) on %d job%s%s\n", s.ran,
          s.total, s.wall_s, s.wall_s > 0 ? static_cast<double>(s.ran) / s.wall_s : 0.0, s.jobs,
          s.jobs == 1 ? "" : "s",
          s.recorded ? (", " + std::to_string(s.recorded) + " recorded before").c_str() : "");
      out.flush();
      err << line;
    }
    return 0;
  } catch (const ConfigError& ex) {
    err << ex.what() << "\n";
  } catch (const std::exception& ex) {
    err << (command.compare ? "vehicles compare: " : "vehicles sweep: ") << errorText(ex) << "\n";
  }
  return 1;
}

int merge(const Registry& registry, const MergeCommand& command, std::ostream& out,
          std::ostream& err) {
  try {
    const experiment::Experiment e = experiment::loadExperiment(command.experiment, registry);
    const std::string out_dir =
        command.out_dir.empty() ? defaultOut(command.experiment) : command.out_dir;
    const experiment::SweepOutcome s =
        experiment::mergeShards(e, command.shards, out_dir, command.command_line);
    printOutcome(e, s, out_dir, out);
    return 0;
  } catch (const ConfigError& ex) {
    err << ex.what() << "\n";
  } catch (const std::exception& ex) {
    err << "vehicles merge: " << errorText(ex) << "\n";
  }
  return 1;
}

}  // namespace vehicles::cli
