#include "vehicles/core/symbol.h"

#include <algorithm>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

// In the object file of the process's symbol table, so that the plug-in loader can tell a
// plug-in that carries its own copy of the framework (vehicles/plugin.h).
extern "C" __attribute__((visibility("default"))) const char vehicles_symbol_table_marker = 0;

namespace vehicles {

namespace {

// The process's texts: a deque keeps each string where it was put, so text() can hand out
// references; the map finds a text's number.
struct Table {
  std::mutex mutex;
  std::deque<std::string> texts{std::string()};  // number 0: the empty name
  std::unordered_map<std::string_view, std::uint32_t> numbers{{std::string_view(), 0}};
};

Table& table() {
  static Table t;  // (never destroyed before a static Symbol's last use: constructed first)
  return t;
}

}  // namespace

Symbol::Symbol(std::string_view text) {
  if (text.empty()) return;
  Table& t = table();
  const std::lock_guard lock(t.mutex);
  if (auto it = t.numbers.find(text); it != t.numbers.end()) {
    id_ = it->second;
    return;
  }
  if (t.texts.size() > 0xFFFFFFFEu) throw std::length_error("Symbol: too many distinct names");
  id_ = static_cast<std::uint32_t>(t.texts.size());
  const std::string& stored = t.texts.emplace_back(text);
  t.numbers.emplace(stored, id_);
}

const std::string& Symbol::text() const {
  Table& t = table();
  const std::lock_guard lock(t.mutex);
  return t.texts[id_];
}

bool SymbolSet::contains(Symbol s) const {
  return std::find(items_.begin(), items_.end(), s) != items_.end();
}

void SymbolSet::insert(Symbol s) {
  if (!contains(s)) items_.push_back(s);
}

void SymbolSet::erase(Symbol s) {
  if (auto it = std::find(items_.begin(), items_.end(), s); it != items_.end()) items_.erase(it);
}

std::vector<std::string> SymbolSet::texts() const {
  std::vector<std::string> out;
  for (Symbol s : items_) out.push_back(s.text());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vehicles
