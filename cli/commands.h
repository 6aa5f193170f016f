// The `vehicles` subcommands. Each returns the process exit code: 0 success, 1 a problem with
// the input (printed to err), 2 a usage error.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles::cli {

int validate(const Registry& registry, const std::vector<std::string>& files, std::ostream& out,
             std::ostream& err);
enum class ListFormat { Text, Json, Markdown };
int list(const Registry& registry, ListFormat format, std::ostream& out);
int schema(const Registry& registry, std::ostream& out);
int decide(const Registry& registry, const std::string& file, const std::string& script,
           bool as_json, std::ostream& out, std::ostream& err);

}  // namespace vehicles::cli
