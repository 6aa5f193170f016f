// The declarative value specs: every mistake of a document found in one pass, each at its
// pointer; defaults filled in; the JSON Schema generated from the same spec; the chain of
// inclusion and the cap on the errors shown.
#include <catch2/catch.hpp>

#include "vehicles/core/errors.h"
#include "vehicles/core/params.h"

using namespace vehicles;

namespace {

ParamSpec boxSpec() {
  return param::object(
      "", "a box",
      {param::number("x_m", 0, 0, 10, "centre x, m").requiredKey(),
       param::number("size_m", 0.1, 1e-4, 10, "side, m"),
       param::array("corners", param::number("", 0, -1, 1, ""), "").sized(2, 2),
       param::anyOf(
           "vehicle",
           {param::string("", nullptr, "a file").called("a vehicle file name"),
            param::json("", nullptr, {{"type", "object"}}, "").called("an inline vehicle")},
           ""),
       param::variant("sensor", "kind",
                      {param::object("light", "a light sensor",
                                     {param::number("gain", 1, 0, 5, "")}, "a light sensor")},
                      "")},
      "a test box");
}

std::vector<std::string> pointersOf(const ConfigError& e) {
  std::vector<std::string> out = {e.pointer()};
  for (const ConfigError& m : e.more()) out.push_back(m.pointer());
  return out;
}

}  // namespace

TEST_CASE("the mistakes of a document are found in one pass and each at its pointer") {
  const Json bad = {{"size_m", -1},
                    {"sizee", 1},
                    {"corners", {1}},
                    {"vehicle", 3},
                    {"sensor", {{"kind", "lihgt"}}}};
  try {
    readDocument(boxSpec(), bad, "box.json");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "box.json");
    CHECK(pointersOf(e) == std::vector<std::string>{"/sizee", "/x_m", "/size_m", "/corners",
                                                    "/vehicle", "/sensor/kind"});
    CHECK_THAT(e.what(), Catch::Contains("found the unknown key \"sizee\" (did you mean "
                                         "\"size_m\"?)"));
    CHECK_THAT(e.what(), Catch::Contains("expected the required key \"x_m\" of a box"));
    CHECK_THAT(e.what(),
               Catch::Contains("expected a vehicle file name or an inline vehicle, found the "
                               "number 3"));
    CHECK_THAT(e.what(), Catch::Contains("found the string \"lihgt\" (did you mean \"light\"?)"));
    for (const ConfigError& m : e.more()) CHECK(m.file() == "box.json");
  }
}

TEST_CASE("defaults are filled in all the way down") {
  const Json good = {{"x_m", 2}, {"sensor", {{"kind", "light"}}}};
  const Json read = readDocument(boxSpec(), good, "box.json");
  CHECK(read["size_m"] == 0.1);
  CHECK(read["sensor"]["gain"] == 1);
  CHECK_FALSE(read.contains("corners"));
}

TEST_CASE("the schema comes from the same spec") {
  const Json s = paramSchema(boxSpec());
  CHECK(s["additionalProperties"] == false);
  CHECK(s["required"] == Json::array({"x_m"}));
  CHECK(s["properties"]["size_m"]["minimum"] == 1e-4);
  CHECK(s["properties"]["corners"]["minItems"] == 2);
  CHECK(s["properties"]["vehicle"]["anyOf"].size() == 2);
  CHECK(s["properties"]["sensor"]["oneOf"][0]["properties"]["kind"]["const"] == "light");
  // every key the reader accepts is a property, and no other
  for (const ParamSpec& f : boxSpec().fields) CHECK(s["properties"].contains(f.name));
  CHECK(s["properties"].size() == boxSpec().fields.size());
}

TEST_CASE("errors show the chain of inclusion and at most kShown of themselves") {
  std::vector<ConfigError> many;
  for (int i = 0; i < 25; ++i) {
    many.emplace_back("v.json", std::string("/k").append(std::to_string(i)), "x", "y");
  }
  const ConfigError e = ConfigError::all(many).includedFrom("world.json", "/robots/0/vehicle");
  CHECK(e.more().size() == ConfigError::kShown - 1);
  CHECK(e.omitted() == 5);
  const std::string text = e.what();
  CHECK_THAT(text, Catch::StartsWith("v.json: at /k0: expected x, found y\n  included from "
                                     "world.json at /robots/0/vehicle\nv.json: at /k1:"));
  CHECK_THAT(text, Catch::EndsWith("... and 5 more errors (the first 20 are shown)"));
  CHECK(e.more()[3].chain().size() == 1);
}

TEST_CASE("a document with very many mistakes keeps kShown of them and counts the rest") {
  Json doc = Json::object();
  for (int i = 0; i < 100000; ++i) doc[std::string("k").append(std::to_string(i))] = i;
  try {
    readDocument(param::object("", "a thing", {}, ""), doc, "many.json");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.more().size() + 1 == ConfigError::kShown);
    CHECK(e.omitted() == 100000 - ConfigError::kShown);
  }
}
