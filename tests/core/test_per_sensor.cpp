// PerSensor: one double per sensor of a group, in storage of its own or lent by a host (the
// simulator lends it).
#include <array>
#include <catch2/catch.hpp>
#include <utility>
#include <vector>

#include "vehicles/core/types.h"

using vehicles::PerSensor;

TEST_CASE("per-sensor values are owned as in a vector until lent storage") {
  PerSensor r = {0.25, 0.5, 0.75};
  CHECK(r.size() == 3);
  CHECK_FALSE(r.lent());
  CHECK(r == std::vector<double>{0.25, 0.5, 0.75});
  CHECK(r.vector() == std::vector<double>{0.25, 0.5, 0.75});

  std::array<double, 3> storage{};
  r.lend(storage.data());
  CHECK(r.lent());
  CHECK(r.data() == storage.data());
  CHECK(storage == std::array<double, 3>{0.25, 0.5, 0.75});  // the values moved in
  r[1] = 9.0;
  CHECK(storage[1] == 9.0);
  storage[2] = 7.0;  // the host writes, the readings read
  CHECK(r.back() == 7.0);
}

TEST_CASE("lent per-sensor values keep the storage while their size stays the same") {
  std::array<double, 2> storage{};
  PerSensor r = {1.0, 2.0};
  r.lend(storage.data());

  SECTION("assigning values of the same size writes them there") {
    r = {3.0, 4.0};
    CHECK(r.data() == storage.data());
    CHECK(storage == std::array<double, 2>{3.0, 4.0});
    r.assign(2, 5.0);
    CHECK(storage == std::array<double, 2>{5.0, 5.0});
    r = std::vector<double>{6.0, 7.0};
    CHECK(storage == std::array<double, 2>{6.0, 7.0});
    PerSensor other = {8.0, 9.0};
    r = std::move(other);
    CHECK(r.data() == storage.data());
    CHECK(storage == std::array<double, 2>{8.0, 9.0});
  }
  SECTION("another size makes them own their values, leaving the storage alone") {
    r.resize(3, 0.5);
    CHECK_FALSE(r.lent());
    CHECK(r == std::vector<double>{1.0, 2.0, 0.5});
    r[0] = -1.0;
    CHECK(storage == std::array<double, 2>{1.0, 2.0});
  }
  SECTION("assigning another size does as well") {
    r = {1.0};
    CHECK_FALSE(r.lent());
    CHECK(r.size() == 1);
    CHECK(storage == std::array<double, 2>{1.0, 2.0});
  }
}

TEST_CASE("a copy of lent per-sensor values owns them, a move takes the loan along") {
  std::array<double, 2> storage{};
  PerSensor r = {1.0, 2.0};
  r.lend(storage.data());

  const PerSensor copy = r;
  CHECK_FALSE(copy.lent());
  storage[0] = 42.0;  // the host writes the next tick's readings
  CHECK(copy == std::vector<double>{1.0, 2.0});
  CHECK(r[0] == 42.0);

  PerSensor assigned = {0.0, 0.0, 0.0};
  assigned = r;
  CHECK_FALSE(assigned.lent());
  storage[1] = 43.0;
  CHECK(assigned == std::vector<double>{42.0, 2.0});

  PerSensor moved = std::move(r);
  CHECK(moved.lent());
  CHECK(moved.data() == storage.data());
  CHECK(r.empty());  // NOLINT(bugprone-use-after-move): moved-from readings are empty
  PerSensor owned = {5.0};
  PerSensor moved_owned = std::move(owned);
  CHECK_FALSE(moved_owned.lent());
  CHECK(moved_owned == std::vector<double>{5.0});
}
