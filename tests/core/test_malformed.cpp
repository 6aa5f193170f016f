// Every malformed config is rejected with a ConfigError naming the right JSON pointer and
// problem.
#include <catch2/catch.hpp>

#include "malformed_cases.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/core/errors.h"

using vehicles::testdata::kMalformedCases;

TEST_CASE("at least 25 malformed configs are covered", "[config]") {
  STATIC_REQUIRE(std::size(kMalformedCases) >= 25);
}

TEST_CASE("malformed configs name the pointer and the problem", "[config]") {
  const vehicles::Registry registry = vehicles::builtinRegistry();
  for (const auto& c : kMalformedCases) {
    INFO("case: " << c.name);
    const auto document = nlohmann::json::parse(c.json);
    try {
      vehicles::controllerFromDocument(document, registry, "inline.json");
      FAIL("no error for: " << c.name);
    } catch (const vehicles::ConfigError& e) {
      INFO("message: " << e.what());
      CHECK(e.pointer() == c.pointer);
      CHECK(e.file() == "inline.json");
      CHECK_THAT(e.what(), Catch::Contains(c.message));
      // The message always carries file and pointer together.
      CHECK_THAT(e.what(), Catch::Contains(std::string("inline.json: at ") +
                                           (*c.pointer ? c.pointer : "the document root")));
    }
  }
}
