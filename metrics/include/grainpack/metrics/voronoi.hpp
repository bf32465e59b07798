#pragma once
/// @file
/// Voronoi local packing fraction phi_l,i = V_particle,i / V_cell,i (ALGORITHMS §7), from CGAL.
///
///  * Spheres: Laguerre (power, radical) cells, the tessellation whose face between i and j is the
///    plane |x - x_i|^2 - R_i^2 = |x - x_j|^2 - R_j^2. Periodic cubes use CGAL's periodic regular
///    triangulation (if enabled, N >= 1000) when its precondition holds (weights below L^2/64; since adding a constant to
///    every weight does not change the diagram, the weights are R^2 - R_min^2); otherwise, or for a
///    non-cubic box, the non-periodic regular triangulation of the particles plus the periodic
///    images within a band of the faces (the band is widened until the cells tile the box).
///  * Ellipsoids and poly-ellipsoids: set-Voronoi (cells of all points closer to a particle's
///    surface than to any other), approximated by the ordinary Voronoi diagram of points sampled
///    on each surface, the cells of one particle's points merged (Schaller et al. 2013). Only the
///    faces between points of different particles are built: the merged cell's volume is the
///    divergence-theorem sum over them. It converges to the exact set-Voronoi cell as the point
///    count grows (docs/metrics.md gives the measured error per points per particle).
///  * Walls (box containers, floor, bed top): the points are mirrored across each plane, which
///    makes the plane a cell face exactly (the bisector of a point and its mirror image) and cannot
///    change any cell inside the domain. Cylinder walls are mirrored across the tangent plane at
///    the nearest wall point, an approximation near the wall: exclude a wall band (mask) there.
/// Global identity: sum_i V_p,i / sum_i V_cell,i = phi of the tessellated volume, i.e. the
/// harmonic mean of phi_l weighted by particle volume, not the arithmetic mean.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace grainpack {

struct VoronoiOptions {
  enum class Method : unsigned char { automatic, laguerre, set_voronoi };
  /// automatic: Laguerre if every particle is a sphere, set-Voronoi otherwise.
  Method method = Method::automatic;
  /// Set-Voronoi surface points per particle (quasi-uniform: Fibonacci directions mapped onto the
  /// surface). 400 gives a local-phi error of order 1e-3 (docs/metrics.md).
  int points_per_particle = 400;
  /// Use CGAL's periodic regular triangulation (guarded) for periodic cubes with >= 1000 spheres.
  /// Off by default: measured 7.7 s against 2.1 s for the image path at 97 556 spheres
  /// (docs/metrics.md), and ~25 s on small degenerate lattices.
  bool allow_periodic_triangulation = false;
};

struct LocalPackingFraction {
  std::vector<double> cell_volume;  ///< per particle, m^3 (0 for a hidden point: overlapping spheres)
  std::vector<double> local_phi;    ///< V_p / V_cell (0 when the cell is empty)
  double mean = 0.0;                ///< arithmetic mean of local_phi (over the mask)
  double std = 0.0;                 ///< standard deviation
  double global_phi = 0.0;          ///< sum V_p / sum V_cell (over the mask): harmonic identity
  double total_cell_volume = 0.0;   ///< all particles, m^3
  double tessellated_volume = 0.0;  ///< the domain volume the cells should tile (0 if open), m^3
  std::size_t hidden = 0;           ///< particles without a cell
  std::string method;               ///< "laguerre-periodic-cgal", "laguerre-images-cgal", "set-voronoi-cgal"
  int points_per_particle = 0;      ///< set-Voronoi only
  std::size_t points = 0;           ///< points triangulated (incl. images and mirrors)
};

/// Throws std::invalid_argument for an unbounded domain (cells would be infinite), std::runtime_error
/// if the tessellation fails to tile the domain.
LocalPackingFraction local_packing_fraction(const Packing& packing, const VoronoiOptions& options = {},
                                            const std::vector<bool>* mask = nullptr);

/// Surface sample points of a posed shape: n quasi-uniform points (world frame).
std::vector<Eigen::Vector3d> surface_points(const PolyEllipsoid& shape, const Pose& pose, int n);

/// Recomputes mean / std / global_phi of `result` over `mask` (all particles when nullptr).
void summarise_local_packing_fraction(const Packing& packing, LocalPackingFraction& result,
                                      const std::vector<bool>* mask);

}  // namespace grainpack
