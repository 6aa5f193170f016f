#include "sweep_outputs.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "vehicles/experiment/compare.h"
#include "vehicles/experiment/csv.h"
#include "vehicles/experiment/files.h"
#include "vehicles/experiment/plot.h"
#include "vehicles/experiment/stats.h"
#include "vehicles/experiment/summary.h"

namespace vehicles::experiment {

namespace fs = std::filesystem;

namespace {

// The columns of runs.csv the analyses and their figures read.
std::vector<std::size_t> analysedColumns(const Experiment& e,
                                         const std::vector<std::string>& columns) {
  std::set<std::string> names = {"outcome"};  // (defaultFigures' stacked bars)
  for (const AnovaSpec& spec : e.analyses) {
    names.insert(spec.subject);
    names.insert(spec.dv);
    names.insert(spec.within.begin(), spec.within.end());
  }
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (names.count(columns[i])) used.push_back(i);
  }
  return used;
}

void writeAnalyses(const Experiment& e, const CsvTable& table, const fs::path& dir,
                   SweepOutcome& outcome) {
  Json results = Json::array();
  FigureSet figures;
  std::set<std::string> names;
  for (const AnovaSpec& spec : e.analyses) {
    const AnovaResult result = rmAnova(table, spec);
    outcome.analysis_text.append("\n").append(formatAnova(result));
    results.push_back(anovaToJson(result));
    const FigureSet set = defaultFigures(table, spec);
    for (const auto& b : set.bars) {
      if (names.insert(figureFileName(b)).second) figures.bars.push_back(b);
    }
    for (const auto& p : set.interactions) {
      if (names.insert(figureFileName(p)).second) figures.interactions.push_back(p);
    }
  }
  writeFileAtomically((dir / "analysis.txt").string(), outcome.analysis_text);
  writeFileAtomically((dir / "analysis.json").string(), results.dump(2) + "\n");
  outcome.figures = writeFigures(table, figures, dir.string());
}

}  // namespace

SweepOutcome writeOutputs(const Experiment& e, const RunSource& runs, bool write_events,
                          const std::string& out_dir, const Json& manifest) {
  const std::vector<std::string> columns = runColumns(e);
  const fs::path dir(out_dir);
  OutputFile csv((dir / "runs.csv").string()), jsonl((dir / "runs.jsonl").string()),
      timing((dir / "timing.csv").string());
  OutputFile events(write_events ? (dir / journal::kEventsFile).string() : std::string());
  csv.stream() << csvRow(columns);
  timing.stream() << "run,wall_s\n";

  const std::vector<std::size_t> analysed = analysedColumns(e, columns);
  CsvTable table;
  table.file = (dir / "runs.csv").string();
  for (std::size_t c : analysed) table.header.push_back(columns[c]);

  std::vector<std::vector<Json>> rows;
  rows.reserve(e.runCount());
  std::vector<std::string> fields;
  for (std::size_t id = 0; id < e.runCount(); ++id) {
    journal::Record r = runs.record(id);
    fields.clear();
    for (const Json& v : r.values) fields.push_back(csvValue(v));
    csv.stream() << csvRow(fields);
    jsonl.stream() << runsJsonlRow(columns, r.values, r.details);
    timing.stream() << id << ',' << Json(r.wall_s).dump() << '\n';
    if (write_events && r.events_bytes > 0) events.stream() << runs.events(id);
    if (!e.analyses.empty()) {
      std::vector<std::string> row;
      row.reserve(analysed.size());
      for (std::size_t c : analysed) row.push_back(fields[c]);
      table.rows.push_back(std::move(row));
      table.lines.push_back(id + 2);
    }
    rows.push_back(std::move(r.values));
  }
  csv.commit();
  jsonl.commit();
  timing.commit();
  if (write_events) events.commit();

  SweepOutcome outcome;
  const Summary summary = summarize(e, rows);
  writeFileAtomically((dir / "summary.txt").string(), summary.text);
  outcome.summary_text = summary.text;
  writeFileAtomically((dir / "summary.json").string(), summary.json.dump(2) + "\n");
  if (!e.analyses.empty()) writeAnalyses(e, table, dir, outcome);
  if (e.compare) {
    const CompareReport report = compareRuns(e, *e.compare, rows);
    writeFileAtomically((dir / "compare.txt").string(), report.text);
    outcome.compare_text = report.text;
    writeFileAtomically((dir / "compare.json").string(), report.json.dump(2) + "\n");
    writeFileAtomically((dir / "compare.svg").string(), report.svg);
  }
  writeFileAtomically((dir / "manifest.json").string(), manifest.dump(2) + "\n");
  outcome.complete = true;
  return outcome;
}

}  // namespace vehicles::experiment
