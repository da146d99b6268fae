// rigdrive: the command-line tool of the rigdrive system. Subcommands register themselves
// (command.hpp); this file only parses and dispatches, and turns exceptions into one clear line.

#include "command.hpp"

#include <cstdio>
#include <exception>
#include <iostream>
#include <map>

namespace rigdrive::cli {
std::vector<Subcommand>& registry() {
  static std::vector<Subcommand> commands;
  return commands;
}
}  // namespace rigdrive::cli

int main(int argc, char** argv) {
  CLI::App app{"rigdrive: drive-file development for servo-hydraulic road simulators"};
  app.set_version_flag("--version", std::string("rigdrive ") + RIGDRIVE_VERSION);
  app.require_subcommand(1);
  std::map<CLI::App*, rigdrive::cli::Runner> runners;
  for (auto& cmd : rigdrive::cli::registry()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.summary);
    runners[sub] = cmd.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : runners) {
      if (sub->parsed()) return run();
    }
  } catch (const std::exception& e) {
    std::cerr << "rigdrive: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
