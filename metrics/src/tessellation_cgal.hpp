#pragma once
// Plain interface to the CGAL tessellations (metrics/src/cgal/tessellation_cgal.cpp), so that only
// one translation unit pays CGAL's compile cost and -frounding-math. std::vector in, std::vector out.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace grainpack::detail {

struct CellVolumes {
  std::vector<double> volume;  ///< per primary point / label, m^3; 0 for hidden points
  std::size_t unbounded = 0;   ///< primary cells touching the convex hull (volume set to 0)
  std::size_t hidden = 0;      ///< primary points that are not vertices (hidden weighted points)
};

/// Power (Laguerre) cell volumes of weighted points (weight = radius^2 up to a common constant),
/// non-periodic regular triangulation; volumes for the first n_primary points only (the others are
/// images or mirrors that bound them).
CellVolumes power_cell_volumes(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights,
                               std::size_t n_primary);

/// Power cell volumes in the periodic cube [0, L)^3 with CGAL's periodic regular triangulation.
/// Precondition (checked, throws std::invalid_argument): every point in [0, L)^3 and
/// 0 <= weight < L^2 / 64 (a violation segfaults inside CGAL in Release builds).
CellVolumes periodic_power_cell_volumes(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<double>& weights, double box_length);

/// Volumes of the unions of the Voronoi cells of points with the same label (set-Voronoi
/// approximation). Labels 0..n_labels-1 are measured; any label >= n_labels marks an image or a
/// mirror point (each distinct value is its own body). Only faces between different labels are
/// built.
CellVolumes merged_voronoi_cell_volumes(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<std::uint32_t>& labels, std::uint32_t n_labels);

}  // namespace grainpack::detail
