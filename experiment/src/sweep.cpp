#include "vehicles/experiment/sweep.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <new>
#include <ostream>
#include <stdexcept>
#include <thread>

#include "journal.h"
#include "sweep_outputs.h"
#include "vehicles/core/document_plugins.h"
#include "vehicles/core/files.h"
#include "vehicles/experiment/files.h"
#include "vehicles/experiment/progress.h"
#include "vehicles/version.h"

namespace vehicles::experiment {

namespace fs = std::filesystem;

namespace {

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

bool keepsEvents(const Experiment& e) { return e.record.events != RecordSpec::Events::None; }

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
    throw std::runtime_error(out_dir + " holds " + found + " but no sweep journal (" +
                             journal::kJournalFile +
                             "); writing there would replace them: use another --out folder "
                             "or remove them");
  }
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
  const std::string journal_path = (fs::path(o.out_dir) / journal::kJournalFile).string();
  const std::string events_path = (fs::path(o.out_dir) / journal::kEventsFile).string();

  if (fs::exists(journal_path)) {
    if (!o.resume) {
      throw std::runtime_error(o.out_dir + " already holds a sweep (" + journal_path +
                               "); use --resume to continue it, or another --out folder");
    }
  } else {
    refuseForeignOutputs(o.out_dir);
    writeFileAtomically(journal_path,
                        journal::sealedLine(journal::header(e, o.shard_index, o.shard_count)));
  }
  // (after the journal: a folder with an event log but no journal would be refused as foreign)
  if (keepsEvents(e) && !fs::exists(events_path)) writeFileAtomically(events_path, "");
  journal::Journal j(o.out_dir, e);
  const Json shard = j.headerLine().value("shard", Json::array({0, 1}));
  if (shard != Json::array({o.shard_index, o.shard_count})) {
    throw std::runtime_error(journal_path + " belongs to shard " + shard[0].dump() + "/" +
                             shard[1].dump() + ", not to shard " + std::to_string(o.shard_index) +
                             "/" + std::to_string(o.shard_count));
  }
  if (j.validBytes() < j.fileBytes()) fs::resize_file(journal_path, j.validBytes());
  // Runs whose events did not reach the disk (a machine crash between the two files' syncs)
  // run again; events of a run that was not journaled (killed in between) are cut off.
  const std::size_t consistent = j.checkEvents(keepsEvents(e));
  if (consistent < j.recorded()) {
    progress << "vehicles sweep: " << journal::kEventsFile << " lacks the events of "
             << j.recorded() - consistent << " journaled runs; they run again\n";
    j.dropFrom(consistent);
  }
  if (keepsEvents(e) && j.eventsOrder() == journal::EventsOrder::Journal &&
      fs::file_size(events_path) > j.eventsBytes()) {
    fs::resize_file(events_path, j.eventsBytes());
  }

  std::vector<std::size_t> todo;
  std::size_t total = 0;
  for (std::size_t id = o.shard_index; id < e.runCount(); id += o.shard_count) {
    ++total;
    if (!j.slot(id).present()) todo.push_back(id);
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
  if (!todo.empty()) {
    journal::Writer writer(o.out_dir, keepsEvents(e));
    ProgressLine progress_line(progress, o.progress, "runs", total, outcome.recorded);
    auto worker = [&] {
      for (;;) {
        if (failed) return;
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size()) return;
        try {
          RunResult r = executeRun(e, runSpec(e, todo[k]), registry);
          journal::Record record;
          record.id = r.id;
          record.values = std::move(r.values);
          record.details = std::move(r.details);
          record.events_bytes = r.events.size();
          record.events_check = hashText(r.events);
          record.wall_s = r.wall_s;
          const std::string line = journal::recordLine(record);
          std::lock_guard<std::mutex> lock(mutex);
          writer.append(r.events, line);
          j.add(record, line.size());  // (the index kept current, not read back)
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
      {"version", VEHICLES_VERSION_STRING},
      {"plugins", loadedPluginRecords()},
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
  const RunSource runs{[&](std::size_t id) { return j.record(id); },
                       [&](std::size_t id) { return j.events(id); }};
  const bool write_events = keepsEvents(e) && j.eventsOrder() != journal::EventsOrder::RunId;
  SweepOutcome final_outcome = writeOutputs(e, runs, write_events, o.out_dir, manifest);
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
  // Every shard's journal, checked with its events; which shard holds each run.
  std::vector<std::unique_ptr<journal::Journal>> shards;
  std::vector<std::uint32_t> holder(e.runCount(), UINT32_MAX);
  for (const std::string& dir : shard_dirs) {
    const std::string path = (fs::path(dir) / journal::kJournalFile).string();
    if (!fs::exists(path)) throw std::runtime_error(dir + " holds no sweep journal (" + path + ")");
    auto j = std::make_unique<journal::Journal>(dir, e);
    if (j->checkEvents(keepsEvents(e)) != j->recorded()) {
      throw std::runtime_error(path + ": " + journal::kEventsFile +
                               " beside it lacks the events of some of its runs; resume that "
                               "shard (--resume) before merging");
    }
    const auto index = static_cast<std::uint32_t>(shards.size());
    for (std::size_t id : j->order()) {
      if (holder[id] == UINT32_MAX) {
        holder[id] = index;
      } else if (shards[holder[id]]->slot(id).results != j->slot(id).results) {
        throw std::runtime_error(path + ": run " + std::to_string(id) +
                                 " differs from the same run in another shard");
      }
    }
    shards.push_back(std::move(j));
  }
  std::vector<std::size_t> missing;
  for (std::size_t id = 0; id < e.runCount(); ++id) {
    if (holder[id] == UINT32_MAX) missing.push_back(id);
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
  const std::string out_journal = (fs::path(out_dir) / journal::kJournalFile).string();
  if (fs::exists(out_journal)) {
    const journal::Journal j(out_dir, e);
    for (std::size_t id : j.order()) {
      if (shards[holder[id]]->slot(id).results != j.slot(id).results) {
        throw std::runtime_error(out_journal + ": run " + std::to_string(id) +
                                 " differs from the same run in the shards; use another --out "
                                 "folder or remove that one");
      }
    }
  } else {
    refuseForeignOutputs(out_dir);
  }
  fs::create_directories(out_dir);
  auto shardOf = [&](std::size_t id) -> const journal::Journal& { return *shards[holder[id]]; };
  // The events, then the journal, both in run-id order: the folder is then a complete sweep
  // (a resume finds nothing to do), and its event log is already in its final order.
  if (keepsEvents(e)) {
    OutputFile events((fs::path(out_dir) / journal::kEventsFile).string());
    for (std::size_t id = 0; id < e.runCount(); ++id) events.stream() << shardOf(id).events(id);
    events.commit();
  }
  double wall = 0.0;
  {
    OutputFile merged(out_journal);
    merged.stream() << journal::sealedLine(journal::header(e, 0, 1));
    for (std::size_t id = 0; id < e.runCount(); ++id) {
      merged.stream() << shardOf(id).line(id);
      wall += shardOf(id).slot(id).wall_s;
    }
    merged.commit();
  }
  const Json manifest = {{"experiment", fs::absolute(e.file).lexically_normal().string()},
                         {"config_hash", e.config_hash},
                         {"version", VEHICLES_VERSION_STRING},
                         {"plugins", loadedPluginRecords()},
                         {"command", command_line},
                         {"started", started},
                         {"finished", utcNow()},
                         {"merged_from", shard_dirs},
                         {"runs", e.runCount()},
                         {"run_wall_s_total", wall}};
  const RunSource runs{[&](std::size_t id) { return shardOf(id).record(id); },
                       [&](std::size_t id) { return shardOf(id).events(id); }};
  SweepOutcome outcome = writeOutputs(e, runs, false, out_dir, manifest);
  outcome.total = e.runCount();
  outcome.recorded = e.runCount();
  return outcome;
}

}  // namespace vehicles::experiment
