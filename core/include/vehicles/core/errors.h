// The two kinds of error: ConfigError for bad data (names file, JSON pointer, what was expected
// and what was found; it may carry the further errors found in the same reading, and the chain
// of documents that include the one it is in) and PerceptError for a percept that does not fit
// the controller. Misuse of the API is a std::logic_error.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace vehicles {

// A document that includes another one: the file, and the JSON pointer of the key naming it.
struct Inclusion {
  std::string file;
  std::string pointer;
};

class ConfigError : public std::runtime_error {
 public:
  // pointer is a JSON pointer ("" for the document root).
  ConfigError(std::string file, std::string pointer, std::string expected, std::string found);

  // The errors of one reading as one: the first, with the others after it (at most kShown in
  // all, and a count of the rest, also_omitted more of them). errors must not be empty.
  static ConfigError all(std::vector<ConfigError> errors, std::size_t also_omitted = 0);
  static constexpr std::size_t kShown = 20;

  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& expected() const { return expected_; }
  const std::string& found() const { return found_; }
  // The further errors found with this one (each without more of its own), and how many were
  // found beyond those shown.
  const std::vector<ConfigError>& more() const { return more_; }
  std::size_t omitted() const { return omitted_; }
  // The documents that include this one's, innermost first ("included from world.json at
  // /vehicle").
  const std::vector<Inclusion>& chain() const { return chain_; }

  // The same error attributed to a file, and those with it where they have none (used by
  // loaders that know the file name).
  ConfigError inFile(const std::string& file) const;
  // The same errors, found in a part of another document: each in file, its pointer prefixed
  // (a controller inline in a scenario at /vehicle).
  ConfigError movedInto(const std::string& file, const std::string& prefix) const;
  // The same errors, included from file at pointer (appended to each one's chain).
  ConfigError includedFrom(const std::string& file, const std::string& pointer) const;

 private:
  void refreshMessage();
  // A copy with change(error, is_first) applied to it and to each error with it.
  template <class Change>
  ConfigError eachChanged(Change change) const;
  std::string file_, pointer_, expected_, found_;
  std::vector<ConfigError> more_;
  std::size_t omitted_ = 0;
  std::vector<Inclusion> chain_;
};

// Collects the errors of one reading, so that all are reported at once.
class ErrorList {
 public:
  // Keeps the first ConfigError::kShown errors and counts the others (a document with a million
  // unknown keys costs no more).
  void add(ConfigError error);
  bool empty() const { return errors_.empty(); }
  std::size_t size() const { return errors_.size() + dropped_; }
  // Throws ConfigError::all of the errors, in the order found, when there is any.
  void throwIfAny() const;

 private:
  std::vector<ConfigError> errors_;
  std::size_t dropped_ = 0;
};

// A percept lacks a sensor group, or a group has the wrong size, for the controller running on it.
class PerceptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A short description of a JSON value for "found ..." parts of messages: `the string "abc"`,
// `the number -3`, `an object`, `an array of 4 elements`, `null`.
std::string describe(const nlohmann::json& value);

// The candidate closest to word by edit distance, or "" when none is close enough to suggest.
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean \"x\"?)" with x the closest candidate (closestMatch), or "" when there is none:
// the suggestion every message appends to what it found.
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

// didYouMean, or when nothing is close, a hint that a plug-in may define the name (for unknown
// type names, which plug-ins add).
std::string didYouMeanOrPlugin(const std::string& word, const std::vector<std::string>& candidates);

// "a, b, c" for a list of names.
std::string joinNames(const std::vector<std::string>& names);

}  // namespace vehicles
