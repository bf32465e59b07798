#pragma once
// Plain interface to the OpenVDB translation unit (metrics/src/vdb/voxel_vdb.cpp).

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace grainpack::detail {

struct VoxelParticle {
  PolyEllipsoid shape;
  Pose pose;
  float value = 0.0f;  ///< painted into the second grid (local packing fraction)
};

struct VoxelGridRequest {
  double voxel_size = 0.0;
  int boundary_samples = 4;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< a voxel corner (aligns voxels with a region)
  bool paint_values = false;
};

/// Sum over voxels of occupancy x (overlap of the voxel with the box [lo, hi]) x h^3, m^3; for a
/// cylinder (radius > 0) the voxel centre decides. active receives the active voxel count.
double voxel_solid_volume(const std::vector<VoxelParticle>& particles, const VoxelGridRequest& request,
                          const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double cyl_x, double cyl_y,
                          double cyl_radius, std::size_t& active);

/// Builds the grids and writes them to `file`. Returns the active voxel count of the occupancy.
std::size_t voxel_write(const std::string& file, const std::vector<VoxelParticle>& particles,
                        const VoxelGridRequest& request);

double voxel_read_occupancy_volume(const std::string& file);

}  // namespace grainpack::detail
