// The `vehicles` command line: the CLI11 app with every subcommand and its options. Parsing runs
// no command: the chosen subcommand's callback stores it as action(), which main() then runs, so
// that the parser can be driven on its own (the option-parsing fuzzer, tests/fuzz/).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

#include "vehicles/core/registry.h"

namespace vehicles::cli {

class CommandLine {
 public:
  // command_line: the whole invocation as one text (sweep, compare and merge record it);
  // terminal: whether run, view and snapshot may show a progress line on stderr. registry must
  // outlive this object and its action.
  CommandLine(const Registry& registry, std::string command_line, bool terminal);
  ~CommandLine();
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  // Parse with app().parse(argc, argv); a usage error or a help request is a CLI::ParseError.
  CLI::App& app() { return app_; }
  // After a successful parse, the chosen command: running it prints its output to std::cout
  // and std::cerr and returns the exit code. Empty before.
  const std::function<int()>& action() const { return action_; }
  // After a failed parse of argv: a "did you mean" for a misspelt command or option, as a
  // message to print instead of CLI11's; "" when there is none to give.
  std::string misspelling(int argc, const char* const* argv) const;

 private:
  struct Values;  // the variables the options write into

  const Registry& registry_;
  const bool terminal_;
  std::unique_ptr<Values> values_;  // before app_: the app's options point into it
  CLI::App app_;
  std::function<int()> action_;
};

}  // namespace vehicles::cli
