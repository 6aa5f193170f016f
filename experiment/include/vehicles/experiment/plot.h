// Figures of a sweep as standalone SVG (hand-written, no dependency): stacked bars of outcome
// categories by factor level, and an interaction plot of cell means with confidence intervals.
// Elements carry classes (and data-* attributes) so tests and stylesheets can find them:
//   stacked bars: <rect class="bar" data-factor data-level data-category> per non-empty segment,
//                 <rect class="swatch"> per legend entry;
//   interaction:  <circle class="point" data-series data-level> per cell with data,
//                 <line class="errorbar"> (vertical) and two <line class="errorbar-cap"> per cell
//                 with n >= 2, <polyline class="series"> per level of the lines factor,
//                 <line class="swatch"> per legend entry.
// Both have axis labels, ticks, a legend and a title.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "vehicles/core/xml.h"
#include "vehicles/experiment/csv.h"
#include "vehicles/experiment/files.h"
#include "vehicles/experiment/stats.h"

namespace vehicles::experiment {

// Counts of an outcome's categories at each level of one factor.
struct CategoryCounts {
  std::string factor;
  std::vector<std::string> levels;
  std::vector<std::string> categories;
  std::vector<std::vector<std::size_t>> counts;  // [level][category]
};

struct StackedBarsSpec {
  std::string outcome = "outcome";      // the categorical column (e.g. unanimous/partial/failed)
  std::vector<std::string> by;          // one panel per factor column
  std::vector<std::string> categories;  // stacking order, bottom first; empty: first appearance
  LevelOrder levels;                    // explicit level orders (others: first appearance)
  std::string title;                    // "" for "<outcome> by <factors>"
};

// The counts the stacked bars show, one entry per factor of spec.by. Throws std::runtime_error
// naming the file (and line) for a missing column or a category not in spec.categories.
std::vector<CategoryCounts> countCategories(const CsvTable& runs, const StackedBarsSpec& spec);

// Stacked bars: one panel per factor, one bar per level, segments the percent of its runs in
// each category (labelled with the percent when tall enough).
std::string stackedBarsSvg(const CsvTable& runs, const StackedBarsSpec& spec);

struct InteractionPlotSpec {
  std::string measure;  // numeric column (e.g. participation)
  std::string x;        // factor on the x axis
  std::string lines;    // one line per level of this factor
  LevelOrder levels;    // explicit level orders (others: first appearance)
  std::string title;    // "" for "<measure> by <x> and <lines>"
  std::string y_label;  // "" for "<measure> (mean, 95% CI)"
};

// Interaction plot: the mean of measure in every (x, lines) cell (all runs of the cell, other
// factors pooled) with its kConfidence CI as error bars; one line per level of lines, slightly
// dodged sideways so the bars do not overlap. Throws like describe().
std::string interactionPlotSvg(const CsvTable& runs, const InteractionPlotSpec& spec);

// The figures a sweep writes for one analysis: the interaction plot of its dv (x = its first
// within factor, lines = its second; none with a single factor) and, when runs has a column
// outcome_column, the stacked bars of that column by every within factor.
struct FigureSet {
  std::vector<StackedBarsSpec> bars;
  std::vector<InteractionPlotSpec> interactions;
};
FigureSet defaultFigures(const CsvTable& runs, const AnovaSpec& analysis,
                         const std::string& outcome_column = "outcome");

// File names: "<outcome>_by_<f1>_<f2>.svg" and "<measure>_by_<x>_and_<lines>.svg".
std::string figureFileName(const StackedBarsSpec& spec);
std::string figureFileName(const InteractionPlotSpec& spec);

// Renders every figure of set and writes it into directory dir (created if missing), each file
// atomically (written to a temporary file beside it, then renamed). Returns the paths written.
// Throws std::runtime_error for bad data (as the renderers) or a file that cannot be written.
std::vector<std::string> writeFigures(const CsvTable& runs, const FigureSet& set,
                                      const std::string& dir);

// (escapeXml: vehicles/core/xml.h)
using vehicles::escapeXml;

}  // namespace vehicles::experiment
