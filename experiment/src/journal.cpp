#include "journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "vehicles/core/document_plugins.h"
#include "vehicles/core/files.h"
#include "vehicles/experiment/files.h"

namespace vehicles::experiment::journal {

namespace fs = std::filesystem;

namespace {

// "probe 0.3.0 (sha256 1a2b3c4d..., /path/libprobe.so)"
std::string pluginText(const Json& p) {
  return p.value("name", "?") + " " + p.value("version", "?") + " (sha256 " +
         p.value("sha256", "?").substr(0, 12) + "..., " + p.value("path", "?") + ")";
}

// The plug-ins recorded in a journal must be those loaded now, byte for byte (their files'
// hashes; a path may differ, as on another machine of a cluster): runs of another plug-in's
// code cannot be mixed with this one's.
void checkPlugins(const Json& recorded, const std::string& path) {
  const Json now = loadedPluginRecords();
  const auto key = [](const Json& p) { return p.value("name", "") + " " + p.value("sha256", ""); };
  std::set<std::string> a, b;
  for (const Json& p : recorded) a.insert(key(p));
  for (const Json& p : now) b.insert(key(p));
  if (a == b) return;
  std::string was, is;
  for (const Json& p : recorded) was.append(was.empty() ? "" : ", ").append(pluginText(p));
  for (const Json& p : now) is.append(is.empty() ? "" : ", ").append(pluginText(p));
  throw std::runtime_error(path +
                           " was written with other plug-ins: " + (was.empty() ? "none" : was) +
                           "; this vehicles has loaded " + (is.empty() ? "none" : is) +
                           ". Runs of changed plug-in code cannot be mixed: load the same "
                           "plug-in files, or use another --out folder");
}

// 3: a run's events are in events.jsonl, its line holds their size and hash (format 2 held
// the events themselves; format 1 had no "check").
constexpr int kFormat = 3;
// The longest journal line read (a run's values and per-robot details).
constexpr std::size_t kMaxLineBytes = kMaxDocumentBytes;

// hashText's hash (64-bit FNV-1a), fed in pieces.
struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void add(const char* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(data[i]);
      h *= 0x100000001b3ull;
    }
  }
};

std::uint64_t hexValue(const std::string& hex) {
  if (hex.size() != 16) throw std::runtime_error("expected 16 hex digits, found \"" + hex + "\"");
  std::size_t used = 0;
  const std::uint64_t v = std::stoull(hex, &used, 16);
  if (used != hex.size()) throw std::runtime_error("expected hex digits, found \"" + hex + "\"");
  return v;
}

// Removes a line's "check" and verifies it; throws naming the line when it is missing or does
// not match the content.
void unseal(Json& record, const std::string& where) {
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

Record recordFromJson(const Json& value) {
  Record r;
  if (!value.at("run").is_number_unsigned()) {
    throw std::runtime_error("expected a run id (an integer from 0), found " + value["run"].dump());
  }
  r.id = value.at("run").get<std::size_t>();
  r.values = value.at("values").get<std::vector<Json>>();
  r.details = value.at("details");
  r.events_bytes = value.at("events_bytes").get<std::uint64_t>();
  r.events_check = value.at("events_check").get<std::string>();
  r.wall_s = value.at("wall_s").get<double>();
  return r;
}

// The slot of a record whose line of line_bytes starts at offset.
Slot slotOf(const Record& r, std::uint64_t offset, std::uint64_t line_bytes) {
  Slot s;
  s.offset = offset;
  s.length = static_cast<std::uint32_t>(line_bytes);
  s.events_bytes = r.events_bytes;
  s.events_check = hexValue(r.events_check);
  s.results = hexValue(hashText(Json(r.values).dump() + r.events_check));
  s.wall_s = r.wall_s;
  return s;
}

std::string preadAll(int fd, std::uint64_t offset, std::uint64_t length, const std::string& path) {
  std::string data(length, '\0');
  std::uint64_t done = 0;
  while (done < length) {
    const ssize_t n =
        ::pread(fd, data.data() + done, length - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(systemError("cannot read", path));
    if (n == 0) throw std::runtime_error(path + ": cut short while it was read");
    done += static_cast<std::uint64_t>(n);
  }
  return data;
}

// Whether bytes [offset, offset + length) of fd (size file_bytes) hash to check, read through
// buffer (one for every block: most blocks are a few KB).
bool blockMatches(int fd, std::uint64_t file_bytes, std::uint64_t offset, std::uint64_t length,
                  std::uint64_t check, const std::string& path, std::vector<char>& buffer) {
  if (offset + length > file_bytes) return false;
  Fnv fnv;
  for (std::uint64_t done = 0; done < length;) {
    const std::uint64_t want = std::min<std::uint64_t>(buffer.size(), length - done);
    const ssize_t n = ::pread(fd, buffer.data(), want, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(systemError("cannot read", path));
    if (n == 0) return false;
    fnv.add(buffer.data(), static_cast<std::size_t>(n));
    done += static_cast<std::uint64_t>(n);
  }
  return fnv.h == check;
}

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::uint64_t fileSize(int fd, const std::string& path) {
  const off_t end = ::lseek(fd, 0, SEEK_END);
  if (end < 0) throw std::runtime_error(systemError("cannot read", path));
  return static_cast<std::uint64_t>(end);
}

}  // namespace

std::string sealedLine(Json record) {
  record["check"] = hashText(record.dump());
  return record.dump() + "\n";
}

Json header(const Experiment& e, std::size_t shard_index, std::size_t shard_count) {
  return {{"vehicles_journal", kFormat},
          {"config_hash", e.config_hash},
          {"runs", e.runCount()},
          {"shard", {shard_index, shard_count}},
          {"plugins", loadedPluginRecords()},
          {"columns", runColumns(e)}};
}

std::string recordLine(const Record& r) {
  return sealedLine({{"run", r.id},
                     {"values", r.values},
                     {"details", r.details},
                     {"events_bytes", r.events_bytes},
                     {"events_check", r.events_check},
                     {"wall_s", r.wall_s}});
}

Journal::Journal(const std::string& folder, const Experiment& e)
    : folder_(folder), path_((fs::path(folder) / kJournalFile).string()) {
  checkRegularFile(path_, std::numeric_limits<std::uintmax_t>::max(), "a sweep journal");
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(systemError("cannot read", path_));
  slots_.resize(e.runCount());
  const std::size_t columns = runColumns(e).size();

  std::vector<char> buffer(std::size_t{1} << 20);
  std::string line;
  std::uint64_t offset = 0, line_start = 0;
  std::size_t number = 0;
  auto process = [&] {
    ++number;
    const std::string where = path_ + ":" + std::to_string(number) + ": ";
    Json value;
    try {
      value = Json::parse(line);
    } catch (const Json::exception& ex) {
      throw std::runtime_error(where + "a damaged journal line (" + ex.what() +
                               "); the journal cannot be trusted");
    }
    if (number == 1) {
      if (!value.is_object() || !value.contains("vehicles_journal")) {
        throw std::runtime_error(path_ + ":1: not a vehicles sweep journal");
      }
      if (value["vehicles_journal"] != kFormat) {
        throw std::runtime_error(path_ + ":1: a journal of format " +
                                 value["vehicles_journal"].dump() +
                                 "; this vehicles reads format " + std::to_string(kFormat) +
                                 " (events in events.jsonl): sweep again into a new --out folder");
      }
      unseal(value, where);
      header_ = value;
      const std::string hash = header_.value("config_hash", std::string());
      if (hash != e.config_hash) {
        throw std::runtime_error(path_ + " was written by another configuration (config hash " +
                                 hash + ", this experiment's is " + e.config_hash +
                                 "): its runs cannot be mixed with this experiment's; use "
                                 "another --out folder or remove that one");
      }
      checkPlugins(header_.value("plugins", Json::array()), path_);
      return;
    }
    unseal(value, where);
    try {
      const Record r = recordFromJson(value);
      if (r.id >= slots_.size() || r.values.size() != columns) {
        throw std::runtime_error("run " + std::to_string(r.id) + " does not fit this experiment");
      }
      Slot& s = slots_[r.id];
      if (s.present()) throw std::runtime_error("run " + std::to_string(r.id) + " recorded twice");
      s = slotOf(r, line_start, line.size() + 1);
      order_.push_back(r.id);
    } catch (const Json::exception& ex) {
      throw std::runtime_error(where + "a malformed journal entry (" + ex.what() + ")");
    } catch (const std::runtime_error& ex) {
      throw std::runtime_error(where + ex.what());
    }
  };
  for (;;) {
    const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::runtime_error(systemError("cannot read", path_));
    if (n == 0) break;
    for (ssize_t i = 0; i < n; ++i) {
      const char c = buffer[static_cast<std::size_t>(i)];
      ++offset;
      if (c != '\n') {
        if (line.size() >= kMaxLineBytes) {
          throw std::runtime_error(path_ + ":" + std::to_string(number + 1) +
                                   ": a journal line longer than " +
                                   std::to_string(kMaxLineBytes >> 20) + " MiB");
        }
        line.push_back(c);
        continue;
      }
      process();
      line.clear();
      line_start = offset;
    }
  }
  file_bytes_ = offset;
  valid_bytes_ = line_start;  // a torn last line: the run was in flight
  if (header_.is_null()) throw std::runtime_error(path_ + ": an empty journal");
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
  if (events_fd_ >= 0) ::close(events_fd_);
}

std::string Journal::line(std::size_t id) const {
  const Slot& s = slots_.at(id);
  return preadAll(fd_, s.offset, s.length, path_);
}

Record Journal::record(std::size_t id) const {
  std::string text = line(id);
  text.pop_back();
  Json value = Json::parse(text);
  value.erase("check");
  return recordFromJson(value);
}

std::size_t Journal::checkEvents(bool has_events_file) {
  const std::string events_path = (fs::path(folder_) / kEventsFile).string();
  std::uint64_t file_bytes = 0;
  if (has_events_file && fs::exists(events_path)) {
    checkRegularFile(events_path, std::numeric_limits<std::uintmax_t>::max(), "an event log");
    events_fd_ = ::open(events_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (events_fd_ < 0) throw std::runtime_error(systemError("cannot read", events_path));
    file_bytes = fileSize(events_fd_, events_path);
  }
  std::vector<char> buffer(std::size_t{1} << 20);
  // The offsets of the blocks if the file is in the given order, and how many of them match.
  auto check = [&](const std::vector<std::size_t>& ids) {
    events_offset_.assign(slots_.size(), 0);
    std::uint64_t offset = 0;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const Slot& s = slots_[ids[k]];
      if (s.events_bytes > 0 &&
          (events_fd_ < 0 || !blockMatches(events_fd_, file_bytes, offset, s.events_bytes,
                                           s.events_check, events_path, buffer))) {
        events_bytes_ = offset;
        return k;
      }
      events_offset_[ids[k]] = offset;
      offset += s.events_bytes;
    }
    events_bytes_ = offset;
    return ids.size();
  };
  events_order_ = EventsOrder::Journal;
  const std::size_t in_journal_order = check(order_);
  if (in_journal_order == order_.size() || order_.size() != slots_.size()) {
    if (in_journal_order < order_.size()) check(order_);  // (the offsets of the matching part)
    return in_journal_order;
  }
  std::vector<std::size_t> ids(slots_.size());
  for (std::size_t id = 0; id < ids.size(); ++id) ids[id] = id;
  if (check(ids) == ids.size()) {
    events_order_ = EventsOrder::RunId;
    return order_.size();
  }
  return check(order_);
}

std::string Journal::events(std::size_t id) const {
  const Slot& s = slots_.at(id);
  if (s.events_bytes == 0) return {};
  return preadAll(events_fd_, events_offset_.at(id), s.events_bytes,
                  (fs::path(folder_) / kEventsFile).string());
}

void Journal::dropFrom(std::size_t k) {
  if (k >= order_.size()) return;
  const std::uint64_t cut = slots_[order_[k]].offset;
  for (std::size_t i = k; i < order_.size(); ++i) slots_[order_[i]] = Slot();
  order_.resize(k);
  fs::resize_file(path_, cut);
  valid_bytes_ = file_bytes_ = cut;
}

void Journal::add(const Record& record, std::uint64_t line_bytes) {
  Slot& s = slots_.at(record.id);
  if (s.present()) throw std::logic_error("run " + std::to_string(record.id) + " added twice");
  s = slotOf(record, valid_bytes_, line_bytes);
  order_.push_back(record.id);
  events_offset_.resize(slots_.size());
  events_offset_[record.id] = events_bytes_;
  events_bytes_ += record.events_bytes;
  valid_bytes_ += line_bytes;
  file_bytes_ = valid_bytes_;
}

Writer::Writer(const std::string& folder, bool keep_events)
    : journal_path_((fs::path(folder) / kJournalFile).string()),
      events_path_((fs::path(folder) / kEventsFile).string()) {
  journal_fd_ = ::open(journal_path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (journal_fd_ < 0) throw std::runtime_error(systemError("cannot open", journal_path_));
  if (keep_events) {
    events_fd_ = ::open(events_path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (events_fd_ < 0) throw std::runtime_error(systemError("cannot open", events_path_));
  }
  last_sync_ns_ = nowNs();
}

Writer::~Writer() {
  if (events_fd_ >= 0) {
    ::fdatasync(events_fd_);
    ::close(events_fd_);
  }
  ::fdatasync(journal_fd_);
  ::close(journal_fd_);
}

void Writer::sync() {
  if (events_fd_ >= 0 && ::fdatasync(events_fd_) != 0) {
    throw std::runtime_error(systemError("cannot sync", events_path_));
  }
  if (::fdatasync(journal_fd_) != 0)
    throw std::runtime_error(systemError("cannot sync", journal_path_));
}

void Writer::append(const std::string& events, const std::string& line) {
  if (!events.empty()) {
    if (events_fd_ < 0) throw std::logic_error("events for a sweep that records none");
    writeAll(events_fd_, events, events_path_);
  }
  writeAll(journal_fd_, line, journal_path_);
  const std::int64_t now = nowNs();
  if (now - last_sync_ns_ > std::int64_t{1000000000}) {
    sync();
    last_sync_ns_ = now;
  }
}

}  // namespace vehicles::experiment::journal
