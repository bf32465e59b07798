#include "grainpack/metrics/voxel_fields.hpp"

#include "shape_extent.hpp"
#include "voxel_vdb.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace grainpack {
namespace {

double default_voxel_size(const Packing& packing, const VoxelOptions& options) {
  if (options.voxel_size > 0.0) return options.voxel_size;
  if (options.voxel_size < 0.0) throw std::invalid_argument("voxel fields: voxel_size must be >= 0");
  double amin = std::numeric_limits<double>::infinity();
  for (const auto& s : packing.shapes) amin = std::min(amin, s.min_semi_axis());
  if (!std::isfinite(amin)) throw std::invalid_argument("voxel fields: empty packing");
  return amin / 8.0;
}

/// The particles and their periodic images (only images whose extent enters the domain box).
std::vector<detail::VoxelParticle> with_images(const Packing& packing, const std::vector<double>* values) {
  std::vector<detail::VoxelParticle> out;
  out.reserve(packing.size());
  const auto shifts = detail::periodic_shifts(packing.domain);
  const Domain& d = packing.domain;
  for (std::size_t i = 0; i < packing.size(); ++i)
    for (const auto& sh : shifts) {
      const Pose pose(packing.poses[i].position + sh, packing.poses[i].orientation);
      if (sh.squaredNorm() > 0.0) {
        const auto [lo, hi] = detail::world_extent(packing.shapes[i], pose);
        bool enters = true;
        for (int a = 0; a < 3; ++a)
          if (d.is_periodic(a) && (hi[a] <= d.lower[a] || lo[a] >= d.upper[a])) enters = false;
        if (!enters) continue;
      }
      out.push_back({packing.shapes[i], pose, values ? float((*values)[i]) : 0.0f});
    }
  return out;
}

}  // namespace

VoxelPackingFraction voxel_packing_fraction(const Packing& packing, const Region& region, const VoxelOptions& options) {
  region.validate();
  detail::VoxelGridRequest req;
  req.voxel_size = default_voxel_size(packing, options);
  req.boundary_samples = options.boundary_samples;
  req.origin = region.lower;  // voxel faces on the region's lower faces
  const auto particles = with_images(packing, nullptr);
  VoxelPackingFraction r;
  r.voxel_size = req.voxel_size;
  r.solid_volume = detail::voxel_solid_volume(particles, req, region.lower, region.upper, region.axis_x, region.axis_y,
                                              region.kind == Region::Kind::cylinder ? region.radius : 0.0,
                                              r.active_voxels);
  r.packing_fraction = r.solid_volume / region.volume();
  return r;
}

std::size_t write_voxel_fields(const std::filesystem::path& file, const Packing& packing, const VoxelOptions& options,
                               const std::vector<double>* local_phi) {
  if (local_phi && local_phi->size() != packing.size())
    throw std::invalid_argument("write_voxel_fields: local_phi has " + std::to_string(local_phi->size()) +
                                " values for " + std::to_string(packing.size()) + " particles");
  detail::VoxelGridRequest req;
  req.voxel_size = default_voxel_size(packing, options);
  req.boundary_samples = options.boundary_samples;
  req.origin = packing.domain.lower;
  req.paint_values = local_phi != nullptr;
  return detail::voxel_write(file.string(), with_images(packing, local_phi), req);
}

double read_voxel_occupancy_volume(const std::filesystem::path& file) {
  return detail::voxel_read_occupancy_volume(file.string());
}

}  // namespace grainpack
