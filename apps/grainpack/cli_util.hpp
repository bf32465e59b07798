#pragma once
// Small helpers shared by the grainpack subcommands: shape and size arguments, positive
// numbers, output-file extensions. Every helper reports bad input as UsageError (exit code 2,
// one line naming the option).

#include "commands.hpp"

#include "grainpack/geometry/mesh_io.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace grainpack::cli {

/// A --shape argument resolved against --size: the preset's canonical name (or "custom" for six
/// ratios) and the scaled shape.
struct ShapeArgument {
  std::string name;
  PolyEllipsoid shape;
};

/// Throws UsageError unless `value` is finite and > 0. `option` names the flag ("--size").
inline void require_positive(double value, const std::string& option) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw UsageError(option + ": expected a positive number, got " + std::to_string(value));
  }
}

/// A shape selection without a size: the preset's canonical name (or "custom" for six ratios)
/// and the ratios a1+,a1-,a2+,a2-,a3+,a3- (fractions of the major semi-length, the largest 1).
struct ShapeSelection {
  std::string name;
  SemiAxes ratios;
};

/// Parses "NAME" (preset) or "a1+,a1-,a2+,a2-,a3+,a3-" (ratios, scaled so the largest is 1), the
/// one shape-selection rule of every subcommand (--shape of assemble / pack dem, each item of
/// study --shapes). Bad text: UsageError "<option>: <reason>".
inline ShapeSelection parse_shape_selection(const std::string& text, const std::string& option = "--shape") {
  std::string name = "custom";
  try {
    name = shape_preset(text).name;
  } catch (const std::invalid_argument&) {
    // not a preset name: six ratios, checked below
  }
  try {
    return {name, parse_shape_ratios(text)};
  } catch (const std::invalid_argument& e) {
    throw UsageError(option + ": " + e.what());
  }
}

/// parse_shape_selection scaled so that the major semi-length is `size` (m).
inline ShapeArgument parse_shape_argument(const std::string& text, double size, const std::string& option = "--shape") {
  require_positive(size, "--size");
  ShapeSelection s = parse_shape_selection(text, option);
  try {
    return {std::move(s.name), scaled_shape(s.ratios, size)};
  } catch (const std::invalid_argument& e) {
    throw UsageError(option + ": " + e.what());
  }
}

/// Throws UsageError unless `resolution` is a valid mesh vertex count (>= 12).
inline void require_mesh_resolution(int resolution, const std::string& option = "--resolution") {
  if (resolution < 12) {
    throw UsageError(option + ": a mesh needs at least 12 vertices, got " + std::to_string(resolution));
  }
}

/// The mesh format named by the output file's extension; UsageError if it names none.
inline MeshFormat output_mesh_format(const std::filesystem::path& output, const std::string& option = "--output") {
  const std::optional<MeshFormat> f = mesh_format_from_extension(output);
  if (!f) {
    throw UsageError(option + ": '" + output.string() + "' has extension '" + output.extension().string() +
                     "', expected .obj, .ply, .stl or .vtp");
  }
  return *f;
}

/// Throws UsageError unless the output file's extension is one of `extensions` (each with the
/// leading dot, compared case-insensitively).
inline void require_extension(const std::filesystem::path& output, std::initializer_list<std::string_view> extensions,
                              const std::string& option = "--output") {
  std::string ext = output.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::string list;
  for (const auto e : extensions) {
    if (ext == e) return;
    list += (list.empty() ? "" : ", ") + std::string(e);
  }
  throw UsageError(option + ": '" + output.string() + "' must end in " + list);
}

/// Throws UsageError unless the output file's directory exists (so the failure is a clear usage
/// line instead of an I/O error after the work is done).
inline void require_output_directory(const std::filesystem::path& output, const std::string& option = "--output") {
  const std::filesystem::path dir = output.has_parent_path() ? output.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir)) {
    throw UsageError(option + ": directory '" + dir.string() + "' does not exist");
  }
}

}  // namespace grainpack::cli
