#pragma once
/// @file
/// Mesh export for viewers (ParaView, Blender, MeshLab): a single convex mesh in the body frame,
/// or a whole packing with every particle's mesh posed in the world frame
/// (x_world = pose.to_world(x_body)) and per-particle attributes. Formats (docs/mesh-export.md):
///
///  * OBJ  text; one group `o particle_<id>` per particle, preceded by a `#` comment line with
///         its attributes; coordinates written shortest-round-trip (exact).
///  * PLY  binary little-endian; float64 vertices; per-face properties id, shape, size,
///         equivalent_radius (packing export).
///  * STL  binary; float32 vertices (about 7 significant digits); **no per-particle attributes**
///         (STL has no attribute channel beyond an unused 16-bit word per triangle), so a packing
///         is one unstructured triangle soup. The 80-byte header carries a truncated provenance.
///  * VTP  VTK XML PolyData, raw appended binary, float64 points; cell data id (Int64), shape
///         (Int32), size, equivalent_radius (Float64), semi_axes (6 components); field data with
///         the shape names indexed by shape code and the provenance lines.
///
/// Every file carries its provenance (shape parameters, resolution, volume option, frame) in a
/// header comment (OBJ/PLY), the STL header or VTP field data. Files are written to a temporary
/// file in the same directory and renamed into place, so a failed write never leaves a partial
/// file. Shape codes: the presets in shape_presets() order (sphere 0, prolate 1, oblate 2,
/// carrot 3, half-dome 4), then any other name (e.g. "custom") in order of first appearance.

#include "grainpack/geometry/convex_mesh.hpp"
#include "grainpack/geometry/packing.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace grainpack {

enum class MeshFormat : unsigned char { obj, ply, stl, vtp };

/// "obj", "ply", "stl", "vtp" (lower case).
[[nodiscard]] const char* mesh_format_name(MeshFormat format);
/// Parses a format name (case-insensitive, a leading '.' allowed). Throws std::invalid_argument
/// listing the valid names.
[[nodiscard]] MeshFormat parse_mesh_format(std::string_view name);
/// The format named by the file's extension, or std::nullopt if it names none of the four.
[[nodiscard]] std::optional<MeshFormat> mesh_format_from_extension(const std::filesystem::path& file);

/// Where a single mesh came from; written into the file header.
struct MeshProvenance {
  std::string shape_name = "custom";  ///< preset name or "custom"
  SemiAxes semi_axes{};               ///< (a1+, a1-, a2+, a2-, a3+, a3-), m
  int resolution = 0;                 ///< requested vertex count
  bool rescaled_to_volume = false;    ///< MeshOptions::rescale_to_volume
  std::vector<std::string> comments;  ///< extra single-line comments (e.g. the command line)
};

/// Writes one mesh (in whatever frame its vertices are, normally the body frame).
/// Throws std::runtime_error naming the file on an I/O failure, std::invalid_argument on a mesh
/// with out-of-range indices.
void write_mesh(const std::filesystem::path& file, const ConvexMesh& mesh, MeshFormat format,
                const MeshProvenance& provenance);

/// Every particle's mesh in the world frame, concatenated: particle p owns the vertices
/// [vertex_begin[p], vertex_begin[p+1]) and the triangles [triangle_begin[p], triangle_begin[p+1]).
/// Triangles index the concatenated vertex array.
struct PackingMesh {
  std::vector<Eigen::Vector3d> vertices;        ///< world frame, m
  std::vector<std::array<int, 3>> triangles;    ///< counter-clockwise seen from outside
  std::vector<std::size_t> vertex_begin;        ///< size() = particles + 1
  std::vector<std::size_t> triangle_begin;      ///< size() = particles + 1
  std::size_t unique_shapes = 0;                ///< distinct semi-axis sets meshed
};

/// Meshes each distinct shape once (options apply to all), then poses a copy per particle.
/// Throws std::invalid_argument if the total vertex count does not fit an int (use a lower
/// resolution) or the resolution is invalid.
[[nodiscard]] PackingMesh make_packing_mesh(const Packing& packing, const MeshOptions& options);

/// Integer code of a shape name as written by write_packing_mesh; `names` accumulates the
/// non-preset names in order of first appearance (codes 5, 6, ...). A preset alias such as
/// "half_dome" maps to the preset's code.
[[nodiscard]] int shape_code(const std::string& name, std::vector<std::string>& names);

struct PackingExportOptions {
  MeshOptions mesh{256, false, true};  ///< per-particle resolution (256 keeps 10^4 particles < 0.1 GB)
  std::vector<std::string> comments;   ///< extra single-line comments (e.g. the command line)
};

struct PackingExportSummary {
  std::size_t particles = 0;
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t unique_shapes = 0;
};

/// Writes the packing's meshes in the world frame with per-particle attributes (see the file
/// comment for what each format can carry). Throws like write_mesh.
PackingExportSummary write_packing_mesh(const std::filesystem::path& file, const Packing& packing, MeshFormat format,
                                        const PackingExportOptions& options = {});

/// What read_mesh_file recovers from a file grainpack wrote (and from simple files of the same
/// formats written by others: OBJ v/f/o lines, binary/ASCII-free PLY with float/double vertices
/// and int/uint face lists, binary STL, VTP with raw appended or ascii arrays).
struct MeshFileData {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  /// Per-triangle attributes by name (VTP cell data, PLY face properties); multi-component VTP
  /// arrays are stored as name_0, name_1, ...
  std::map<std::string, std::vector<double>> cell_data;
  /// OBJ: group name per triangle (empty before the first `o`/`g`); empty for other formats.
  std::vector<std::string> triangle_group;
  /// Header comments (OBJ/PLY), the STL header text, VTP field-data provenance lines.
  std::vector<std::string> comments;
  /// VTP string field data (e.g. "shape_names").
  std::map<std::string, std::vector<std::string>> field_strings;
};

/// Reads a mesh file, format from the extension. STL vertices are welded by exact float32
/// equality so that the result is an indexed mesh. Throws std::runtime_error naming the file and,
/// for text formats, the line on malformed input.
[[nodiscard]] MeshFileData read_mesh_file(const std::filesystem::path& file);

}  // namespace grainpack
