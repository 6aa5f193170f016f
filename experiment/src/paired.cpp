#include "vehicles/experiment/paired.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace vehicles::experiment {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kExactLimit = 50;

std::vector<double> differences(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("paired samples of different sizes");
  std::vector<double> d(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) d[i] = x[i] - y[i];
  return d;
}

double meanOf(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double sdOf(const std::vector<double>& v, double mean) {
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

}  // namespace

PairedT pairedT(const std::vector<double>& x, const std::vector<double>& y) {
  const std::vector<double> d = differences(x, y);
  PairedT r;
  r.n = d.size();
  if (r.n < 2) {
    r.mean_difference = r.n ? d[0] : kNaN;
    r.sd_difference = r.t = r.df = r.p = kNaN;
    return r;
  }
  r.df = static_cast<double>(r.n - 1);
  if (std::all_of(d.begin(), d.end(), [](double v) { return v == 0.0; })) {
    r.mean_difference = r.sd_difference = 0.0;
    r.t = kNaN;
    r.p = 1.0;
    return r;
  }
  r.mean_difference = meanOf(d);
  r.sd_difference = sdOf(d, r.mean_difference);
  if (r.sd_difference == 0.0) {
    r.t = std::copysign(std::numeric_limits<double>::infinity(), r.mean_difference);
    r.p = 0.0;
    return r;
  }
  r.t = r.mean_difference / (r.sd_difference / std::sqrt(static_cast<double>(r.n)));
  const boost::math::students_t dist(r.df);
  r.p = std::min(1.0, 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(r.t))));
  return r;
}

SignedRank signedRank(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> d = differences(x, y);
  SignedRank r;
  const std::size_t all = d.size();
  d.erase(std::remove(d.begin(), d.end(), 0.0), d.end());
  r.n = d.size();
  r.zeros = all - r.n;
  if (all == 0) {
    r.z = r.p = kNaN;
    return r;
  }
  if (r.n == 0) {
    r.v = 0.0;
    r.z = kNaN;
    r.p = 1.0;
    return r;
  }
  // Average ranks of |d|.
  std::vector<std::size_t> order(r.n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return std::abs(d[a]) < std::abs(d[b]); });
  std::vector<double> rank(r.n);
  double tie_term = 0.0;  // sum of t^3 - t over tie groups
  bool ties = false;
  for (std::size_t i = 0; i < r.n;) {
    std::size_t j = i;
    while (j + 1 < r.n && std::abs(d[order[j + 1]]) == std::abs(d[order[i]])) ++j;
    const double average = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = average;
    const double t = static_cast<double>(j - i + 1);
    if (j > i) ties = true;
    tie_term += t * t * t - t;
    i = j + 1;
  }
  for (std::size_t i = 0; i < r.n; ++i) {
    if (d[i] > 0) r.v += rank[i];
  }
  const double n = static_cast<double>(r.n);
  r.exact = r.n < kExactLimit && !ties && r.zeros == 0;
  if (r.exact) {
    // Counts of subsets of {1..n} by their sum: the null distribution of V (2^n equally likely).
    const std::size_t max_sum = r.n * (r.n + 1) / 2;
    std::vector<double> count(max_sum + 1, 0.0);
    count[0] = 1.0;
    for (std::size_t k = 1; k <= r.n; ++k) {
      for (std::size_t s = max_sum; s >= k; --s) count[s] += count[s - k];
    }
    const double total = std::ldexp(1.0, static_cast<int>(r.n));
    const auto v = static_cast<std::size_t>(std::llround(r.v));
    double lower = 0.0, upper = 0.0;
    for (std::size_t s = 0; s <= max_sum; ++s) {
      if (s <= v) lower += count[s];
      if (s >= v) upper += count[s];
    }
    r.z = kNaN;
    r.p = std::min(1.0, 2.0 * std::min(lower, upper) / total);
    return r;
  }
  const double mean = n * (n + 1) / 4.0;
  const double variance = n * (n + 1) * (2 * n + 1) / 24.0 - tie_term / 48.0;
  const double centred = r.v - mean;
  if (variance <= 0.0) {
    r.z = kNaN;
    r.p = 1.0;
    return r;
  }
  const double correction = centred > 0 ? 0.5 : (centred < 0 ? -0.5 : 0.0);
  r.z = (centred - correction) / std::sqrt(variance);
  const boost::math::normal normal;
  r.p = std::min(1.0, 2.0 * std::min(boost::math::cdf(normal, r.z),
                                     boost::math::cdf(boost::math::complement(normal, r.z))));
  return r;
}

double bonferroni(double p, std::size_t family) {
  if (std::isnan(p)) return p;
  return std::min(1.0, p * static_cast<double>(family));
}

}  // namespace vehicles::experiment
