#include <catch2/catch.hpp>

#include "vehicles/experiment/csv.h"

using namespace vehicles::experiment;

TEST_CASE("csv: fields are quoted only when needed and read back unchanged") {
  const std::vector<std::string> fields = {"plain", "a,b", "say \"hi\"", "two\nlines", "", "inf"};
  const std::string text = csvRow({"c1", "c2", "c3", "c4", "c5", "c6"}) + csvRow(fields);
  CHECK(csvRow(fields) == "plain,\"a,b\",\"say \"\"hi\"\"\",\"two\nlines\",,inf\n");
  const CsvTable table = parseCsv(text, "t.csv");
  REQUIRE(table.rows.size() == 1);
  CHECK(table.rows[0] == fields);
  CHECK(table.column("c6") == 5);
  CHECK(table.lines[0] == 2);
}

TEST_CASE("csv: CRLF line ends and trailing blank lines are accepted") {
  const CsvTable table = parseCsv("a,b\r\n1,2\r\n3,4\r\n\r\n", "t.csv");
  REQUIRE(table.rows.size() == 2);
  CHECK(table.rows[1] == std::vector<std::string>{"3", "4"});
}

TEST_CASE("csv: malformed tables are errors naming file and line") {
  CHECK_THROWS_WITH(parseCsv("a,b\n1,2\n3\n", "t.csv"),
                    "t.csv:3: expected 2 fields (as the header), found 1");
  CHECK_THROWS_WITH(parseCsv("a,b\n\"1,2\n", "t.csv"), "t.csv:2: unterminated quoted field");
  CHECK_THROWS_WITH(parseCsv("a,a\n", "t.csv"),
                    "t.csv:1: column \"a\" appears twice in the header");
  CHECK_THROWS_WITH(parseCsv("", "t.csv"), "t.csv:1: no header row");
  CHECK_THROWS_WITH(parseCsv("a,b\n1,2\n", "t.csv").column("c"),
                    "t.csv: no column \"c\"; the columns are a, b");
}
