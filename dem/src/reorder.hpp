#pragma once
// Internal: spatial re-sorting of the flat particle arrays of a DemState.
//
// Why: the pair loop reads x, v, w of both particles of every candidate pair and writes f, tq of
// both. In input order (the peer assembly is random sequential addition, largest sphere first)
// the partners of a particle are scattered over the whole arrays, so beyond a few thousand
// particles nearly every partner access misses the L1/L2 caches. In Morton (Z-curve) order of a
// grid of about one particle diameter, neighbours in space are neighbours in memory, and the
// candidate pairs (sorted by (i, j)) walk the arrays almost sequentially. Deposition moves the
// particles by many diameters, so the order is refreshed every few neighbour-list rebuilds.
//
// Determinism: the order depends only on the positions (ties broken by the current index), so a
// run stays bitwise reproducible for a given seed and thread count.

#include "dem_state.hpp"

#include <cstdint>
#include <vector>

namespace grainpack::detail {

/// Implemented by the steppers that keep per-particle data of their own (derived from the state
/// at the last neighbour-list build): told when the particle arrays were permuted.
class PermutationListener {
 public:
  virtual ~PermutationListener() = default;
  virtual void particles_permuted() = 0;
};

/// Z-curve order of the centroids on a grid of cell size `cell` (m, > 0): order[k] = current
/// index of the particle that goes to slot k.
std::vector<std::uint32_t> morton_order(const std::vector<Eigen::Vector3d>& x, double cell);

/// Moves every per-particle array of `s` (constants, dynamics, wall histories, positions at the
/// last build) into the new order (order[k] = current index of new slot k), renumbers the
/// candidate pairs with their tangential history, warm-start normals and periodic shifts (a
/// pair whose ends swap gets its history, normal and shift negated: all are oriented from the
/// lower to the higher index) and re-sorts them by (i, j). Marks the neighbour list for a
/// rebuild. `slot` (external index -> slot) is updated to follow the particles.
void permute_particles(DemState& s, const std::vector<std::uint32_t>& order, std::vector<std::uint32_t>& slot);

}  // namespace grainpack::detail
