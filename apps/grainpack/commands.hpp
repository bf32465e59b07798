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

void register_mesh_command(CLI::App& app);               // cmd_mesh.cpp
void register_export_command(CLI::App& app);             // cmd_export.cpp
void register_assemble_command(CLI::App& app);           // cmd_assemble.cpp
void register_contact_command(CLI::App& app);            // cmd_contact.cpp
void register_validate_contacts_command(CLI::App& app);  // cmd_validate_contacts.cpp
void register_pack_mc_command(CLI::App& pack);           // cmd_pack_mc.cpp   (grainpack pack mc)
void register_pack_dem_command(CLI::App& pack);          // cmd_pack_dem.cpp  (grainpack pack dem)
void register_analyze_command(CLI::App& app);            // cmd_analyze.cpp
void register_study_command(CLI::App& app);              // cmd_study.cpp

}  // namespace grainpack::cli
