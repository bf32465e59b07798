#pragma once
// Packings for the metrics benchmarks (deterministic, seed given). Metrics cost depends on the
// particle count, the neighbour count and the shape, not on how the packing was made, so the
// benchmarks use the known-answer lattices of the metrics tests (one copy: tests/metrics/lattices.hpp),
// perturbed, and for non-spherical shapes linearly stretched into dense packings of the spec's
// presets.

#include "grainpack/geometry/packing.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include "../tests/metrics/lattices.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <string>

namespace grainpack::bench {

/// n^3 FCC cells (4 n^3 spheres) in a periodic cube, radii shrunk by up to `shrink` (relative) at
/// random and centres jittered by up to `jitter` of the freed room: ~12 near neighbours each, some
/// touching, the rest at gaps up to ~2 shrink.
inline Packing fcc_spheres(int n, double shrink, double jitter, unsigned seed) {
  test::LatticeOptions o;
  o.shrink = shrink;
  o.jitter = jitter;
  o.seed = seed;
  return test::lattice_packing(test::Lattice::fcc, n, o);
}

/// The same perturbed FCC mapped to a dense packing of one shape preset (sphere, prolate, oblate,
/// carrot, half-dome) or six ratios: the FCC is stretched so each sphere becomes the preset's
/// circumscribing ellipsoid (semi-axes max(a_k+, a_k-)), which is then replaced by the preset itself
/// (inscribed, so the bodies stay disjoint). All bodies are aligned; 4 n^3 particles at packing
/// fraction 0.7405 (1 - shrink)^3 times the preset's volume / its ellipsoid's. Prolate and oblate
/// keep the 12 FCC contacts per particle (at shrink 0); carrot and half-dome keep those through full
/// octants.
inline Packing fcc_shapes(const std::string& shape, int n, double shrink, double jitter, unsigned seed) {
  const SemiAxes ratios = parse_shape_ratios(shape);
  Eigen::Vector3d e;
  for (int k = 0; k < 3; ++k) e[k] = std::max(ratios[2 * k], ratios[2 * k + 1]);
  test::LatticeOptions o;
  o.shrink = shrink;
  o.jitter = jitter;
  o.seed = seed;
  o.stretch = e / e.minCoeff();
  for (int q = 0; q < 6; ++q) o.fill[q] = ratios[q] / e[q / 2];
  return test::lattice_packing(test::Lattice::fcc, n, o);
}

/// Randomly oriented copies of `shape` on a jittered simple-cubic lattice in a periodic cube.
inline Packing jittered_shapes(const PolyEllipsoid& shape, int n_side, double spacing, double jitter, unsigned seed) {
  return test::jittered_particles(shape, n_side, spacing, jitter, seed);
}

}  // namespace grainpack::bench
