// Paired comparisons of two conditions measured on the same units (worlds): the paired t test
// and the Wilcoxon signed-rank test, two-sided. (Means with their t-based 95% intervals:
// summarise() in stats.h.)
//
// Conventions (documented because tests pin them):
// - The differences are d_i = x_i - y_i; pairs where either value is undefined are dropped by
//   the caller.
// - Paired t: t = mean(d) / (sd(d) / sqrt(n)), df = n - 1. When every difference is exactly 0
//   (comparing a condition with itself) t is undefined and p = 1. When sd(d) = 0 but the mean
//   is not 0, t = +-infinity and p = 0. With n < 2 nothing is defined.
// - Wilcoxon signed-rank (as R's wilcox.test with its defaults): zero differences are dropped
//   (Wilcoxon's method), tied |d| get their average rank, V is the sum of the ranks of the
//   positive differences. With fewer than 50 non-zero differences, no ties and no zeros, p is
//   exact (the null distribution of V by enumeration); otherwise the normal approximation with
//   the tie-corrected variance and a continuity correction of 0.5. With no non-zero
//   differences V = 0 and p = 1; with no pairs at all p is undefined (NaN).
// - Bonferroni: p times the family size, capped at 1.
#pragma once

#include <cstddef>
#include <vector>

namespace vehicles::experiment {

struct PairedT {
  std::size_t n = 0;
  double mean_difference = 0.0, sd_difference = 0.0;
  double t = 0.0, df = 0.0, p = 1.0;  // t NaN when undefined; p NaN for n < 2
};
PairedT pairedT(const std::vector<double>& x, const std::vector<double>& y);

struct SignedRank {
  std::size_t n = 0;      // non-zero differences used
  std::size_t zeros = 0;  // zero differences dropped
  bool exact = false;     // exact p (else normal approximation)
  double v = 0.0;         // sum of the ranks of the positive differences
  double z = 0.0;         // the approximation's z (NaN when exact)
  double p = 1.0;
};
SignedRank signedRank(const std::vector<double>& x, const std::vector<double>& y);

// min(1, p * family); NaN stays NaN.
double bonferroni(double p, std::size_t family);

}  // namespace vehicles::experiment
