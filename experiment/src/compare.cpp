#include "vehicles/experiment/compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "vehicles/experiment/paired.h"
#include "vehicles/experiment/plot.h"
#include "vehicles/experiment/stats.h"

namespace vehicles::experiment {

namespace {

Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
std::string fixed(double v, int digits = 3) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}f}", v, digits);
}
std::string pText(double p) {
  if (std::isnan(p)) return "-";
  if (p < 0.001) return "<0.001";
  return fmt::format("{:.3f}", p);
}

// A tick step of about range/4 from {1, 2, 5} x 10^k.
double niceStep(double range) {
  if (!(range > 0)) return 1.0;
  const double raw = range / 4.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw) return m * magnitude;
  }
  return 10.0 * magnitude;
}

struct Column {
  std::string label;
  std::vector<std::vector<double>> values;  // per measure, per pair key (NaN: undefined)
};

std::string svgChart(const CompareSpec& spec, const std::vector<Column>& columns,
                     const std::vector<std::vector<CellSummary>>& stats) {
  const int panel_w = 240, panel_h = 200, per_row = 3;
  const int rows = static_cast<int>((spec.measures.size() + per_row - 1) / per_row);
  const int width = panel_w * per_row + 20, height = panel_h * rows + 70;
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n"
      "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"white\"/>\n"
      "<text x=\"{}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">{} compared: mean and 95% "
      "CI per measure (baseline {})</text>\n",
      width, height, width, height, width, height, width / 2, escapeXml(spec.factor),
      escapeXml(spec.baseline));
  const char* palette[] = {"#4477aa", "#ee6677", "#228833", "#ccbb44",
                           "#66ccee", "#aa3377", "#bbbbbb"};
  // Legend.
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const int x = 20 + static_cast<int>(c) * 150;
    svg += fmt::format(
        "<rect class=\"legend\" x=\"{}\" y=\"32\" width=\"12\" height=\"12\" fill=\"{}\"/>"
        "<text x=\"{}\" y=\"42\">{}</text>\n",
        x, palette[c % 7], x + 16, escapeXml(columns[c].label));
  }
  for (std::size_t m = 0; m < spec.measures.size(); ++m) {
    const int px = 10 + static_cast<int>(m % per_row) * panel_w;
    const int py = 55 + static_cast<int>(m / per_row) * panel_h;
    // The legend names the bars (labels under them would overlap).
    const int left = px + 45, right = px + panel_w - 10, top = py + 22, bottom = py + panel_h - 20;
    double lo = 0.0, hi = 0.0;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const CellSummary& d = stats[m][c];
      for (double v : {d.mean, d.ci_low, d.ci_high}) {
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
    }
    if (hi == lo) hi = lo + 1.0;
    const double step = niceStep(hi - lo);
    lo = std::floor(lo / step) * step;
    hi = std::ceil(hi / step) * step;
    auto y = [&](double v) { return bottom - (v - lo) / (hi - lo) * (bottom - top); };
    svg +=
        fmt::format("<g class=\"panel\"><text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n",
                    (left + right) / 2, py + 12, escapeXml(spec.measures[m]));
    svg += fmt::format(
        "<line class=\"axis\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n"
        "<line class=\"axis\" x1=\"{}\" y1=\"{:.2f}\" x2=\"{}\" y2=\"{:.2f}\" stroke=\"black\"/>\n",
        left, top, left, bottom, left, y(0.0), right, y(0.0));
    for (double t = lo; t <= hi + step * 1e-9; t += step) {
      svg += fmt::format(
          "<line class=\"tick\" x1=\"{}\" y1=\"{:.2f}\" x2=\"{}\" y2=\"{:.2f}\" stroke=\"black\"/>"
          "<text x=\"{}\" y=\"{:.2f}\" text-anchor=\"end\">{}</text>\n",
          left - 4, y(t), left, y(t), left - 6, y(t) + 4, fmt::format("{:g}", t));
    }
    const double slot = static_cast<double>(right - left) / static_cast<double>(columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const CellSummary& d = stats[m][c];
      const double x0 = left + slot * (static_cast<double>(c) + 0.15), w = slot * 0.7;
      if (std::isfinite(d.mean)) {
        const double y0 = y(std::max(d.mean, 0.0)), y1 = y(std::min(d.mean, 0.0));
        svg += fmt::format(
            "<rect class=\"bar\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
            "fill=\"{}\"><title>{}: {}</title></rect>\n",
            x0, y0, w, y1 - y0, palette[c % 7], escapeXml(columns[c].label), fixed(d.mean));
      }
      if (std::isfinite(d.ci_low) && std::isfinite(d.ci_high)) {
        const double xc = x0 + w / 2;
        svg += fmt::format(
            "<path class=\"errorbar\" "
            "d=\"M{:.2f},{:.2f}V{:.2f}M{:.2f},{:.2f}H{:.2f}M{:.2f},{:.2f}H{:.2f}\" "
            "stroke=\"black\" fill=\"none\"/>\n",
            xc, y(d.ci_low), y(d.ci_high), xc - 4, y(d.ci_low), xc + 4, xc - 4, y(d.ci_high),
            xc + 4);
      }
    }
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace

CompareReport compareRuns(const Experiment& e, const CompareSpec& spec,
                          const std::vector<std::vector<Json>>& rows) {
  const std::vector<std::string> columns_of_runs = runColumns(e);
  auto index = [&](const std::string& name) {
    return static_cast<std::size_t>(
        std::find(columns_of_runs.begin(), columns_of_runs.end(), name) - columns_of_runs.begin());
  };
  const std::size_t factor_col = index(spec.factor);
  const Factor* factor = nullptr;
  for (const Factor& f : e.factors) {
    if (f.name == spec.factor) factor = &f;
  }
  if (!factor) throw std::logic_error("no factor " + spec.factor);

  // The pairing key of a run: world, replicate and the other factors' labels.
  std::vector<std::size_t> key_cols = {index("world"), index("replicate")};
  for (const Factor& f : e.factors) {
    if (f.name != spec.factor) key_cols.push_back(index(f.name));
  }
  std::map<std::string, std::size_t> keys;                   // key text -> pair index
  std::map<std::string, const std::vector<Json>*> by_level;  // level + key -> run
  for (const auto& row : rows) {
    std::string key;
    for (std::size_t c : key_cols) key.append(row[c].dump()).push_back('|');
    keys.emplace(key, keys.size());
    by_level[row[factor_col].get<std::string>() + "\n" + key] = &row;
  }
  std::vector<std::size_t> measure_cols;
  for (const std::string& m : spec.measures) measure_cols.push_back(index(m));
  std::vector<Column> columns;
  for (const Level& level : factor->levels) {
    Column col;
    col.label = level.label;
    col.values.assign(spec.measures.size(), std::vector<double>(keys.size(), std::nan("")));
    for (const auto& [key, k] : keys) {
      auto it = by_level.find(level.label + "\n" + key);
      if (it == by_level.end()) {
        throw std::runtime_error("no run at " + spec.factor + "=" + level.label + " for " + key +
                                 " (world|replicate|other levels): the sweep is incomplete");
      }
      for (std::size_t m = 0; m < spec.measures.size(); ++m) {
        const Json& v = (*it->second)[measure_cols[m]];
        if (v.is_number()) col.values[m][k] = v.get<double>();
      }
    }
    columns.push_back(std::move(col));
  }
  std::size_t base = 0;
  while (columns[base].label != spec.baseline) ++base;

  CompareReport report;
  std::string& t = report.text;
  // Table 1: per measure and level.
  std::vector<std::vector<CellSummary>> stats(spec.measures.size());
  std::size_t mw = 8;
  for (const std::string& m : spec.measures) mw = std::max(mw, m.size());
  std::vector<std::vector<std::string>> cells(spec.measures.size());
  std::size_t cw = 12;
  for (std::size_t m = 0; m < spec.measures.size(); ++m) {
    for (const Column& col : columns) {
      std::vector<double> defined;
      for (double v : col.values[m]) {
        if (!std::isnan(v)) defined.push_back(v);
      }
      stats[m].push_back(summarise(defined));
      const CellSummary& d = stats[m].back();
      cells[m].push_back(fmt::format("{} ({}) [{}, {}]", fixed(d.mean), fixed(d.sd),
                                     fixed(d.ci_low), fixed(d.ci_high)));
      cw = std::max(cw, cells[m].back().size());
    }
  }
  t += fmt::format("\n{} compared on {} matched sets of runs: mean (SD) [95% CI]\n", spec.factor,
                   keys.size());
  std::string head = fmt::format("  {:<{}}", "measure", mw);
  for (const Column& col : columns) {
    head +=
        fmt::format("  {:>{}}", col.label + (col.label == spec.baseline ? " (baseline)" : ""), cw);
  }
  t += head + "\n";
  Json measures_json = Json::array();
  for (std::size_t m = 0; m < spec.measures.size(); ++m) {
    std::string line = fmt::format("  {:<{}}", spec.measures[m], mw);
    Json levels = Json::object();
    for (std::size_t c = 0; c < columns.size(); ++c) {
      line += fmt::format("  {:>{}}", cells[m][c], cw);
      const CellSummary& d = stats[m][c];
      levels[columns[c].label] = {{"n", d.n},
                                  {"mean", num(d.mean)},
                                  {"sd", num(d.sd)},
                                  {"ci95", {num(d.ci_low), num(d.ci_high)}}};
    }
    t += line + "\n";
    measures_json.push_back({{"measure", spec.measures[m]}, {"levels", levels}});
  }

  // Table 2: paired differences from the baseline.
  const std::size_t family = columns.size() > 1 ? columns.size() - 1 : 1;
  t += fmt::format(
      "\ndifferences from {} (level - baseline), paired over matched runs; p Bonferroni-corrected "
      "over {} comparison{}\n",
      spec.baseline, family, family == 1 ? "" : "s");
  std::size_t lw = 5;
  for (const Column& col : columns) lw = std::max(lw, col.label.size());
  t += fmt::format("  {:<{}}  {:<{}} {:>4} {:>10} {:>10} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8}\n",
                   "measure", mw, "level", lw, "n", "mean diff", "sd diff", "t", "p", "p_bonf", "V",
                   "p_W", "p_W_bonf");
  Json diffs = Json::array();
  for (std::size_t m = 0; m < spec.measures.size(); ++m) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c == base) continue;
      std::vector<double> x, y;
      for (std::size_t k = 0; k < keys.size(); ++k) {
        const double a = columns[c].values[m][k], b = columns[base].values[m][k];
        if (!std::isnan(a) && !std::isnan(b)) {
          x.push_back(a);
          y.push_back(b);
        }
      }
      const PairedT pt = pairedT(x, y);
      const SignedRank w = signedRank(x, y);
      t += fmt::format("  {:<{}}  {:<{}} {:>4} {:>10} {:>10} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8}\n",
                       spec.measures[m], mw, columns[c].label, lw, pt.n, fixed(pt.mean_difference),
                       fixed(pt.sd_difference), fixed(pt.t, 2), pText(pt.p),
                       pText(bonferroni(pt.p, family)), fixed(w.v, 1), pText(w.p),
                       pText(bonferroni(w.p, family)));
      diffs.push_back({{"measure", spec.measures[m]},
                       {"level", columns[c].label},
                       {"n", pt.n},
                       {"mean_difference", num(pt.mean_difference)},
                       {"sd_difference", num(pt.sd_difference)},
                       {"t", std::isinf(pt.t) ? Json(pt.t > 0 ? "inf" : "-inf") : num(pt.t)},
                       {"df", num(pt.df)},
                       {"p_t", num(pt.p)},
                       {"p_t_bonferroni", num(bonferroni(pt.p, family))},
                       {"wilcoxon_v", w.v},
                       {"wilcoxon_n", w.n},
                       {"wilcoxon_zeros", w.zeros},
                       {"wilcoxon_exact", w.exact},
                       {"p_wilcoxon", num(w.p)},
                       {"p_wilcoxon_bonferroni", num(bonferroni(w.p, family))}});
    }
  }
  report.json = {{"factor", spec.factor},     {"baseline", spec.baseline},
                 {"pairs", keys.size()},      {"bonferroni_family", family},
                 {"measures", measures_json}, {"differences", diffs}};
  report.svg = svgChart(spec, columns, stats);
  return report;
}

}  // namespace vehicles::experiment
