/// @file
/// The analytic narrow phase: closed forms (sphere-sphere, particle-plane) and the support-function
/// minimisation P = min_{|n|=1} h_A(n) + h_B(-n) for ellipsoids and poly-ellipsoids.
/// See docs/contact.md for the formulation, the starts, the tolerances and the fallback.

#include "grainpack/geometry/contact.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>

namespace grainpack {
namespace {

bool finite(const Eigen::Vector3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

/// A usable orientation: finite and far enough from zero to normalise (the solver normalises).
bool finite(const Eigen::Quaterniond& q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z()) &&
         q.coeffs().cwiseAbs().maxCoeff() > 1e-150;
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


// --- the support-function solver -----------------------------------------------------------------
//
// f(n) = h_A(n) + h_B(-n) = -n.d + h'_A(R_A^T n) + h'_B(-R_B^T n), d = c_B - c_A, h' the body-frame
// support value. Everything is computed relative to c_A so that large coordinates cost only the one
// subtraction d = c_B - c_A. Gradient g = s_A(n) - s_B(-n) (relative to c_A); chart Hessian at n in
// the tangent basis T: K = T^T (H_A(n) + H_B(-n)) T - f I (the -f I is the sphere's curvature in the
// chart n(u) = (n + T u) / |n + T u|, using that f is homogeneous of degree one).

/// One posed body as the solver sees it: rotation matrix and the six semi-axes squared.
struct SolverBody {
  Eigen::Matrix3d rotation;  // body -> world
  std::array<double, 6> axes2;
};

SolverBody make_body(const PolyEllipsoid& shape, const Eigen::Quaterniond& q) {
  SolverBody body;
  body.rotation = q.toRotationMatrix();
  for (int i = 0; i < 6; ++i) body.axes2[i] = shape.semi_axes()[i] * shape.semi_axes()[i];
  return body;
}

/// Support of one body in body direction m: the octant's squared axes, the support point and value.
struct SupportEval {
  Eigen::Vector3d m;      // body-frame direction
  Eigen::Vector3d a2;     // squared semi-axes of m's octant
  Eigen::Vector3d point;  // body-frame support point s(m)
  double value = 0.0;     // h(m)
};

inline void support_eval(const SolverBody& body, const Eigen::Vector3d& m, SupportEval& out) {
  out.m = m;
  out.a2 = {m[0] >= 0.0 ? body.axes2[0] : body.axes2[1], m[1] >= 0.0 ? body.axes2[2] : body.axes2[3],
            m[2] >= 0.0 ? body.axes2[4] : body.axes2[5]};
  const Eigen::Vector3d q = out.a2.cwiseProduct(m);
  out.value = std::sqrt(q.dot(m));
  out.point = q / out.value;
}

/// t_i^T H' t_j for the body support Hessian H' = (diag(a2) - s s^T) / h, for body vectors ti, tj.
inline double hessian_form(const SupportEval& e, const Eigen::Vector3d& ti, const Eigen::Vector3d& tj) {
  return (e.a2.cwiseProduct(ti).dot(tj) - e.point.dot(ti) * e.point.dot(tj)) / e.value;
}

/// Orthonormal tangent basis of a unit n, continuous except across n_z = 0 sign flips
/// (Duff et al. 2017, "Building an orthonormal basis, revisited").
inline void tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const double sign = std::copysign(1.0, n.z());
  const double a = -1.0 / (sign + n.z());
  const double b = n.x() * n.y() * a;
  t1 = {1.0 + sign * n.x() * n.x() * a, sign * b, -sign * n.x()};
  t2 = {b, sign + n.y() * n.y() * a, -n.y()};
}

struct Problem {
  SolverBody a, b;
  Eigen::Vector3d d;  // c_B - c_A
  double length;      // the smaller minimum semi-axis: the scale of every tolerance
};

/// State at one unit normal.
struct Point {
  Eigen::Vector3d n;
  double f = 0.0;
  Eigen::Vector3d g;  // s_A(n) - s_B(-n), relative to c_A
  SupportEval sa, sb;
};

inline void evaluate(const Problem& p, const Eigen::Vector3d& n, Point& x) {
  x.n = n;
  support_eval(p.a, p.a.rotation.transpose() * n, x.sa);
  support_eval(p.b, -(p.b.rotation.transpose() * n), x.sb);
  x.f = (x.sa.value + x.sb.value) - n.dot(p.d);
  x.g = p.a.rotation * x.sa.point - p.b.rotation * x.sb.point - p.d;
}

inline double objective(const Problem& p, const Eigen::Vector3d& n) {
  const Eigen::Vector3d ma = p.a.rotation.transpose() * n;
  const Eigen::Vector3d mb = -(p.b.rotation.transpose() * n);
  const auto value = [](const SolverBody& body, const Eigen::Vector3d& m) {
    const double x = m[0] * m[0] * (m[0] >= 0.0 ? body.axes2[0] : body.axes2[1]);
    const double y = m[1] * m[1] * (m[1] >= 0.0 ? body.axes2[2] : body.axes2[3]);
    const double z = m[2] * m[2] * (m[2] >= 0.0 ? body.axes2[4] : body.axes2[5]);
    return std::sqrt(x + y + z);
  };
  return (value(p.a, ma) + value(p.b, mb)) - n.dot(p.d);
}

struct LocalResult {
  Point x;
  int iterations = 0;
  double residual = 0.0;  // |tangential gradient| / length
  bool converged = false;
};

/// Riemannian Newton on the unit sphere in the gnomonic chart at the current iterate, with a
/// Levenberg shift when the chart Hessian is not safely positive definite, a trust radius, and an
/// Armijo backtracking line search. Converges to a local minimum (or stops at the round-off floor).
void newton(const Problem& p, const Eigen::Vector3d& start, double tol, int max_iterations, double floor_residual,
            LocalResult& out) {
  Point& x = out.x;
  evaluate(p, start, x);
  out.iterations = 0;
  out.converged = false;
  double radius = 1.0;  // trust radius in chart units (tan of the step angle)
  const double shift_floor = 1e-3 * p.length;
  Point trial;
  for (;;) {
    Eigen::Vector3d t1, t2;
    tangent_basis(x.n, t1, t2);
    const double g1 = t1.dot(x.g), g2 = t2.dot(x.g);
    const double gnorm = std::sqrt(g1 * g1 + g2 * g2);
    out.residual = gnorm / p.length;
    if (!std::isfinite(out.residual)) return;
    if (out.residual <= tol) {
      out.converged = true;
      return;
    }
    if (out.iterations >= max_iterations) return;
    ++out.iterations;
    // Chart Hessian.
    const Eigen::Vector3d ta1 = p.a.rotation.transpose() * t1, ta2 = p.a.rotation.transpose() * t2;
    const Eigen::Vector3d tb1 = p.b.rotation.transpose() * t1, tb2 = p.b.rotation.transpose() * t2;
    const double k11 = hessian_form(x.sa, ta1, ta1) + hessian_form(x.sb, tb1, tb1) - x.f;
    const double k22 = hessian_form(x.sa, ta2, ta2) + hessian_form(x.sb, tb2, tb2) - x.f;
    const double k12 = hessian_form(x.sa, ta1, ta2) + hessian_form(x.sb, tb1, tb2);
    const double mean = 0.5 * (k11 + k22);
    const double root = std::sqrt(0.25 * (k11 - k22) * (k11 - k22) + k12 * k12);
    const double lambda_min = mean - root;
    const double shift = lambda_min >= shift_floor ? 0.0 : shift_floor - lambda_min;
    const double h11 = k11 + shift, h22 = k22 + shift;
    const double det = h11 * h22 - k12 * k12;
    double u1 = -(h22 * g1 - k12 * g2) / det;
    double u2 = -(h11 * g2 - k12 * g1) / det;
    if (!std::isfinite(u1) || !std::isfinite(u2)) {  // degenerate model: steepest descent
      u1 = -g1 / (std::abs(mean) + p.length);
      u2 = -g2 / (std::abs(mean) + p.length);
    }
    double step = std::sqrt(u1 * u1 + u2 * u2);
    if (step > radius) {
      u1 *= radius / step;
      u2 *= radius / step;
      step = radius;
    }
    // Armijo backtracking. Near the solution the predicted decrease drops below the round-off of
    // f; then a pure Newton step (no shift) is taken as is: it is the quadratic-convergence regime.
    const double slope = g1 * u1 + g2 * u2;  // < 0
    const double f_noise = 8.0 * std::numeric_limits<double>::epsilon() * (std::abs(x.f) + p.d.norm() + p.length);
    bool accepted = false;
    double t = 1.0;
    for (int ls = 0; ls < 40; ++ls) {
      const Eigen::Vector3d m = (x.n + t * (u1 * t1 + u2 * t2)).normalized();
      evaluate(p, m, trial);
      if (trial.f <= x.f + 1e-4 * t * slope || (shift == 0.0 && t == 1.0 && -slope <= f_noise)) {
        accepted = true;
        break;
      }
      t *= 0.5;
    }
    if (!accepted) {
      // No decrease representable: we are at the round-off floor of f.
      out.converged = out.residual <= floor_residual;
      return;
    }
    radius = t == 1.0 ? std::min(2.0 * radius, 4.0) : std::max(t * step, 1e-12);
    x = trial;
  }
}

/// The smallest principal curvature radius on the surface, octant by octant (m).
double min_curvature_radius(const PolyEllipsoid& shape) {
  if (shape.kind() != ShapeKind::poly_ellipsoid) return shape.min_semi_axis() * shape.min_semi_axis() / shape.max_semi_axis();
  double best = std::numeric_limits<double>::infinity();
  for (int oct = 0; oct < 8; ++oct) {
    const double a1 = shape.semi_axis(0, (oct & 1) ? -1 : 1);
    const double a2 = shape.semi_axis(1, (oct & 2) ? -1 : 1);
    const double a3 = shape.semi_axis(2, (oct & 4) ? -1 : 1);
    const double amin = std::min({a1, a2, a3});
    best = std::min(best, amin * amin / std::max({a1, a2, a3}));
  }
  return best;
}

/// Every critical point of f with f <= 0 is the global minimum (the supporting half-space argument),
/// and so is one with 0 < f < rho_A + rho_B (an internally tangent ball of radius rho_A + rho_B
/// touches the Minkowski difference at the witness, Blaschke's rolling theorem). Above that bound
/// the minimum can be local: elongated bodies in deep overlap have one per "side".
bool certified_global(const PolyEllipsoid& a, const PolyEllipsoid& b, double f) {
  if (f <= 0.0) return true;
  const double cheap = a.min_semi_axis() * a.min_semi_axis() / a.max_semi_axis() +
                       b.min_semi_axis() * b.min_semi_axis() / b.max_semi_axis();
  if (f < cheap) return true;
  return f < min_curvature_radius(a) + min_curvature_radius(b);
}

/// A good cold start: the centre line bent by the bodies' mean shape, n ~ (M_A + M_B)^-2 d with
/// M = R diag(a) R^T (exact for two aligned similar ellipsoids), compared with the plain centre line.
Eigen::Vector3d scaled_centre_line(const PolyEllipsoid& a, const Problem& p, const PolyEllipsoid& b) {
  const auto mean_axes = [](const PolyEllipsoid& s) {
    const SemiAxes& ax = s.semi_axes();
    return Eigen::Vector3d(0.5 * (ax[0] + ax[1]), 0.5 * (ax[2] + ax[3]), 0.5 * (ax[4] + ax[5]));
  };
  const Eigen::Matrix3d m = p.a.rotation * mean_axes(a).asDiagonal() * p.a.rotation.transpose() +
                            p.b.rotation * mean_axes(b).asDiagonal() * p.b.rotation.transpose();
  // (M^2)^-1 d by two solves with the SPD M (LDLT-free: M is 3x3 SPD, use the adjugate).
  const Eigen::Matrix3d mi = m.inverse();
  return mi * (mi * p.d);
}

/// The solver core. `dense` is the secondary (fallback) mode: ten times the iteration cap and, on
/// top of the axis starts, the best eight of 512 quasi-uniform directions (a Fibonacci lattice),
/// all refined, the smallest converged minimum kept.
ContactResult solve_support_contact(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                    const Pose& pose_b, const ContactOptions& options, bool dense) {
  Problem p;
  const Eigen::Quaterniond qa = pose_a.orientation.normalized();
  const Eigen::Quaterniond qb = pose_b.orientation.normalized();
  p.a = make_body(a, qa);
  p.b = make_body(b, qb);
  p.d = pose_b.position - pose_a.position;
  p.length = std::min(a.min_semi_axis(), b.min_semi_axis());
  const double tol = std::max(options.relative_tolerance, 0.0);
  const int max_iterations = std::max(options.max_iterations, 1) * (dense ? 10 : 1);
  // Round-off floor of the tangential gradient (relative): the support points carry ~eps of the
  // larger body size and of |d|.
  const double floor_residual =
      std::max(tol, 64.0 * std::numeric_limits<double>::epsilon() *
                        (p.d.norm() + a.max_semi_axis() + b.max_semi_axis()) / p.length);

  // Starts, in order: the warm start, else the better of the centre line and the scaled centre line.
  Eigen::Vector3d start = Eigen::Vector3d::UnitZ();
  double unused = 0.0;
  bool have_start = false;
  if (options.initial_normal != nullptr && finite(*options.initial_normal))
    have_start = safe_direction(*options.initial_normal, start, unused);
  if (!have_start) {
    Eigen::Vector3d line, scaled;
    if (safe_direction(p.d, line, unused)) {
      start = line;
      have_start = true;
      if (safe_direction(scaled_centre_line(a, p, b), scaled, unused) && objective(p, scaled) < objective(p, line))
        start = scaled;
    }
  }

  LocalResult best, run;
  int iterations = 0;
  bool have_best = false;
  if (have_start) {
    newton(p, start, tol, max_iterations, floor_residual, best);
    iterations += best.iterations;
    have_best = std::isfinite(best.x.f);
  }
  if (dense || !have_best || !best.converged || !certified_global(a, b, best.x.f)) {
    // Multi-start: the principal axes of both bodies, both signs, and the centre line. Deep
    // overlaps of elongated bodies have one local minimum per side, and each side's basin contains
    // that side's axis direction; the smallest converged minimum wins.
    constexpr int dense_samples = 512, dense_keep = 8;
    Eigen::Vector3d starts[14 + dense_keep];
    int count = 0;
    if (dense) {
      // Keep the eight lowest samples (insertion into a small sorted array: no allocation).
      double kept_f[dense_keep];
      int kept = 0;
      const double golden = 3.8832220774509331;  // pi (3 - sqrt 5)
      for (int i = 0; i < dense_samples; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / dense_samples;
        const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
        const Eigen::Vector3d n(rho * std::cos(golden * i), rho * std::sin(golden * i), z);
        const double f = objective(p, n);
        if (!std::isfinite(f) || (kept == dense_keep && f >= kept_f[kept - 1])) continue;
        int j = kept < dense_keep ? kept++ : dense_keep - 1;
        while (j > 0 && kept_f[j - 1] > f) {
          kept_f[j] = kept_f[j - 1];
          starts[j] = starts[j - 1];
          --j;
        }
        kept_f[j] = f;
        starts[j] = n;
      }
      count = kept;
    }
    for (int k = 0; k < 3; ++k) {
      starts[count++] = p.a.rotation.col(k);
      starts[count++] = -p.a.rotation.col(k);
      starts[count++] = p.b.rotation.col(k);
      starts[count++] = -p.b.rotation.col(k);
    }
    Eigen::Vector3d line;
    if (safe_direction(p.d, line, unused)) starts[count++] = line;
    for (int i = 0; i < count; ++i) {
      newton(p, starts[i], tol, max_iterations, floor_residual, run);
      iterations += run.iterations;
      if (!std::isfinite(run.x.f)) continue;
      const bool better = !have_best || (run.converged && !best.converged) ||
                          (run.converged == best.converged && run.x.f < best.x.f);
      if (better) {
        best = run;
        have_best = true;
      }
      if (!dense && best.converged && certified_global(a, b, best.x.f)) break;
    }
  }

  ContactResult r;
  if (!have_best) {
    r = conservative_result(a, pose_a, b, pose_b);
    r.iterations = iterations;
    return r;
  }
  const Point& x = best.x;
  r.penetration = x.f;
  r.overlap = x.f > 0.0;
  r.normal = x.n;
  r.witness_a = pose_a.position + p.a.rotation * x.sa.point;
  r.witness_b = pose_b.position + p.b.rotation * x.sb.point;
  r.contact_point = 0.5 * (r.witness_a + r.witness_b);
  r.iterations = iterations;
  r.residual = best.residual;
  r.status = best.converged ? ContactStatus::converged : ContactStatus::not_converged;
  if (options.compute_curvatures) {
    r.curvature_a = world_curvatures(a, qa, x.sa.point);
    r.curvature_b = world_curvatures(b, qb, x.sb.point);
  }
  return r;
}

bool all_finite(const ContactResult& r) {
  return std::isfinite(r.penetration) && finite(r.normal) && finite(r.witness_a) && finite(r.witness_b) &&
         finite(r.contact_point) && std::isfinite(r.residual) && std::isfinite(r.curvature_a.kappa_max) &&
         std::isfinite(r.curvature_a.kappa_min) && std::isfinite(r.curvature_b.kappa_max) &&
         std::isfinite(r.curvature_b.kappa_min) && finite(r.curvature_a.direction_max) &&
         finite(r.curvature_b.direction_max) && finite(r.curvature_a.direction_min) &&
         finite(r.curvature_b.direction_min);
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
  if (!all_finite(r)) {  // e.g. semi-axes and coordinates whose products overflow
    ContactResult failed;
    failed.status = ContactStatus::failed;
    failed.overlap = true;
    failed.penetration = a.bounding_radius();
    failed.normal = -m;
    failed.residual = std::numeric_limits<double>::max();
    return failed;
  }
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
    r = solve_support_contact(a, pose_a, b, pose_b, options, false);
    if (r.status != ContactStatus::converged) {
      // Fallback 1: dense starts, ten times the iteration cap.
      ContactResult second = solve_support_contact(a, pose_a, b, pose_b, options, true);
      second.iterations += r.iterations;
      if (second.status == ContactStatus::converged && all_finite(second)) {
        second.status = ContactStatus::fallback_used;
        r = second;
      } else {
        // Fallback 2: libccd GJK+EPA on the same support functions (robust, ~1e-5 accurate).
        ContactOptions ccd_options = options;
        ccd_options.method = ContactMethod::libccd_gjk_epa;
        ContactResult third = contact_libccd(a, pose_a, b, pose_b, ccd_options, nullptr);
        if (third.status == ContactStatus::converged && all_finite(third)) {
          third.status = ContactStatus::fallback_used;
          third.iterations += second.iterations;
          r = third;
        } else if (all_finite(second) && (!all_finite(r) || second.penetration < r.penetration)) {
          r = second;  // the better non-converged iterate (f at any n bounds P from above)
        }
      }
    }
    if (!all_finite(r)) {
      const int it = r.iterations;
      r = conservative_result(a, pose_a, b, pose_b);
      r.iterations = it;
    }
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
