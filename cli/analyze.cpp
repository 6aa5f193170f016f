// `vehicles analyze` (repeated-measures ANOVA tables of a runs table) and `vehicles plot` (its
// SVG figures).
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>

#include "commands.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"
#include "vehicles/experiment/csv.h"
#include "vehicles/experiment/plot.h"
#include "vehicles/experiment/stats.h"

namespace vehicles::cli {

namespace {

namespace ex = vehicles::experiment;

// A usage problem in an option's value (exit code 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "--levels range=inf,0.5,0.1" entries into a level order.
ex::LevelOrder parseLevels(const std::vector<std::string>& entries) {
  ex::LevelOrder order;
  for (const auto& entry : entries) {
    const std::size_t equals = entry.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == entry.size()) {
      throw UsageError("--levels \"" + entry + "\": expected FACTOR=LEVEL,LEVEL,...");
    }
    std::vector<std::string> levels;
    std::size_t start = equals + 1;
    while (start <= entry.size()) {
      const std::size_t comma = std::min(entry.find(',', start), entry.size());
      levels.push_back(entry.substr(start, comma - start));
      if (levels.back().empty()) {
        throw UsageError("--levels \"" + entry + "\": an empty level label");
      }
      start = comma + 1;
    }
    if (!order.emplace(entry.substr(0, equals), levels).second) {
      throw UsageError("--levels: " + entry.substr(0, equals) + " is given twice");
    }
  }
  return order;
}

// The analyses of a JSON file: an experiment file (its "analysis" entry), an array of analyses
// or one analysis.
std::vector<ex::AnovaSpec> readAnalyses(const std::string& file) {
  // (as every configuration is read: line and column of a syntax error, duplicate keys and
  // runaway nesting refused)
  const nlohmann::json doc = loadJsonFile(file);
  if (doc.is_object() && doc.contains("analysis")) {
    return ex::anovaSpecsFromJson(doc.at("analysis"), file, "/analysis");
  }
  return ex::anovaSpecsFromJson(doc, file, "");
}

}  // namespace

int analyze(const AnalyzeOptions& options, std::ostream& out, std::ostream& err) {
  try {
    const std::string conflict = sameFileConflict(
        {{"--json", options.json_file}}, {{"RUNS", options.runs}, {"--spec", options.spec_file}});
    if (!conflict.empty()) throw UsageError(conflict);
    std::vector<ex::AnovaSpec> specs;
    if (!options.spec_file.empty()) {
      if (!options.dv.empty() || !options.within.empty() || !options.subject.empty() ||
          !options.contrasts.empty() || !options.levels.empty()) {
        throw UsageError(
            "--spec gives the whole analysis; leave out --dv, --within, --subject, "
            "--levels and --contrast");
      }
      specs = readAnalyses(options.spec_file);
    } else {
      if (options.dv.empty() || options.within.empty() || options.subject.empty()) {
        throw UsageError("give --dv, --within and --subject (or --spec FILE)");
      }
      ex::AnovaSpec spec;
      spec.dv = options.dv;
      spec.within = options.within;
      spec.subject = options.subject;
      spec.levels = parseLevels(options.levels);
      for (const auto& text : options.contrasts) {
        try {
          spec.contrasts.push_back(ex::parseContrast(text));
        } catch (const std::runtime_error& e) {
          throw UsageError(std::string("--contrast: ") + e.what());
        }
      }
      specs.push_back(spec);
    }
    const ex::CsvTable runs = ex::readCsv(options.runs);
    nlohmann::json json = nlohmann::json::array();
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const ex::AnovaResult result = ex::rmAnova(runs, specs[i]);
      out << (i ? "\n" : "") << ex::formatAnova(result);
      json.push_back(ex::anovaToJson(result));
    }
    if (!options.json_file.empty()) {
      ex::writeFileAtomically(options.json_file,
                              (json.size() == 1 ? json[0] : json).dump(2) + "\n");
    }
    return 0;
  } catch (const UsageError& e) {
    err << "vehicles analyze: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << errorText(e) << "\n";
    return 1;
  }
}

int plot(const PlotOptions& options, std::ostream& out, std::ostream& err) {
  try {
    ex::FigureSet set;
    const ex::LevelOrder levels = parseLevels(options.levels);
    const bool interaction =
        !options.measure.empty() || !options.x.empty() || !options.lines.empty();
    if (interaction) {
      if (options.measure.empty() || options.x.empty() || options.lines.empty()) {
        throw UsageError("an interaction plot needs --measure, --x and --lines");
      }
      set.interactions.push_back({options.measure, options.x, options.lines, levels, "", ""});
    }
    if (!options.by.empty()) {
      ex::StackedBarsSpec bars;
      bars.outcome = options.outcome;
      bars.by = options.by;
      bars.categories = options.categories;
      bars.levels = levels;
      set.bars.push_back(bars);
    } else if (!options.categories.empty()) {
      throw UsageError("--categories needs --by (the factors of the stacked bars)");
    }
    if (set.bars.empty() && set.interactions.empty()) {
      throw UsageError(
          "nothing to plot: give --measure, --x and --lines (interaction plot) and/or --by "
          "(stacked bars of --outcome)");
    }
    const ex::CsvTable runs = ex::readCsv(options.runs);
    for (const auto& path : ex::writeFigures(runs, set, options.out_dir)) out << path << "\n";
    return 0;
  } catch (const UsageError& e) {
    err << "vehicles plot: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << errorText(e) << "\n";
    return 1;
  }
}

}  // namespace vehicles::cli
