// Names bound once: a Symbol stands for a name (a message payload, a flag) by a number, so that
// comparing, copying and storing one at run time never touches its text. Equal texts give equal
// symbols everywhere in the process (they are interned in one table, like the symbols of Lisp),
// so two controllers built apart still agree on a payload. The text is looked up only to be
// written. Symbols are for names, not data: each distinct text is kept until the process ends.
#pragma once

#include <compare>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vehicles {

class Symbol {
 public:
  Symbol() = default;  // the empty name
  // The symbol of text, interned on first use (thread-safe; takes a lock, so bind names when a
  // controller is built, not in a tick).
  explicit Symbol(std::string_view text);
  // From a literal, implicitly (OutgoingMessage{1, "ok"}): a literal is a name written in code.
  Symbol(const char* text)
      : Symbol(std::string_view(text)) {}  // NOLINT(google-explicit-constructor)

  // The text, valid for the rest of the process (thread-safe; takes a lock).
  const std::string& text() const;
  bool empty() const { return id_ == 0; }
  // A number unique to the text in this process; it depends on the order texts were first
  // interned, so never write it: write text().
  std::uint32_t id() const { return id_; }

  friend bool operator==(Symbol, Symbol) = default;
  friend auto operator<=>(Symbol, Symbol) = default;

 private:
  std::uint32_t id_ = 0;
};

// A small set of symbols (a controller's flags, the payloads it has sent): a vector searched in
// order, which allocates only when a symbol is first added.
class SymbolSet {
 public:
  bool contains(Symbol s) const;
  void insert(Symbol s);
  void erase(Symbol s);
  std::size_t size() const { return items_.size(); }
  bool empty() const { return items_.empty(); }
  // The texts, sorted (for writing).
  std::vector<std::string> texts() const;

 private:
  std::vector<Symbol> items_;
};

}  // namespace vehicles
