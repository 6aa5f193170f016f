#include "vehicles/experiment/plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "vehicles/experiment/files.h"

namespace vehicles::experiment {

namespace {

// Layout, in SVG user units (px at 100% zoom).
constexpr double kFontSize = 12;
constexpr double kTitleSize = 14;
constexpr double kMarginTop = 44;     // title band
constexpr double kMarginLeft = 64;    // y tick labels and the y axis label
constexpr double kMarginBottom = 56;  // x tick labels and the x axis label
constexpr double kMarginRight = 16;
constexpr double kPlotHeight = 240;
constexpr double kBarWidth = 40;
constexpr double kBarGap = 22;
constexpr double kPanelGap = 28;
constexpr double kLegendWidth = 150;
constexpr double kLegendRow = 18;
constexpr double kSwatch = 12;
constexpr double kTickLength = 5;
constexpr double kSlotWidth = 110;  // interaction plot: width per x level
constexpr double kPointRadius = 4;
constexpr double kCapHalfWidth = 5;     // half width of an error bar's cap
constexpr double kMaxDodge = 10;        // sideways offset between neighbouring series
constexpr double kMinLabelPercent = 7;  // segments at least this tall carry their percent
constexpr double kPercent = 100;
constexpr double kPercentStep = 20;  // y ticks of the stacked bars
constexpr int kTargetTicks = 5;      // about this many y ticks on a numeric axis

// Okabe-Ito colours (distinguishable with colour-vision deficiencies).
const std::vector<std::string> kPalette = {"#009E73", "#E69F00", "#D55E00", "#0072B2",
                                           "#CC79A7", "#56B4E9", "#F0E442", "#000000"};

std::string colour(std::size_t i) { return kPalette[i % kPalette.size()]; }

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

// Coordinates with two decimals: exact enough, and the output is stable text.
std::string n2(double x) { return fmt::format("{:.2f}", x); }

class Svg {
 public:
  Svg(double width, double height, const std::string& title) : width_(width) {
    body_ += fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
        "viewBox=\"0 0 {0} {1}\" font-family=\"Helvetica, Arial, sans-serif\" "
        "font-size=\"{2}\">\n",
        n2(width), n2(height), kFontSize);
    body_ += "<title>" + escapeXml(title) + "</title>\n";
    body_ += fmt::format("<rect class=\"background\" width=\"{}\" height=\"{}\" fill=\"white\"/>\n",
                         n2(width), n2(height));
    text(width / 2, kMarginTop / 2 + kTitleSize / 2, title, "middle",
         fmt::format("font-size=\"{}\" font-weight=\"bold\" class=\"title\"", kTitleSize));
  }

  void line(double x1, double y1, double x2, double y2, const std::string& attributes) {
    body_ += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" {}/>\n", n2(x1), n2(y1),
                         n2(x2), n2(y2), attributes);
  }
  void text(double x, double y, const std::string& content, const std::string& anchor,
            const std::string& attributes = "") {
    body_ += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"{}\"{}{}>{}</text>\n", n2(x), n2(y),
                         anchor, attributes.empty() ? "" : " ", attributes, escapeXml(content));
  }
  // A label rotated to read bottom-up, centred on (x, y).
  void verticalText(double x, double y, const std::string& content) {
    body_ += fmt::format(
        "<text x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" transform=\"rotate(-90 {0} {1})\" "
        "class=\"axis-label\">{2}</text>\n",
        n2(x), n2(y), escapeXml(content));
  }
  void raw(const std::string& element) { body_ += element; }
  double width() const { return width_; }
  std::string finish() { return body_ + "</svg>\n"; }

 private:
  double width_;
  std::string body_;
};

// Ticks from lo to hi at a 1, 2 or 5 x 10^k step, covering [lo, hi].
struct Ticks {
  double first = 0, step = 1;
  int count = 2;
  int decimals = 0;
  double last() const { return first + step * (count - 1); }
};

Ticks niceTicks(double lo, double hi) {
  if (!(hi > lo)) {
    const double pad = lo == 0 ? 1 : std::abs(lo) / 10;
    lo -= pad;
    hi += pad;
  }
  const double rough = (hi - lo) / kTargetTicks;
  const double magnitude = std::pow(10, std::floor(std::log10(rough)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= rough) break;
  }
  Ticks t;
  t.step = step;
  t.first = std::floor(lo / step) * step;
  t.count = static_cast<int>(std::ceil(hi / step - t.first / step - 1e-9)) + 1;
  t.decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return t;
}

// A y axis on the left of a plot area: line, ticks, labels, grid lines.
void yAxis(Svg& svg, double left, double right, double top, double bottom, const Ticks& ticks,
           const std::string& label, const std::string& suffix = "") {
  const auto y = [&](double v) {
    return bottom - (v - ticks.first) / (ticks.last() - ticks.first) * (bottom - top);
  };
  for (int i = 0; i < ticks.count; ++i) {
    const double v = ticks.first + i * ticks.step;
    svg.line(left, y(v), right, y(v), "class=\"grid\" stroke=\"#dddddd\"");
    svg.line(left - kTickLength, y(v), left, y(v), "class=\"tick\" stroke=\"black\"");
    svg.text(left - kTickLength - 2, y(v) + kFontSize / 3,
             fmt::format("{:.{}f}", v, ticks.decimals) + suffix, "end", "class=\"tick-label\"");
  }
  svg.line(left, top, left, bottom, "class=\"axis\" stroke=\"black\"");
  svg.verticalText(left - kMarginLeft + kFontSize + 2, (top + bottom) / 2, label);
}

}  // namespace

std::vector<CategoryCounts> countCategories(const CsvTable& runs, const StackedBarsSpec& spec) {
  if (spec.by.empty()) throw std::runtime_error(runs.file + ": stacked bars need a factor");
  const std::size_t outcome = runs.column(spec.outcome);
  std::vector<std::string> categories = spec.categories;
  for (std::size_t r = 0; r < runs.rows.size(); ++r) {
    const std::string& value = runs.rows[r][outcome];
    if (std::find(categories.begin(), categories.end(), value) != categories.end()) continue;
    if (!spec.categories.empty()) {
      throw std::runtime_error(
          runs.file + ":" + std::to_string(runs.lines[r]) + ": " + spec.outcome + " = \"" + value +
          "\" is not among the categories given (" + joined(spec.categories, ", ") + ")");
    }
    categories.push_back(value);
  }
  std::vector<CategoryCounts> out;
  for (const auto& factor : spec.by) {
    const std::size_t column = runs.column(factor);
    CategoryCounts c{factor, {}, categories, {}};
    const auto given = spec.levels.find(factor);
    if (given != spec.levels.end()) c.levels = given->second;
    for (const auto& row : runs.rows) {
      if (std::find(c.levels.begin(), c.levels.end(), row[column]) == c.levels.end()) {
        if (given != spec.levels.end()) {
          throw std::runtime_error(runs.file + ": " + factor + " = \"" + row[column] +
                                   "\" is not among the levels given (" + joined(c.levels, ", ") +
                                   ")");
        }
        c.levels.push_back(row[column]);
      }
    }
    c.counts.assign(c.levels.size(), std::vector<std::size_t>(categories.size(), 0));
    for (const auto& row : runs.rows) {
      const auto level = std::find(c.levels.begin(), c.levels.end(), row[column]);
      const auto category = std::find(categories.begin(), categories.end(), row[outcome]);
      ++c.counts[static_cast<std::size_t>(level - c.levels.begin())]
                [static_cast<std::size_t>(category - categories.begin())];
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::string stackedBarsSvg(const CsvTable& runs, const StackedBarsSpec& spec) {
  const auto panels = countCategories(runs, spec);
  const std::vector<std::string>& categories = panels.front().categories;

  // Sizes: panels side by side, the legend on the right.
  std::vector<double> panel_width;
  double plots = 0;
  for (const auto& p : panels) {
    panel_width.push_back(static_cast<double>(p.levels.size()) * (kBarWidth + kBarGap) + kBarGap);
    plots += panel_width.back();
  }
  plots += kPanelGap * static_cast<double>(panels.size() - 1);
  const double width = kMarginLeft + plots + kLegendWidth + kMarginRight;
  const double height = kMarginTop + kPlotHeight + kMarginBottom;
  const double top = kMarginTop, bottom = kMarginTop + kPlotHeight;
  const std::string title =
      spec.title.empty() ? spec.outcome + " by " + joined(spec.by, " and ") : spec.title;
  Svg svg(width, height, title);

  Ticks ticks;
  ticks.first = 0;
  ticks.step = kPercentStep;
  ticks.count = static_cast<int>(kPercent / kPercentStep) + 1;
  yAxis(svg, kMarginLeft, kMarginLeft + plots, top, bottom, ticks, "runs (%)", "%");
  const auto y = [&](double percent) { return bottom - percent / kPercent * kPlotHeight; };

  double left = kMarginLeft;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const CategoryCounts& panel = panels[p];
    svg.line(left, bottom, left + panel_width[p], bottom, "class=\"axis\" stroke=\"black\"");
    for (std::size_t l = 0; l < panel.levels.size(); ++l) {
      const double x = left + kBarGap + static_cast<double>(l) * (kBarWidth + kBarGap);
      std::size_t total = 0;
      for (std::size_t count : panel.counts[l]) total += count;
      double below = 0;  // percent already stacked
      for (std::size_t c = 0; c < categories.size() && total > 0; ++c) {
        const std::size_t count = panel.counts[l][c];
        if (count == 0) continue;
        const double percent = kPercent * static_cast<double>(count) / static_cast<double>(total);
        const double y_top = y(below + percent);
        svg.raw(fmt::format(
            "<rect class=\"bar\" data-factor=\"{}\" data-level=\"{}\" data-category=\"{}\" "
            "x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" stroke=\"white\">"
            "<title>{}={}: {} {:.1f}% ({} of {})</title></rect>\n",
            escapeXml(panel.factor), escapeXml(panel.levels[l]), escapeXml(categories[c]), n2(x),
            n2(y_top), n2(kBarWidth), n2(y(below) - y_top), colour(c), escapeXml(panel.factor),
            escapeXml(panel.levels[l]), escapeXml(categories[c]), percent, count, total));
        if (percent >= kMinLabelPercent) {
          svg.text(x + kBarWidth / 2, (y_top + y(below)) / 2 + kFontSize / 3,
                   fmt::format("{:.0f}%", percent), "middle",
                   "class=\"bar-label\" fill=\"white\" font-size=\"10\"");
        }
        below += percent;
      }
      svg.text(x + kBarWidth / 2, bottom + kFontSize + kTickLength, panel.levels[l], "middle",
               "class=\"tick-label\"");
      svg.text(x + kBarWidth / 2, bottom + 2 * kFontSize + kTickLength, fmt::format("n={}", total),
               "middle",
               "class=\"count\" fill=\"#555555\" "
               "font-size=\"10\"");
    }
    svg.text(left + panel_width[p] / 2, bottom + kMarginBottom - kFontSize / 2, panel.factor,
             "middle", "class=\"axis-label\" font-weight=\"bold\"");
    left += panel_width[p] + kPanelGap;
  }

  // Legend: top category first, as the stack reads.
  const double legend_x = kMarginLeft + plots + kPanelGap;
  svg.text(legend_x, top, spec.outcome, "start", "class=\"legend-title\" font-weight=\"bold\"");
  for (std::size_t i = 0; i < categories.size(); ++i) {
    const std::size_t c = categories.size() - 1 - i;
    const double row = top + kLegendRow * static_cast<double>(i + 1);
    svg.raw(fmt::format(
        "<rect class=\"swatch\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n",
        n2(legend_x), n2(row - kSwatch + 2), n2(kSwatch), n2(kSwatch), colour(c)));
    svg.text(legend_x + kSwatch + 6, row, categories[c], "start", "class=\"legend-label\"");
  }
  return svg.finish();
}

std::string interactionPlotSvg(const CsvTable& runs, const InteractionPlotSpec& spec) {
  if (spec.x == spec.lines) {
    throw std::runtime_error(runs.file + ": the x factor and the lines factor must differ");
  }
  // Level orders of other factors (an analysis's third factor, say) do not concern this plot.
  LevelOrder levels;
  for (const auto& name : {spec.lines, spec.x}) {
    const auto given = spec.levels.find(name);
    if (given != spec.levels.end()) levels.insert(*given);
  }
  const Descriptives d = describe(runs, spec.measure, {spec.lines, spec.x}, levels);
  const std::vector<std::string>& series = d.factors[0].levels;
  const std::vector<std::string>& xs = d.factors[1].levels;
  const auto cell = [&](std::size_t s, std::size_t x) -> const CellSummary& {
    return d.cells[s * xs.size() + x];
  };

  // The y range covers every mean and interval.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& c : d.cells) {
    for (double v : {c.mean, c.ci_low, c.ci_high}) {
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  if (!std::isfinite(lo)) lo = hi = 0;
  const Ticks ticks = niceTicks(lo, hi);

  const double plot_width = kSlotWidth * static_cast<double>(xs.size());
  const double width = kMarginLeft + plot_width + kLegendWidth + kMarginRight;
  const double height = kMarginTop + kPlotHeight + kMarginBottom;
  const double top = kMarginTop, bottom = kMarginTop + kPlotHeight, left = kMarginLeft;
  const std::string title =
      spec.title.empty() ? spec.measure + " by " + spec.x + " and " + spec.lines : spec.title;
  Svg svg(width, height, title);
  yAxis(svg, left, left + plot_width, top, bottom, ticks,
        spec.y_label.empty()
            ? fmt::format("{} (mean, {:g}% CI)", spec.measure, kConfidence * kPercent)
            : spec.y_label);
  const auto y = [&](double v) {
    return bottom - (v - ticks.first) / (ticks.last() - ticks.first) * kPlotHeight;
  };
  svg.line(left, bottom, left + plot_width, bottom, "class=\"axis\" stroke=\"black\"");
  for (std::size_t x = 0; x < xs.size(); ++x) {
    const double cx = left + (static_cast<double>(x) + 0.5) * kSlotWidth;
    svg.line(cx, bottom, cx, bottom + kTickLength, "class=\"tick\" stroke=\"black\"");
    svg.text(cx, bottom + kFontSize + kTickLength, xs[x], "middle", "class=\"tick-label\"");
  }
  svg.text(left + plot_width / 2, bottom + kMarginBottom - kFontSize / 2, spec.x, "middle",
           "class=\"axis-label\" font-weight=\"bold\"");

  // One series per level of the lines factor, dodged so that intervals do not overlap.
  const double dodge =
      std::min(kMaxDodge, kSlotWidth / (2 * static_cast<double>(series.size() + 1)));
  for (std::size_t s = 0; s < series.size(); ++s) {
    const double offset =
        (static_cast<double>(s) - (static_cast<double>(series.size()) - 1) / 2) * dodge;
    const std::string stroke = colour(s);
    std::string points;
    std::string marks;
    for (std::size_t x = 0; x < xs.size(); ++x) {
      const CellSummary& c = cell(s, x);
      if (c.n == 0) continue;
      const double cx = left + (static_cast<double>(x) + 0.5) * kSlotWidth + offset;
      if (!points.empty()) points.push_back(' ');
      points += fmt::format("{},{}", n2(cx), n2(y(c.mean)));
      const std::string data = fmt::format("data-series=\"{}\" data-level=\"{}\"",
                                           escapeXml(series[s]), escapeXml(xs[x]));
      if (c.n >= 2) {
        marks += fmt::format(
            "<line class=\"errorbar\" {} x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" "
            "stroke=\"{}\"/>\n",
            data, n2(cx), n2(y(c.ci_low)), n2(cx), n2(y(c.ci_high)), stroke);
        for (double v : {c.ci_low, c.ci_high}) {
          marks += fmt::format(
              "<line class=\"errorbar-cap\" {} x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" "
              "stroke=\"{}\"/>\n",
              data, n2(cx - kCapHalfWidth), n2(y(v)), n2(cx + kCapHalfWidth), n2(y(v)), stroke);
        }
      }
      marks += fmt::format(
          "<circle class=\"point\" {} cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\">"
          "<title>{}={}, {}={}: mean {:.4g}, {:g}% CI [{:.4g}, {:.4g}], n={}</title></circle>\n",
          data, n2(cx), n2(y(c.mean)), n2(kPointRadius), stroke, escapeXml(spec.lines),
          escapeXml(series[s]), escapeXml(spec.x), escapeXml(xs[x]), c.mean, kConfidence * kPercent,
          c.ci_low, c.ci_high, c.n);
    }
    svg.raw(
        fmt::format("<polyline class=\"series\" data-series=\"{}\" points=\"{}\" fill=\"none\" "
                    "stroke=\"{}\" stroke-width=\"2\"/>\n",
                    escapeXml(series[s]), points, stroke));
    svg.raw(marks);
  }

  // Legend.
  const double legend_x = left + plot_width + kPanelGap;
  svg.text(legend_x, top, spec.lines, "start", "class=\"legend-title\" font-weight=\"bold\"");
  for (std::size_t s = 0; s < series.size(); ++s) {
    const double row = top + kLegendRow * static_cast<double>(s + 1);
    svg.line(legend_x, row - kSwatch / 2 + 2, legend_x + 2 * kSwatch, row - kSwatch / 2 + 2,
             fmt::format("class=\"swatch\" stroke=\"{}\" stroke-width=\"2\"", colour(s)));
    svg.text(legend_x + 2 * kSwatch + 6, row, series[s], "start", "class=\"legend-label\"");
  }
  return svg.finish();
}

FigureSet defaultFigures(const CsvTable& runs, const AnovaSpec& analysis,
                         const std::string& outcome_column) {
  FigureSet set;
  if (analysis.within.size() >= 2) {
    InteractionPlotSpec plot;
    plot.measure = analysis.dv;
    plot.x = analysis.within[0];
    plot.lines = analysis.within[1];
    plot.levels = analysis.levels;
    set.interactions.push_back(plot);
  }
  if (runs.hasColumn(outcome_column) && !analysis.within.empty()) {
    StackedBarsSpec bars;
    bars.outcome = outcome_column;
    bars.by = analysis.within;
    bars.levels = analysis.levels;
    set.bars.push_back(bars);
  }
  return set;
}

std::string figureFileName(const StackedBarsSpec& spec) {
  return spec.outcome + "_by_" + joined(spec.by, "_") + ".svg";
}

std::string figureFileName(const InteractionPlotSpec& spec) {
  return spec.measure + "_by_" + spec.x + "_and_" + spec.lines + ".svg";
}

std::vector<std::string> writeFigures(const CsvTable& runs, const FigureSet& set,
                                      const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw std::runtime_error(dir + ": cannot create the directory: " + error.message());
  // Render everything first, so bad data writes no file at all.
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& bars : set.bars) {
    files.emplace_back(figureFileName(bars), stackedBarsSvg(runs, bars));
  }
  for (const auto& plot : set.interactions) {
    files.emplace_back(figureFileName(plot), interactionPlotSvg(runs, plot));
  }
  std::vector<std::string> paths;
  for (const auto& [name, svg] : files) {
    paths.push_back((std::filesystem::path(dir) / name).string());
    writeFileAtomically(paths.back(), svg);
  }
  return paths;
}

}  // namespace vehicles::experiment
