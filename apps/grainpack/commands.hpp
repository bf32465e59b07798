#pragma once
// The grainpack command-line tool: one register function per subcommand, each in its own file
// (cmd_<name>.cpp). A subcommand reports bad input by throwing UsageError (exit code 2, one line)
// and other failures by throwing std::exception (exit code 1, one line).

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>

namespace grainpack::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void register_mesh_command(CLI::App& app);
void register_export_command(CLI::App& app);

}  // namespace grainpack::cli
