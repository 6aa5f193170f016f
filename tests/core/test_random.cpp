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

TEST_CASE("normal draws have mean 0 and unit variance", "[random]") {
  RandomStream s(6, 1, 2, "normal");
  const int n = 200000;
  double sum = 0, sum2 = 0;
  int beyond_2sd = 0;
  for (int i = 0; i < n; ++i) {
    const double z = s.normal();
    REQUIRE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
    beyond_2sd += std::abs(z) > 2.0;
  }
  CHECK(sum / n == Approx(0.0).margin(0.01));
  CHECK(sum2 / n == Approx(1.0).margin(0.02));
  // P(|Z| > 2) = 0.0455.
  CHECK(static_cast<double>(beyond_2sd) / n == Approx(0.0455).margin(0.003));
}

TEST_CASE("neighbouring ticks give unrelated first draws", "[random]") {
  std::set<std::uint64_t> seen;
  for (std::uint64_t tick = 0; tick < 10000; ++tick) {
    seen.insert(RandomStream(1, 1, tick, "p").nextU64());
  }
  CHECK(seen.size() == 10000);
}
