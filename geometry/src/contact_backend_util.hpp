#pragma once
/// @file
/// Private helpers shared by the libccd and FCL contact back ends (contact_libccd.cpp,
/// contact_fcl.cpp, contact_engine.cpp). Not installed.
///
/// Both back ends run in a *pair frame*: origin at A's geometric centre, lengths divided by
/// L = min(a.min_semi_axis(), b.min_semi_axis()). Two reasons:
///  * translation: coordinates around 1e6 m would leave ~1e-10 m of resolution in the support
///    points, so the solvers see only the relative placement (exact invariance under a common
///    translation);
///  * scale: libccd's EPA compares `epa_tolerance` with a *squared* length (ECOSYSTEM §2), so an
///    absolute tolerance is not scale-free; in units of L it is.

#include "grainpack/geometry/contact.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace grainpack::detail {

inline bool all_finite(const Eigen::Vector3d& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
inline bool all_finite(const Eigen::Quaterniond& q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z());
}

/// A poly-ellipsoid placed in the pair frame: x_pair = centre + R x_body (lengths in units of L).
struct PairFrameShape {
  const PolyEllipsoid* shape = nullptr;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< pair frame, units of L
  double inv_scale = 1.0;                            ///< 1 / L

  /// Support point in the pair frame for a (non-zero) pair-frame direction d.
  [[nodiscard]] Eigen::Vector3d support(const Eigen::Vector3d& d) const {
    return centre + inv_scale * (rotation * shape->support(rotation.transpose() * d));
  }
  /// Support value h(d) = max over the body of d.x, pair frame (units of L for unit d).
  [[nodiscard]] double support_value(const Eigen::Vector3d& d) const {
    return d.dot(centre) + inv_scale * shape->support_value(rotation.transpose() * d);
  }
};

/// The pair frame of (A, B): origin at A's position, scale L.
struct PairFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< world, m
  double scale = 1.0;                                ///< L, m
  PairFrameShape a;
  PairFrameShape b;

  PairFrame(const PolyEllipsoid& sa, const Pose& pa, const PolyEllipsoid& sb, const Pose& pb)
      : origin(pa.position), scale(std::min(sa.min_semi_axis(), sb.min_semi_axis())) {
    a.shape = &sa;
    b.shape = &sb;
    a.rotation = pa.orientation.normalized().toRotationMatrix();
    b.rotation = pb.orientation.normalized().toRotationMatrix();
    a.inv_scale = b.inv_scale = 1.0 / scale;
    a.centre.setZero();
    b.centre = (pb.position - pa.position) / scale;
  }
  [[nodiscard]] Eigen::Vector3d to_world(const Eigen::Vector3d& x) const { return origin + scale * x; }
};

/// Overlap of the pair along unit n (pair frame, units of L): g(n) = h_A(n) + h_B(-n).
/// g(n) >= P for every n, with equality at the minimum-translation direction, so g at a back
/// end's normal is an a-posteriori upper bound on the true penetration.
inline double overlap_along(const PairFrame& f, const Eigen::Vector3d& n) {
  return f.a.support_value(n) + f.b.support_value(-n);
}

/// Principal curvatures at a world point of a posed shape (projected radially onto the surface),
/// directions in the world frame.
inline PrincipalCurvatures world_curvatures_at(const PolyEllipsoid& shape, const Pose& pose,
                                               const Eigen::Vector3d& world_point) {
  const Eigen::Quaterniond q = pose.orientation.normalized();
  Eigen::Vector3d body = q.conjugate() * (world_point - pose.position);
  if (!(body.squaredNorm() > 0.0)) body = Eigen::Vector3d::UnitZ() * shape.min_semi_axis();
  PrincipalCurvatures pc = shape.curvatures(body);
  pc.direction_max = q * pc.direction_max;
  pc.direction_min = q * pc.direction_min;
  return pc;
}

/// Fills the result from a pair-frame normal (A to B) and signed penetration (units of L) and
/// pair-frame witness points; converts to world units.
inline void set_world_result(ContactResult& r, const PairFrame& f, double penetration_l, const Eigen::Vector3d& n,
                             const Eigen::Vector3d& wa_l, const Eigen::Vector3d& wb_l) {
  r.penetration = penetration_l * f.scale;
  r.overlap = r.penetration > 0.0;
  r.normal = n;
  r.witness_a = f.to_world(wa_l);
  r.witness_b = f.to_world(wb_l);
  r.contact_point = 0.5 * (r.witness_a + r.witness_b);
}

/// A finite answer for a query no back end could handle: the centre-line direction, with the
/// overlap along it, g(n) >= P, so an overlap is never missed. Witness points are the support
/// points along that direction. Status failed.
inline ContactResult centre_line_guess(const PairFrame& f) {
  ContactResult r;
  Eigen::Vector3d n = f.b.centre;
  const double len = n.norm();
  n = (len > 0.0 && std::isfinite(len)) ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
  const double g = overlap_along(f, n);
  set_world_result(r, f, g, n, f.a.support(n), f.b.support(-n));
  r.status = ContactStatus::failed;
  r.residual = std::numeric_limits<double>::max();
  return r;
}

/// The poses are not finite: nothing can be computed. The answer is a reported failure with an
/// overlap of the combined bounding radii, so that an MC move is rejected and a DEM run notices.
inline bool poses_finite(const Pose& pose_a, const Pose& pose_b) {
  return all_finite(pose_a.position) && all_finite(pose_b.position) && all_finite(pose_a.orientation) &&
         all_finite(pose_b.orientation);
}
inline ContactResult non_finite_pose_result(const PolyEllipsoid& a, const PolyEllipsoid& b) {
  ContactResult r;
  r.status = ContactStatus::failed;
  r.overlap = true;
  r.penetration = a.bounding_radius() + b.bounding_radius();
  r.residual = std::numeric_limits<double>::max();
  return r;
}

inline bool result_finite(const ContactResult& r) {
  return std::isfinite(r.penetration) && all_finite(r.normal) && all_finite(r.witness_a) &&
         all_finite(r.witness_b) && all_finite(r.contact_point) && std::isfinite(r.residual);
}

inline void count_result(ContactCounters* counters, const ContactResult& r) {
  if (counters == nullptr) return;
  ++counters->queries;
  counters->iterations += static_cast<std::uint64_t>(std::max(r.iterations, 0));
  switch (r.status) {
    case ContactStatus::converged: break;
    case ContactStatus::fallback_used: ++counters->fallbacks; break;
    case ContactStatus::not_converged: ++counters->not_converged; break;
    case ContactStatus::failed: ++counters->failures; break;
  }
}

inline void fill_curvatures(ContactResult& r, const PolyEllipsoid& a, const Pose& pa, const PolyEllipsoid& b,
                            const Pose& pb) {
  r.curvature_a = world_curvatures_at(a, pa, r.witness_a);
  r.curvature_b = world_curvatures_at(b, pb, r.witness_b);
}

/// Result of the support-function GJK distance (gjk_distance in contact_libccd.cpp).
struct GjkDistanceResult {
  bool overlap = false;     ///< the origin was enclosed (distance 0 to tolerance)
  bool converged = false;   ///< duality gap below tolerance
  double distance = 0.0;    ///< pair frame, units of L (0 when overlap)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< from A to B
  Eigen::Vector3d witness_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d witness_b = Eigen::Vector3d::Zero();
  int iterations = 0;
  double gap = 0.0;  ///< upper minus lower bound on the distance at exit, units of L
};

/// GJK distance (Gilbert, Johnson & Keerthi 1988) between the two pair-frame shapes, on their
/// support functions, with the duality-gap stopping rule |v| - v.w/|v| <= tolerance (units of L),
/// which bounds the distance error rigorously. Witness points are the support points at the
/// converged direction (exactly on each surface).
GjkDistanceResult gjk_distance(const PairFrame& f, double tolerance, int max_iterations);

}  // namespace grainpack::detail
