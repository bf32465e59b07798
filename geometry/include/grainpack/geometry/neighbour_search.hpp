#pragma once
/// @file
/// Broad phase: candidate pairs of bounding spheres, for polydisperse particles (bounding-radius
/// ratio up to 12.5) in open, walled or periodic domains. Every generator and metric finds its
/// neighbours through this one interface, so that a distributed (MPI domain-decomposed)
/// implementation can replace it later without touching the physics.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace grainpack {

/// A pair whose bounding spheres (inflated by the margin) overlap. i < j.
/// `shift` is the periodic image offset to add to particle j's position (zero if not periodic).
struct CandidatePair {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
};

class NeighbourSearch {
 public:
  virtual ~NeighbourSearch() = default;
  /// (Re)builds the structure for spheres (centres, radii) in the domain. Periodic axes of the
  /// domain are honoured with the minimum image (requires 2 * (max radius + margin) < box length).
  virtual void build(std::span<const Eigen::Vector3d> centres, std::span<const double> radii, const Domain& domain,
                     double margin) = 0;
  /// All pairs with |c_i - c_j - shift| < r_i + r_j + 2 margin, i < j, in a deterministic order
  /// (sorted by i, then j). Appends to `out` after clearing it.
  virtual void candidate_pairs(std::vector<CandidatePair>& out) const = 0;
  /// Indices of spheres whose inflated bounding sphere overlaps the given sphere (for queries of
  /// one particle or a test sphere), with their shifts: |centre - c_j - shift| < radius + r_j + margin.
  /// In the results i and j both hold the found index j; sorted by j.
  virtual void query(const Eigen::Vector3d& centre, double radius, std::vector<CandidatePair>& out) const = 0;
  /// OpenMP threads used by build()/candidate_pairs(); 0 (the default) = the OpenMP default.
  /// The output never depends on it.
  virtual void set_threads(int threads) { (void)threads; }
};

/// The default implementation: a hierarchy of uniform cell grids, one level per factor-of-two
/// band of radii, so that a few large particles do not force huge cells on the many small ones.
std::unique_ptr<NeighbourSearch> make_cell_hierarchy_search();

}  // namespace grainpack
