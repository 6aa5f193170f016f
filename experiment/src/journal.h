// A sweep's durable record (private to the experiment module): journal.jsonl, a header line and
// one line per finished run, and events.jsonl, the runs' event logs, both appended as each run
// ends (the events first), so that the journal's line order is the order of the event blocks.
// A journal line holds the run's values, details, the size and hash of its events, wall time,
// and "check", the hash of the line's content. Nothing is held in memory per run but its place
// (Slot): tables are written by reading the records back from disk.
//
// After the outputs are written events.jsonl is in run-id order; before, in journal order.
// Which one a folder holds is found by checking the event blocks' hashes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vehicles/core/types.h"
#include "vehicles/experiment/experiment.h"

namespace vehicles::experiment::journal {

inline constexpr const char* kJournalFile = "journal.jsonl";
inline constexpr const char* kEventsFile = "events.jsonl";

// A line with "check", the hash of the rest of its content, added.
std::string sealedLine(Json record);

// The header line's content for an experiment (shard i of n).
Json header(const Experiment& e, std::size_t shard_index, std::size_t shard_count);

// One run as journaled.
struct Record {
  std::size_t id = 0;
  std::vector<Json> values;  // runColumns() order
  Json details;
  std::uint64_t events_bytes = 0;
  std::string events_check;  // hashText of the run's events
  double wall_s = 0.0;
};

// The sealed journal line of a record.
std::string recordLine(const Record& record);

// Where a run's record is, and what is needed without reading it back.
struct Slot {
  static constexpr std::uint64_t kAbsent = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t offset = kAbsent;  // of its line in the journal
  std::uint32_t length = 0;        // of its line, with the line end
  std::uint64_t events_bytes = 0;
  std::uint64_t events_check = 0;  // the hash, as a number
  std::uint64_t results = 0;       // a hash of its values and events, to compare records
  double wall_s = 0.0;
  bool present() const { return offset != kAbsent; }
};

enum class EventsOrder { Journal, RunId };

// A folder's journal, read through once (every line's check verified, the header checked
// against the experiment), then its records read back one at a time.
class Journal {
 public:
  // Throws std::runtime_error "path:line: ..." for a damaged, edited or foreign journal. A
  // torn last line (no line end: the run was in flight) is left out.
  Journal(const std::string& folder, const Experiment& e);
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal();

  const std::string& path() const { return path_; }
  const Json& headerLine() const { return header_; }  // without "check"
  const Slot& slot(std::size_t id) const { return slots_[id]; }
  std::size_t recorded() const { return order_.size(); }
  const std::vector<std::size_t>& order() const { return order_; }  // run ids, line order
  std::uint64_t validBytes() const { return valid_bytes_; }
  std::uint64_t fileBytes() const { return file_bytes_; }

  // The line of a present run, as written (sealed, with its line end).
  std::string line(std::size_t id) const;
  Record record(std::size_t id) const;

  // Checks events.jsonl against the records, in journal order and, when every run is
  // recorded, in run-id order. Returns how many runs, in journal order, have their events
  // there (all: the folder is consistent), and sets events_order. Opens the file for events().
  std::size_t checkEvents(bool has_events_file);
  EventsOrder eventsOrder() const { return events_order_; }
  std::uint64_t eventsBytes() const { return events_bytes_; }  // of the checked runs
  // A present run's events (after checkEvents).
  std::string events(std::size_t id) const;

  // Forgets the runs from position k of order() on (and cuts the journal's file there): their
  // events were missing, so they run again.
  void dropFrom(std::size_t k);

  // A record just appended (by Writer, its line of line_bytes after the journal's valid bytes,
  // its events after the checked ones), so that the index covers it without reading the files
  // again. Only while the events are in journal order.
  void add(const Record& record, std::uint64_t line_bytes);

 private:
  std::string folder_, path_;
  Json header_;
  std::vector<Slot> slots_;
  std::vector<std::size_t> order_;
  std::uint64_t valid_bytes_ = 0, file_bytes_ = 0;
  int fd_ = -1, events_fd_ = -1;
  EventsOrder events_order_ = EventsOrder::Journal;
  std::vector<std::uint64_t> events_offset_;  // by run id, after checkEvents
  std::uint64_t events_bytes_ = 0;
};

// Appends runs to a folder's journal and events: write() per run (survives the process being
// killed), fdatasync at most once a second and on close, the events before the journal
// (survives a crash of the machine up to then).
class Writer {
 public:
  // keep_events: whether events.jsonl is written (an experiment that records none has none).
  Writer(const std::string& folder, bool keep_events);
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer();
  void append(const std::string& events, const std::string& line);

 private:
  void sync();
  std::string journal_path_, events_path_;
  int journal_fd_ = -1, events_fd_ = -1;
  std::int64_t last_sync_ns_ = 0;
};

}  // namespace vehicles::experiment::journal
