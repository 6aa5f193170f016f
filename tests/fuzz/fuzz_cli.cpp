// Fuzz target: any bytes as the arguments of `vehicles` (split at NUL or newline, after
// argv[0] = "vehicles"), parsed by the command's own parser (cli/app.h) and, on a usage error or
// a help request, answered as main() answers it (CLI::App::exit, here into a string). The chosen
// command is never run.
//
// A CLI::ParseError is the documented outcome of bad arguments; anything else escaping, a
// sanitizer report or a hang is a finding. (Run it in the source folder, as the test does, so
// that the example paths of the seeds exist and their parse reaches the subcommands' checks.)
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "app.h"
#include "vehicles/builtins.h"

namespace {

// Larger inputs are skipped (libFuzzer runs with -max_len=65536).
constexpr std::size_t kMaxInputBytes = std::size_t{64} << 10;

// The arguments after argv[0]: the pieces between separators; a final separator ends the last
// argument rather than starting an empty one (so that a seed file may end with a newline).
std::vector<std::string> arguments(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"vehicles"};
  std::string current;
  for (std::size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\0' || c == '\n') {
      args.push_back(std::move(current));
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) args.push_back(std::move(current));
  return args;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxInputBytes) return 0;
  static const vehicles::Registry registry = vehicles::builtinRegistry();
  const std::vector<std::string> args = arguments(data, size);
  std::vector<const char*> argv;
  std::string command_line;  // as main() builds it
  for (const std::string& a : args) {
    argv.push_back(a.c_str());
    command_line.append(command_line.empty() ? "" : " ").append(a);
  }
  vehicles::cli::CommandLine command(registry, command_line, false);
  try {
    command.app().parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    std::ostringstream out, err;
    command.app().exit(e, out, err);
  }
  return 0;
}
