// What an analysis may hold, declared once (core/params.h): anovaSpecFromJson (stats_spec.cpp)
// checks a value against it, the experiment's schema is generated from it; and the checks of an
// analysis against the experiment it is in, or the data it runs on.
#include "analysis_spec.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>

namespace vehicles::experiment::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The keys of a contrast's term; a contrast (contrast == true) may instead be an interaction.
std::vector<ParamSpec> termFields(bool contrast) {
  ParamSpec factor = param::string("factor", nullptr, "the within factor the contrast is on");
  return {
      contrast ? std::move(factor).mayBeAbsent() : std::move(factor).requiredKey(),
      param::choice("type", "helmert", {"helmert", "adjacent", "vs_control", "weights"},
                    "how the factor's levels are compared (default: weights when \"weights\" "
                    "are given, else helmert)")
          .mayBeAbsent(),
      param::array(
          "weights",
          param::number("", 0, -kInf, kInf, "a level's weight").requiredKey().called("a number"),
          "one weight per level, in level order, summing to 0 (type weights)")
          .sized(2)
          .called("an array of numbers"),
      param::string("control", nullptr,
                    "the level the others are compared with (vs_control; default: the first)")
          .mayBeAbsent()};
}

ParamSpec contrastSpec() {
  std::vector<ParamSpec> fields = termFields(true);
  fields.insert(
      fields.begin(),
      {param::string("name", nullptr, "the contrast's name (default: generated)").mayBeAbsent(),
       param::string("family", nullptr,
                     "the Bonferroni family (default: this analysis's contrasts)")
           .mayBeAbsent()});
  fields.push_back(
      param::array("interaction",
                   param::object("", "a contrast term", termFields(false),
                                 "the part of an interaction contrast on one factor"),
                   "an interaction contrast: the product of its terms (instead of \"factor\")")
          .sized(2));
  return param::object("", "a contrast", std::move(fields),
                       "a planned contrast on one factor, or an interaction of several");
}

std::string quoted(const std::string& word, const std::vector<std::string>& known) {
  return "\"" + word + "\"" + didYouMean(word, known);
}

bool among(const std::string& word, const std::vector<std::string>& names) {
  return std::find(names.begin(), names.end(), word) != names.end();
}

}  // namespace

const ParamSpec& analysisSpec() {
  static const ParamSpec spec = param::object(
      "", "an analysis",
      {param::string("dv", nullptr,
                     "the dependent variable: a numeric measure (a column of runs.csv)")
           .requiredKey(),
       param::array("within", param::string("", nullptr, "a factor").called("a factor name"),
                    "the within-subject factors (columns of runs.csv), in table order")
           .sized(1)
           .called("an array of factor names")
           .requiredKey(),
       param::string("subject", nullptr, "the subject column (e.g. world)").requiredKey(),
       param::map(
           "levels",
           param::array("", param::string("", nullptr, "a level").called("a level label"), "")
               .sized(1)
               .called("a factor's levels in order"),
           "level orders of within factors (others: in order of first appearance)"),
       param::array("contrasts", contrastSpec(), "planned contrasts")},
      "a repeated-measures ANOVA of runs.csv");
  return spec;
}

ParamSpec analysesSpec(std::string name) {
  return param::anyOf(
      std::move(name),
      {ParamSpec(analysisSpec()),
       param::array("", analysisSpec(), "").sized(1).called("a non-empty array of analyses")},
      "repeated-measures ANOVAs of runs.csv (one analysis or a list)");
}

void checkTermLevels(const std::string& file, const ContrastTerm& term,
                     const std::vector<std::string>& levels, const std::string& source,
                     ErrorList& errors) {
  if (term.pointer.empty()) return;
  const JsonPointer at(term.pointer);
  if (term.kind == ContrastKind::VsControl && !term.control.empty() &&
      !among(term.control, levels)) {
    errors.add(
        ConfigError(file, (at / "control").to_string(),
                    "one of the levels of " + term.factor + source + ": " + joinNames(levels),
                    quoted(term.control, levels)));
  }
  if (term.kind == ContrastKind::Weights && term.weights.size() != levels.size()) {
    errors.add(ConfigError(file, (at / "weights").to_string(),
                           fmt::format("one weight per level of {}{} ({}: {})", term.factor, source,
                                       levels.size(), joinNames(levels)),
                           fmt::format("{} weights", term.weights.size())));
  }
}

void checkAnalysisAgainst(const AnovaSpec& a, const Experiment& e, ErrorList& errors) {
  const JsonPointer at(a.pointer);
  auto add = [&](const JsonPointer& where, const std::string& expected, const std::string& found,
                 const std::vector<std::string>& known) {
    errors.add(ConfigError(a.file, where.to_string(), expected, quoted(found, known)));
  };
  const std::vector<std::string> numeric = e.measureNames(false);
  if (!among(a.dv, numeric)) {
    add(at / "dv", "a numeric measure of the metrics: " + joinNames(numeric), a.dv, numeric);
  }
  const std::vector<std::string> columns = runColumns(e);
  if (!among(a.subject, columns)) {
    add(at / "subject", "a column of runs.csv (e.g. world): " + joinNames(columns), a.subject,
        columns);
  }
  // Each factor's level labels, as runs.csv writes them.
  std::map<std::string, std::vector<std::string>> labels;
  std::vector<std::string> names;
  for (const Factor& f : e.factors) {
    names.push_back(f.name);
    for (const Level& l : f.levels) labels[f.name].push_back(l.label);
  }
  names.push_back("replicate");
  for (int r = 0; r < e.replicates; ++r) labels["replicate"].push_back(std::to_string(r));
  for (std::size_t k = 0; k < a.within.size(); ++k) {
    if (!among(a.within[k], names)) {
      add(at / "within" / k, "a factor of the experiment (or replicate): " + joinNames(names),
          a.within[k], names);
    }
  }
  for (const auto& [factor, order] : a.levels) {
    const auto known = labels.find(factor);
    if (known == labels.end()) continue;  // (not a factor: said above)
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (!among(order[i], known->second)) {
        add(at / "levels" / factor / i, "a level of " + factor + ": " + joinNames(known->second),
            order[i], known->second);
      }
    }
  }
  for (const ContrastSpec& c : a.contrasts) {
    for (const ContrastTerm& t : c.terms) {
      const auto known = labels.find(t.factor);
      if (known == labels.end() || !among(t.factor, a.within)) continue;
      const auto order = a.levels.find(t.factor);
      checkTermLevels(a.file, t, order != a.levels.end() ? order->second : known->second, "",
                      errors);
    }
  }
}

}  // namespace vehicles::experiment::detail
