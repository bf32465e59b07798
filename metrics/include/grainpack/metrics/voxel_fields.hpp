#pragma once
/// @file
/// Voxel fields with OpenVDB: the particle occupancy (solid fraction per voxel, a fog volume for
/// Blender or Houdini) and the local packing fraction painted on each particle's voxels, written as
/// .vdb, plus a voxel packing fraction of a region that cross-checks the exact one.
///
/// Occupancy is analytic per voxel, not through a mesh (ECOSYSTEM §5: meshToLevelSet +
/// levelSetVolume needs a_min/h >= 16 for 1e-3): with u the octant-wise scaled body coordinate
/// (|u| = 1 on the surface), a voxel of half-diagonal delta is fully inside when
/// a_min (1 - |u|) > delta and fully outside when a_min (|u| - 1) > delta at its centre (the map
/// x -> u has Lipschitz constant 1/a_min, so these are certain); only the remaining boundary voxels
/// are sub-sampled with boundary_samples^3 points. Error: O(h / (a_min boundary_samples^2)) of the
/// particle volume (measured in docs/metrics.md).

#include "grainpack/geometry/packing.hpp"
#include "grainpack/metrics/region.hpp"

#include <cstddef>
#include <filesystem>
#include <vector>

namespace grainpack {

struct VoxelOptions {
  /// Voxel edge, m. 0 picks (smallest minimum semi-axis) / 8.
  double voxel_size = 0.0;
  /// Sub-samples per axis on boundary voxels (>= 1).
  int boundary_samples = 4;
};

struct VoxelPackingFraction {
  double packing_fraction = 0.0;
  double solid_volume = 0.0;  ///< m^3
  double voxel_size = 0.0;    ///< m
  std::size_t active_voxels = 0;
};

/// Packing fraction of a region from the occupancy grid (voxels cut by the region boundary count
/// with their overlap volume; cylinder regions by voxel centre). Periodic images included.
VoxelPackingFraction voxel_packing_fraction(const Packing& packing, const Region& region,
                                            const VoxelOptions& options = {});

/// Writes `file` (.vdb) with a FloatGrid "occupancy" (fog volume, class GRID_FOG_VOLUME) and, if
/// local_phi is given (one value per particle), a FloatGrid "local_packing_fraction" holding each
/// particle's value on the voxels it occupies by more than half. Returns the active voxel count.
std::size_t write_voxel_fields(const std::filesystem::path& file, const Packing& packing,
                               const VoxelOptions& options = {}, const std::vector<double>* local_phi = nullptr);

/// Reads back the occupancy grid of a .vdb written above and sums it (m^3), for round-trip checks.
double read_voxel_occupancy_volume(const std::filesystem::path& file);

}  // namespace grainpack
