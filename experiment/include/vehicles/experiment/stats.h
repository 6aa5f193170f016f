// Statistics of factorial experiments: descriptives per cell, the repeated-measures ANOVA for
// any number of within-subject factors (sphericity test, Greenhouse-Geisser and Huynh-Feldt
// corrections) and planned contrasts with Bonferroni correction over declared families.
//
// Input is long format, as the sweep writes runs.csv: one record per row, a subject column (for
// the mobbing study: world), one column per within factor (range, group_size) and a numeric
// dependent variable (participation). Factor values are labels ("inf" is a level, not a
// number).
//
// Formulas (n subjects, an effect with p numerator df, orthonormal contrast matrix M of the
// effect, Y the n x cells matrix, Z = Y M^T, SSPE = sum (Z - mean Z)^T (Z - mean Z),
// S = SSPE / (n - 1)):
//   SS = n |mean Z|^2, SS_error = tr SSPE, df = p, df_error = p (n - 1), F = MS / MS_error;
//   GG = tr(S)^2 / (p tr(S^2)); HF_raw = (n p GG - 2) / (p (n - 1 - p GG)), HF = min(1, HF_raw);
//   Mauchly W = det S / (tr S / p)^p, chi2 = -((n - 1) - (2p^2 + p + 2) / (6p)) ln W,
//   df = p (p + 1) / 2 - 1; partial eta2 = SS / (SS + SS_error);
//   generalized eta2 = SS / (SS + SS_subjects + sum of every effect's SS_error).
// Exact degenerate cases (a sum of squares at most kRelativeZero times the data's within-subject
// sum of squares counts as exactly 0, so rounding noise is never reported as a result):
//   SS_error = 0: F = inf and p = 0 when SS > 0; F, p and partial eta2 undefined (NaN) when
//   SS = 0 too. Rank-deficient SSPE (0 < rank < p): W = 0, chi2 = inf, p = 0, GG = HF = 1/p.
//   SSPE = 0: W, chi2, its p, GG and HF undefined (NaN). A 1-df effect has no sphericity test
//   (Sphericity::tested false, W = 1, chi2 = 0, df = 0, p NaN) and its epsilons are 1.
// Numbers that are undefined are NaN in the structs, "undefined" in text and null in JSON.
#pragma once

#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vehicles/experiment/csv.h"

namespace vehicles::experiment {

// A sum of squares at most this fraction of the within-subject sum of squares is exactly zero.
inline constexpr double kRelativeZero = 1e-10;
// Confidence level of the intervals in descriptives and plots.
inline constexpr double kConfidence = 0.95;

// Explicit level orders: factor name -> its levels in order. A factor not listed takes its
// levels in order of first appearance in the records.
using LevelOrder = std::map<std::string, std::vector<std::string>>;

// A factor and its levels, in analysis order.
struct FactorLevels {
  std::string name;
  std::vector<std::string> levels;
};

// Mean, SD (n - 1 denominator), n and the kConfidence CI (mean +- t(n - 1) SD / sqrt n) of one
// cell. sd and the CI are NaN when n < 2, mean when n = 0.
struct CellSummary {
  std::vector<std::string> levels;  // one per factor
  std::size_t n = 0;
  double mean = 0, sd = 0, ci_low = 0, ci_high = 0;
};
// The summary of one sample (levels left empty): n, mean, SD and the kConfidence CI.
CellSummary summarise(const std::vector<double>& values);

// Descriptives of a dependent variable in every cell of some factors.
struct Descriptives {
  std::string dv;
  std::vector<FactorLevels> factors;
  std::vector<CellSummary> cells;  // first factor slowest, last factor fastest
};

// Groups the records of table by the given factor columns and summarises column dv in each cell
// (every record counts; no subject structure). Throws std::runtime_error naming file, line and
// column for a missing column, a non-numeric or non-finite value, or a level not in order.
Descriptives describe(const CsvTable& table, const std::string& dv,
                      const std::vector<std::string>& factors, const LevelOrder& order = {});

// How the levels of one factor are compared.
enum class ContrastKind {
  Weights,    // the given weights (one per level, summing to 0)
  VsControl,  // each other level minus the control level
  Adjacent,   // each level minus the one before it
  Helmert,    // the mean of the later levels minus each level (last level excluded)
};

// The part of a contrast on one factor.
struct ContrastTerm {
  std::string factor;
  ContrastKind kind = ContrastKind::Helmert;
  std::vector<double> weights;  // Weights only: one per level, in level order
  std::string control;          // VsControl only: "" for the first level
  // Where the term is written in AnovaSpec::file (its JSON pointer), "" when in no document:
  // what only the data can tell (a control that is not a level, a weight per level) is said
  // there.
  std::string pointer;
};

// A planned contrast, or a set of them (a named kind expands to one contrast per comparison).
// One term: a main-effect contrast, the cells averaged over the other factors. Several terms:
// an interaction contrast, the product of the terms' weights (other factors averaged), e.g.
// {group_size adjacent, range helmert} = the Helmert contrasts of range for 10 robots minus for
// 3. Every contrast is an F(1, n - 1) test. Contrasts with the same family are Bonferroni-
// corrected together (m = the family's size); "" puts the contrasts of this spec alone in one.
struct ContrastSpec {
  std::string name;  // "" for generated names ("range: 0.5 - inf")
  std::vector<ContrastTerm> terms;
  std::string family;
};

// One repeated-measures analysis.
struct AnovaSpec {
  std::string subject;              // the subject column (e.g. world)
  std::string dv;                   // the dependent variable column
  std::vector<std::string> within;  // within-subject factor columns, in table order
  LevelOrder levels;                // explicit level orders (others: first appearance)
  std::vector<ContrastSpec> contrasts;
  // The document the spec was read from and its JSON pointer there ("" when from none).
  std::string file, pointer;
};

// Mauchly's test of sphericity for one effect.
struct Sphericity {
  bool tested = false;  // false for a 1-df effect (nothing to test)
  double w = 1, chi2 = 0, df = 0, p = 0;
  std::size_t error_rank = 0;  // rank of SSPE (eigenvalues above the zero threshold)
};

// One main effect or interaction. Corrected tests use df and df_error times the epsilon.
struct EffectResult {
  std::string name;                  // factors joined by " x "
  std::vector<std::string> factors;  // in analysis order
  double ss = 0, df = 0, ms = 0, ss_error = 0, df_error = 0, ms_error = 0, f = 0, p = 0;
  double partial_eta_sq = 0, generalized_eta_sq = 0;
  double gg_epsilon = 1, hf_epsilon_raw = 1, hf_epsilon = 1, lb_epsilon = 1;
  double gg_p = 0, hf_p = 0, lb_p = 0;
  Sphericity mauchly;
};

// One planned contrast: L_i = sum of cell_weights * y_i per subject, estimate = mean L,
// SE = sd(L) / sqrt n, t = estimate / SE, F = t^2 on (1, n - 1) df. ss and ss_error are on the
// unit-length scale of the weights (so a full orthogonal set adds up to the effect's SS).
struct ContrastResult {
  std::string name, family;
  std::size_t family_size = 1;
  std::vector<double> cell_weights;  // in cell order (first factor slowest)
  double estimate = 0, se = 0, t = 0, f = 0, df = 1, df_error = 0, p = 0, p_bonferroni = 0;
  double ss = 0, ss_error = 0, partial_eta_sq = 0;
};

struct AnovaResult {
  std::string file;  // the table's file
  AnovaSpec spec;
  std::vector<FactorLevels> factors;  // within factors with their levels, in analysis order
  std::vector<std::string> subjects;  // sorted (numerically when every label is a number)
  Descriptives descriptives;          // one record per subject in every cell
  double grand_mean = 0, ss_subjects = 0, df_subjects = 0;
  std::vector<EffectResult> effects;  // main effects, then two-way interactions, ...
  std::vector<ContrastResult> contrasts;
};

// Reads one analysis from JSON (an experiment file's "analysis" entry):
//   {"dv": "participation", "within": ["range", "group_size"], "subject": "world",
//    "levels": {"range": ["inf", "0.5", "0.1"]},
//    "contrasts": [{"factor": "range", "type": "helmert", "family": "helmert2"},
//                  {"factor": "range", "type": "vs_control", "control": "inf"},
//                  {"name": "low_vs_mid", "factor": "range", "weights": [0, -1, 1]},
//                  {"interaction": [{"factor": "group_size", "type": "adjacent"},
//                                   {"factor": "range", "type": "helmert"}]}]}
// "levels" and "contrasts" are optional; "type" is helmert, adjacent, vs_control or weights
// (implied by "weights"). The value is checked against analysisSpec (analysis_spec.h) and then
// for what ties its values together (a level order or contrast on a within factor, weights
// summing to 0, ...): every mistake at once, ConfigError(file, pointer, ...) (ConfigError::all).
AnovaSpec anovaSpecFromJson(const nlohmann::json& value, const std::string& file,
                            const std::string& pointer);
// Reads an experiment file's "analysis" entry: an array of analyses (or a single analysis
// object), at pointer (e.g. "/analysis"); every mistake of every analysis at once.
std::vector<AnovaSpec> anovaSpecsFromJson(const nlohmann::json& value, const std::string& file,
                                          const std::string& pointer);
// The spec as JSON, in the form anovaSpecFromJson reads.
nlohmann::json anovaSpecToJson(const AnovaSpec& spec);

// Parses a contrast written on the command line:
//   [NAME=]FACTOR:KIND[*FACTOR:KIND...][@FAMILY]
// with KIND helmert, adjacent, vs_control, vs_control(LEVEL) or comma-separated weights,
// e.g. "range:helmert@h", "group_size:adjacent*range:vs_control(inf)", "lm=range:0,-1,1".
// Throws std::runtime_error saying what is wrong.
ContrastSpec parseContrast(const std::string& text);

// Runs the analysis. Throws std::runtime_error naming the file (and line where there is one) for
// a missing column, a non-numeric dv, a subject without a record in some cell ("subject world=3
// has no record for range=0.1, group_size=3"), two records for one subject and cell, a factor
// with one level, fewer than two subjects, or a contrast that does not fit the factors (a
// contrast read from a document: ConfigError at its pointer in spec.file, e.g. a control that
// is not a level of the data, or weights not one per level).
AnovaResult rmAnova(const CsvTable& table, const AnovaSpec& spec);

// SPSS-style text: descriptives, Mauchly's test, tests of within-subjects effects (sphericity
// assumed, Greenhouse-Geisser, Huynh-Feldt, lower bound; error rows), contrasts.
std::string formatAnova(const AnovaResult& result);

// The same numbers as JSON. JSON has no infinities: +inf is the string "inf", -inf "-inf", and
// an undefined number (NaN: 0/0, or no test) is null.
nlohmann::json anovaToJson(const AnovaResult& result);

}  // namespace vehicles::experiment
