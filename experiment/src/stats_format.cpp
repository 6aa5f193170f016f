// Text tables (SPSS layout) and JSON of an AnovaResult.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "vehicles/experiment/stats.h"

namespace vehicles::experiment {

namespace {

// Significant digits of sums of squares, mean squares, F and means in the text tables.
constexpr int kDigits = 6;
// Below this a p value is printed in scientific notation (above it, 4 decimals).
constexpr double kSmallP = 1e-3;

std::string general(double x, int digits = kDigits) {
  if (std::isnan(x)) return "undefined";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", x, digits);
}

std::string fixed(double x) {
  if (std::isnan(x)) return "undefined";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.4f}", x);
}

std::string pValue(double p) {
  if (std::isnan(p)) return "undefined";
  if (p == 0) return "0";
  if (p < kSmallP) return fmt::format("{:.3e}", p);
  return fmt::format("{:.4f}", p);
}

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

nlohmann::json number(double x) {
  if (std::isnan(x)) return nullptr;
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}

void descriptivesTable(std::string& out, const Descriptives& d) {
  std::vector<std::size_t> widths;
  for (std::size_t k = 0; k < d.factors.size(); ++k) {
    std::size_t w = d.factors[k].name.size();
    for (const auto& level : d.factors[k].levels) w = std::max(w, level.size());
    widths.push_back(w);
  }
  out += "Descriptive statistics of " + d.dv +
         fmt::format(" ({:g}% CI: mean +- t SD/sqrt N)\n", kConfidence * 100);
  for (std::size_t k = 0; k < d.factors.size(); ++k) {
    out += fmt::format("{:<{}}  ", d.factors[k].name, widths[k]);
  }
  out += fmt::format("{:>10}  {:>10}  {:>4}  {}\n", "Mean", "SD", "N",
                     fmt::format("{:g}% CI", kConfidence * 100));
  for (const auto& cell : d.cells) {
    for (std::size_t k = 0; k < cell.levels.size(); ++k) {
      out += fmt::format("{:<{}}  ", cell.levels[k], widths[k]);
    }
    out += fmt::format("{:>10}  {:>10}  {:>4}  [{}, {}]\n", general(cell.mean), general(cell.sd),
                       cell.n, general(cell.ci_low), general(cell.ci_high));
  }
}

}  // namespace

std::string formatAnova(const AnovaResult& r) {
  std::string out;
  std::vector<std::string> factors;
  for (const auto& f : r.factors) factors.push_back(f.name + " (" + joined(f.levels, ", ") + ")");
  out += "Repeated-measures ANOVA of " + r.spec.dv + " (" + r.file + ")\n";
  out += fmt::format("Subjects: {} (n = {}); within-subject factors: {}\n\n", r.spec.subject,
                     r.subjects.size(), joined(factors, ", "));
  descriptivesTable(out, r.descriptives);

  std::size_t source = std::string("Source").size();
  for (const auto& e : r.effects) source = std::max(source, e.name.size() + 7);  // "Error()"

  // Mauchly's test with the epsilons.
  out += "\nMauchly's test of sphericity (1-df effects have nothing to test: blank)\n";
  out += fmt::format("{:<{}}  {:>11}  {:>12}  {:>3}  {:>10}  {:>10}  {:>10}  {:>10}  {:>11}\n",
                     "Effect", source, "Mauchly's W", "Approx. chi2", "df", "Sig.", "GG epsilon",
                     "HF epsilon", "HF raw", "Lower bound");
  for (const auto& e : r.effects) {
    const auto& m = e.mauchly;
    out += fmt::format("{:<{}}  {:>11}  {:>12}  {:>3}  {:>10}  {:>10}  {:>10}  {:>10}  {:>11}\n",
                       e.name, source, m.tested ? fixed(m.w) : "", m.tested ? fixed(m.chi2) : "",
                       m.tested ? fmt::format("{:g}", m.df) : "", m.tested ? pValue(m.p) : "",
                       fixed(e.gg_epsilon), fixed(e.hf_epsilon), fixed(e.hf_epsilon_raw),
                       fixed(e.lb_epsilon));
  }

  // Univariate tests, each with its three corrections, then the error terms.
  out += "\nTests of within-subjects effects\n";
  const std::size_t correction = std::string("Greenhouse-Geisser").size();
  const auto header =
      fmt::format("{:<{}}  {:<{}}  {:>12}  {:>8}  {:>12}  {:>10}  {:>10}  {:>12}\n", "Source",
                  source, "", correction, "SS", "df", "MS", "F", "Sig.", "Partial eta2");
  out += header;
  for (const auto& e : r.effects) {
    const std::vector<std::pair<std::string, double>> rows = {{"Sphericity assumed", 1.0},
                                                              {"Greenhouse-Geisser", e.gg_epsilon},
                                                              {"Huynh-Feldt", e.hf_epsilon},
                                                              {"Lower-bound", e.lb_epsilon}};
    const std::vector<double> p = {e.p, e.gg_p, e.hf_p, e.lb_p};
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double df = rows[i].second * e.df;
      out += fmt::format("{:<{}}  {:<{}}  {:>12}  {:>8}  {:>12}  {:>10}  {:>10}  {:>12}\n",
                         i == 0 ? e.name : "", source, rows[i].first, correction, general(e.ss),
                         general(df, 4), general(e.ss / df), general(e.f, 5), pValue(p[i]),
                         i == 0 ? fixed(e.partial_eta_sq) : "");
    }
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const double df = rows[i].second * e.df_error;
      out += fmt::format("{:<{}}  {:<{}}  {:>12}  {:>8}  {:>12}\n",
                         i == 0 ? "Error(" + e.name + ")" : "", source, rows[i].first, correction,
                         general(e.ss_error), general(df, 4), general(e.ss_error / df));
    }
  }

  // Planned contrasts.
  if (!r.contrasts.empty()) {
    std::size_t name = std::string("Contrast").size(), family = std::string("Family").size();
    for (const auto& c : r.contrasts) {
      name = std::max(name, c.name.size());
      family = std::max(family, c.family.size());
    }
    out += fmt::format("\nPlanned contrasts (F(1, {:g}); Bonferroni over each family of m)\n",
                       r.contrasts.front().df_error);
    out += fmt::format("{:<{}}  {:>12}  {:>10}  {:>10}  {:>10}  {:<{}}  {:>2}  {:>10}  {:>12}\n",
                       "Contrast", name, "Estimate", "SE", "F", "Sig.", "Family", family, "m",
                       "Bonf. Sig.", "Partial eta2");
    for (const auto& c : r.contrasts) {
      out += fmt::format("{:<{}}  {:>12}  {:>10}  {:>10}  {:>10}  {:<{}}  {:>2}  {:>10}  {:>12}\n",
                         c.name, name, general(c.estimate), general(c.se), general(c.f, 5),
                         pValue(c.p), c.family, family, c.family_size, pValue(c.p_bonferroni),
                         fixed(c.partial_eta_sq));
    }
  }
  // No trailing blanks (columns left empty at the end of a row).
  std::string trimmed;
  std::size_t start = 0;
  while (start < out.size()) {
    const std::size_t end = out.find('\n', start);
    std::string line = out.substr(start, end - start);
    line.erase(line.find_last_not_of(' ') + 1);
    trimmed += line + "\n";
    start = end + 1;
  }
  return trimmed;
}

nlohmann::json anovaToJson(const AnovaResult& r) {
  using Json = nlohmann::json;
  Json out;
  out["conventions"] =
      "JSON has no infinities: \"inf\" and \"-inf\" stand for them; null is an undefined number "
      "(0/0) or no test (the Mauchly p of a 1-df effect)";
  out["file"] = r.file;
  out["analysis"] = anovaSpecToJson(r.spec);
  out["subjects"] = r.subjects;
  out["n_subjects"] = r.subjects.size();
  out["factors"] = Json::array();
  for (const auto& f : r.factors)
    out["factors"].push_back({{"name", f.name}, {"levels", f.levels}});
  out["grand_mean"] = number(r.grand_mean);
  out["SS_subjects"] = number(r.ss_subjects);
  out["df_subjects"] = number(r.df_subjects);
  out["descriptives"] = Json::array();
  for (const auto& cell : r.descriptives.cells) {
    Json levels;
    for (std::size_t k = 0; k < r.factors.size(); ++k) levels[r.factors[k].name] = cell.levels[k];
    out["descriptives"].push_back({{"levels", levels},
                                   {"n", cell.n},
                                   {"mean", number(cell.mean)},
                                   {"sd", number(cell.sd)},
                                   {"ci_low", number(cell.ci_low)},
                                   {"ci_high", number(cell.ci_high)}});
  }
  out["effects"] = Json::array();
  for (const auto& e : r.effects) {
    const auto& m = e.mauchly;
    out["effects"].push_back({
        {"effect", e.name},
        {"factors", e.factors},
        {"SS", number(e.ss)},
        {"df", number(e.df)},
        {"MS", number(e.ms)},
        {"SS_error", number(e.ss_error)},
        {"df_error", number(e.df_error)},
        {"MS_error", number(e.ms_error)},
        {"F", number(e.f)},
        {"p", number(e.p)},
        {"partial_eta_sq", number(e.partial_eta_sq)},
        {"generalized_eta_sq", number(e.generalized_eta_sq)},
        {"GG_epsilon", number(e.gg_epsilon)},
        {"GG_df", number(e.gg_epsilon * e.df)},
        {"GG_df_error", number(e.gg_epsilon * e.df_error)},
        {"GG_p", number(e.gg_p)},
        {"HF_epsilon_raw", number(e.hf_epsilon_raw)},
        {"HF_epsilon", number(e.hf_epsilon)},
        {"HF_df", number(e.hf_epsilon * e.df)},
        {"HF_df_error", number(e.hf_epsilon * e.df_error)},
        {"HF_p", number(e.hf_p)},
        {"LB_epsilon", number(e.lb_epsilon)},
        {"LB_p", number(e.lb_p)},
        {"mauchly",
         {{"tested", m.tested},
          {"W", number(m.w)},
          {"chisq", number(m.chi2)},
          {"df", number(m.df)},
          {"p", number(m.p)},
          {"error_rank", m.error_rank}}},
    });
  }
  out["contrasts"] = Json::array();
  for (const auto& c : r.contrasts) {
    Json weights = Json::array();
    for (double w : c.cell_weights) weights.push_back(number(w));
    out["contrasts"].push_back({{"name", c.name},
                                {"family", c.family},
                                {"family_size", c.family_size},
                                {"cell_weights", weights},
                                {"estimate", number(c.estimate)},
                                {"SE", number(c.se)},
                                {"t", number(c.t)},
                                {"F", number(c.f)},
                                {"df", number(c.df)},
                                {"df_error", number(c.df_error)},
                                {"p", number(c.p)},
                                {"p_bonferroni", number(c.p_bonferroni)},
                                {"SS_unit", number(c.ss)},
                                {"SS_error_unit", number(c.ss_error)},
                                {"partial_eta_sq", number(c.partial_eta_sq)}});
  }
  return out;
}

}  // namespace vehicles::experiment
