// The cells of a table's factors, descriptives per cell, and the errors naming the table.
#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>

#include "stats_detail.h"

namespace vehicles::experiment {

namespace detail {

std::runtime_error rowError(const CsvTable& table, std::size_t row, const std::string& what) {
  return std::runtime_error(table.file + ":" + std::to_string(table.lines[row]) + ": " + what);
}

std::runtime_error fileError(const std::string& file, const std::string& what) {
  return std::runtime_error(file + ": " + what);
}

bool parseDouble(const std::string& text, double& value) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  return ec == std::errc() && ptr == end;
}

double readValue(const CsvTable& table, std::size_t row, std::size_t column) {
  const std::string& text = table.rows[row][column];
  double value = 0;
  if (!parseDouble(text, value) || !std::isfinite(value)) {
    throw rowError(
        table, row,
        "column " + table.header[column] + ": expected a finite number, found \"" + text + "\"");
  }
  return value;
}

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += separator;
    out += items[i];
  }
  return out;
}

Coded codeFactors(const CsvTable& table, const std::vector<std::string>& names,
                  const LevelOrder& order) {
  Coded coded;
  for (const auto& [name, levels] : order) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      throw fileError(table.file, "a level order is given for \"" + name +
                                      "\", which is not one of the factors (" +
                                      joined(names, ", ") + ")");
    }
  }
  std::vector<std::vector<std::size_t>> index(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(k), names[k]) !=
        names.begin() + static_cast<std::ptrdiff_t>(k)) {
      throw fileError(table.file, "factor \"" + names[k] + "\" is listed twice");
    }
    const std::size_t column = table.column(names[k]);
    FactorLevels factor{names[k], {}};
    const auto given = order.find(names[k]);
    if (given != order.end()) {
      factor.levels = given->second;
      for (std::size_t i = 0; i < factor.levels.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          if (factor.levels[i] == factor.levels[j]) {
            throw fileError(table.file, "the level order of " + names[k] + " lists \"" +
                                            factor.levels[i] + "\" twice");
          }
        }
      }
    }
    index[k].resize(table.rows.size());
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      const std::string& value = table.rows[r][column];
      const auto found = std::find(factor.levels.begin(), factor.levels.end(), value);
      if (found == factor.levels.end() && given != order.end()) {
        throw rowError(table, r,
                       names[k] + " = \"" + value + "\" is not among the levels given (" +
                           joined(factor.levels, ", ") + ")");
      }
      if (found == factor.levels.end()) factor.levels.push_back(value);
      index[k][r] = static_cast<std::size_t>(
          std::find(factor.levels.begin(), factor.levels.end(), value) - factor.levels.begin());
    }
    coded.factors.push_back(std::move(factor));
  }
  coded.cell.assign(table.rows.size(), 0);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::size_t size = coded.factors[k].levels.size();
    coded.cells *= size;
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      coded.cell[r] = coded.cell[r] * size + index[k][r];
    }
  }
  return coded;
}

// The level index of each factor in a cell.
std::vector<std::size_t> cellLevels(const std::vector<FactorLevels>& factors, std::size_t cell) {
  std::vector<std::size_t> levels(factors.size());
  for (std::size_t k = factors.size(); k-- > 0;) {
    levels[k] = cell % factors[k].levels.size();
    cell /= factors[k].levels.size();
  }
  return levels;
}

// "range=0.1, group_size=3"
std::string cellLabel(const std::vector<FactorLevels>& factors, std::size_t cell) {
  const auto levels = cellLevels(factors, cell);
  std::string label;
  for (std::size_t k = 0; k < factors.size(); ++k) {
    if (k) label += ", ";
    label += factors[k].name + "=" + factors[k].levels[levels[k]];
  }
  return label;
}

}  // namespace detail

using namespace detail;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

CellSummary summarise(const std::vector<double>& values) {
  CellSummary s;
  s.n = values.size();
  if (s.n == 0) {
    s.mean = s.sd = s.ci_low = s.ci_high = kNaN;
    return s;
  }
  const double n = static_cast<double>(s.n);
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  if (s.n < 2) {
    s.sd = s.ci_low = s.ci_high = kNaN;
    return s;
  }
  double squares = 0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(squares / (n - 1));
  const boost::math::students_t_distribution<double> t(n - 1);
  const double half = boost::math::quantile(t, 0.5 + kConfidence / 2) * s.sd / std::sqrt(n);
  s.ci_low = s.mean - half;
  s.ci_high = s.mean + half;
  return s;
}

// --- Descriptives ------------------------------------------------------------------------------

Descriptives describe(const CsvTable& table, const std::string& dv,
                      const std::vector<std::string>& factors, const LevelOrder& order) {
  const std::size_t column = table.column(dv);
  const Coded coded = codeFactors(table, factors, order);
  std::vector<std::vector<double>> values(coded.cells);
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    values[coded.cell[r]].push_back(readValue(table, r, column));
  }
  Descriptives out{dv, coded.factors, {}};
  for (std::size_t cell = 0; cell < coded.cells; ++cell) {
    CellSummary s = summarise(values[cell]);
    for (std::size_t level : cellLevels(coded.factors, cell)) {
      s.levels.push_back(coded.factors[s.levels.size()].levels[level]);
    }
    out.cells.push_back(std::move(s));
  }
  return out;
}

}  // namespace vehicles::experiment
