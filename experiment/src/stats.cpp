#include "vehicles/experiment/stats.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "vehicles/core/errors.h"
#include "vehicles/core/registry.h"

namespace vehicles::experiment {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kNone = static_cast<std::size_t>(-1);
// A within-subject deviation below this fraction of the data's magnitude is rounding of the data
// (means of equal numbers that are not exactly representable), so all-equal data give SS = 0.
constexpr double kRelativeRounding = 1e-12;
// Contrast weights must sum to 0 within this fraction of their absolute sum.
constexpr double kWeightSumTolerance = 1e-9;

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

// The factor columns of a table coded as level indices, and each record's cell (mixed radix,
// first factor slowest).
struct Coded {
  std::vector<FactorLevels> factors;
  std::vector<std::size_t> cell;  // per row
  std::size_t cells = 1;
};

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

// P(F_{df1,df2} > f), exact at the ends: undefined F gives NaN, an infinite F gives 0.
double fTail(double f, double df1, double df2) {
  if (std::isnan(f) || std::isnan(df1) || std::isnan(df2)) return kNaN;
  if (std::isinf(f)) return 0;
  if (f <= 0) return 1;
  return boost::math::cdf(
      boost::math::complement(boost::math::fisher_f_distribution<double>(df1, df2), f));
}

double chiTail(double chi2, double df) {
  if (std::isnan(chi2)) return kNaN;
  if (std::isinf(chi2)) return 0;
  if (chi2 <= 0) return 1;
  return boost::math::cdf(
      boost::math::complement(boost::math::chi_squared_distribution<double>(df), chi2));
}

// Orthonormal contrasts of a factor with L levels: (L - 1) x L, rows orthogonal to the constant
// (normalised Helmert: row j compares level j + 1 with the mean of the levels before it).
Eigen::MatrixXd orthonormalContrasts(std::size_t levels) {
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(levels - 1),
                                                static_cast<Eigen::Index>(levels));
  for (Eigen::Index j = 0; j + 1 < static_cast<Eigen::Index>(levels); ++j) {
    const double before = static_cast<double>(j + 1);
    const double norm = std::sqrt(before * (before + 1));
    basis.row(j).head(j + 1).setConstant(1 / norm);
    basis(j, j + 1) = -before / norm;
  }
  return basis;
}

Eigen::MatrixXd kron(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd out(a.rows() * b.rows(), a.cols() * b.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      out.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
    }
  }
  return out;
}

// Subjects sorted numerically when every label is a number, else as strings, so the order of
// the rows never changes a result.
void sortSubjects(std::vector<std::string>& subjects) {
  std::vector<double> values(subjects.size());
  bool numeric = true;
  for (std::size_t i = 0; i < subjects.size() && numeric; ++i) {
    numeric = parseDouble(subjects[i], values[i]);
  }
  if (!numeric) {
    std::sort(subjects.begin(), subjects.end());
    return;
  }
  std::sort(subjects.begin(), subjects.end(), [](const std::string& a, const std::string& b) {
    double x = 0, y = 0;
    parseDouble(a, x);
    parseDouble(b, y);
    return x != y ? x < y : a < b;
  });
}

std::string weightLabel(const std::vector<double>& weights) {
  std::string label = "(";
  for (std::size_t i = 0; i < weights.size(); ++i) {
    label += (i ? ", " : "") + fmt::format("{:g}", weights[i]);
  }
  return label + ")";
}

// The comparisons a term stands for: (label, weights over the factor's levels).
std::vector<std::pair<std::string, std::vector<double>>> expandTerm(const ContrastTerm& term,
                                                                    const FactorLevels& factor,
                                                                    const std::string& file) {
  const auto& levels = factor.levels;
  const std::size_t count = levels.size();
  std::vector<std::pair<std::string, std::vector<double>>> out;
  switch (term.kind) {
    case ContrastKind::Weights: {
      if (term.weights.size() != count) {
        throw fileError(file,
                        fmt::format("contrast weights for {} need one per level ({}: {}), "
                                    "found {}",
                                    factor.name, count, joined(levels, ", "), term.weights.size()));
      }
      double sum = 0, size = 0;
      for (double w : term.weights) {
        if (!std::isfinite(w)) throw fileError(file, "contrast weights must be finite");
        sum += w;
        size += std::abs(w);
      }
      if (size == 0 || std::abs(sum) > kWeightSumTolerance * size) {
        throw fileError(file, fmt::format("contrast weights {} for {} must sum to 0 and not all "
                                          "be 0 (they sum to {:g})",
                                          weightLabel(term.weights), factor.name, sum));
      }
      out.emplace_back(weightLabel(term.weights), term.weights);
      break;
    }
    case ContrastKind::VsControl: {
      std::size_t control = 0;
      if (!term.control.empty()) {
        const auto found = std::find(levels.begin(), levels.end(), term.control);
        if (found == levels.end()) {
          throw fileError(file, "the control level \"" + term.control + "\" is not a level of " +
                                    factor.name + " (" + joined(levels, ", ") + ")");
        }
        control = static_cast<std::size_t>(found - levels.begin());
      }
      for (std::size_t i = 0; i < count; ++i) {
        if (i == control) continue;
        std::vector<double> w(count, 0.0);
        w[i] = 1;
        w[control] = -1;
        out.emplace_back(levels[i] + " - " + levels[control], w);
      }
      break;
    }
    case ContrastKind::Adjacent:
      for (std::size_t i = 1; i < count; ++i) {
        std::vector<double> w(count, 0.0);
        w[i] = 1;
        w[i - 1] = -1;
        out.emplace_back(levels[i] + " - " + levels[i - 1], w);
      }
      break;
    case ContrastKind::Helmert:
      for (std::size_t i = 0; i + 1 < count; ++i) {
        std::vector<double> w(count, 0.0);
        const double later = static_cast<double>(count - 1 - i);
        w[i] = -1;
        std::vector<std::string> names;
        for (std::size_t j = i + 1; j < count; ++j) {
          w[j] = 1 / later;
          names.push_back(levels[j]);
        }
        const std::string mean = names.size() == 1 ? names[0] : "mean(" + joined(names, ", ") + ")";
        out.emplace_back(mean + " - " + levels[i], w);
      }
      break;
  }
  return out;
}

struct ExpandedContrast {
  std::string name, family;
  std::vector<double> cell_weights;
};

std::vector<ExpandedContrast> expandContrasts(const std::vector<ContrastSpec>& specs,
                                              const std::vector<FactorLevels>& factors,
                                              const std::string& file) {
  std::vector<ExpandedContrast> out;
  for (std::size_t s = 0; s < specs.size(); ++s) {
    const ContrastSpec& spec = specs[s];
    if (spec.terms.empty()) throw fileError(file, "a contrast needs at least one factor");
    // Per factor: the comparisons of its term, or none when the factor is averaged over.
    std::vector<std::vector<std::pair<std::string, std::vector<double>>>> per(factors.size());
    std::vector<std::size_t> order;  // factors in the order the spec names them
    for (const auto& term : spec.terms) {
      std::size_t k = 0;
      while (k < factors.size() && factors[k].name != term.factor) ++k;
      if (k == factors.size()) {
        std::vector<std::string> names;
        for (const auto& f : factors) names.push_back(f.name);
        throw fileError(file, "contrast on \"" + term.factor +
                                  "\", which is not a within factor (" + joined(names, ", ") + ")");
      }
      if (!per[k].empty()) throw fileError(file, "a contrast names " + term.factor + " twice");
      per[k] = expandTerm(term, factors[k], file);
      order.push_back(k);
    }
    // Every combination of the terms' comparisons (the last term fastest).
    std::vector<std::size_t> pick(order.size(), 0);
    const std::string family = spec.family.empty() ? "set " + std::to_string(s + 1) : spec.family;
    std::size_t total = 1;
    for (std::size_t k : order) total *= per[k].size();
    for (std::size_t combination = 0; combination < total; ++combination) {
      std::size_t rest = combination;
      for (std::size_t t = order.size(); t-- > 0;) {
        pick[t] = rest % per[order[t]].size();
        rest /= per[order[t]].size();
      }
      std::string label;
      for (std::size_t t = 0; t < order.size(); ++t) {
        label += (t ? " x " : "") + factors[order[t]].name + ": " + per[order[t]][pick[t]].first;
      }
      ExpandedContrast c;
      c.family = family;
      c.name = spec.name.empty() ? label : (total == 1 ? spec.name : spec.name + " / " + label);
      std::size_t cells = 1;
      for (const auto& f : factors) cells *= f.levels.size();
      c.cell_weights.assign(cells, 1.0);
      for (std::size_t cell = 0; cell < cells; ++cell) {
        const auto levels = cellLevels(factors, cell);
        for (std::size_t k = 0; k < factors.size(); ++k) {
          const auto where = std::find(order.begin(), order.end(), k);
          if (where == order.end()) {
            c.cell_weights[cell] /= static_cast<double>(factors[k].levels.size());
          } else {
            const std::size_t t = static_cast<std::size_t>(where - order.begin());
            c.cell_weights[cell] *= per[k][pick[t]].second[levels[k]];
          }
        }
      }
      out.push_back(std::move(c));
    }
  }
  return out;
}

// --- JSON spec ---------------------------------------------------------------------------------

using Json = nlohmann::json;
using Pointer = nlohmann::json::json_pointer;

// The core's unknown-key check, its error said in the spec's file.
void rejectUnknown(const Json& object, const std::string& file, const Pointer& where,
                   const std::vector<std::string>& allowed, const std::string& what) {
  try {
    rejectUnknownKeys(object, where, allowed, what);
  } catch (const ConfigError& e) {
    throw e.inFile(file);
  }
}

std::string stringAt(const Json& object, const std::string& key, const std::string& file,
                     const Pointer& where, const std::string& what) {
  if (!object.contains(key)) {
    throw ConfigError(file, where.to_string(), "the key \"" + key + "\" (" + what + ")",
                      "an object without it");
  }
  const Json& value = object.at(key);
  if (!value.is_string() || value.get<std::string>().empty()) {
    throw ConfigError(file, (where / key).to_string(), what, vehicles::describe(value));
  }
  return value.get<std::string>();
}

std::vector<std::string> stringsAt(const Json& value, const std::string& file, const Pointer& where,
                                   const std::string& what) {
  if (!value.is_array() || value.empty()) {
    throw ConfigError(file, where.to_string(), what, vehicles::describe(value));
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (!value[i].is_string() || value[i].get<std::string>().empty()) {
      throw ConfigError(file, (where / i).to_string(), "a non-empty string",
                        vehicles::describe(value[i]));
    }
    out.push_back(value[i].get<std::string>());
  }
  return out;
}

ContrastTerm termFromJson(const Json& value, const std::string& file, const Pointer& where,
                          bool allow_spec_keys) {
  if (!value.is_object())
    throw ConfigError(file, where.to_string(), "an object", vehicles::describe(value));
  std::vector<std::string> allowed = {"factor", "type", "weights", "control"};
  if (allow_spec_keys) {
    allowed.insert(allowed.begin(), {"name", "family"});
  }
  rejectUnknown(value, file, where, allowed, allow_spec_keys ? "a contrast" : "a contrast term");
  ContrastTerm term;
  term.factor = stringAt(value, "factor", file, where, "a factor name");
  std::string type = value.contains("weights") ? "weights" : "helmert";
  if (value.contains("type")) type = stringAt(value, "type", file, where, "a contrast type");
  const std::vector<std::string> types = {"helmert", "adjacent", "vs_control", "weights"};
  if (type == "helmert") {
    term.kind = ContrastKind::Helmert;
  } else if (type == "adjacent") {
    term.kind = ContrastKind::Adjacent;
  } else if (type == "vs_control") {
    term.kind = ContrastKind::VsControl;
  } else if (type == "weights") {
    term.kind = ContrastKind::Weights;
  } else {
    throw ConfigError(file, (where / "type").to_string(), "one of " + joinNames(types),
                      vehicles::describe(value.at("type")));
  }
  if (value.contains("weights") != (term.kind == ContrastKind::Weights)) {
    throw ConfigError(file, (where / "weights").to_string(),
                      "\"weights\" exactly when the type is weights",
                      value.contains("weights") ? "weights with type " + type : "no weights");
  }
  if (term.kind == ContrastKind::Weights) {
    const Json& weights = value.at("weights");
    if (!weights.is_array() || weights.size() < 2) {
      throw ConfigError(file, (where / "weights").to_string(), "an array of numbers, one per level",
                        vehicles::describe(weights));
    }
    for (std::size_t i = 0; i < weights.size(); ++i) {
      if (!weights[i].is_number() || !std::isfinite(weights[i].get<double>())) {
        throw ConfigError(file, (where / "weights" / i).to_string(), "a finite number",
                          vehicles::describe(weights[i]));
      }
      term.weights.push_back(weights[i].get<double>());
    }
  }
  if (value.contains("control")) {
    if (term.kind != ContrastKind::VsControl) {
      throw ConfigError(file, (where / "control").to_string(), "a control only with vs_control",
                        "a control with type " + type);
    }
    term.control = stringAt(value, "control", file, where, "a level label");
  }
  return term;
}

Json termToJson(const ContrastTerm& term) {
  Json out = {{"factor", term.factor}};
  switch (term.kind) {
    case ContrastKind::Weights:
      out["weights"] = term.weights;
      break;
    case ContrastKind::VsControl:
      out["type"] = "vs_control";
      if (!term.control.empty()) out["control"] = term.control;
      break;
    case ContrastKind::Adjacent:
      out["type"] = "adjacent";
      break;
    case ContrastKind::Helmert:
      out["type"] = "helmert";
      break;
  }
  return out;
}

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

// --- Spec --------------------------------------------------------------------------------------

AnovaSpec anovaSpecFromJson(const nlohmann::json& value, const std::string& file,
                            const std::string& pointer) {
  const Pointer where(pointer);
  if (!value.is_object()) {
    throw ConfigError(file, pointer, "an analysis object (dv, within, subject, ...)",
                      vehicles::describe(value));
  }
  rejectUnknown(value, file, where, {"dv", "within", "subject", "levels", "contrasts"},
                "an analysis");
  AnovaSpec spec;
  spec.dv = stringAt(value, "dv", file, where, "the dependent variable column");
  spec.subject = stringAt(value, "subject", file, where, "the subject column");
  if (!value.contains("within")) {
    throw ConfigError(file, pointer, "the key \"within\" (the within-subject factor columns)",
                      "an object without it");
  }
  spec.within =
      stringsAt(value.at("within"), file, where / "within", "a non-empty array of factor columns");
  if (value.contains("levels")) {
    const Json& levels = value.at("levels");
    if (!levels.is_object()) {
      throw ConfigError(file, (where / "levels").to_string(),
                        "an object: factor -> its levels in order", vehicles::describe(levels));
    }
    for (const auto& item : levels.items()) {
      if (std::find(spec.within.begin(), spec.within.end(), item.key()) == spec.within.end()) {
        throw ConfigError(file, (where / "levels" / item.key()).to_string(),
                          "a within factor (" + joinNames(spec.within) + ")",
                          "\"" + item.key() + "\"");
      }
      spec.levels[item.key()] = stringsAt(item.value(), file, where / "levels" / item.key(),
                                          "a non-empty array of level labels (strings)");
    }
  }
  if (value.contains("contrasts")) {
    const Json& contrasts = value.at("contrasts");
    if (!contrasts.is_array()) {
      throw ConfigError(file, (where / "contrasts").to_string(), "an array of contrasts",
                        vehicles::describe(contrasts));
    }
    for (std::size_t i = 0; i < contrasts.size(); ++i) {
      const Json& c = contrasts[i];
      const Pointer at = where / "contrasts" / i;
      ContrastSpec contrast;
      if (c.is_object() && c.contains("interaction")) {
        rejectUnknown(c, file, at, {"name", "family", "interaction"}, "an interaction contrast");
        const Json& terms = c.at("interaction");
        if (!terms.is_array() || terms.size() < 2) {
          throw ConfigError(file, (at / "interaction").to_string(),
                            "an array of at least two contrast terms", vehicles::describe(terms));
        }
        for (std::size_t t = 0; t < terms.size(); ++t) {
          contrast.terms.push_back(termFromJson(terms[t], file, at / "interaction" / t, false));
        }
      } else {
        contrast.terms.push_back(termFromJson(c, file, at, true));
      }
      if (c.contains("name")) contrast.name = stringAt(c, "name", file, at, "a contrast name");
      if (c.contains("family")) {
        contrast.family = stringAt(c, "family", file, at, "a Bonferroni family name");
      }
      spec.contrasts.push_back(std::move(contrast));
    }
  }
  return spec;
}

std::vector<AnovaSpec> anovaSpecsFromJson(const nlohmann::json& value, const std::string& file,
                                          const std::string& pointer) {
  if (value.is_object()) return {anovaSpecFromJson(value, file, pointer)};
  if (!value.is_array() || value.empty()) {
    throw ConfigError(file, pointer, "an analysis object or a non-empty array of them",
                      vehicles::describe(value));
  }
  std::vector<AnovaSpec> out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    out.push_back(anovaSpecFromJson(value[i], file, (Pointer(pointer) / i).to_string()));
  }
  return out;
}

nlohmann::json anovaSpecToJson(const AnovaSpec& spec) {
  Json out = {{"dv", spec.dv}, {"within", spec.within}, {"subject", spec.subject}};
  if (!spec.levels.empty()) out["levels"] = spec.levels;
  if (!spec.contrasts.empty()) {
    Json contrasts = Json::array();
    for (const auto& c : spec.contrasts) {
      Json item;
      if (c.terms.size() == 1) {
        item = termToJson(c.terms[0]);
      } else {
        item["interaction"] = Json::array();
        for (const auto& t : c.terms) item["interaction"].push_back(termToJson(t));
      }
      if (!c.name.empty()) item["name"] = c.name;
      if (!c.family.empty()) item["family"] = c.family;
      contrasts.push_back(item);
    }
    out["contrasts"] = contrasts;
  }
  return out;
}

ContrastSpec parseContrast(const std::string& text) {
  const std::string usage =
      " (expected [NAME=]FACTOR:KIND[*FACTOR:KIND...][@FAMILY], KIND helmert, adjacent, "
      "vs_control, vs_control(LEVEL) or comma-separated weights)";
  ContrastSpec spec;
  std::string rest = text;
  const std::size_t at = rest.rfind('@');
  if (at != std::string::npos) {
    spec.family = rest.substr(at + 1);
    rest = rest.substr(0, at);
    if (spec.family.empty())
      throw std::runtime_error("contrast \"" + text + "\": empty family" + usage);
  }
  const std::size_t equals = rest.find('=');
  if (equals != std::string::npos && equals < rest.find(':')) {
    spec.name = rest.substr(0, equals);
    rest = rest.substr(equals + 1);
  }
  std::size_t start = 0;
  while (start <= rest.size()) {
    const std::size_t star = std::min(rest.find('*', start), rest.size());
    const std::string part = rest.substr(start, star - start);
    const std::size_t colon = part.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == part.size()) {
      throw std::runtime_error("contrast \"" + text + "\": cannot read \"" + part + "\"" + usage);
    }
    ContrastTerm term;
    term.factor = part.substr(0, colon);
    const std::string kind = part.substr(colon + 1);
    if (kind == "helmert") {
      term.kind = ContrastKind::Helmert;
    } else if (kind == "adjacent") {
      term.kind = ContrastKind::Adjacent;
    } else if (kind == "vs_control") {
      term.kind = ContrastKind::VsControl;
    } else if (kind.rfind("vs_control(", 0) == 0 && kind.back() == ')' &&
               kind.size() > std::string("vs_control()").size()) {
      term.kind = ContrastKind::VsControl;
      term.control = kind.substr(11, kind.size() - 12);
    } else {
      term.kind = ContrastKind::Weights;
      std::size_t from = 0;
      while (from <= kind.size()) {
        const std::size_t comma = std::min(kind.find(',', from), kind.size());
        double w = 0;
        if (!parseDouble(kind.substr(from, comma - from), w) || !std::isfinite(w)) {
          throw std::runtime_error("contrast \"" + text + "\": cannot read \"" + kind + "\"" +
                                   usage);
        }
        term.weights.push_back(w);
        from = comma + 1;
      }
    }
    spec.terms.push_back(std::move(term));
    start = star + 1;
  }
  return spec;
}

// --- ANOVA -------------------------------------------------------------------------------------

AnovaResult rmAnova(const CsvTable& table, const AnovaSpec& spec) {
  const std::string& file = table.file;
  if (spec.within.empty()) throw fileError(file, "the analysis needs at least one within factor");
  for (const auto& name : spec.within) {
    if (name == spec.subject || name == spec.dv) {
      throw fileError(file, "\"" + name + "\" cannot be both a factor and the subject or dv");
    }
  }
  if (spec.subject == spec.dv) throw fileError(file, "the subject column cannot be the dv");
  const std::size_t subject_column = table.column(spec.subject);
  const std::size_t dv_column = table.column(spec.dv);
  const Coded coded = codeFactors(table, spec.within, spec.levels);
  for (const auto& factor : coded.factors) {
    if (factor.levels.size() < 2) {
      throw fileError(file, "factor " + factor.name + " has " +
                                std::to_string(factor.levels.size()) + " level(s) (" +
                                joined(factor.levels, ", ") +
                                "); a within-subject factor needs at least two");
    }
  }

  AnovaResult result;
  result.file = file;
  result.spec = spec;
  result.factors = coded.factors;

  // Subjects, in a canonical order, and one record per subject and cell.
  for (const auto& row : table.rows) {
    const std::string& s = row[subject_column];
    if (std::find(result.subjects.begin(), result.subjects.end(), s) == result.subjects.end()) {
      result.subjects.push_back(s);
    }
  }
  sortSubjects(result.subjects);
  const std::size_t n_subjects = result.subjects.size();
  const std::size_t cells = coded.cells;
  if (n_subjects < 2) {
    throw fileError(file, "a repeated-measures ANOVA needs at least two subjects (" + spec.subject +
                              "), found " + std::to_string(n_subjects));
  }
  std::vector<std::size_t> record(n_subjects * cells, kNone);
  Eigen::MatrixXd y(static_cast<Eigen::Index>(n_subjects), static_cast<Eigen::Index>(cells));
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::string& label = table.rows[r][subject_column];
    const std::size_t s = static_cast<std::size_t>(
        std::find(result.subjects.begin(), result.subjects.end(), label) - result.subjects.begin());
    const std::size_t cell = coded.cell[r];
    const double value = readValue(table, r, dv_column);
    std::size_t& first = record[s * cells + cell];
    if (first != kNone) {
      throw rowError(table, r,
                     "a second record for subject " + spec.subject + "=" + label + " in " +
                         cellLabel(coded.factors, cell) + " (the first is on line " +
                         std::to_string(table.lines[first]) +
                         "); average replicates first, or add the factor that tells them apart "
                         "to the within factors");
    }
    first = r;
    y(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(cell)) = value;
  }
  for (std::size_t s = 0; s < n_subjects; ++s) {
    for (std::size_t cell = 0; cell < cells; ++cell) {
      if (record[s * cells + cell] == kNone) {
        throw fileError(file, "subject " + spec.subject + "=" + result.subjects[s] +
                                  " has no record for " + cellLabel(coded.factors, cell));
      }
    }
  }

  // Descriptives per cell.
  result.descriptives.dv = spec.dv;
  result.descriptives.factors = coded.factors;
  for (std::size_t cell = 0; cell < cells; ++cell) {
    const Eigen::VectorXd column = y.col(static_cast<Eigen::Index>(cell));
    CellSummary s = summarise(std::vector<double>(column.data(), column.data() + column.size()));
    const auto levels = cellLevels(coded.factors, cell);
    for (std::size_t k = 0; k < levels.size(); ++k) {
      s.levels.push_back(coded.factors[k].levels[levels[k]]);
    }
    result.descriptives.cells.push_back(std::move(s));
  }

  // Subjects' sum of squares and the scale below which a sum of squares is exactly zero.
  const double n = static_cast<double>(n_subjects);
  const double c = static_cast<double>(cells);
  result.grand_mean = y.mean();
  const Eigen::VectorXd subject_means = y.rowwise().mean();
  result.ss_subjects = c * (subject_means.array() - result.grand_mean).square().sum();
  result.df_subjects = n - 1;
  double ss_within = (y.colwise() - subject_means).squaredNorm();
  if (ss_within <= kRelativeRounding * kRelativeRounding * y.squaredNorm()) ss_within = 0;
  const double zero = kRelativeZero * ss_within;
  const auto snap = [zero](double ss) { return ss <= zero ? 0.0 : ss; };

  // Every effect: main effects first, then interactions of two factors, ...
  const std::size_t k_factors = coded.factors.size();
  std::vector<unsigned> masks;
  for (unsigned m = 1; m < (1u << k_factors); ++m) masks.push_back(m);
  std::stable_sort(masks.begin(), masks.end(), [](unsigned a, unsigned b) {
    if (std::popcount(a) != std::popcount(b)) return std::popcount(a) < std::popcount(b);
    // Same size: lexicographic in factor order (lowest factor index first).
    for (unsigned bit = 1; bit; bit <<= 1) {
      if ((a & bit) != (b & bit)) return (a & bit) != 0;
    }
    return false;
  });
  std::vector<Eigen::MatrixXd> bases, averages;
  for (const auto& factor : coded.factors) {
    const Eigen::Index levels = static_cast<Eigen::Index>(factor.levels.size());
    bases.push_back(orthonormalContrasts(factor.levels.size()));
    averages.push_back(
        Eigen::MatrixXd::Constant(1, levels, 1 / std::sqrt(static_cast<double>(levels))));
  }
  double ss_errors = 0;
  for (unsigned mask : masks) {
    EffectResult e;
    Eigen::MatrixXd m = Eigen::MatrixXd::Ones(1, 1);
    for (std::size_t k = 0; k < k_factors; ++k) {
      const bool in = (mask >> k) & 1u;
      m = kron(m, in ? bases[k] : averages[k]);
      if (in) e.factors.push_back(coded.factors[k].name);
    }
    e.name = joined(e.factors, " x ");
    const Eigen::MatrixXd z = y * m.transpose();
    const Eigen::RowVectorXd z_mean = z.colwise().mean();
    const Eigen::MatrixXd centred = z.rowwise() - z_mean;
    const Eigen::MatrixXd sspe = centred.transpose() * centred;
    const double p = static_cast<double>(m.rows());
    e.ss = snap(n * z_mean.squaredNorm());
    e.ss_error = snap(sspe.trace());
    e.df = p;
    e.df_error = p * (n - 1);
    e.ms = e.ss / e.df;
    e.ms_error = e.ss_error / e.df_error;

    // Eigenvalues of SSPE with rounding noise set to exactly zero.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(sspe, Eigen::EigenvaluesOnly);
    Eigen::VectorXd eigen = solver.eigenvalues();
    std::size_t rank = 0;
    for (Eigen::Index i = 0; i < eigen.size(); ++i) {
      eigen(i) = snap(eigen(i));
      if (eigen(i) > 0) ++rank;
    }
    if (rank == 0) e.ss_error = e.ms_error = 0;
    e.mauchly.error_rank = rank;

    // The univariate test; an exactly zero error gives inf (or undefined when SS is 0 too).
    if (e.ss_error == 0) {
      e.f = e.ss > 0 ? kInf : kNaN;
      e.partial_eta_sq = e.ss > 0 ? 1 : kNaN;
    } else {
      e.f = e.ms / e.ms_error;
      e.partial_eta_sq = e.ss / (e.ss + e.ss_error);
    }
    e.p = fTail(e.f, e.df, e.df_error);

    // Sphericity: nothing to test for 1 df; otherwise from the eigenvalues of S = SSPE/(n-1)
    // (the factor 1/(n-1) cancels in W and GG).
    e.lb_epsilon = 1 / p;
    if (p == 1) {
      e.mauchly = Sphericity{false, 1, 0, 0, kNaN, rank};
      e.gg_epsilon = e.hf_epsilon_raw = e.hf_epsilon = 1;
    } else {
      e.mauchly.tested = true;
      e.mauchly.df = p * (p + 1) / 2 - 1;
      if (rank == 0) {
        e.mauchly.w = e.mauchly.chi2 = e.mauchly.p = kNaN;
        e.gg_epsilon = e.hf_epsilon_raw = e.hf_epsilon = kNaN;
      } else if (static_cast<double>(rank) < p) {
        e.mauchly.w = 0;
        e.mauchly.chi2 = kInf;
        e.mauchly.p = 0;
        e.gg_epsilon = e.hf_epsilon_raw = e.hf_epsilon = 1 / p;
      } else {
        const double mean_eigen = eigen.mean();
        double w = 1;
        for (Eigen::Index i = 0; i < eigen.size(); ++i) w *= eigen(i) / mean_eigen;
        e.mauchly.w = w;
        e.mauchly.chi2 = -((n - 1) - (2 * p * p + p + 2) / (6 * p)) * std::log(w);
        e.mauchly.p = chiTail(e.mauchly.chi2, e.mauchly.df);
        e.gg_epsilon = eigen.sum() * eigen.sum() / (p * eigen.squaredNorm());
        // Huynh-Feldt; its denominator vanishes as GG -> (n-1)/p, where the estimate -> +inf.
        const double denominator = p * (n - 1 - p * e.gg_epsilon);
        e.hf_epsilon_raw = denominator > 0 ? (n * p * e.gg_epsilon - 2) / denominator : kInf;
        e.hf_epsilon = std::min(1.0, e.hf_epsilon_raw);
      }
    }
    e.gg_p = fTail(e.f, e.gg_epsilon * e.df, e.gg_epsilon * e.df_error);
    e.hf_p = fTail(e.f, e.hf_epsilon * e.df, e.hf_epsilon * e.df_error);
    e.lb_p = fTail(e.f, e.lb_epsilon * e.df, e.lb_epsilon * e.df_error);
    ss_errors += e.ss_error;
    result.effects.push_back(std::move(e));
  }
  // Generalized eta squared (Olejnik & Algina, all factors within): every error term and the
  // subjects' variation count as individual differences.
  for (auto& e : result.effects) {
    const double denominator = e.ss + result.ss_subjects + ss_errors;
    e.generalized_eta_sq = denominator > 0 ? e.ss / denominator : kNaN;
  }

  // Planned contrasts: one score per subject, a one-sample test of its mean.
  const auto expanded = expandContrasts(spec.contrasts, coded.factors, file);
  for (const auto& x : expanded) {
    ContrastResult r;
    r.name = x.name;
    r.family = x.family;
    r.family_size = static_cast<std::size_t>(
        std::count_if(expanded.begin(), expanded.end(),
                      [&](const ExpandedContrast& o) { return o.family == x.family; }));
    r.cell_weights = x.cell_weights;
    const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(
        x.cell_weights.data(), static_cast<Eigen::Index>(x.cell_weights.size()));
    const Eigen::VectorXd scores = y * w;
    const double norm2 = w.squaredNorm();
    r.estimate = scores.mean();
    const double ss_error_raw = (scores.array() - r.estimate).square().sum();
    r.ss = snap(n * r.estimate * r.estimate / norm2);
    r.ss_error = snap(ss_error_raw / norm2);
    if (r.ss == 0) r.estimate = 0;
    r.se = r.ss_error == 0 ? 0 : std::sqrt(ss_error_raw / (n - 1)) / std::sqrt(n);
    r.df_error = n - 1;
    if (r.se == 0) {
      r.t = r.estimate == 0 ? kNaN : std::copysign(kInf, r.estimate);
      r.partial_eta_sq = r.ss > 0 ? 1 : kNaN;
    } else {
      r.t = r.estimate / r.se;
      r.partial_eta_sq = r.ss / (r.ss + r.ss_error);
    }
    r.f = r.t * r.t;
    r.p = fTail(r.f, r.df, r.df_error);
    r.p_bonferroni = std::min(1.0, static_cast<double>(r.family_size) * r.p);
    if (std::isnan(r.p)) r.p_bonferroni = kNaN;
    result.contrasts.push_back(std::move(r));
  }
  return result;
}

}  // namespace vehicles::experiment
