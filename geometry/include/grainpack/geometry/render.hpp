#pragma once
/// @file
/// A small software renderer for packings: convex meshes rasterised with a z-buffer, Lambert
/// shading, orthographic camera, written as PNG. It exists so that a report can show each packing
/// without ParaView; for publication-quality images export a .vtp (mesh_io.hpp) instead.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <vector>

namespace grainpack {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major, top row first, 3 bytes per pixel
};

struct RenderOptions {
  int width = 800;                 ///< pixels
  int height = 600;                ///< pixels
  int mesh_vertices = 162;         ///< per particle; meshes are built once per distinct shape ratio
  /// Direction the camera looks along (world frame, need not be unit). Default: from above a corner.
  Eigen::Vector3d view_direction = Eigen::Vector3d(-1.0, -0.6, -0.7);
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  /// Fraction of the image left empty around the packing's bounding box.
  double margin = 0.05;
  enum class ColourBy : unsigned char { size, shape, id } colour_by = ColourBy::size;
};

/// Renders every particle. Throws std::invalid_argument for a non-positive image size.
RgbImage render_packing(const Packing& packing, const RenderOptions& options = {});

/// Writes an 8-bit RGB PNG (stored, uncompressed deflate blocks: no zlib needed) atomically.
void write_png(const std::filesystem::path& file, const RgbImage& image);

}  // namespace grainpack
