// vehicles: the command-line front end.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "app.h"
#include "vehicles/builtins.h"
#include "vehicles/core/document_plugins.h"
#include "vehicles/core/memory_reserve.h"
#include "vehicles/plugins/loader.h"

int main(int argc, char** argv) {
  vehicles::installMemoryReserve(16u << 20);  // see memory_reserve.h
  vehicles::Registry registry = vehicles::builtinRegistry();
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line.append(i ? " " : "").append(argv[i]);
  // Plug-ins: --plugin PATH (repeatable, before or after the subcommand) is taken out and loaded
  // before the command line is parsed; documents' "plugins" lists load as they are read.
  vehicles::plugins::installDocumentLoader(registry);
  try {
    for (const std::string& path : vehicles::plugins::takePluginOptions(argc, argv)) {
      vehicles::plugins::loadPlugin(path, registry);
    }
  } catch (const vehicles::PluginRefusal& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  // Progress lines go to stderr, and only to a terminal.
  vehicles::cli::CommandLine command(registry, command_line, ::isatty(STDERR_FILENO));
  try {
    command.app().parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A misspelt command or option gets its nearest match; otherwise CLI11 prints the message
    // (or the help). A usage error exits 2, as the subcommands do, rather than with CLI11's own
    // codes (105 for a failed check, 106 for a failed conversion).
    if (e.get_exit_code() != 0) {
      if (const std::string hint = command.misspelling(argc, argv); !hint.empty()) {
        std::cerr << hint << "\n";
        return 2;
      }
    }
    return command.app().exit(e) == 0 ? 0 : 2;
  }
  // (the app requires a subcommand, so a successful parse has chosen one)
  return command.action() ? command.action()() : 0;
}
