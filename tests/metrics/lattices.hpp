#pragma once
// Known-answer packings for the metrics tests: cubic lattices of touching spheres in periodic
// boxes, and random non-overlapping configurations.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace grainpack::test {

enum class Lattice { sc, bcc, fcc };

/// Basis of the conventional cubic cell (units of the lattice constant).
inline std::vector<Eigen::Vector3d> lattice_basis(Lattice l) {
  switch (l) {
    case Lattice::sc:
      return {{0, 0, 0}};
    case Lattice::bcc:
      return {{0, 0, 0}, {0.5, 0.5, 0.5}};
    case Lattice::fcc:
    default:
      return {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  }
}

/// Nearest-neighbour distance in units of the lattice constant.
inline double nearest_distance(Lattice l) {
  switch (l) {
    case Lattice::sc:
      return 1.0;
    case Lattice::bcc:
      return std::sqrt(3.0) / 2.0;
    case Lattice::fcc:
    default:
      return 1.0 / std::sqrt(2.0);
  }
}

/// n^3 conventional cells of touching spheres (radius = half the nearest distance) in a periodic
/// cube of side n a, shifted by `offset` (in units of a) so no centre sits on a face.
inline Packing lattice_packing(Lattice l, int n, double a = 1.0, double offset = 0.25) {
  Packing p;
  const double r = 0.5 * nearest_distance(l) * a;
  const auto basis = lattice_basis(l);
  std::int64_t id = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          const Eigen::Vector3d x = a * (Eigen::Vector3d(i, j, k) + b + Eigen::Vector3d::Constant(offset));
          p.add(id++, "sphere", PolyEllipsoid::sphere(r), Pose(x, Eigen::Quaterniond::Identity()));
        }
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(n * a));
  return p;
}

/// Random sequential addition of non-overlapping spheres, radii uniform in [r_lo, r_hi], in a
/// periodic cube of side L (brute force; for small test sizes).
inline Packing rsa_spheres(int n, double L, double r_lo, double r_hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing p;
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(L));
  std::vector<Eigen::Vector3d> xs;
  std::vector<double> rs;
  int attempts = 0;
  while (int(xs.size()) < n && attempts < 1000000) {
    ++attempts;
    const double r = r_lo + (r_hi - r_lo) * u(rng);
    const Eigen::Vector3d x(L * u(rng), L * u(rng), L * u(rng));
    bool ok = true;
    for (std::size_t k = 0; k < xs.size() && ok; ++k) {
      Eigen::Vector3d d = x - xs[k];
      for (int a = 0; a < 3; ++a) d[a] -= L * std::round(d[a] / L);
      ok = d.norm() > r + rs[k];
    }
    if (!ok) continue;
    xs.push_back(x);
    rs.push_back(r);
    p.add(std::int64_t(xs.size() - 1), "sphere", PolyEllipsoid::sphere(r), Pose(x, Eigen::Quaterniond::Identity()));
  }
  return p;
}

/// Randomly oriented copies of `shape` on a jittered simple-cubic lattice with spacing large
/// enough that bounding spheres never overlap, in a periodic cube.
inline Packing jittered_particles(const PolyEllipsoid& shape, int n_side, double spacing, double jitter,
                                  unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing p;
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(n_side * spacing));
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

}  // namespace grainpack::test
