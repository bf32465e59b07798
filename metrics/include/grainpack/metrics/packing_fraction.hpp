#pragma once
/// @file
/// Packing fraction of a region, exact for particles cut by the region boundary.
///
/// Method. A particle whose exact axis-aligned extent (from the support function) lies inside the
/// region counts fully, one that misses it counts zero. A cut particle is integrated in its body
/// frame: each of the eight octants of a poly-ellipsoid is the linear image x = c + R diag(a) u of
/// an octant of the unit ball, so along a ray u = r w (|w| = 1) the world point is linear in r and
/// the part of the ray inside a convex region is an interval [r_lo, r_hi] in closed form (slab
/// clipping for boxes, a quadratic for cylinders). The octant volume inside the region is then
///     V = a1 a2 a3 * integral over the octant's directions of (r_hi^3 - r_lo^3) / 3 dOmega,
/// a two-dimensional integral evaluated by adaptive Gauss-Legendre cubature (Duffy map of the
/// octant triangle onto the unit square) to a relative tolerance of the particle volume. The
/// integrand is continuous with kinks where the region boundary enters, which the adaptivity
/// resolves; the reported error bound is the sum of the accepted |coarse - fine| differences.
/// Fast paths, exact to round-off: a sphere or ellipsoid cut by a single plane (a spherical cap
/// after the affine map), used for boxes cut by one face and for slabs of the profile phi(z).
///
/// Periodic domains: particles crossing a periodic face are counted through their images.

#include "grainpack/geometry/packing.hpp"
#include "grainpack/metrics/region.hpp"

#include <cstddef>
#include <vector>

namespace grainpack {

struct PackingFractionOptions {
  /// Target relative error of each cut particle's volume inside the region (relative to that
  /// particle's volume). 1e-9 costs ~1e3 cubature cells per cut particle.
  double relative_tolerance = 1e-9;
};

struct PackingFractionResult {
  double packing_fraction = 0.0;   ///< solid_volume / region_volume
  double solid_volume = 0.0;       ///< m^3 of particle material inside the region
  double region_volume = 0.0;      ///< m^3
  std::size_t particles_inside = 0;  ///< fully inside
  std::size_t particles_cut = 0;     ///< cut by the region boundary (incl. periodic images)
  double error_bound = 0.0;        ///< estimated absolute error of solid_volume, m^3
};

/// Packing fraction of `region`. Pure; OpenMP-parallel over particles (deterministic reduction).
PackingFractionResult packing_fraction(const Packing& packing, const Region& region,
                                       const PackingFractionOptions& options = {});

/// Volume (m^3) of one posed particle inside a region (no periodic images). `error` (optional)
/// receives the estimated absolute error.
double particle_volume_in_region(const PolyEllipsoid& shape, const Pose& pose, const Region& region,
                                 const PackingFractionOptions& options = {}, double* error = nullptr);

/// Closed form: volume of the cap of height h (0 <= h <= 2r) of a sphere of radius r,
/// pi h^2 (3r - h) / 3.
double sphere_cap_volume(double radius, double height);

/// Volume of a posed particle below the plane z = height (m^3). Exact (closed form) for spheres and
/// ellipsoids, adaptive cubature for poly-ellipsoids.
double particle_volume_below(const PolyEllipsoid& shape, const Pose& pose, double height,
                             const PackingFractionOptions& options = {});

/// Vertical profile phi(z): the region's z range is cut into `bins` slabs of equal height and the
/// packing fraction of each slab (region restricted to that slab) is computed exactly as above.
struct PackingFractionProfile {
  std::vector<double> z;    ///< slab centres, m
  std::vector<double> phi;  ///< packing fraction per slab
  double bin_height = 0.0;  ///< m
};
PackingFractionProfile packing_fraction_profile(const Packing& packing, const Region& region, int bins,
                                                const PackingFractionOptions& options = {});

}  // namespace grainpack
