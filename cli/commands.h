// The `vehicles` subcommands. Each returns the process exit code: 0 success, 1 a problem with
// the input (printed to err), 2 a usage error.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles::cli {

int validate(const Registry& registry, const std::vector<std::string>& files, std::ostream& out,
             std::ostream& err);
enum class ListFormat { Text, Json, Markdown };
int list(const Registry& registry, ListFormat format, std::ostream& out);
int schema(const Registry& registry, std::ostream& out);
struct RunOptions {
  std::string scenario;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::string trace_file;  // "" for none
  std::uint64_t trace_every = 1;
  std::string events_file;  // "" for none
  std::string save_world;   // "" for none: writes the world (all objects explicit) as JSON
  int threads = 0;          // 0: the scenario's setting
};
int run(const Registry& registry, const RunOptions& options, std::ostream& out, std::ostream& err);

int decide(const Registry& registry, const std::string& file, const std::string& script,
           bool as_json, std::ostream& out, std::ostream& err);

}  // namespace vehicles::cli
