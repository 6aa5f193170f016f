#include "vehicles/experiment/csv.h"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "vehicles/core/files.h"

namespace vehicles::experiment {

namespace {

std::runtime_error csvError(const std::string& file, std::size_t line, const std::string& what) {
  std::string message = file;
  message.append(":").append(std::to_string(line)).append(": ").append(what);
  return std::runtime_error(message);
}

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  std::string message = file;
  message.append(": no column \"").append(name).append("\"; the columns are");
  for (std::size_t i = 0; i < header.size(); ++i) {
    message.append(i == 0 ? " " : ", ").append(header[i]);
  }
  throw std::runtime_error(message);
}

bool CsvTable::hasColumn(const std::string& name) const {
  for (const auto& h : header) {
    if (h == name) return true;
  }
  return false;
}

std::string csvField(const std::string& value) {
  if (value.find_first_of(",\"\r\n") == std::string::npos) return value;
  std::string quoted = "\"";
  for (char c : value) {
    if (c == '"') quoted.push_back('"');
    quoted.push_back(c);
  }
  quoted.push_back('"');
  return quoted;
}

std::string csvRow(const std::vector<std::string>& fields) {
  std::string row;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) row.push_back(',');
    row.append(csvField(fields[i]));
  }
  row.push_back('\n');
  return row;
}

CsvTable parseCsv(const std::string& text, const std::string& file) {
  CsvTable table;
  table.file = file;
  std::vector<std::vector<std::string>> records;
  std::vector<std::size_t> starts;
  std::size_t line = 1;
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    // Blank lines (only at the end, or between records) are skipped.
    if (text[i] == '\n' || (text[i] == '\r' && i + 1 < n && text[i + 1] == '\n')) {
      i += text[i] == '\r' ? 2 : 1;
      ++line;
      continue;
    }
    std::vector<std::string> record;
    const std::size_t start_line = line;
    std::string field;
    bool end_of_record = false;
    while (!end_of_record) {
      field.clear();
      if (i < n && text[i] == '"') {
        ++i;
        for (;;) {
          if (i >= n) throw csvError(file, start_line, "unterminated quoted field");
          if (text[i] == '"') {
            if (i + 1 < n && text[i + 1] == '"') {
              field.push_back('"');
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          if (text[i] == '\n') ++line;
          field.push_back(text[i++]);
        }
        if (i < n && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
          throw csvError(file, line, "text after a closing quote");
        }
      } else {
        while (i < n && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
          if (text[i] == '"') throw csvError(file, line, "a quote inside an unquoted field");
          field.push_back(text[i++]);
        }
      }
      record.push_back(field);
      if (i >= n) {
        end_of_record = true;
      } else if (text[i] == ',') {
        ++i;
      } else {
        if (text[i] == '\r') {
          if (i + 1 >= n || text[i + 1] != '\n')
            throw csvError(file, line, "a lone carriage return");
          ++i;
        }
        ++i;
        ++line;
        end_of_record = true;
      }
    }
    records.push_back(std::move(record));
    starts.push_back(start_line);
  }
  if (records.empty()) throw csvError(file, 1, "no header row");
  table.header = std::move(records.front());
  std::set<std::string> seen;
  for (const auto& name : table.header) {
    if (name.empty()) throw csvError(file, starts.front(), "an empty column name in the header");
    if (!seen.insert(name).second) {
      throw csvError(file, starts.front(), "column \"" + name + "\" appears twice in the header");
    }
  }
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != table.header.size()) {
      throw csvError(file, starts[r],
                     "expected " + std::to_string(table.header.size()) +
                         " fields (as the header), found " + std::to_string(records[r].size()));
    }
    table.rows.push_back(std::move(records[r]));
    table.lines.push_back(starts[r]);
  }
  return table;
}

CsvTable readCsv(const std::string& path) {
  return parseCsv(readRegularFile(path, kMaxTableBytes, "a CSV table"), path);
}

}  // namespace vehicles::experiment
