#pragma once
// Helpers for the DEM tests: small scenes built in code.

#include "grainpack/dem/simulation.hpp"

#include <cmath>
#include <numbers>

namespace grainpack::test {

/// A scene with only the listed effects switched on, E = 1e7 Pa (soft: contact durations of
/// ~0.1-0.2 s for metre-sized bodies, so a few hundred steps resolve an impact).
inline DemScene bare_scene(bool gravity, bool damping, bool friction, bool walls) {
  DemScene s;
  s.effects = DemEffects{gravity, true, damping, friction, false, walls};
  s.material.young = 1.0e7;
  s.material.poisson = 0.3;
  s.material.density = 2650.0;
  s.material.restitution = 0.5;
  s.output.progress_interval = 0.0;
  return s;
}

/// Least-squares slope of v_x(t) over `seconds` of simulated time.
inline double mean_acceleration_x(DemSystem& sys, double seconds) {
  double st = 0, sv = 0, stt = 0, stv = 0;
  const int n = int(seconds / sys.time_step());
  for (int k = 0; k < n; ++k) {
    sys.step();
    const double t = sys.time(), v = sys.velocity(0).x();
    st += t;
    sv += v;
    stt += t * t;
    stv += t * v;
  }
  return (n * stv - st * sv) / (n * stt - st * st);
}

inline DemBoundary floor_only() {
  DemBoundary b;
  b.planes.push_back(Plane{Eigen::Vector3d::UnitZ(), 0.0});
  return b;
}

inline Packing one_body(const PolyEllipsoid& shape, const Pose& pose) {
  Packing p;
  p.add(0, "custom", shape, pose);
  return p;
}

/// The rest tests' small frictional bed: a 5 x 5 layer of touching spheres of radius r on the floor
/// and a 4 x 4 layer in its hollows (each upper sphere on four lower ones), 41 spheres with x, y in
/// [0, 5 d], in a box of 14 d x 14 d x 5 d with periodic sides and a floor. Tests add their own
/// bodies near x = 9.5 d, at least 4 d from the bed and its periodic images.
struct SmallBed {
  Packing packing;
  DemBoundary boundary;
};

inline SmallBed two_layer_sphere_bed(double r) {
  SmallBed b;
  const double d = 2.0 * r, w = 14.0 * d;
  const PolyEllipsoid sphere = PolyEllipsoid::sphere(r);
  std::int64_t id = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      b.packing.add(id++, "sphere", sphere, Pose(Eigen::Vector3d((i + 0.5) * d, (j + 0.5) * d, r), Eigen::Quaterniond::Identity()));
  // Upper layer: over the centre of four lower spheres, touching them (centre distance d).
  const double z2 = r + d / std::sqrt(2.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      b.packing.add(id++, "sphere", sphere, Pose(Eigen::Vector3d((i + 1.0) * d, (j + 1.0) * d, z2), Eigen::Quaterniond::Identity()));
  b.boundary.planes.push_back(Plane{Eigen::Vector3d::UnitZ(), 0.0});
  b.boundary.domain.kind = Domain::Kind::box_container;
  b.boundary.domain.lower = Eigen::Vector3d::Zero();
  b.boundary.domain.upper = Eigen::Vector3d(w, w, 5.0 * d);
  b.boundary.domain.periodic_sides = true;
  b.packing.domain = b.boundary.domain;
  return b;
}

/// Volume of a sphere of radius r centred at height zc between the planes z = lo and z = hi.
inline double sphere_slab_volume(double r, double zc, double lo, double hi) {
  auto cap_below = [&](double z) {  // volume of the part of the sphere below height z
    const double h = std::clamp(z - (zc - r), 0.0, 2.0 * r);
    return std::numbers::pi * h * h * (3.0 * r - h) / 3.0;
  };
  return std::max(0.0, cap_below(hi) - cap_below(lo));
}

}  // namespace grainpack::test
