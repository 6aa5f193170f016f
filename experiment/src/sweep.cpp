#include "vehicles/experiment/sweep.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <new>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "vehicles/core/files.h"
#include "vehicles/experiment/compare.h"
#include "vehicles/experiment/csv.h"
#include "vehicles/experiment/files.h"
#include "vehicles/experiment/plot.h"
#include "vehicles/experiment/progress.h"
#include "vehicles/experiment/stats.h"
#include "vehicles/experiment/summary.h"

namespace vehicles::experiment {

namespace fs = std::filesystem;

namespace {

constexpr const char* kJournal = "journal.jsonl";
// 2: every line carries "check", the hash of its content (format 1 had none).
constexpr int kJournalFormat = 2;

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

// A journal line: the record with "check", hashText() of the record's JSON text, added, so
// that a line edited into another valid record, or damaged on disk, is found on reading.
std::string sealedLine(Json record) {
  record["check"] = hashText(record.dump());
  return record.dump() + "\n";
}

// Removes a journal line's "check" and verifies it; throws naming the line when it is missing
// or does not match the content.
void unseal(Json& record, const std::string& path, std::size_t line) {
  const auto where = path + ":" + std::to_string(line) + ": ";
  if (!record.is_object() || !record.contains("check") || !record["check"].is_string()) {
    throw std::runtime_error(where +
                             "a journal line without its checksum (\"check\"): written "
                             "by an older vehicles, or edited; the journal cannot be trusted");
  }
  const std::string stored = record["check"].get<std::string>();
  record.erase("check");
  if (hashText(record.dump()) != stored) {
    throw std::runtime_error(
        where +
        "the line's checksum does not match its content: it was changed after it was "
        "written (edited, or damaged on disk), so the journal cannot be trusted; restore "
        "the journal, or sweep again into a new --out folder");
  }
}

Json journalHeader(const Experiment& e, const SweepOptions& o) {
  return {{"vehicles_journal", kJournalFormat},
          {"config_hash", e.config_hash},
          {"runs", e.runCount()},
          {"shard", {o.shard_index, o.shard_count}},
          {"columns", runColumns(e)}};
}

// One journaled run.
struct Entry {
  std::vector<Json> values;
  Json details;
  std::string events;
  double wall_s = 0.0;
};

// Whether two records of a run agree on its results (wall time aside).
bool sameResults(const Entry& a, const Entry& b) {
  return a.values == b.values && a.events == b.events;
}

// A run's journal record.
Json entryToJson(std::size_t id, const Entry& e) {
  return {{"run", id},
          {"values", e.values},
          {"details", e.details},
          {"events", e.events},
          {"wall_s", e.wall_s}};
}

struct Journal {
  Json header;
  std::map<std::size_t, Entry> entries;
  std::size_t valid_bytes = 0;  // up to the end of the last complete line
  std::size_t file_bytes = 0;
};

// Reads a journal; a torn last line (no line end) is left out of valid_bytes.
Journal readJournal(const std::string& path) {
  const std::string text = readRegularFile(path, kMaxTableBytes, "a sweep journal");
  Journal j;
  j.file_bytes = text.size();
  std::size_t pos = 0, line = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // torn: the run was in flight
    ++line;
    Json value;
    try {
      value = Json::parse(text.begin() + static_cast<std::ptrdiff_t>(pos),
                          text.begin() + static_cast<std::ptrdiff_t>(end));
    } catch (const Json::exception& ex) {
      throw std::runtime_error(path + ":" + std::to_string(line) + ": a damaged journal line (" +
                               ex.what() + "); the journal cannot be trusted");
    }
    if (line == 1) {
      if (!value.is_object() || !value.contains("vehicles_journal")) {
        throw std::runtime_error(path + ":1: not a vehicles sweep journal");
      }
      if (value["vehicles_journal"] != kJournalFormat) {
        throw std::runtime_error(path + ":1: a journal of format " +
                                 value["vehicles_journal"].dump() +
                                 "; this vehicles reads format " + std::to_string(kJournalFormat) +
                                 " (with checksums): sweep again into a new --out folder");
      }
      unseal(value, path, line);
      j.header = value;
    } else {
      unseal(value, path, line);
      try {
        Entry e;
        if (!value.at("run").is_number_unsigned()) {
          throw std::runtime_error("expected a run id (an integer from 0), found " +
                                   value["run"].dump());
        }
        const std::size_t id = value.at("run").get<std::size_t>();
        e.values = value.at("values").get<std::vector<Json>>();
        e.details = value.at("details");
        e.events = value.at("events").get<std::string>();
        e.wall_s = value.at("wall_s").get<double>();
        if (!j.entries.emplace(id, std::move(e)).second) {
          throw std::runtime_error("run " + std::to_string(id) + " recorded twice");
        }
      } catch (const Json::exception& ex) {
        throw std::runtime_error(path + ":" + std::to_string(line) +
                                 ": a malformed journal entry (" + ex.what() + ")");
      } catch (const std::runtime_error& ex) {
        throw std::runtime_error(path + ":" + std::to_string(line) + ": " + ex.what());
      }
    }
    pos = end + 1;
  }
  j.valid_bytes = pos;
  if (j.header.is_null()) throw std::runtime_error(path + ": an empty journal");
  return j;
}

void checkJournal(const Journal& j, const Experiment& e, const std::string& path) {
  const std::string hash = j.header.value("config_hash", std::string());
  if (hash != e.config_hash) {
    throw std::runtime_error(path + " was written by another configuration (config hash " + hash +
                             ", this experiment's is " + e.config_hash +
                             "): its runs cannot be mixed with this experiment's; use another "
                             "--out folder or remove that one");
  }
  const std::size_t columns = runColumns(e).size();
  for (const auto& [id, entry] : j.entries) {
    if (id >= e.runCount() || entry.values.size() != columns) {
      throw std::runtime_error(path + ": run " + std::to_string(id) +
                               " does not fit this experiment");
    }
  }
}

// A folder without a journal that already holds files a sweep writes (runs.csv, ..., figures):
// they are not of a sweep this program can resume or merge, so writing there would replace
// them.
void refuseForeignOutputs(const std::string& out_dir) {
  static const char* const kOutputs[] = {"runs.csv",     "runs.jsonl",    "events.jsonl",
                                         "timing.csv",   "summary.txt",   "summary.json",
                                         "analysis.txt", "analysis.json", "compare.txt",
                                         "compare.json", "compare.svg",   "manifest.json"};
  std::string found;
  std::error_code error;
  for (const char* name : kOutputs) {
    if (fs::exists(fs::path(out_dir) / name, error))
      found.append(found.empty() ? "" : ", ").append(name);
  }
  if (fs::is_directory(out_dir, error)) {
    for (const auto& item : fs::directory_iterator(out_dir, error)) {
      if (item.path().extension() == ".svg" && item.path().filename() != "compare.svg") {
        found.append(found.empty() ? "" : ", ").append(item.path().filename().string());
      }
    }
  }
  if (!found.empty()) {
    throw std::runtime_error(out_dir + " holds " + found + " but no sweep journal (" + kJournal +
                             "); writing there would replace them: use another --out folder "
                             "or remove them");
  }
}

// Appends lines to the journal: write() per line (survives the process being killed),
// fdatasync at most once a second and on close (survives a crash of the machine up to then).
class JournalWriter {
 public:
  explicit JournalWriter(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(systemError("cannot open", path));
    last_sync_ = std::chrono::steady_clock::now();
  }
  ~JournalWriter() {
    if (fd_ >= 0) {
      ::fdatasync(fd_);
      ::close(fd_);
    }
  }
  void append(const std::string& line) {
    writeAll(fd_, line, path_);
    const auto now = std::chrono::steady_clock::now();
    if (now - last_sync_ > std::chrono::seconds(1)) {
      if (::fdatasync(fd_) != 0) throw std::runtime_error(systemError("cannot sync", path_));
      last_sync_ = now;
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::chrono::steady_clock::time_point last_sync_;
};

// Writes the output files from a complete set of entries.
SweepOutcome finalize(const Experiment& e, const std::map<std::size_t, Entry>& entries,
                      const std::string& out_dir, const Json& manifest) {
  const std::vector<std::string> columns = runColumns(e);
  std::string csv = csvRow(columns), jsonl, events, timing = "run,wall_s\n";
  SweepOutcome outcome;
  for (const auto& [id, entry] : entries) {
    std::vector<std::string> fields;
    for (const Json& v : entry.values) fields.push_back(csvValue(v));
    csv.append(csvRow(fields));
    jsonl.append(runsJsonlRow(columns, entry.values, entry.details));
    events.append(entry.events);
    timing.append(std::to_string(id)).append(",").append(Json(entry.wall_s).dump()).append("\n");
    outcome.rows.push_back(entry.values);
  }
  const fs::path dir(out_dir);
  writeFileAtomically((dir / "runs.csv").string(), csv);
  writeFileAtomically((dir / "runs.jsonl").string(), jsonl);
  writeFileAtomically((dir / "events.jsonl").string(), events);
  writeFileAtomically((dir / "timing.csv").string(), timing);
  const Summary summary = summarize(e, outcome.rows);
  writeFileAtomically((dir / "summary.txt").string(), summary.text);
  outcome.summary_text = summary.text;
  writeFileAtomically((dir / "summary.json").string(), summary.json.dump(2) + "\n");
  if (!e.analyses.empty()) {
    const CsvTable table = parseCsv(csv, (dir / "runs.csv").string());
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
    outcome.figures = writeFigures(table, figures, out_dir);
  }
  if (e.compare) {
    const CompareReport report = compareRuns(e, *e.compare, outcome.rows);
    writeFileAtomically((dir / "compare.txt").string(), report.text);
    outcome.compare_text = report.text;
    writeFileAtomically((dir / "compare.json").string(), report.json.dump(2) + "\n");
    writeFileAtomically((dir / "compare.svg").string(), report.svg);
  }
  writeFileAtomically((dir / "manifest.json").string(), manifest.dump(2) + "\n");
  outcome.complete = true;
  return outcome;
}

}  // namespace

std::string runsJsonlRow(const std::vector<std::string>& columns, const std::vector<Json>& values,
                         const Json& details) {
  std::string line = "{";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) line.push_back(',');
    line.append(Json(columns[i]).dump()).push_back(':');
    line.append(values[i].dump());
  }
  line.append(",\"details\":").append(details.dump()).append("}\n");
  return line;
}

std::string csvValue(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_null()) return "";
  return value.dump();
}

SweepOutcome runSweep(const Experiment& e, const Registry& registry, const SweepOptions& o,
                      std::ostream& progress) {
  if (o.shard_count == 0 || o.shard_index >= o.shard_count) {
    throw std::runtime_error("a shard i/n needs 0 <= i < n");
  }
  const auto session_start = std::chrono::steady_clock::now();
  const std::string started = utcNow();
  fs::create_directories(o.out_dir);
  const std::string journal_path = (fs::path(o.out_dir) / kJournal).string();

  std::map<std::size_t, Entry> entries;
  if (fs::exists(journal_path)) {
    if (!o.resume) {
      throw std::runtime_error(o.out_dir + " already holds a sweep (" + journal_path +
                               "); use --resume to continue it, or another --out folder");
    }
    Journal j = readJournal(journal_path);
    checkJournal(j, e, journal_path);
    const Json shard = j.header.value("shard", Json::array({0, 1}));
    if (shard != Json::array({o.shard_index, o.shard_count})) {
      throw std::runtime_error(journal_path + " belongs to shard " + shard[0].dump() + "/" +
                               shard[1].dump() + ", not to shard " + std::to_string(o.shard_index) +
                               "/" + std::to_string(o.shard_count));
    }
    if (j.valid_bytes < j.file_bytes) fs::resize_file(journal_path, j.valid_bytes);
    entries = std::move(j.entries);
  } else {
    refuseForeignOutputs(o.out_dir);
    writeFileAtomically(journal_path, sealedLine(journalHeader(e, o)));
  }

  std::vector<std::size_t> todo;
  std::size_t total = 0;
  for (std::size_t id = o.shard_index; id < e.runCount(); id += o.shard_count) {
    ++total;
    if (!entries.count(id)) todo.push_back(id);
  }
  SweepOutcome outcome;
  outcome.total = total;
  outcome.recorded = total - todo.size();

  int jobs =
      o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(1, todo.size()))));
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::size_t done = 0;
  {
    JournalWriter journal(journal_path);
    ProgressLine progress_line(progress, o.progress, "runs", total, outcome.recorded);
    auto worker = [&] {
      for (;;) {
        if (failed) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) return;
        try {
          RunResult r = executeRun(e, runSpec(e, todo[k]), registry);
          Entry entry{std::move(r.values), std::move(r.details), std::move(r.events), r.wall_s};
          const std::string line = sealedLine(entryToJson(r.id, entry));
          std::lock_guard<std::mutex> lock(mutex);
          journal.append(line);
          entries[r.id] = std::move(entry);
          ++done;
          progress_line.update(outcome.recorded + done);
        } catch (...) {
          // Out of memory, said with its run and what to do (alone, "std::bad_alloc" said
          // neither); the runs in flight are journaled first, as for any error.
          std::exception_ptr caught = std::current_exception();
          try {
            std::rethrow_exception(caught);
          } catch (const std::bad_alloc&) {
            caught = std::make_exception_ptr(std::runtime_error(
                "run " + std::to_string(todo[k]) + ": out of memory (std::bad_alloc) with " +
                std::to_string(jobs) + " runs at once: lower --jobs, or the world's robots or " +
                "radio traffic (see \"memory_budget_mb\" in the scenario)"));
          } catch (...) {
          }
          std::lock_guard<std::mutex> lock(mutex);
          if (!error) error = caught;
          failed = true;
          return;
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < jobs; ++t) threads.emplace_back(worker);
    worker();
    for (auto& t : threads) t.join();
    if (done > 0) progress_line.finish(outcome.recorded + done);
  }
  outcome.ran = done;
  outcome.jobs = jobs;
  outcome.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count();
  if (error) std::rethrow_exception(error);

  Json manifest = {
      {"experiment", fs::absolute(e.file).lexically_normal().string()},
      {"config_hash", e.config_hash},
      {"version", VEHICLES_VERSION},
      {"command", o.command_line},
      {"started", started},
      {"finished", utcNow()},
      {"jobs", jobs},
      {"shard", {o.shard_index, o.shard_count}},
      {"runs", total},
      {"runs_recorded_before", outcome.recorded},
      {"runs_this_session", done},
      {"wall_s", outcome.wall_s},
      {"runs_per_s", outcome.wall_s > 0 ? static_cast<double>(done) / outcome.wall_s : 0.0}};
  // A resume with nothing left to run keeps the manifest of the sessions that ran the runs
  // (rewritten, it said jobs 1 and 0 runs/s); a damaged one is replaced.
  const std::string manifest_path = (fs::path(o.out_dir) / "manifest.json").string();
  if (done == 0 && fs::exists(manifest_path)) {
    try {
      manifest = Json::parse(readRegularFile(manifest_path, kMaxDocumentBytes, "a manifest"));
    } catch (const std::exception&) {
    }
  }
  if (o.shard_count > 1) {
    writeFileAtomically(manifest_path, manifest.dump(2) + "\n");
    return outcome;
  }
  SweepOutcome final_outcome = finalize(e, entries, o.out_dir, manifest);
  final_outcome.total = outcome.total;
  final_outcome.recorded = outcome.recorded;
  final_outcome.ran = outcome.ran;
  final_outcome.wall_s = outcome.wall_s;
  final_outcome.jobs = outcome.jobs;
  return final_outcome;
}

SweepOutcome mergeShards(const Experiment& e, const std::vector<std::string>& shard_dirs,
                         const std::string& out_dir, const std::string& command_line) {
  const std::string started = utcNow();
  std::map<std::size_t, Entry> entries;
  for (const std::string& dir : shard_dirs) {
    const std::string path = (fs::path(dir) / kJournal).string();
    if (!fs::exists(path)) throw std::runtime_error(dir + " holds no sweep journal (" + path + ")");
    Journal j = readJournal(path);
    checkJournal(j, e, path);
    for (auto& [id, entry] : j.entries) {
      auto [it, inserted] = entries.emplace(id, entry);
      if (!inserted && !sameResults(it->second, entry)) {
        throw std::runtime_error(path + ": run " + std::to_string(id) +
                                 " differs from the same run in another shard");
      }
    }
  }
  std::vector<std::size_t> missing;
  for (std::size_t id = 0; id < e.runCount(); ++id) {
    if (!entries.count(id)) missing.push_back(id);
  }
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 10; ++i) {
      list.append(i ? ", " : "").append(std::to_string(missing[i]));
    }
    if (missing.size() > 10) list.append(", ...");
    throw std::runtime_error("the shards lack " + std::to_string(missing.size()) + " of " +
                             std::to_string(e.runCount()) + " runs (" + list +
                             "); run the missing shards (or --resume them) first");
  }
  // The output folder: not a shard (its journal would be replaced by the merged one), and
  // whatever it holds must be of this experiment and agree with the merged runs, so that
  // writing the merged outputs over it loses nothing.
  std::error_code error;
  for (const std::string& dir : shard_dirs) {
    if (fs::exists(out_dir, error) && fs::equivalent(out_dir, dir, error)) {
      throw std::runtime_error("the output folder " + out_dir + " is one of the shards (" + dir +
                               "); merge into another folder");
    }
  }
  const std::string out_journal = (fs::path(out_dir) / kJournal).string();
  if (fs::exists(out_journal)) {
    const Journal j = readJournal(out_journal);
    checkJournal(j, e, out_journal);
    for (const auto& [id, entry] : j.entries) {
      if (!sameResults(entries.at(id), entry)) {
        throw std::runtime_error(out_journal + ": run " + std::to_string(id) +
                                 " differs from the same run in the shards; use another --out "
                                 "folder or remove that one");
      }
    }
  } else {
    refuseForeignOutputs(out_dir);
  }
  fs::create_directories(out_dir);
  // The merged journal, so that the folder is a complete sweep (resume finds nothing to do).
  SweepOptions whole;
  std::string journal = sealedLine(journalHeader(e, whole));
  for (const auto& [id, entry] : entries) journal.append(sealedLine(entryToJson(id, entry)));
  writeFileAtomically((fs::path(out_dir) / kJournal).string(), journal);
  double wall = 0.0;
  for (const auto& [id, entry] : entries) wall += entry.wall_s;
  const Json manifest = {{"experiment", fs::absolute(e.file).lexically_normal().string()},
                         {"config_hash", e.config_hash},
                         {"version", VEHICLES_VERSION},
                         {"command", command_line},
                         {"started", started},
                         {"finished", utcNow()},
                         {"merged_from", shard_dirs},
                         {"runs", e.runCount()},
                         {"run_wall_s_total", wall}};
  SweepOutcome outcome = finalize(e, entries, out_dir, manifest);
  outcome.total = e.runCount();
  outcome.recorded = e.runCount();
  return outcome;
}

}  // namespace vehicles::experiment
