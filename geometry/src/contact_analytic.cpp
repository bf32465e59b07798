/// @file
/// The analytic narrow phase: closed forms (sphere-sphere, particle-plane) and the support-function
/// minimisation P = min_{|n|=1} h_A(n) + h_B(-n) for ellipsoids and poly-ellipsoids.
/// See docs/contact.md for the formulation, the starts, the tolerances and the fallback.

#include "grainpack/geometry/contact.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>

namespace grainpack {
namespace {

bool finite(const Eigen::Vector3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

bool finite(const Eigen::Quaterniond& q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z());
}

/// Unit vector along v and its length without underflow or overflow for tiny or huge v.
/// Returns false (and leaves the outputs alone) when v is exactly zero.
bool safe_direction(const Eigen::Vector3d& v, Eigen::Vector3d& unit, double& length) {
  const double m = v.cwiseAbs().maxCoeff();
  if (!(m > 0.0) || !std::isfinite(m)) return false;
  const Eigen::Vector3d e = v / m;
  const double en = e.norm();
  unit = e / en;
  length = m * en;
  return true;
}

/// Principal curvatures at a body-frame surface point, with the directions rotated to the world.
PrincipalCurvatures world_curvatures(const PolyEllipsoid& shape, const Eigen::Quaterniond& q,
                                     const Eigen::Vector3d& body_point) {
  PrincipalCurvatures pc = shape.curvatures(body_point);
  pc.direction_max = q * pc.direction_max;
  pc.direction_min = q * pc.direction_min;
  return pc;
}

/// A finite, conservative answer for a query the solver could not handle: the bounding spheres
/// about the geometric centres contain the bodies, so R_a + R_b - |c_b - c_a| bounds the true
/// penetration from above; an overlap is never missed. Normal along the centre line.
ContactResult conservative_result(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                  const Pose& pose_b) {
  ContactResult r;
  r.status = ContactStatus::failed;
  const bool poses_finite = finite(pose_a.position) && finite(pose_b.position) && finite(pose_a.orientation) &&
                            finite(pose_b.orientation);
  if (!poses_finite) {
    // Nothing trustworthy to build on: report an overlap of the combined bounding radii so that
    // an MC move is rejected and a DEM run notices.
    r.overlap = true;
    r.penetration = a.bounding_radius() + b.bounding_radius();
    r.residual = std::numeric_limits<double>::max();
    return r;
  }
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double dist = 0.0;
  safe_direction(pose_b.position - pose_a.position, n, dist);
  r.normal = n;
  r.penetration = a.bounding_radius() + b.bounding_radius() - dist;
  r.overlap = r.penetration > 0.0;
  r.witness_a = pose_a.position + a.bounding_radius() * n;
  r.witness_b = pose_b.position - b.bounding_radius() * n;
  r.contact_point = 0.5 * (r.witness_a + r.witness_b);
  r.residual = std::numeric_limits<double>::max();
  return r;
}

ContactResult sphere_sphere(double ra, const Pose& pose_a, double rb, const Pose& pose_b) {
  ContactResult r;
  // Coincident centres: every direction is a minimiser of h_A(n) + h_B(-n) = ra + rb; +z is the
  // documented deterministic choice.
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double dist = 0.0;
  safe_direction(pose_b.position - pose_a.position, n, dist);
  r.normal = n;
  r.penetration = ra + rb - dist;
  r.overlap = r.penetration > 0.0;
  r.witness_a = pose_a.position + ra * n;
  r.witness_b = pose_b.position - rb * n;
  r.contact_point = 0.5 * (r.witness_a + r.witness_b);
  r.status = ContactStatus::converged;
  r.iterations = 0;
  r.residual = 0.0;
  return r;
}

void count(ContactCounters* counters, const ContactResult& r) {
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

/// A double as a C++ expression: 17 significant digits (round-trips exactly), and the
/// numeric_limits spelling for NaN and infinities so that the text still compiles.
std::string cxx(double v) {
  if (std::isnan(v)) return "std::numeric_limits<double>::quiet_NaN()";
  if (std::isinf(v)) return v > 0 ? "std::numeric_limits<double>::infinity()" : "-std::numeric_limits<double>::infinity()";
  std::ostringstream out;
  out << std::setprecision(17) << v;
  return out.str();
}

void write_pose(std::ostringstream& out, const char* name, const Pose& pose) {
  out << "const grainpack::Pose " << name << "(Eigen::Vector3d(" << cxx(pose.position.x()) << ", "
      << cxx(pose.position.y()) << ", " << cxx(pose.position.z()) << "), Eigen::Quaterniond("
      << cxx(pose.orientation.w()) << ", " << cxx(pose.orientation.x()) << ", " << cxx(pose.orientation.y()) << ", "
      << cxx(pose.orientation.z()) << "));\n";
}

void write_shape(std::ostringstream& out, const char* name, const PolyEllipsoid& shape) {
  const SemiAxes& s = shape.semi_axes();
  out << "const grainpack::PolyEllipsoid " << name << "(grainpack::SemiAxes{" << cxx(s[0]) << ", " << cxx(s[1])
      << ", " << cxx(s[2]) << ", " << cxx(s[3]) << ", " << cxx(s[4]) << ", " << cxx(s[5]) << "});\n";
}

}  // namespace

const char* to_string(ContactMethod m) {
  switch (m) {
    case ContactMethod::analytic: return "analytic";
    case ContactMethod::libccd_gjk_epa: return "libccd_gjk_epa";
    case ContactMethod::libccd_mpr: return "libccd_mpr";
    case ContactMethod::fcl_mesh: return "fcl_mesh";
    case ContactMethod::fcl_ellipsoid: return "fcl_ellipsoid";
  }
  return "unknown";
}

const char* to_string(ContactStatus s) {
  switch (s) {
    case ContactStatus::converged: return "converged";
    case ContactStatus::fallback_used: return "fallback_used";
    case ContactStatus::not_converged: return "not_converged";
    case ContactStatus::failed: return "failed";
  }
  return "unknown";
}

ContactResult contact_plane(const PolyEllipsoid& a, const Pose& pose_a, const Plane& plane,
                            const ContactOptions& options) {
  ContactResult r;
  Eigen::Vector3d m;  // unit plane normal, into the domain
  double m_len = 0.0;
  if (!finite(pose_a.position) || !finite(pose_a.orientation) || !std::isfinite(plane.offset) ||
      !finite(plane.normal) || !safe_direction(plane.normal, m, m_len)) {
    r.status = ContactStatus::failed;
    r.overlap = true;
    r.penetration = a.bounding_radius();
    r.normal = -Eigen::Vector3d::UnitZ();
    r.residual = std::numeric_limits<double>::max();
    return r;
  }
  // The plane is m.x = offset / |normal| once the normal is normalised (tolerates a non-unit input).
  const double offset = plane.offset / m_len;
  const Eigen::Quaterniond q = pose_a.orientation.normalized();
  // Deepest point towards the wall: the support point in the direction -m, in the body frame.
  const Eigen::Vector3d d_body = q.conjugate() * (-m);
  const Eigen::Vector3d s_body = a.support(d_body);
  // Height of the deepest point above the plane, computed relative to the centre to keep the
  // digits of large coordinates: m.c - offset - h(-m in body).
  const double height = (m.dot(pose_a.position) - offset) - a.support_value(d_body);
  r.penetration = -height;
  r.overlap = r.penetration > 0.0;
  r.normal = -m;
  r.witness_a = pose_a.position + q * s_body;
  r.witness_b = r.witness_a - height * m;  // its projection onto the plane
  r.contact_point = 0.5 * (r.witness_a + r.witness_b);
  if (options.compute_curvatures) {
    r.curvature_a = world_curvatures(a, q, s_body);
    r.curvature_b = PrincipalCurvatures{};
    r.curvature_b.kappa_max = r.curvature_b.kappa_min = 0.0;
    r.curvature_b.direction_max = r.curvature_a.direction_max;
    r.curvature_b.direction_min = r.curvature_a.direction_min;
  }
  r.status = ContactStatus::converged;
  r.iterations = 0;
  r.residual = 0.0;
  return r;
}

ContactResult contact_analytic(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                               const ContactOptions& options, ContactCounters* counters) {
  ContactResult r;
  const bool poses_finite = finite(pose_a.position) && finite(pose_b.position) && finite(pose_a.orientation) &&
                            finite(pose_b.orientation);
  if (!poses_finite) {
    r = conservative_result(a, pose_a, b, pose_b);
  } else if (a.kind() == ShapeKind::sphere && b.kind() == ShapeKind::sphere) {
    r = sphere_sphere(a.semi_axes()[0], pose_a, b.semi_axes()[0], pose_b);
    if (options.compute_curvatures) {
      const double ka = 1.0 / a.semi_axes()[0], kb = 1.0 / b.semi_axes()[0];
      // Any tangent pair is principal on a sphere; pick one orthogonal to the normal.
      Eigen::Vector3d t1 = r.normal.unitOrthogonal();
      Eigen::Vector3d t2 = r.normal.cross(t1);
      r.curvature_a = {ka, ka, t1, t2};
      r.curvature_b = {kb, kb, t1, t2};
    }
  } else {
    // General pair: the support-function solver is not wired in yet.
    r = conservative_result(a, pose_a, b, pose_b);
  }
  count(counters, r);
  return r;
}

std::string format_contact_configuration(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                         const Pose& pose_b) {
  std::ostringstream out;
  out << "// grainpack contact configuration (paste into a regression test)\n";
  write_shape(out, "shape_a", a);
  write_pose(out, "pose_a", pose_a);
  write_shape(out, "shape_b", b);
  write_pose(out, "pose_b", pose_b);
  return out.str();
}

}  // namespace grainpack
