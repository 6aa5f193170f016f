// Comma-separated tables as the sweep writes them (runs.csv, timing.csv) and the analysis reads
// them: RFC 4180 quoting (fields holding a comma, a quote or a line break are quoted, quotes
// doubled), "\n" line ends, a header row naming the columns. Values stay strings: "inf" in a
// factor column is a level label, and it is the reader of a column who decides it is numeric.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace vehicles::experiment {

struct CsvTable {
  std::string file;  // where it was read from (for messages)
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // every row has header.size() fields
  std::vector<std::size_t> lines;              // 1-based line on which each row starts

  // Index of a column; throws std::runtime_error naming the file and the known columns.
  std::size_t column(const std::string& name) const;
  bool hasColumn(const std::string& name) const;
};

// One field, quoted when needed.
std::string csvField(const std::string& value);
// One row (fields joined by commas, quoted when needed) ending in "\n".
std::string csvRow(const std::vector<std::string>& fields);

// Parses CSV text. Throws std::runtime_error "file:line: ..." for an unterminated quote, a row
// whose field count differs from the header's, an empty or duplicate column name, or no header.
// A "\r\n" line end is accepted; blank lines at the end are ignored.
CsvTable parseCsv(const std::string& text, const std::string& file = "<csv>");
// Reads and parses a file; throws std::runtime_error when it cannot be read.
CsvTable readCsv(const std::string& path);

}  // namespace vehicles::experiment
