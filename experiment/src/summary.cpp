#include "vehicles/experiment/summary.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace vehicles::experiment {

namespace {

// Which runs a table row covers: a level per factor, or -1 for any.
using Selector = std::vector<int>;

struct Stats {
  std::size_t n = 0;
  double mean = 0.0, sd = 0.0;  // sd NaN for n < 2, mean NaN for n == 0
};

Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) {
    s.mean = s.sd = std::nan("");
    return s;
  }
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  if (v.size() < 2) {
    s.sd = std::nan("");
    return s;
  }
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  return s;
}

Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
std::string fixed(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string("-");
}

class Tabulator {
 public:
  Tabulator(const Experiment& e, const std::vector<std::vector<Json>>& rows) : e_(e), rows_(rows) {
    const auto columns = runColumns(e);
    for (std::size_t i = 0; i < columns.size(); ++i) index_[columns[i]] = i;
    for (const Factor& f : e.factors) factor_col_.push_back(index_.at(f.name));
    // Level index of every run in every factor.
    for (const auto& row : rows) {
      std::vector<int> levels;
      for (std::size_t k = 0; k < e.factors.size(); ++k) {
        const std::string label = row[factor_col_[k]].get<std::string>();
        int found = -1;
        for (std::size_t j = 0; j < e.factors[k].levels.size(); ++j) {
          if (e.factors[k].levels[j].label == label) found = static_cast<int>(j);
        }
        levels.push_back(found);
      }
      run_levels_.push_back(levels);
    }
  }

  bool selected(std::size_t run, const Selector& s) const {
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (s[k] >= 0 && run_levels_[run][k] != s[k]) return false;
    }
    return true;
  }

  std::vector<double> values(const std::string& measure, const Selector& s) const {
    std::vector<double> out;
    const std::size_t c = index_.at(measure);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      if (selected(r, s) && rows_[r][c].is_number()) out.push_back(rows_[r][c].get<double>());
    }
    return out;
  }

  // Counts per category (in the declared order) and the number of runs selected.
  std::vector<std::size_t> counts(const std::string& measure, const std::vector<std::string>& cats,
                                  const Selector& s, std::size_t& n) const {
    std::vector<std::size_t> out(cats.size(), 0);
    n = 0;
    const std::size_t c = index_.at(measure);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      if (!selected(r, s)) continue;
      ++n;
      if (!rows_[r][c].is_string()) continue;
      const auto it = std::find(cats.begin(), cats.end(), rows_[r][c].get<std::string>());
      if (it != cats.end()) ++out[static_cast<std::size_t>(it - cats.begin())];
    }
    return out;
  }

  // Every selector of the table: each level of each factor, then each cell, then all.
  std::vector<Selector> cellSelectors() const {
    std::vector<Selector> out;
    const std::size_t k = e_.factors.size();
    for (std::size_t c = 0; c < e_.cells(); ++c) {
      Selector s(k);
      std::size_t rest = c;
      for (std::size_t f = k; f-- > 0;) {
        s[f] = static_cast<int>(rest % e_.factors[f].levels.size());
        rest /= e_.factors[f].levels.size();
      }
      out.push_back(s);
    }
    return out;
  }

  std::string label(const Selector& s) const {
    std::string out;
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (s[k] < 0) continue;
      if (!out.empty()) out.append(", ");
      out.append(e_.factors[k].name)
          .append("=")
          .append(e_.factors[k].levels[static_cast<std::size_t>(s[k])].label);
    }
    return out.empty() ? "all" : out;
  }

  Json levelsJson(const Selector& s) const {
    Json j = Json::object();
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (s[k] >= 0)
        j[e_.factors[k].name] = e_.factors[k].levels[static_cast<std::size_t>(s[k])].label;
    }
    return j;
  }

 private:
  const Experiment& e_;
  const std::vector<std::vector<Json>>& rows_;
  std::vector<std::size_t> factor_col_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<int>> run_levels_;
};

const MeasureSpec& measureSpec(const Experiment& e, const std::string& name) {
  const MeasureSpec* spec = e.measure(name);
  if (!spec) throw std::logic_error("no measure " + name);
  return *spec;
}

}  // namespace

Summary summarize(const Experiment& e, const std::vector<std::vector<Json>>& rows) {
  Summary out;
  const Tabulator tab(e, rows);
  const std::size_t k = e.factors.size();
  std::string& t = out.text;
  out.json = {{"runs", rows.size()}, {"worlds", e.worlds}, {"replicates", e.replicates}};

  // Header: what was run.
  std::string design;
  for (const Factor& f : e.factors) {
    if (!design.empty()) design.append(" x ");
    design.append(fmt::format("{} ({})", f.name, f.levels.size()));
  }
  t.append(fmt::format("{} runs: {} world{} x {} replicate{} x {} cell{}{}{}\n", rows.size(),
                       e.worlds, e.worlds == 1 ? "" : "s", e.replicates,
                       e.replicates == 1 ? "" : "s", e.cells(), e.cells() == 1 ? "" : "s",
                       design.empty() ? "" : " = ", design));

  // Selectors: per factor level, then per cell, then all.
  std::vector<std::pair<std::string, std::vector<Selector>>> groups;
  for (std::size_t f = 0; f < k; ++f) {
    std::vector<Selector> sel;
    for (std::size_t j = 0; j < e.factors[f].levels.size(); ++j) {
      Selector s(k, -1);
      s[f] = static_cast<int>(j);
      sel.push_back(s);
    }
    groups.emplace_back("by " + e.factors[f].name, sel);
  }
  if (k > 1) groups.emplace_back("by cell", tab.cellSelectors());
  groups.emplace_back("overall", std::vector<Selector>{Selector(k, -1)});

  Json categorical = Json::object();
  for (const std::string& name : e.summary.categorical) {
    const MeasureSpec& spec = measureSpec(e, name);
    t.append(fmt::format("\n{}: percent of runs ({})\n", name, spec.doc));
    std::size_t width = 8;
    for (const auto& [g, sels] : groups) {
      for (const Selector& s : sels) width = std::max(width, tab.label(s).size());
    }
    std::string head = fmt::format("  {:<{}} {:>5}", "", width, "n");
    for (const std::string& c : spec.categories) head.append(fmt::format(" {:>10}", c));
    t.append(head).append("\n");
    Json j = {{"categories", spec.categories}};
    for (const auto& [g, sels] : groups) {
      Json rowsj = Json::array();
      for (const Selector& s : sels) {
        std::size_t n = 0;
        const auto counts = tab.counts(name, spec.categories, s, n);
        std::string line = fmt::format("  {:<{}} {:>5}", tab.label(s), width, n);
        Json percent = Json::object();
        for (std::size_t c = 0; c < counts.size(); ++c) {
          const double p =
              n ? 100.0 * static_cast<double>(counts[c]) / static_cast<double>(n) : std::nan("");
          line.append(fmt::format(" {:>10}", fixed(p, 1)));
          percent[spec.categories[c]] = num(p);
        }
        t.append(line).append("\n");
        rowsj.push_back({{"levels", tab.levelsJson(s)}, {"n", n}, {"percent", percent}});
      }
      j[g == "overall" ? "overall" : g.substr(3)] = g == "overall" ? rowsj[0] : rowsj;
    }
    categorical[name] = j;
  }
  out.json["categorical"] = categorical;

  Json numeric = Json::object();
  for (const std::string& name : e.summary.numeric) {
    const MeasureSpec& spec = measureSpec(e, name);
    t.append(fmt::format("\n{}: mean (SD, n) ({})\n", name, spec.doc));
    auto cellText = [&](const Selector& s) {
      const Stats st = stats(tab.values(name, s));
      return fmt::format("{} ({}, {})", fixed(st.mean, 2), fixed(st.sd, 2), st.n);
    };
    if (k == 2) {
      // Crossed: rows the first factor's levels, columns the second's, margins "all".
      const Factor& a = e.factors[0];
      const Factor& b = e.factors[1];
      std::size_t w0 = a.name.size() + 1;
      for (const Level& l : a.levels) w0 = std::max(w0, a.name.size() + 1 + l.label.size());
      w0 = std::max<std::size_t>(w0, 4);
      std::vector<std::vector<std::string>> cells;
      std::size_t w = 10;
      for (int i = -1; i < static_cast<int>(a.levels.size()); ++i) {
        std::vector<std::string> row;
        for (int j = -1; j < static_cast<int>(b.levels.size()); ++j) {
          row.push_back(cellText({i, j}));
          w = std::max(w, row.back().size());
        }
        cells.push_back(row);
      }
      std::string head = fmt::format("  {:<{}}", "", w0);
      for (const Level& l : b.levels)
        head.append(fmt::format("  {:>{}}", b.name + "=" + l.label, w));
      head.append(fmt::format("  {:>{}}", "all", w));
      t.append(head).append("\n");
      for (std::size_t i = 1; i <= a.levels.size(); ++i) {
        std::string line = fmt::format("  {:<{}}", a.name + "=" + a.levels[i - 1].label, w0);
        for (std::size_t j = 1; j < cells[i].size(); ++j)
          line.append(fmt::format("  {:>{}}", cells[i][j], w));
        line.append(fmt::format("  {:>{}}", cells[i][0], w));
        t.append(line).append("\n");
      }
      std::string line = fmt::format("  {:<{}}", "all", w0);
      for (std::size_t j = 1; j < cells[0].size(); ++j)
        line.append(fmt::format("  {:>{}}", cells[0][j], w));
      line.append(fmt::format("  {:>{}}", cells[0][0], w));
      t.append(line).append("\n");
    } else {
      std::size_t width = 8;
      for (const auto& [g, sels] : groups) {
        for (const Selector& s : sels) width = std::max(width, tab.label(s).size());
      }
      for (const auto& [g, sels] : groups) {
        for (const Selector& s : sels) {
          t.append(fmt::format("  {:<{}}  {}\n", tab.label(s), width, cellText(s)));
        }
      }
    }
    Json j = Json::object();
    for (const auto& [g, sels] : groups) {
      Json rowsj = Json::array();
      for (const Selector& s : sels) {
        const Stats st = stats(tab.values(name, s));
        rowsj.push_back({{"levels", tab.levelsJson(s)},
                         {"n", st.n},
                         {"mean", num(st.mean)},
                         {"sd", num(st.sd)}});
      }
      j[g == "overall" ? "overall" : g.substr(3)] = g == "overall" ? rowsj[0] : rowsj;
    }
    numeric[name] = j;
  }
  out.json["numeric"] = numeric;
  return out;
}

}  // namespace vehicles::experiment
