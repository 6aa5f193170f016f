// The repeated-measures ANOVA: effects, sphericity and its corrections, and planned contrasts
// (the cells and contrast weights come from stats_cells.cpp and stats_contrasts.cpp).
#include "vehicles/experiment/stats.h"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "stats_detail.h"

namespace vehicles::experiment {

using namespace detail;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// A within-subject deviation below this fraction of the data's magnitude is rounding of the data
// (means of equal numbers that are not exactly representable), so all-equal data give SS = 0.
constexpr double kRelativeRounding = 1e-12;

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

}  // namespace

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
  const auto expanded = expandContrasts(spec.contrasts, coded.factors, file, spec.file);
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
