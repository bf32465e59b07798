// grainpack mesh: a convex triangle mesh of one particle shape in its body frame, written as
// OBJ, PLY, STL or VTP (format from the output extension).
#include "cli_util.hpp"
#include "commands.hpp"

#include "grainpack/geometry/convex_mesh.hpp"
#include "grainpack/geometry/mesh_io.hpp"

#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace grainpack::cli {
namespace {

struct MeshArgs {
  std::string shape;
  double size = 1.0;
  int resolution = 1024;
  bool exact_volume = false;
  std::string output;
};

void run_mesh(const MeshArgs& a) {
  const MeshFormat format = output_mesh_format(a.output);
  require_mesh_resolution(a.resolution);
  const ShapeArgument shape = parse_shape_argument(a.shape, a.size);
  require_output_directory(a.output);

  MeshOptions options;
  options.vertices = a.resolution;
  options.rescale_to_volume = a.exact_volume;
  const ConvexMesh mesh = make_convex_mesh(shape.shape, options);

  MeshProvenance prov;
  prov.shape_name = shape.name;
  prov.semi_axes = shape.shape.semi_axes();
  prov.resolution = a.resolution;
  prov.rescaled_to_volume = a.exact_volume;
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "command: grainpack mesh --shape " << a.shape << " --size " << a.size << " --resolution " << a.resolution
      << (a.exact_volume ? " --exact-volume" : "") << " --output " << a.output;
  prov.comments.push_back(cmd.str());
  write_mesh(a.output, mesh, format, prov);

  const double v = mesh.volume();
  const double v0 = shape.shape.volume();
  std::cout << "wrote " << a.output << ": " << shape.name << ", " << mesh.vertices.size() << " vertices, "
            << mesh.triangles.size() << " triangles, volume " << v << " m^3 (analytic " << v0
            << ", relative difference " << (v - v0) / v0 << ")\n";
}

}  // namespace

void register_mesh_command(CLI::App& app) {
  auto args = std::make_shared<MeshArgs>();
  CLI::App* cmd = app.add_subcommand(
      "mesh", "Write a closed, outward, convex triangle mesh of one shape in its body frame (OBJ, PLY, STL, VTP)");
  cmd->add_option("--shape", args->shape,
                  "preset (sphere, prolate, oblate, carrot, half-dome) or six ratios a1+,a1-,a2+,a2-,a3+,a3-")
      ->required();
  cmd->add_option("--size", args->size, "major semi-length R in metres (the largest semi-axis)")
      ->capture_default_str();
  cmd->add_option("--resolution", args->resolution, "number of mesh vertices N (>= 12)")->capture_default_str();
  cmd->add_flag("--exact-volume", args->exact_volume,
                "scale the mesh about the shape centroid to the analytic volume (vertices then lie slightly outside)");
  cmd->add_option("--output", args->output, "output file; the format follows the extension: .obj .ply .stl .vtp")
      ->required();
  cmd->callback([args] { run_mesh(*args); });
}

}  // namespace grainpack::cli
