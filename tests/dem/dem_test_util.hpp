#pragma once
// Helpers for the DEM tests: small scenes built in code.

#include "grainpack/dem/simulation.hpp"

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

/// Volume of a sphere of radius r centred at height zc between the planes z = lo and z = hi.
inline double sphere_slab_volume(double r, double zc, double lo, double hi) {
  auto cap_below = [&](double z) {  // volume of the part of the sphere below height z
    const double h = std::clamp(z - (zc - r), 0.0, 2.0 * r);
    return std::numbers::pi * h * h * (3.0 * r - h) / 3.0;
  };
  return std::max(0.0, cap_below(hi) - cap_below(lo));
}

}  // namespace grainpack::test
