#pragma once
// Known-answer packings for the metrics tests and benchmarks (bench/metrics_common.hpp includes
// this header, so there is one copy): cubic lattices of touching spheres in periodic boxes, their
// perturbed and linearly stretched forms (ellipsoids, poly-ellipsoids), and random non-overlapping
// configurations.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <algorithm>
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

/// How lattice_packing perturbs and maps the lattice of touching spheres.
struct LatticeOptions {
  double a = 1.0;         ///< lattice constant of the sphere lattice, m
  double offset = 0.25;   ///< shift of every centre, units of a (keeps centres off the faces)
  double shrink = 0.0;    ///< each sphere radius is shrunk by a random fraction in [0, shrink]
  /// Each centre moves by jitter * (r0 - r) * U(-1/2, 1/2) per axis: with jitter <= 1 it stays
  /// inside the room its shrinkage freed, so the spheres stay disjoint.
  double jitter = 0.0;
  unsigned seed = 1;
  /// The whole packing (centres, bodies and the periodic box) is mapped by diag(stretch). A linear
  /// map keeps disjoint bodies disjoint and touching bodies touching, so spheres become axis-aligned
  /// ellipsoids with semi-axes r stretch_k, the contact graph and the packing fraction unchanged.
  Eigen::Vector3d stretch = Eigen::Vector3d::Ones();
  /// Each ellipsoid is replaced by the poly-ellipsoid with semi-axes fill (a1+, a1-, a2+, a2-, a3+,
  /// a3-) times its own (each <= 1): every octant lies inside the ellipsoid's octant, so the bodies
  /// stay disjoint; contacts through a full octant survive, the others open into gaps.
  SemiAxes fill = {1, 1, 1, 1, 1, 1};
};

/// n^3 conventional cells of touching spheres (radius = half the nearest distance) in a periodic
/// cube of side n a (box n a stretch_k with a stretch), perturbed and mapped by `o`. The defaults
/// give the exact lattice: Z = 12/8/6 and phi = pi sqrt(2)/6, pi sqrt(3)/8, pi/6 for fcc/bcc/sc.
inline Packing lattice_packing(Lattice l, int n, const LatticeOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing p;
  const double r0 = 0.5 * nearest_distance(l) * o.a;
  const auto basis = lattice_basis(l);
  const bool sphere = o.stretch.isApprox(Eigen::Vector3d::Ones(), 0.0) &&
                      std::all_of(o.fill.begin(), o.fill.end(), [](double f) { return f == 1.0; });
  p.reserve(std::size_t(n) * n * n * basis.size());
  std::int64_t id = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          const double r = r0 * (1.0 - o.shrink * u(rng));
          const double room = r0 - r;
          Eigen::Vector3d x = o.a * (Eigen::Vector3d(i, j, k) + b + Eigen::Vector3d::Constant(o.offset));
          if (o.jitter > 0.0) x += o.jitter * room * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
          x = x.cwiseProduct(o.stretch);
          if (sphere) {
            p.add(id++, "sphere", PolyEllipsoid::sphere(r), Pose(x, Eigen::Quaterniond::Identity()));
          } else {
            SemiAxes s;
            for (int q = 0; q < 6; ++q) s[q] = r * o.stretch[q / 2] * o.fill[q];
            p.add(id++, "custom", PolyEllipsoid(s), Pose(x, Eigen::Quaterniond::Identity()));
          }
        }
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(n * o.a).cwiseProduct(o.stretch));
  return p;
}

/// The exact lattice of touching spheres, lattice constant a, centres shifted by `offset` (units of a).
inline Packing lattice_packing(Lattice l, int n, double a = 1.0, double offset = 0.25) {
  LatticeOptions o;
  o.a = a;
  o.offset = offset;
  return lattice_packing(l, n, o);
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

}  // namespace grainpack::test
