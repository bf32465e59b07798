#pragma once
// Synthetic packings for the metrics benchmarks (deterministic, seed given): metrics cost depends
// on the particle count, the neighbour count and the shape, not on how the packing was made.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cmath>
#include <random>

namespace grainpack::bench {

/// n^3 FCC cells (4 n^3 spheres) in a periodic cube, radii shrunk by up to `shrink` (relative) at
/// random and centres jittered by up to `jitter` of the radius: ~12 near neighbours each, some
/// touching, the rest at gaps up to ~2 shrink.
inline Packing fcc_spheres(int n, double shrink, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing p;
  const double a = 1.0;
  const double r0 = 0.5 * a / std::sqrt(2.0);
  const Eigen::Vector3d basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  p.reserve(std::size_t(4) * n * n * n);
  std::int64_t id = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          const double r = r0 * (1.0 - shrink * u(rng));
          const double room = r0 - r;  // jitter within the shrinkage keeps them apart
          const Eigen::Vector3d x = a * (Eigen::Vector3d(i, j, k) + b + Eigen::Vector3d::Constant(0.25)) +
                                    jitter * room * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
          p.add(id++, "sphere", PolyEllipsoid::sphere(r), Pose(x, Eigen::Quaterniond::Identity()));
        }
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(n * a));
  return p;
}

/// Randomly oriented copies of `shape` on a jittered simple-cubic lattice in a periodic cube.
inline Packing jittered_shapes(const PolyEllipsoid& shape, int n_side, double spacing, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing p;
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(n_side * spacing));
  p.reserve(std::size_t(n_side) * n_side * n_side);
  std::int64_t id = 0;
  for (int i = 0; i < n_side; ++i)
    for (int j = 0; j < n_side; ++j)
      for (int k = 0; k < n_side; ++k) {
        const Eigen::Vector3d x = spacing * (Eigen::Vector3d(i, j, k) + Eigen::Vector3d::Constant(0.5)) +
                                  jitter * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
        p.add(id++, "custom", shape, Pose(x, uniform_quaternion(u(rng), u(rng), u(rng))));
      }
  return p;
}

}  // namespace grainpack::bench
