#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "vehicles/core/random.h"

using vehicles::RandomStream;

static_assert(vehicles::purposeKey("wander") != vehicles::purposeKey("noise"));

TEST_CASE("a stream is a pure function of its key and draw index", "[random]") {
  RandomStream a(42, 3, 1000, "noise"), b(42, 3, 1000, "noise");
  for (int i = 0; i < 100; ++i) CHECK(a.nextU64() == b.nextU64());
}

TEST_CASE("each key part changes the stream", "[random]") {
  const std::uint64_t base = RandomStream(1, 2, 3, "p").nextU64();
  CHECK(RandomStream(9, 2, 3, "p").nextU64() != base);
  CHECK(RandomStream(1, 9, 3, "p").nextU64() != base);
  CHECK(RandomStream(1, 2, 9, "p").nextU64() != base);
  CHECK(RandomStream(1, 2, 3, "q").nextU64() != base);
  // Swapping robot and tick is a different key, too.
  CHECK(RandomStream(1, 3, 2, "p").nextU64() != base);
}

TEST_CASE("golden values pin the generator across builds", "[random][determinism]") {
  // Committed values: a change here changes every seeded result of every user.
  RandomStream s(20261213, 7, 11, "golden");
  const std::uint64_t first = s.nextU64();
  const std::uint64_t second = s.nextU64();
  CHECK(first == 0xd2812cc672b6196eull);
  CHECK(second == 0x9334da5dd1f29117ull);
}

TEST_CASE("uniform draws fill the unit interval evenly", "[random]") {
  RandomStream s(5, 0, 0, "uniform");
  const int n = 200000;
  double sum = 0, sum2 = 0, lo = 1, hi = 0;
  int bins[10] = {};
  for (int i = 0; i < n; ++i) {
    const double u = s.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
    sum2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    ++bins[static_cast<int>(u * 10)];
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  CHECK(mean == Approx(0.5).margin(0.005));
  CHECK(var == Approx(1.0 / 12).margin(0.002));
  for (int b : bins) CHECK(b == Approx(n / 10).epsilon(0.03));
  CHECK(lo < 1e-4);
  CHECK(hi > 1 - 1e-4);
}

namespace {
// P(Z <= z) for the standard normal.
double normalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }
}  // namespace

TEST_CASE("normal draws have mean 0, unit variance and normal tails", "[random]") {
  // 10^6 draws from many streams (a stream per robot and tick is how the simulator draws).
  const int streams = 1000, per_stream = 1000, n = streams * per_stream;
  double sum = 0, sum2 = 0, sum3 = 0, sum4 = 0;
  int beyond_1sd = 0, beyond_2sd = 0, beyond_3sd = 0, beyond_4sd = 0, beyond_r = 0;
  int positive = 0;
  // Histogram over [-5, 5) in bins of 0.125: the ziggurat's layers, wedges and tail all land
  // here, so a wrong table or acceptance test shows as a bin off its expected count.
  constexpr int kBins = 80;
  constexpr double kLo = -5.0, kWidth = 0.125;
  int bins[kBins] = {};
  for (int k = 0; k < streams; ++k) {
    RandomStream s(6, 1, static_cast<std::uint64_t>(k), "normal");
    for (int i = 0; i < per_stream; ++i) {
      const double z = s.normal();
      REQUIRE(std::isfinite(z));
      sum += z;
      sum2 += z * z;
      sum3 += z * z * z;
      sum4 += z * z * z * z;
      beyond_1sd += std::abs(z) > 1.0;
      beyond_2sd += std::abs(z) > 2.0;
      beyond_3sd += std::abs(z) > 3.0;
      beyond_4sd += std::abs(z) > 4.0;
      beyond_r += std::abs(z) > 3.6541528853610088;  // the ziggurat's tail
      positive += z > 0;
      const int b = static_cast<int>(std::floor((z - kLo) / kWidth));
      if (b >= 0 && b < kBins) ++bins[b];
    }
  }
  // Margins are about 5 standard errors of each estimate at n = 10^6.
  CHECK(sum / n == Approx(0.0).margin(0.005));
  CHECK(sum2 / n == Approx(1.0).margin(0.007));
  CHECK(sum3 / n == Approx(0.0).margin(0.02));  // skewness
  CHECK(sum4 / n == Approx(3.0).margin(0.05));  // kurtosis
  CHECK(static_cast<double>(positive) / n == Approx(0.5).margin(0.0025));
  const auto fraction = [&](int count) { return static_cast<double>(count) / n; };
  const auto twoSided = [](double z) { return 2.0 * (1.0 - normalCdf(z)); };
  CHECK(fraction(beyond_1sd) == Approx(twoSided(1.0)).margin(0.0024));             // 0.3173
  CHECK(fraction(beyond_2sd) == Approx(twoSided(2.0)).margin(0.0011));             // 0.0455
  CHECK(fraction(beyond_3sd) == Approx(twoSided(3.0)).margin(2.6e-4));             // 0.0027
  CHECK(fraction(beyond_4sd) == Approx(twoSided(4.0)).margin(4e-5));               // 6.3e-5
  CHECK(fraction(beyond_r) == Approx(twoSided(3.6541528853610088)).margin(8e-5));  // 2.6e-4
  for (int b = 0; b < kBins; ++b) {
    const double lo = kLo + b * kWidth;
    const double expected = n * (normalCdf(lo + kWidth) - normalCdf(lo));
    INFO("bin [" << lo << ", " << lo + kWidth << ")");
    CHECK(std::abs(bins[b] - expected) <= 5 * std::sqrt(expected) + 2);
  }
}

TEST_CASE("normal draws are a pure function of the key", "[random][determinism]") {
  RandomStream a(42, 3, 1000, "noise"), b(42, 3, 1000, "noise");
  for (int i = 0; i < 1000; ++i) CHECK(a.normal() == b.normal());
  // Committed values: the first draws of one stream (a change here changes every noisy reading).
  RandomStream s(20261213, 7, 11, "golden");
  const double first = s.normal(), second = s.normal();
  CHECK(first == -0x1.5d621041533bfp+0);
  CHECK(second == -0x1.77430a145eeaap+0);
}

TEST_CASE("neighbouring ticks give unrelated first draws", "[random]") {
  std::set<std::uint64_t> seen;
  for (std::uint64_t tick = 0; tick < 10000; ++tick) {
    seen.insert(RandomStream(1, 1, tick, "p").nextU64());
  }
  CHECK(seen.size() == 10000);
}
