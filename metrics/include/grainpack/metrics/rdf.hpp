#pragma once
/// @file
/// Radial distribution function g(r) of particle centroids.
///
/// Periodic boxes: minimum image, every particle is a reference, g = n(r) / (N rho V_shell(r)).
/// Walled or open domains: only reference particles whose centroid lies in the measurement region
/// eroded by r_max count (their whole shell of radius r_max lies in the region, so no shell
/// correction is needed), their neighbours are all particles; rho is the centroid density of the
/// eroded region. This is the unbiased "guard zone" estimator.
///
/// Normalised by radii (polydisperse packings): the distance of each pair is x = r / (R_i + R_j)
/// with R the volume-equivalent radius, so the contact peak sits at x = 1 for every size; the ideal
/// gas count of pair (i, j) in a bin [x, x + dx] is rho (4 pi / 3)((x+dx)^3 - x^3)(R_i + R_j)^3, so
/// g(x) = n(x) / (N_ref rho (4 pi / 3)((x+dx)^3 - x^3) <(R_i + R_j)^3>), the mean over reference i
/// and all j (exact from the first three moments of R).

#include "grainpack/geometry/packing.hpp"
#include "grainpack/metrics/region.hpp"

#include <cstddef>
#include <optional>
#include <vector>

namespace grainpack {

struct RdfOptions {
  /// Largest distance: metres for the plain g(r); in units of R_i + R_j when normalise_by_radii.
  /// 0 picks 3 mean diameters (plain) or 3 (normalised), limited to half the shortest periodic
  /// length.
  double r_max = 0.0;
  int bins = 250;
  bool normalise_by_radii = false;
  /// Measurement region for non-periodic domains (default: domain_region(packing)).
  std::optional<Region> region;
};

struct Rdf {
  std::vector<double> r;  ///< bin centres (m, or units of R_i + R_j when normalised)
  std::vector<double> g;
  bool normalised = false;
  double r_max = 0.0;
  std::size_t reference_particles = 0;
  double number_density = 0.0;  ///< 1/m^3
};

/// Throws std::invalid_argument for bins < 1, r_max < 0, or an eroded region with no centroid.
Rdf radial_distribution(const Packing& packing, const RdfOptions& options = {});

/// Position of the largest g within [r_lo, r_hi] (bin centre), for peak checks.
double rdf_peak(const Rdf& rdf, double r_lo, double r_hi);

}  // namespace grainpack
