#pragma once
/// @file
/// Test support for narrow-phase contact: exact known-answer constructions and a brute-force
/// oracle that shares no code path with the solvers under test (dense direction sampling of
/// f(n) = h_A(n) + h_B(-n) plus a derivative-free compass refinement). Header-only; used by the
/// analytic, libccd and FCL test suites.
///
/// Known answers (see docs/contact.md): choose a unit n, place B so that s_B(-n) = s_A(n) - delta n.
/// Then the supporting planes of A at s_A(n) and of B at s_B(-n) are parallel with opposite
/// normals, and
///  * for delta <= 0 the two points are the closest pair (the common-normal condition is necessary
///    and sufficient for convex bodies), so P = delta exactly;
///  * for 0 < delta < rho_A + rho_B (the minimum curvature radii) the origin sits at depth delta on
///    the inward normal of the Minkowski difference B - A, whose boundary carries an internally
///    tangent ball of radius >= rho_A + rho_B at every point (Blaschke's rolling theorem), so delta
///    is the global minimum of f: P = delta exactly. Use delta <= 0.9 (rho_A + rho_B).

#include "grainpack/geometry/contact.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"
#include "grainpack/geometry/pose.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace grainpack::test {

/// Angle between two vectors, rad; accurate near 0 and pi (atan2 of |u x v| and u.v).
inline double angle_between(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

/// Every geometric output of a contact query is finite (the "no NaN reaches the caller" contract).
inline bool result_finite(const ContactResult& r) {
  return std::isfinite(r.penetration) && r.normal.allFinite() && r.witness_a.allFinite() &&
         r.witness_b.allFinite() && r.contact_point.allFinite();
}

/// World support point of a posed body: c + R s(R^T d).
inline Eigen::Vector3d world_support(const PolyEllipsoid& shape, const Pose& pose, const Eigen::Vector3d& d) {
  return pose.position + pose.orientation * shape.support(pose.orientation.conjugate() * d);
}

/// World support value without the centre term: h(R^T d) (the centre is added by the caller,
/// relative to a reference point, to keep digits at large coordinates).
inline double body_support_value(const PolyEllipsoid& shape, const Pose& pose, const Eigen::Vector3d& d) {
  return shape.support_value(pose.orientation.conjugate() * d);
}

/// f(n) = h_A(n) + h_B(-n) for unit n, computed relative to A's centre: n.(c_A - c_B) + h'_A + h'_B.
inline double support_objective(const PolyEllipsoid& a, const Pose& pa, const PolyEllipsoid& b, const Pose& pb,
                                const Eigen::Vector3d& n) {
  const Eigen::Vector3d d = pb.position - pa.position;
  return -n.dot(d) + body_support_value(a, pa, n) + body_support_value(b, pb, -n);
}

/// Smallest principal curvature radius anywhere on the surface (m): over the eight octant
/// ellipsoids, min_k a_k^2 / max_k a_k (attained at the tip of the longest axis).
inline double min_curvature_radius(const PolyEllipsoid& shape) {
  double best = std::numeric_limits<double>::infinity();
  for (int oct = 0; oct < 8; ++oct) {
    const double a1 = shape.semi_axis(0, (oct & 1) ? -1 : 1);
    const double a2 = shape.semi_axis(1, (oct & 2) ? -1 : 1);
    const double a3 = shape.semi_axis(2, (oct & 4) ? -1 : 1);
    const double amax = std::max({a1, a2, a3});
    const double amin = std::min({a1, a2, a3});
    best = std::min(best, amin * amin / amax);
  }
  return best;
}

/// Depth up to which the exact construction is guaranteed (rolling-ball bound, with a 10 % margin).
inline double exact_depth_limit(const PolyEllipsoid& a, const PolyEllipsoid& b) {
  return 0.9 * (min_curvature_radius(a) + min_curvature_radius(b));
}

/// A known-answer configuration: P = delta, normal n, witnesses s_A(n) and s_B(-n).
struct ExactContact {
  Pose pose_b;
  Eigen::Vector3d normal;     ///< unit, from A to B
  double penetration;         ///< = delta
  Eigen::Vector3d witness_a;  ///< s_A(n)
  Eigen::Vector3d witness_b;  ///< s_B(-n) = witness_a - delta n
};

/// Places B (with the given orientation) so that s_B(-n) = s_A(n) - delta n. n need not be unit.
/// Exact (P = delta) for delta <= exact_depth_limit(a, b); see the file comment.
inline ExactContact make_exact_contact(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                       const Eigen::Quaterniond& orientation_b, const Eigen::Vector3d& normal,
                                       double delta) {
  ExactContact e;
  e.normal = normal.normalized();
  e.penetration = delta;
  e.witness_a = world_support(a, pose_a, e.normal);
  e.witness_b = e.witness_a - delta * e.normal;
  const Eigen::Vector3d sb_body = b.support(orientation_b.conjugate() * (-e.normal));
  e.pose_b = Pose(e.witness_b - orientation_b * sb_body, orientation_b);
  return e;
}

/// Unit vector from two uniform numbers in [0, 1).
inline Eigen::Vector3d uniform_direction(double u1, double u2) {
  const double z = 2.0 * u1 - 1.0;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 6.283185307179586476925286766559 * u2;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

/// Brute-force minimum of f over the unit sphere.
struct OracleResult {
  double penetration = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

/// Dense sampling (a Fibonacci lattice of `samples` directions), then a compass search in the
/// tangent chart from the `starts` best well-separated samples, shrinking the step to `min_step`
/// radians. Independent of any solver under test; slow (~samples * 30 ns + starts * 50 us).
/// Accuracy: f is C^1 with curvature ~ size, so an angle error theta costs ~ size * theta^2;
/// min_step = 1e-9 gives ~1e-17 of the size, below round-off.
inline OracleResult brute_force_contact(const PolyEllipsoid& a, const Pose& pa, const PolyEllipsoid& b,
                                        const Pose& pb, int samples = 20000, int starts = 12,
                                        double min_step = 1e-9) {
  struct Sample {
    double f;
    Eigen::Vector3d n;
  };
  std::vector<Sample> all;
  all.reserve(static_cast<std::size_t>(samples));
  const double golden = 3.8832220774509331;  // pi (3 - sqrt 5)
  for (int i = 0; i < samples; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / samples;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Eigen::Vector3d n(r * std::cos(golden * i), r * std::sin(golden * i), z);
    all.push_back({support_objective(a, pa, b, pb, n), n});
  }
  std::sort(all.begin(), all.end(), [](const Sample& x, const Sample& y) { return x.f < y.f; });
  // Well-separated starts (>= ~3 sample spacings apart) so that distinct basins are all refined.
  const double separation = 3.0 * std::sqrt(4.0 * 3.14159265358979 / samples);
  std::vector<Eigen::Vector3d> chosen;
  for (const Sample& s : all) {
    if (static_cast<int>(chosen.size()) >= starts) break;
    bool far = true;
    for (const auto& c : chosen) far = far && std::acos(std::clamp(c.dot(s.n), -1.0, 1.0)) > separation;
    if (far) chosen.push_back(s.n);
  }
  OracleResult best;
  best.penetration = std::numeric_limits<double>::infinity();
  for (Eigen::Vector3d n : chosen) {
    double f = support_objective(a, pa, b, pb, n);
    double step = separation;
    while (step > min_step) {
      const Eigen::Vector3d t1 = n.unitOrthogonal();
      const Eigen::Vector3d t2 = n.cross(t1);
      bool improved = false;
      for (int k = 0; k < 8; ++k) {
        const double ang = 0.78539816339744831 * k;
        const Eigen::Vector3d m = (n + step * (std::cos(ang) * t1 + std::sin(ang) * t2)).normalized();
        const double fm = support_objective(a, pa, b, pb, m);
        if (fm < f) {
          f = fm;
          n = m;
          improved = true;
          break;
        }
      }
      if (!improved) step *= 0.5;
    }
    if (f < best.penetration) {
      best.penetration = f;
      best.normal = n;
    }
  }
  return best;
}

/// Random rotation from a generator.
template <class Rng>
Eigen::Quaterniond random_rotation(Rng& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  return uniform_quaternion(u1, u2, u3);
}

/// Random unit direction from a generator.
template <class Rng>
Eigen::Vector3d random_direction(Rng& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng);
  return uniform_direction(u1, u2);
}

}  // namespace grainpack::test
