// The pieces the statistics share (stats.cpp, stats_cells.cpp, stats_contrasts.cpp,
// stats_spec.cpp): errors naming the table, the factor columns coded as cells, and planned
// contrasts expanded into cell weights.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vehicles/experiment/csv.h"
#include "vehicles/experiment/stats.h"

namespace vehicles::experiment::detail {

inline constexpr std::size_t kNone = static_cast<std::size_t>(-1);

// "file:line: what", the line of a row of table.
std::runtime_error rowError(const CsvTable& table, std::size_t row, const std::string& what);
// "file: what".
std::runtime_error fileError(const std::string& file, const std::string& what);
// Reads the whole of text as a number.
bool parseDouble(const std::string& text, double& value);
// The finite number in a cell of table; std::runtime_error naming its line and column otherwise.
double readValue(const CsvTable& table, std::size_t row, std::size_t column);
// The items with separator between them.
std::string joined(const std::vector<std::string>& items, const std::string& separator);

// The factor columns of a table coded as level indices, and each record's cell (mixed radix,
// first factor slowest).
struct Coded {
  std::vector<FactorLevels> factors;
  std::vector<std::size_t> cell;  // per row
  std::size_t cells = 1;
};
// The factors' levels in the given order (the others: in order of first appearance); throws
// std::runtime_error for a level order of no factor, a factor listed twice, a level listed twice
// or a value not among its factor's given levels.
Coded codeFactors(const CsvTable& table, const std::vector<std::string>& names,
                  const LevelOrder& order);
// The level index of each factor in a cell.
std::vector<std::size_t> cellLevels(const std::vector<FactorLevels>& factors, std::size_t cell);
// "range=0.1, group_size=3"
std::string cellLabel(const std::vector<FactorLevels>& factors, std::size_t cell);

// A planned contrast over the cells.
struct ExpandedContrast {
  std::string name, family;
  std::vector<double> cell_weights;
};
// The contrasts specs stand for, over the factors' cells (each named kind expanded into its
// comparisons). Throws std::runtime_error naming file (the table) when a contrast does not fit
// the factors; ConfigError at the contrast's pointer in spec_file for one read from a document.
std::vector<ExpandedContrast> expandContrasts(const std::vector<ContrastSpec>& specs,
                                              const std::vector<FactorLevels>& factors,
                                              const std::string& file,
                                              const std::string& spec_file);

}  // namespace vehicles::experiment::detail
