// The two kinds of error: ConfigError for bad data (names file, JSON pointer, what was expected
// and what was found) and PerceptError for a percept that does not fit the controller.
// Misuse of the API is a std::logic_error.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace vehicles {

class ConfigError : public std::runtime_error {
 public:
  // pointer is a JSON pointer ("" for the document root).
  ConfigError(std::string file, std::string pointer, std::string expected, std::string found);

  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& expected() const { return expected_; }
  const std::string& found() const { return found_; }

  // The same error attributed to a file (used by loaders that know the file name).
  ConfigError inFile(const std::string& file) const;

 private:
  std::string file_, pointer_, expected_, found_;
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

// "a, b, c" for a list of names.
std::string joinNames(const std::vector<std::string>& names);

}  // namespace vehicles
