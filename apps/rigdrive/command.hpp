#pragma once
// Subcommands of the `rigdrive` CLI register themselves: each lives in its own cmd_*.cpp and
// defines one RIGDRIVE_SUBCOMMAND, so adding a command touches no shared file.
//
// A subcommand's `setup` adds its options to the CLI11 subcommand it is given and returns the
// function to run after parsing; that function returns the process exit code.

#include <CLI/CLI.hpp>

#include <functional>
#include <vector>

namespace rigdrive::cli {

using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App& subcommand)>;

struct Subcommand {
  const char* name;
  const char* summary;
  Setup setup;
};

std::vector<Subcommand>& registry();

struct Registrar {
  Registrar(const char* name, const char* summary, Setup setup) {
    registry().push_back({name, summary, std::move(setup)});
  }
};

}  // namespace rigdrive::cli

#define RIGDRIVE_CONCAT_INNER(a, b) a##b
#define RIGDRIVE_CONCAT(a, b) RIGDRIVE_CONCAT_INNER(a, b)
#define RIGDRIVE_SUBCOMMAND(name, summary, setup_fn) \
  static const ::rigdrive::cli::Registrar RIGDRIVE_CONCAT(rigdrive_subcommand_, __LINE__)(name, summary, setup_fn)
