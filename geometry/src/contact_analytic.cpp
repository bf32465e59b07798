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

/// Principal curvatures at a body-frame surface point, with the directions rotated to the world by
/// `rotation` (body to world: an Eigen::Quaterniond or an Eigen::Matrix3d, anything with
/// rotation * Eigen::Vector3d).
template <class Rotation>
PrincipalCurvatures world_curvatures(const PolyEllipsoid& shape, const Rotation& rotation,
                                     const Eigen::Vector3d& body_point) {
  PrincipalCurvatures pc = shape.curvatures(body_point);
  pc.direction_max = rotation * pc.direction_max;
  pc.direction_min = rotation * pc.direction_min;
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
// The solver works in A's body frame: n is a unit direction in A's body axes, R = R_A^T R_B takes
// B's body frame to A's, and d = R_A^T (c_B - c_A). Then
//   f(n) = h'_A(n) + h'_B(-R^T n) - n.d,   g(n) = s'_A(n) - R s'_B(-R^T n) - d,
// h' and s' the body-frame support value and point. One 3x3 rotation per evaluation (instead of
// one per body), and everything is relative to c_A, so large coordinates cost only the one
// subtraction c_B - c_A. Gradient g = s_A(n) - s_B(-n); chart Hessian at n in the tangent basis T:
// K = T^T (H'_A(n) + R H'_B(-R^T n) R^T) T - f I (the -f I is the sphere's curvature in the chart
// n(u) = (n + T u) / |n + T u|, using that f is homogeneous of degree one). The results are rotated
// back to the world once, at the end.

/// Rotation matrix of q / |q| for any finite non-zero q. The factor 2 / |q|^2 makes the matrix
/// orthogonal to round-off without normalising q first (one division, no square root); quaternions
/// too small or too large to square are rescaled first.
[[gnu::always_inline]] inline Eigen::Matrix3d rotation_of(const Eigen::Quaterniond& quaternion) {
  Eigen::Vector4d c = quaternion.coeffs();  // x, y, z, w
  double n2 = c.squaredNorm();
  if (!(n2 > 1e-280 && n2 < 1e280)) {
    c /= c.cwiseAbs().maxCoeff();
    n2 = c.squaredNorm();
  }
  const double s = 2.0 / n2;
  const double x = c[0], y = c[1], z = c[2], w = c[3];
  const double xs = x * s, ys = y * s, zs = z * s;
  const double wx = w * xs, wy = w * ys, wz = w * zs;
  const double xx = x * xs, xy = x * ys, xz = x * zs;
  const double yy = y * ys, yz = y * zs, zz = z * zs;
  Eigen::Matrix3d r;
  r << 1.0 - (yy + zz), xy - wz, xz + wy,  //
      xy + wz, 1.0 - (xx + zz), yz - wx,   //
      xz - wy, yz + wx, 1.0 - (xx + yy);
  return r;
}

/// Support of one body in body direction m: the octant's squared axes, the support point and
/// 1 / h(m) at the unit m (the Hessian forms multiply by it instead of dividing). The support
/// value h itself enters only f (evaluate()) and is not kept.
struct SupportEval {
  Eigen::Vector3d a2;     // squared semi-axes of m's octant
  Eigen::Vector3d point;  // body-frame support point s(m)
  double inverse = 0.0;   // 1 / h(m)
};

/// a_k^+ squared when m >= 0 (the + side, as PolyEllipsoid::octant_axes), else a_k^- squared,
/// without a branch: t * plus + (1 - t) * minus with t in {0, 1} is exact (one term is 0).
inline double select_octant(double m, double plus, double minus) {
  const double t = static_cast<double>(m >= 0.0);
  return t * plus + (1.0 - t) * minus;
}

/// The squared semi-axes of m's octant. `Predictable`: the signs of m are likely those of the
/// previous call at this site (Newton iterations), so branches are the cheapest selection;
/// otherwise (the first evaluation of a query, whose signs are random) the branch-free
/// select_octant, which saves the mispredictions.
template <bool Predictable = true>
inline Eigen::Vector3d octant_axes2(const std::array<double, 6>& axes2, bool ellipsoid, const Eigen::Vector3d& m) {
  // Branches, not index arithmetic, inside the iterations: measured faster (the octant rarely
  // changes between the iterations of one query, so the branches predict well; a computed-index
  // load sits on the critical path every time). An ellipsoid has one semi-axis per axis: no sign
  // test at all.
  if (ellipsoid) return {axes2[0], axes2[2], axes2[4]};
  if constexpr (Predictable)
    return {m[0] >= 0.0 ? axes2[0] : axes2[1], m[1] >= 0.0 ? axes2[2] : axes2[3], m[2] >= 0.0 ? axes2[4] : axes2[5]};
  else
    return {select_octant(m[0], axes2[0], axes2[1]), select_octant(m[1], axes2[2], axes2[3]),
            select_octant(m[2], axes2[4], axes2[5])};
}

/// Adds u^T H' u, u^T H' v and v^T H' v for the body support Hessian H' = (diag(a2) - s s^T) / h.
inline void add_hessian_forms(const SupportEval& e, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double& k11,
                              double& k12, double& k22) {
  const double pu = e.point.dot(u), pv = e.point.dot(v);
  const Eigen::Vector3d au = e.a2.cwiseProduct(u);
  k11 += (au.dot(u) - pu * pu) * e.inverse;
  k12 += (au.dot(v) - pu * pv) * e.inverse;
  k22 += (e.a2.cwiseProduct(v).dot(v) - pv * pv) * e.inverse;
}

/// Axis of a unit n's smallest component: the tangent basis below is built from it.
inline int tangent_axis(const Eigen::Vector3d& n) {
  const double ax = std::abs(n.x()), ay = std::abs(n.y()), az = std::abs(n.z());
  return ax <= ay ? (ax <= az ? 0 : 2) : (ay <= az ? 1 : 2);
}

/// Orthogonal tangent basis of a unit n without a division: with e the unit vector of axis k,
/// t1 = e - n_k n and t2 = n x e, both orthogonal to n and to each other and both of squared length
/// s2 = 1 - n_k^2 (>= 2/3, k being the axis of n's smallest component). The Newton step is
/// invariant under the choice of tangent basis once the metric s2 I is accounted for (see newton());
/// the orthonormal basis used before (Duff et al. 2017) cost a division on the critical path of
/// every iteration. e is built from k as 0/1 doubles and t2 as a cross product, not by a switch on
/// k: k is random from query to query, so the switch's indirect or conditional branch mispredicted
/// on the first iteration of most cold queries (measured: 4-5 % of a cold query; the products
/// with the zeros of e are exact, so the basis has the values of the switch's).
inline double tangent_basis(const Eigen::Vector3d& n, int k, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const double nk = n[k];
  const Eigen::Vector3d e(static_cast<double>(k == 0), static_cast<double>(k == 1), static_cast<double>(k == 2));
  t1 = e - nk * n;
  t2 = n.cross(e);
  return 1.0 - nk * nk;
}

/// The same basis rotated into B's frame from m = R^T n and the row k of R (R^T e): rotations
/// preserve cross products, so R^T t1 = R^T e - n_k m and R^T t2 = m x R^T e (no matrix product).
inline void rotated_tangent_basis(const Eigen::Vector3d& m, const Eigen::Vector3d& rk, double nk, Eigen::Vector3d& t1,
                                  Eigen::Vector3d& t2) {
  t1 = rk - nk * m;
  t2 = m.cross(rk);
}

struct Problem {
  Eigen::Matrix3d ra;  // A body -> world
  Eigen::Matrix3d r;   // B body -> A body
  std::array<double, 6> a2, b2;  // squared semi-axes
  bool a_ellipsoid = false, b_ellipsoid = false;  // a_k+ = a_k- on every axis (spheres included)
  Eigen::Vector3d d;   // c_B - c_A in A's body frame
  double d_norm = 0.0;
  double length = 0.0;          // the smaller minimum semi-axis: the scale of every tolerance
  double inverse_length = 0.0;  // 1 / length
  double inverse_length2 = 0.0;  // 1 / length^2
};

/// State at one unit normal (A's body frame).
struct Point {
  Eigen::Vector3d n;
  Eigen::Vector3d m;  // R^T n: n in B's frame
  double f = 0.0;
  Eigen::Vector3d g;        // s_A(n) - s_B(-n), relative to c_A
  Eigen::Vector3d sb_in_a;  // R s'_B(-R^T n): B's support point in A's frame, relative to c_B
  SupportEval sa, sb;
};

/// f, g and the supports at the direction of v, and n = v / |v|. v need not be unit (the Newton
/// trial point n + t T u is passed as is): f and the support values are homogeneous of degree 1, so
/// they are computed at v and scaled by 1 / |v|, and the square root of |v|^2 runs alongside the
/// support square roots instead of before them. Precondition: |v|^2 neither underflows nor overflows.
template <bool Predictable = true>
[[gnu::always_inline]] inline void evaluate(const Problem& p, const Eigen::Vector3d& v_in, Point& x) {
  // Work on local copies and store once at the end: the output may alias the input as far as
  // the compiler knows, and reloading after every store serialised the two bodies (measured 1.8x
  // slower).
  const Eigen::Vector3d v = v_in;
  const Eigen::Vector3d mb = -(p.r.transpose() * v);
  const double norm = std::sqrt(v.squaredNorm());
  SupportEval sa, sb;
  sa.a2 = octant_axes2<Predictable>(p.a2, p.a_ellipsoid, v);
  sb.a2 = octant_axes2<Predictable>(p.b2, p.b_ellipsoid, mb);
  const Eigen::Vector3d qa = sa.a2.cwiseProduct(v), qb = sb.a2.cwiseProduct(mb);
  // Both bodies' square roots and reciprocals as one packed operation each (sqrtpd, divpd: the
  // same correctly rounded results as the scalar ones, half the operations on the divider).
  const Eigen::Array2d h = Eigen::Array2d(qa.dot(v), qb.dot(mb)).sqrt();
  const Eigen::Array2d h_inverse = h.inverse();
  sa.inverse = h_inverse[0];
  sb.inverse = h_inverse[1];
  sa.point = qa * sa.inverse;
  sb.point = qb * sb.inverse;
  const double inverse_norm = 1.0 / norm;
  x.n = v * inverse_norm;
  x.m = mb * -inverse_norm;
  x.f = ((h[0] + h[1]) - v.dot(p.d)) * inverse_norm;
  sa.inverse *= norm;
  sb.inverse *= norm;
  const Eigen::Vector3d sb_in_a = p.r * sb.point;
  x.sb_in_a = sb_in_a;
  x.g = sa.point - sb_in_a - p.d;
  x.sa = sa;
  x.sb = sb;
}

/// A start direction, scaled into the range evaluate() accepts (unit only when it has to be).
inline bool start_direction(const Eigen::Vector3d& v, Eigen::Vector3d& out) {
  const double n2 = v.squaredNorm();
  if (n2 > 1e-280 && n2 < 1e280) {
    out = v;
    return true;
  }
  double unused = 0.0;
  return safe_direction(v, out, unused);
}

inline double objective(const Problem& p, const Eigen::Vector3d& n) {
  const Eigen::Vector3d mb = -(p.r.transpose() * n);
  const auto value = [](const std::array<double, 6>& axes2, const Eigen::Vector3d& m) {
    const double x = m[0] * m[0] * (m[0] >= 0.0 ? axes2[0] : axes2[1]);
    const double y = m[1] * m[1] * (m[1] >= 0.0 ? axes2[2] : axes2[3]);
    const double z = m[2] * m[2] * (m[2] >= 0.0 ? axes2[4] : axes2[5]);
    return std::sqrt(x + y + z);
  };
  return (value(p.a2, n) + value(p.b2, mb)) - n.dot(p.d);
}

struct LocalResult {
  Point x;
  int iterations = 0;
  double residual = 0.0;  // |tangential gradient| / length
  bool converged = false;
  bool pruned = false;  // stopped because it cannot beat the incumbent (see newton())
};

/// Riemannian Newton on the unit sphere in the gnomonic chart at the current iterate, with a
/// Levenberg shift when the chart Hessian is not safely positive definite, a trust radius, and an
/// Armijo backtracking line search. Converges to a local minimum (or stops at the round-off floor).
/// `out.x` holds the evaluated start on entry; the last accepted iterate is returned, and it is in
/// `out.x` on return when `settle` (else it may be in `spare`, Newton's second buffer: no copy).
///
/// With an `incumbent` (a converged local minimum of an earlier start of the multi-start), the run
/// is stopped (`pruned`) once it is in the quadratic regime of its own minimum and that minimum
/// cannot be the better answer: K is positive definite beyond the Levenberg floor (no shift) and
/// the Newton step is at most 0.2 (chart units, ~11 degrees), so the quadratic model predicts the
/// local minimum f* = f + slope / 2 (slope = G.u = -G^T K^-1 G) with an error of order |u|^3
/// times the third derivative, well below the margin 4 |slope| ~ 4 |u|^2 K.
/// Pruned when (a) f* exceeds the incumbent by more than 4 |slope| plus the round-off of f (the
/// run ends above the incumbent), or (b) the incumbent's normal lies within 4 |u| of n and f* is
/// within that margin of the incumbent's value (the run is converging to the incumbent itself).
/// Neither case can change the multi-start's answer beyond round-off; the deep-overlap oracle
/// tests and the benchmark check that.
const Point& newton(const Problem& p, double tol, int max_iterations, double floor_residual, LocalResult& out,
                    Point& spare, const Point* incumbent = nullptr, bool settle = true) {
  out.iterations = 0;
  out.converged = false;
  out.pruned = false;
  double radius = 1.0;  // trust radius in chart units (tan of the step angle)
  const double shift_floor = 1e-3 * p.length;
  const double noise_scale = 8.0 * std::numeric_limits<double>::epsilon();
  const double tol2 = tol * tol;
  // Two buffers, swapped on acceptance: the iterate is never copied inside the loop.
  Point* x = &out.x;
  Point* trial = &spare;
  for (;;) {
    // Locals, not loads through x: evaluate() writes through `trial`, which may alias x as far as
    // the compiler knows.
    const Eigen::Vector3d n = x->n;
    const double f = x->f;
    // Tangent basis T = (t1, t2) with T^T T = s2 I (no division). In this basis the gradient is
    // G = T^T g = s G_o, the chart Hessian K = T^T H T - f s2 I = s2 K_o and the step u = u_o / s
    // (G_o, K_o, u_o in an orthonormal basis), so T u, the slope G.u and the Newton iterates are
    // those of the orthonormal chart; the metric enters only the tests below.
    const int k = tangent_axis(n);
    Eigen::Vector3d t1, t2;
    const double s2 = tangent_basis(n, k, t1, t2);
    const double g1 = t1.dot(x->g), g2 = t2.dot(x->g);
    // The residual |G_o| / L is tested squared, |G|^2 / L^2 <= tol^2 s2, and its square root
    // taken only on exit: the division and root sat on every iteration's critical path.
    const double gg = (g1 * g1 + g2 * g2) * p.inverse_length2;
    const auto residual = [&] { return std::sqrt(gg / s2); };
    if (!std::isfinite(gg)) {
      out.residual = residual();
      break;
    }
    if (gg <= tol2 * s2) {
      out.residual = residual();
      out.converged = true;
      break;
    }
    if (out.iterations >= max_iterations) {
      out.residual = residual();
      break;
    }
    ++out.iterations;
    // Chart Hessian: A's forms with t1, t2 directly (A's frame), B's with R^T t1, R^T t2.
    double k11 = -f * s2, k12 = 0.0, k22 = -f * s2;
    add_hessian_forms(x->sa, t1, t2, k11, k12, k22);
    {
      Eigen::Vector3d b1, b2;
      rotated_tangent_basis(x->m, p.r.row(k).transpose(), n[k], b1, b2);
      add_hessian_forms(x->sb, b1, b2, k11, k12, k22);
    }
    // Levenberg shift so that the smaller eigenvalue of K_o is at least shift_floor (of K: s2
    // times that). The common case, K - s2 shift_floor I positive semi-definite, is decided
    // without the eigenvalue's square root.
    const double floor_k = shift_floor * s2;
    double shift = 0.0;
    const double e11 = k11 - floor_k, e22 = k22 - floor_k;
    if (!(e11 >= 0.0 && e22 >= 0.0 && e11 * e22 >= k12 * k12)) {
      const double mean = 0.5 * (k11 + k22);
      const double root = std::sqrt(0.25 * (k11 - k22) * (k11 - k22) + k12 * k12);
      const double lambda_min = mean - root;
      shift = lambda_min >= floor_k ? 0.0 : floor_k - lambda_min;
    }
    const double h11 = k11 + shift, h22 = k22 + shift;
    const double det = h11 * h22 - k12 * k12;
    // u = -w / det with w = adj(H) G. The trial direction n + t T u is passed to evaluate()
    // unnormalised, so it is scaled by det / L^2 (a positive number of order one): the division
    // by det then stays off the trial's critical path (it feeds only the tests below).
    const double w1 = h22 * g1 - k12 * g2, w2 = h11 * g2 - k12 * g1;
    const double inverse_det = 1.0 / det;
    double u1 = -w1 * inverse_det;
    double u2 = -w2 * inverse_det;
    double base = det * p.inverse_length2;
    Eigen::Vector3d tu = (w1 * -p.inverse_length2) * t1 + (w2 * -p.inverse_length2) * t2;
    bool scaled = true;
    if (!std::isfinite(u1) || !std::isfinite(u2)) {  // degenerate model: steepest descent
      const double scale = 1.0 / ((0.5 * std::abs(k11 + k22) + p.length * s2));
      u1 = -g1 * scale;
      u2 = -g2 * scale;
      scaled = false;
    }
    const double step2 = (u1 * u1 + u2 * u2) * s2;  // |T u|^2 = |u_o|^2
    double step = -1.0;  // |u_o|, computed only when needed
    if (step2 > radius * radius) {
      step = std::sqrt(step2);
      u1 *= radius / step;
      u2 *= radius / step;
      step = radius;
      scaled = false;
    }
    if (!scaled || !(base > 1e-60 && base < 1e60)) {
      base = 1.0;
      tu = u1 * t1 + u2 * t2;
    }
    // Armijo backtracking. Near the solution the predicted decrease drops below the round-off of
    // f; then a pure Newton step (no shift) is taken as is: it is the quadratic-convergence regime.
    const double slope = g1 * u1 + g2 * u2;  // < 0
    const double f_noise = noise_scale * (std::abs(f) + p.d_norm + p.length);
    if (incumbent != nullptr && shift == 0.0 && scaled && step2 <= 0.2 * 0.2) {
      const double predicted = f + 0.5 * slope;
      const double margin = -4.0 * slope + f_noise;
      const bool above = predicted > incumbent->f + margin;
      const bool same = (n - incumbent->n).squaredNorm() <= 16.0 * step2 && predicted >= incumbent->f - margin;
      if (above || same) {
        out.residual = residual();
        out.pruned = true;
        break;
      }
    }
    const Eigen::Vector3d base_n = base * n;
    bool accepted = false;
    double t = 1.0;
    for (int ls = 0; ls < 40; ++ls) {
      // |n + t T u| >= 1 (T u is tangent) and <= ~17 (the trust radius), times base in
      // (1e-60, 1e60): in evaluate()'s range.
      evaluate(p, base_n + t * tu, *trial);
      if (trial->f <= f + 1e-4 * t * slope || (shift == 0.0 && t == 1.0 && -slope <= f_noise)) {
        accepted = true;
        break;
      }
      t *= 0.5;
    }
    if (!accepted) {
      // No decrease representable: we are at the round-off floor of f.
      out.residual = residual();
      out.converged = out.residual <= floor_residual;
      break;
    }
    if (t == 1.0) {
      radius = std::min(2.0 * radius, 4.0);
    } else {
      if (step < 0.0) step = std::sqrt(step2);
      radius = std::max(t * step, 1e-12);
    }
    std::swap(x, trial);
  }
  if (settle && x != &out.x) out.x = *x;
  return *x;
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
  // The cheap bound min^2/max per body (<= the octant-wise radius) without a division.
  const double amin = a.min_semi_axis(), amax = a.max_semi_axis(), bmin = b.min_semi_axis(), bmax = b.max_semi_axis();
  if (f * amax * bmax < amin * amin * bmax + bmin * bmin * amax) return true;
  return f < min_curvature_radius(a) + min_curvature_radius(b);
}

/// A good cold start: the centre line bent by the bodies' shapes, n ~ (M_A + M_B)^-2 d with
/// M = R diag(a) R^T (exact for two aligned similar ellipsoids at grazing contact), in A's frame
/// M = diag(a_A) + R diag(a_B) R^T, where a are the semi-axes of the octant of each body that faces
/// the other (A's octant of d, B's octant of -d): for poly-ellipsoids that is the half that meets
/// the other body, and it saves about 0.6 Newton iterations on the carrot and half-dome presets
/// over the mean of the +- semi-axes (measured; docs/contact.md). M is symmetric positive definite,
/// so M^-2 d has the direction of adj(M) adj(M) d: no division. M is scaled by 1 / L^4 so that
/// adj(M)^2 d stays in range (below).
Eigen::Vector3d scaled_centre_line(const Problem& p) {
  const Eigen::Matrix3d& r = p.r;
  const Eigen::Vector3d db = r.transpose() * p.d;  // d in B's frame; B faces -d
  // Branch-free: the signs are random from query to query.
  const Eigen::Vector3d ma = octant_axes2<false>(p.a2, p.a_ellipsoid, p.d);
  const Eigen::Vector3d mb = octant_axes2<false>(p.b2, p.b_ellipsoid, -db);
  // Along the centre line: h_A = |diag(a) d|, h_B = |diag(b) R^T d| (squared semi-axes of the
  // facing octants), and the tangent ellipsoid hB diag(a^2) + hA R diag(b^2) R^T (symmetric).
  const double ha = std::sqrt(ma.dot(p.d.cwiseAbs2())), hb = std::sqrt(mb.dot(db.cwiseAbs2()));
  // M scaled by 1 / L^4 (L the smaller minimum semi-axis) so that adj(M) d stays in range whatever
  // the particle size: M' ~ |d| / L, and |adj(M') d| ~ |d|^3 / L^2. The factor is known before the
  // square roots, so it costs one multiplication beside them instead of a division by the trace
  // after M (measured: -1.5 % of a cold query). A start out of range is rescaled or replaced by the
  // centre line (solve_support_contact).
  const double scale = p.inverse_length2 * p.inverse_length2;
  const Eigen::Vector3d sa = ma * (hb * scale), sb = mb * (ha * scale);
  const Eigen::Vector3d r0 = r.row(0).transpose().cwiseProduct(sb);
  const Eigen::Vector3d r1 = r.row(1).transpose().cwiseProduct(sb);
  const Eigen::Vector3d r2 = r.row(2).transpose().cwiseProduct(sb);
  const double m00 = sa[0] + r0.dot(r.row(0)), m11 = sa[1] + r1.dot(r.row(1)), m22 = sa[2] + r2.dot(r.row(2));
  const double m01 = r0.dot(r.row(1)), m02 = r0.dot(r.row(2)), m12 = r1.dot(r.row(2));
  return Eigen::Vector3d((m11 * m22 - m12 * m12) * p.d[0] + (m02 * m12 - m01 * m22) * p.d[1] +
                             (m01 * m12 - m02 * m11) * p.d[2],
                         (m02 * m12 - m01 * m22) * p.d[0] + (m00 * m22 - m02 * m02) * p.d[1] +
                             (m01 * m02 - m00 * m12) * p.d[2],
                         (m01 * m12 - m02 * m11) * p.d[0] + (m01 * m02 - m00 * m12) * p.d[1] +
                             (m00 * m11 - m01 * m01) * p.d[2]);
}

/// The posed pair in A's body frame: R from the relative quaternion conj(q_A) q_B (rotation_of
/// normalises it), d = R_A^T (c_B - c_A) relative to c_A.
Problem make_problem(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b) {
  Problem p;
  p.ra = rotation_of(pose_a.orientation);
  p.r = rotation_of(pose_a.orientation.conjugate() * pose_b.orientation);
  p.d.noalias() = p.ra.transpose() * (pose_b.position - pose_a.position);
  p.d_norm = p.d.norm();
  for (int i = 0; i < 6; ++i) {
    p.a2[i] = a.semi_axes()[i] * a.semi_axes()[i];
    p.b2[i] = b.semi_axes()[i] * b.semi_axes()[i];
  }
  p.a_ellipsoid = a.kind() != ShapeKind::poly_ellipsoid;
  p.b_ellipsoid = b.kind() != ShapeKind::poly_ellipsoid;
  p.length = std::min(a.min_semi_axis(), b.min_semi_axis());
  p.inverse_length = 1.0 / p.length;
  p.inverse_length2 = p.inverse_length * p.inverse_length;
  return p;
}

/// The solver core, writing into `r` (a default-constructed result: the curvature fields are left
/// as they are unless requested). `dense` is the secondary (fallback) mode: ten times the iteration cap and, on
/// top of the axis starts, the best eight of 512 quasi-uniform directions (a Fibonacci lattice),
/// all refined, the smallest converged minimum kept.
void solve_support_contact(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                           const ContactOptions& options, bool dense, ContactResult& r) {
  const Problem p = make_problem(a, pose_a, b, pose_b);
  const double tol = std::max(options.relative_tolerance, 0.0);
  const int max_iterations = std::max(options.max_iterations, 1) * (dense ? 10 : 1);
  // Round-off floor of the tangential gradient (relative): the support points carry ~eps of the
  // larger body size and of |d|.
  const double floor_residual =
      std::max(tol, 64.0 * std::numeric_limits<double>::epsilon() *
                        (p.d_norm + a.max_semi_axis() + b.max_semi_axis()) * p.inverse_length);

  // Starts, in order: the warm start (rotated into A's frame), else the scaled centre line. The
  // start is evaluated here and Newton continues from that evaluation.
  LocalResult best, run;
  // Newton's second buffer. The first run's last iterate is read where it lies (`last`), not
  // copied into best.x, unless the multi-start needs best.x (measured: -3 % of a cold query).
  Point spare;
  const Point* last = &best.x;
  int iterations = 0;
  bool have_best = false;
  bool have_start = false;
  Eigen::Vector3d start;
  if (options.initial_normal != nullptr && finite(*options.initial_normal) &&
      start_direction(p.ra.transpose() * *options.initial_normal, start)) {
    evaluate<false>(p, start, best.x);
    have_start = true;
  }
  Eigen::Vector3d line;
  const bool have_line = start_direction(p.d, line);
  if (!have_start && have_line) {
    // The scaled centre line alone: comparing it with the plain centre line cost one evaluation
    // per query and paid back less (measured: 5.4 -> 4.4 evaluations per prolate query, the same
    // Newton iterations). The centre line is still among the multi-start directions.
    Eigen::Vector3d scaled;
    if (!start_direction(scaled_centre_line(p), scaled)) scaled = line;
    evaluate<false>(p, scaled, best.x);
    have_start = true;
  }
  if (have_start) {
    last = &newton(p, tol, max_iterations, floor_residual, best, spare, nullptr, false);
    iterations += best.iterations;
    have_best = std::isfinite(last->f);
  }
  if (dense || !have_best || !best.converged || !certified_global(a, b, last->f)) {
    if (last != &best.x) best.x = *last;
    last = &best.x;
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
    // In A's frame A's axes are the unit vectors and B's are the columns of R.
    for (int k = 0; k < 3; ++k) {
      starts[count++] = Eigen::Vector3d::Unit(k);
      starts[count++] = -Eigen::Vector3d::Unit(k);
      starts[count++] = p.r.col(k);
      starts[count++] = -p.r.col(k);
    }
    if (have_line) starts[count++] = line;
    // Every start is evaluated first and the runs go in increasing order of f at the start: the
    // lowest start reached the global minimum in 261 of the 266 uncertified deep-overlap queries
    // of the benchmark, so the incumbent is usually the answer from the first run on and the
    // later runs are pruned (newton()) as soon as they are in their quadratic regime.
    Point evaluated[14 + dense_keep];
    int order[14 + dense_keep];
    for (int i = 0; i < count; ++i) {
      evaluate<false>(p, starts[i], evaluated[i]);
      int j = i;
      const double fi = std::isfinite(evaluated[i].f) ? evaluated[i].f : std::numeric_limits<double>::infinity();
      while (j > 0 && !(evaluated[order[j - 1]].f <= fi)) {
        order[j] = order[j - 1];
        --j;
      }
      order[j] = i;
    }
    for (int i = 0; i < count; ++i) {
      run.x = evaluated[order[i]];
      newton(p, tol, max_iterations, floor_residual, run, spare, !dense && have_best && best.converged ? &best.x : nullptr);
      iterations += run.iterations;
      if (run.pruned || !std::isfinite(run.x.f)) continue;
      const bool better = !have_best || (run.converged && !best.converged) ||
                          (run.converged == best.converged && run.x.f < best.x.f);
      if (better) {
        best = run;
        have_best = true;
      }
      if (!dense && best.converged && certified_global(a, b, best.x.f)) break;
    }
  }

  if (!have_best) {
    r = conservative_result(a, pose_a, b, pose_b);
    r.iterations = iterations;
    return;
  }
  const Point& x = *last;
  r.penetration = x.f;
  r.overlap = x.f > 0.0;
  r.normal.noalias() = p.ra * x.n;
  r.witness_a.noalias() = p.ra * x.sa.point;
  r.witness_a += pose_a.position;
  // s_B(-n) in the world: R_A (R s'_B), and relative to c_B, so that B's witness keeps its digits.
  r.witness_b.noalias() = p.ra * x.sb_in_a;
  r.witness_b += pose_b.position;
  r.contact_point = 0.5 * (r.witness_a + r.witness_b);
  r.iterations = iterations;
  r.residual = best.residual;
  r.status = best.converged ? ContactStatus::converged : ContactStatus::not_converged;
  if (options.compute_curvatures) {
    r.curvature_a = world_curvatures(a, p.ra, x.sa.point);
    r.curvature_b = world_curvatures(b, Eigen::Matrix3d(p.ra * p.r), x.sb.point);
  }
}

/// Whether every field of r that the query filled is finite; the curvature fields only when
/// `curvatures` (otherwise they hold their finite defaults).
bool all_finite(const ContactResult& r, bool curvatures) {
  // 0 * x is 0 for every finite x and NaN for an infinity or a NaN, so the sum of the products is
  // 0 exactly when every field is finite: one test instead of 29 branches (a sum of the fields
  // themselves could overflow). Two fields per packed operation (Eigen::Array2d).
  using Pair = Eigen::Array2d;
  Pair acc = 0.0 * Pair(r.penetration, r.residual);
  acc += 0.0 * Pair(r.normal[0], r.normal[1]);
  acc += 0.0 * Pair(r.normal[2], r.witness_a[0]);
  acc += 0.0 * Pair(r.witness_a[1], r.witness_a[2]);
  acc += 0.0 * Pair(r.witness_b[0], r.witness_b[1]);
  acc += 0.0 * Pair(r.witness_b[2], r.contact_point[0]);
  acc += 0.0 * Pair(r.contact_point[1], r.contact_point[2]);
  if (curvatures) {
    for (const PrincipalCurvatures* c : {&r.curvature_a, &r.curvature_b}) {
      acc += 0.0 * Pair(c->kappa_max, c->kappa_min);
      acc += 0.0 * Pair(c->direction_max[0], c->direction_max[1]);
      acc += 0.0 * Pair(c->direction_max[2], c->direction_min[0]);
      acc += 0.0 * Pair(c->direction_min[1], c->direction_min[2]);
    }
  }
  return acc[0] + acc[1] == 0.0;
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
  if (!all_finite(r, options.compute_curvatures)) {  // e.g. semi-axes and coordinates whose products overflow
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
    solve_support_contact(a, pose_a, b, pose_b, options, false, r);
    if (r.status != ContactStatus::converged) {
      // Fallback 1: dense starts, ten times the iteration cap.
      ContactResult second;
      solve_support_contact(a, pose_a, b, pose_b, options, true, second);
      second.iterations += r.iterations;
      if (second.status == ContactStatus::converged && all_finite(second, options.compute_curvatures)) {
        second.status = ContactStatus::fallback_used;
        r = second;
      } else {
        // Fallback 2: libccd GJK+EPA on the same support functions (robust, ~1e-5 accurate).
        ContactOptions ccd_options = options;
        ccd_options.method = ContactMethod::libccd_gjk_epa;
        ContactResult third = contact_libccd(a, pose_a, b, pose_b, ccd_options, nullptr);
        if (third.status == ContactStatus::converged && all_finite(third, options.compute_curvatures)) {
          third.status = ContactStatus::fallback_used;
          third.iterations += second.iterations;
          r = third;
        } else if (all_finite(second, options.compute_curvatures) && (!all_finite(r, options.compute_curvatures) || second.penetration < r.penetration)) {
          r = second;  // the better non-converged iterate (f at any n bounds P from above)
        }
      }
    }
    if (!all_finite(r, options.compute_curvatures)) {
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
