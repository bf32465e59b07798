// grainpack export: every particle of a packing as a mesh in the world frame, with per-particle
// attributes (id, shape, size, equivalent radius), for ParaView or Blender.
#include "cli_util.hpp"
#include "commands.hpp"

#include "grainpack/geometry/mesh_io.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace grainpack::cli {
namespace {

struct ExportArgs {
  std::string packing;
  std::string format;
  int resolution = 256;
  bool exact_volume = false;
  std::string output;
};

void run_export(const ExportArgs& a) {
  const std::optional<MeshFormat> from_extension = mesh_format_from_extension(a.output);
  MeshFormat format{};
  if (!a.format.empty()) {
    try {
      format = parse_mesh_format(a.format);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--format: ") + e.what());
    }
    if (from_extension && *from_extension != format) {
      throw UsageError("--output: '" + a.output + "' has the extension of " + mesh_format_name(*from_extension) +
                       " but --format is " + mesh_format_name(format));
    }
    if (!from_extension) output_mesh_format(a.output);  // unknown or missing extension: refuse
  } else {
    format = output_mesh_format(a.output);
  }
  require_mesh_resolution(a.resolution);
  require_output_directory(a.output);

  Packing packing;
  try {
    packing = read_packing(a.packing);
  } catch (const PackingFileError& e) {
    throw UsageError(e.what());  // malformed input file: file:line:column: what was expected
  }

  PackingExportOptions options;
  options.mesh.vertices = a.resolution;
  options.mesh.rescale_to_volume = a.exact_volume;
  options.comments.push_back("source: " + a.packing);
  options.comments.push_back("command: grainpack export " + a.packing + " --format " + mesh_format_name(format) +
                             " --resolution " + std::to_string(a.resolution) +
                             (a.exact_volume ? " --exact-volume" : "") + " --output " + a.output);
  const PackingExportSummary s = write_packing_mesh(a.output, packing, format, options);
  std::cout << "wrote " << a.output << ": " << s.particles << " particles (" << s.unique_shapes
            << " distinct shapes), " << s.vertices << " vertices, " << s.triangles << " triangles\n";
}

}  // namespace

void register_export_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Export a packing as meshes in the world frame with per-particle id, shape, size (OBJ, PLY, STL, VTP)");
  cmd->add_option("packing", args->packing, "packing.csv, or the directory holding packing.csv (+ meta.json)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--format", args->format, "obj, ply, stl or vtp (default: from the --output extension)");
  cmd->add_option("--resolution", args->resolution, "mesh vertices per particle (>= 12)")->capture_default_str();
  cmd->add_flag("--exact-volume", args->exact_volume, "rescale each particle's mesh to its analytic volume");
  cmd->add_option("--output", args->output, "output file (.obj, .ply, .stl or .vtp)")->required();
  cmd->callback([args] { run_export(*args); });
}

}  // namespace grainpack::cli
