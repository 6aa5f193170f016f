// Planned contrasts expanded into weights over the cells: a named kind into its comparisons, an
// interaction into the products of its terms' weights.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "analysis_spec.h"
#include "stats_detail.h"
#include "vehicles/core/errors.h"

namespace vehicles::experiment::detail {

namespace {

// Contrast weights must sum to 0 within this fraction of their absolute sum.
constexpr double kWeightSumTolerance = 1e-9;

std::string weightLabel(const std::vector<double>& weights) {
  std::string label = "(";
  for (std::size_t i = 0; i < weights.size(); ++i) {
    label += (i ? ", " : "") + fmt::format("{:g}", weights[i]);
  }
  return label + ")";
}

// The comparisons a term stands for: (label, weights over the factor's levels).
// A term read from a document (spec_file) that does not fit the data is said where it is written.
std::vector<std::pair<std::string, std::vector<double>>> expandTerm(const ContrastTerm& term,
                                                                    const FactorLevels& factor,
                                                                    const std::string& file,
                                                                    const std::string& spec_file) {
  const auto& levels = factor.levels;
  const std::size_t count = levels.size();
  std::vector<std::pair<std::string, std::vector<double>>> out;
  ErrorList errors;
  detail::checkTermLevels(spec_file, term, levels, " in " + file, errors);
  errors.throwIfAny();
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

}  // namespace

std::vector<ExpandedContrast> expandContrasts(const std::vector<ContrastSpec>& specs,
                                              const std::vector<FactorLevels>& factors,
                                              const std::string& file,
                                              const std::string& spec_file) {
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
      per[k] = expandTerm(term, factors[k], file, spec_file);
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

}  // namespace vehicles::experiment::detail
