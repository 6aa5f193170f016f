// Prints the malformed configs of malformed_cases.h as a JSON array of
// {"name", "text", "schema_rejects"} for the JSON Schema check (tests/cli/check_schema.py).
// The texts stay text: a value such as 1e999 must reach the schema validator as written.
#include <iostream>
#include <nlohmann/json.hpp>

#include "malformed_cases.h"

int main() {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : vehicles::testdata::kMalformedCases) {
    out.push_back({{"name", c.name}, {"text", c.json}, {"schema_rejects", c.schema_rejects}});
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}
