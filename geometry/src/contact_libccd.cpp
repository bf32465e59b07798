/// @file
/// The libccd method: GJK+EPA (ccdGJKPenetration) and MPR (ccdMPRPenetration) of Debian's
/// libccd 2.1 on the analytic support function of each posed poly-ellipsoid (no mesh), plus our
/// own support-function GJK distance for separated pairs (libccd 2.1 has only a boolean GJK for
/// them). See docs/contact-methods.md for the conventions and the measured accuracy.
///
/// Everything runs in the pair frame of contact_backend_util.hpp (origin at A, unit L = the
/// smaller minimum semi-axis), so `libccd_relative_tolerance` is handed to libccd unchanged as
/// epa_tolerance = mpr_tolerance = dist_tolerance, and the answer is invariant under a common
/// translation and scale-free. Caveats measured in ECOSYSTEM §2 that this file does not hide:
///  * MPR's depth is along the centre line, not the minimum translation distance;
///  * EPA's achieved length accuracy is about max(tol / P, sqrt(tol)) in units of L;
///  * libccd's GJK misses a few overlaps below ~1e-5 L: those come back through our GJK as
///    "touching" (P = 0, status not_converged), never with a wrong sign beyond that.

#include "contact_backend_util.hpp"

#include <ccd/ccd.h>

#include <array>
#include <cmath>
#include <limits>

namespace grainpack {
namespace detail {
namespace {

/// Iteration cap handed to libccd's GJK. ECOSYSTEM §2: a cap of 20 makes GJK report "no
/// overlap" for 10 % of pairs at P = 1e-3 a_min; 500 is never reached on smooth bodies and still
/// bounds the cost of a degenerate query.
constexpr unsigned long libccd_max_iterations = 500;
/// Cap of our GJK distance loop: on the smooth support functions it converges linearly, to the
/// 1e-10 default in 10-40 iterations (measured in the validation suite).
constexpr int gjk_distance_max_iterations = 200;

void ccd_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* s = static_cast<const PairFrameShape*>(obj);
  Eigen::Vector3d d(dir->v[0], dir->v[1], dir->v[2]);
  // libccd normalises its directions, but a degenerate simplex can hand us a zero vector; any
  // direction then gives a valid support point.
  if (!(d.squaredNorm() > 0.0) || !all_finite(d)) d = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d p = s->support(d);
  out->v[0] = p[0];
  out->v[1] = p[1];
  out->v[2] = p[2];
}

void ccd_center(const void* obj, ccd_vec3_t* c) {
  const auto* s = static_cast<const PairFrameShape*>(obj);
  c->v[0] = s->centre[0];
  c->v[1] = s->centre[1];
  c->v[2] = s->centre[2];
}

struct SimplexVertex {
  Eigen::Vector3d w;  ///< a - b, a point of the Minkowski difference A - B
  Eigen::Vector3d a;
  Eigen::Vector3d b;
};

/// Closest point to the origin of the affine hull of the points in `mask`, if it lies strictly
/// inside their convex hull (all barycentric weights positive). Returns false for a degenerate
/// (near-flat) subset; the closest point of the hull is then found on one of its faces.
bool closest_in_subset(const std::array<SimplexVertex, 4>& s, int mask, Eigen::Vector3d& v, std::array<double, 4>& lambda,
                       bool& encloses_origin) {
  int idx[4];
  int m = 0;
  for (int i = 0; i < 4; ++i)
    if (mask & (1 << i)) idx[m++] = i;
  lambda.fill(0.0);
  encloses_origin = false;
  if (m == 1) {
    v = s[idx[0]].w;
    lambda[idx[0]] = 1.0;
    return true;
  }
  const Eigen::Vector3d& p0 = s[idx[0]].w;
  Eigen::Matrix<double, 3, 3> e;
  for (int j = 1; j < m; ++j) e.col(j - 1) = s[idx[j]].w - p0;
  const int k = m - 1;
  Eigen::Matrix3d g = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  g.topLeftCorner(k, k) = e.leftCols(k).transpose() * e.leftCols(k);
  rhs.head(k) = -(e.leftCols(k).transpose() * p0);
  // Degeneracy: det(G) relative to the product of its diagonal is the squared "sine" of the
  // simplex; below 1e-20 the solve loses every digit and a lower-dimensional face is as good.
  double diag = 1.0;
  for (int j = 0; j < k; ++j) diag *= g(j, j);
  const double det = g.topLeftCorner(k, k).determinant();
  if (!(diag > 0.0) || !(det > 1e-20 * diag)) return false;
  Eigen::Vector3d mu = Eigen::Vector3d::Zero();
  mu.head(k) = g.topLeftCorner(k, k).ldlt().solve(rhs.head(k));
  double l0 = 1.0;
  for (int j = 0; j < k; ++j) {
    if (!(mu[j] > 0.0)) return false;
    l0 -= mu[j];
    lambda[idx[j + 1]] = mu[j];
  }
  if (!(l0 > 0.0)) return false;
  lambda[idx[0]] = l0;
  if (m == 4) {
    encloses_origin = true;
    v.setZero();
  } else {
    v = p0 + e.leftCols(k) * mu.head(k);
  }
  return true;
}

}  // namespace

GjkDistanceResult gjk_distance(const PairFrame& f, double tolerance, int max_iterations) {
  GjkDistanceResult out;
  std::array<SimplexVertex, 4> s;
  int count = 0;
  Eigen::Vector3d v = f.a.centre - f.b.centre;  // initial guess of the closest point of A - B
  if (!(v.squaredNorm() > 0.0)) v = Eigen::Vector3d::UnitX();
  double best_lower = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_normal = -v.normalized();
  for (int it = 1; it <= max_iterations; ++it) {
    out.iterations = it;
    const double vn = v.norm();
    const Eigen::Vector3d vhat = v / vn;
    SimplexVertex nv;
    nv.a = f.a.support(-vhat);
    nv.b = f.b.support(vhat);
    nv.w = nv.a - nv.b;
    // Lower bound on the distance from the separating plane of direction vhat: -g(-vhat).
    const double lower = vhat.dot(nv.w);
    if (lower > best_lower) {
      best_lower = lower;
      best_normal = -vhat;
    }
    out.gap = vn - best_lower;
    if (count > 0 && out.gap <= tolerance) {
      out.converged = true;
      break;
    }
    bool duplicate = false;
    for (int i = 0; i < count; ++i)
      if ((s[i].w - nv.w).squaredNorm() <= 1e-28 * (1.0 + nv.w.squaredNorm())) duplicate = true;
    if (duplicate) {
      // No further progress possible in double precision: the gap is what round-off allows.
      out.converged = out.gap <= std::max(tolerance, 1e-12 * (1.0 + vn));
      break;
    }
    s[count++] = nv;
    // Closest point of the simplex hull: the minimum over the sub-simplices whose affine
    // projection of the origin falls inside them (enumeration of the 2^count - 1 subsets).
    double best = std::numeric_limits<double>::infinity();
    int best_mask = 0;
    Eigen::Vector3d best_v = v;
    bool enclosed = false;
    for (int mask = 1; mask < (1 << count); ++mask) {
      Eigen::Vector3d cand;
      std::array<double, 4> lambda{};
      bool encl = false;
      if (!closest_in_subset(s, mask, cand, lambda, encl)) continue;
      if (encl) {
        enclosed = true;
        break;
      }
      const double d2 = cand.squaredNorm();
      if (d2 < best) {
        best = d2;
        best_mask = mask;
        best_v = cand;
      }
    }
    // The origin inside the simplex, or on it within round-off of the simplex coordinates (a
    // face through the origin makes the tetrahedron test undecidable and GJK would cycle):
    // overlap or touching.
    double scale2 = 0.0;
    for (int i = 0; i < count; ++i) scale2 = std::max(scale2, s[i].w.squaredNorm());
    if (enclosed || best <= 1e-24 * scale2) {
      out.overlap = true;
      break;
    }
    // GJK decreases |v| strictly in exact arithmetic; no decrease means round-off has won.
    if (best >= vn * vn && count > 1) {
      out.converged = out.gap <= std::max(tolerance, 1e-12 * (1.0 + vn));
      break;
    }
    std::array<SimplexVertex, 4> reduced;
    int m = 0;
    for (int i = 0; i < count; ++i)
      if (best_mask & (1 << i)) reduced[m++] = s[i];
    s = reduced;
    count = m;
    v = best_v;
  }
  out.normal = best_normal;
  out.witness_a = f.a.support(best_normal);
  out.witness_b = f.b.support(-best_normal);
  out.distance = out.overlap ? 0.0 : std::max(best_lower, 0.0);
  return out;
}

}  // namespace detail

ContactResult contact_libccd(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                             const ContactOptions& options, ContactCounters* counters) {
  using namespace detail;
  if (!poses_finite(pose_a, pose_b)) {
    const ContactResult failed = non_finite_pose_result(a, b);
    count_result(counters, failed);
    return failed;
  }
  ContactResult r;
  const PairFrame f(a, pose_a, b, pose_b);
  // Below 1e-14 L the EPA stopping rule (a squared length below tol) asks for a polytope finer
  // than round-off; above 1e-2 the answer is meaningless. Clamp rather than loop or mislead.
  double tol = options.libccd_relative_tolerance;
  if (!std::isfinite(tol)) tol = 1e-10;
  tol = std::clamp(tol, 1e-14, 1e-2);

  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = ccd_support;
  ccd.support2 = ccd_support;
  ccd.center1 = ccd_center;
  ccd.center2 = ccd_center;
  ccd.max_iterations = libccd_max_iterations;
  ccd.epa_tolerance = tol;
  ccd.mpr_tolerance = tol;
  ccd.dist_tolerance = tol;

  // An overlap answer from libccd, with the a-posteriori residual |g(n) - depth| (g(n) >= P for
  // every n). Returns false if libccd handed back non-finite numbers.
  auto from_libccd = [&](ccd_real_t depth, const ccd_vec3_t& dir, const ccd_vec3_t& pos, ContactResult& out) {
    // libccd: translating B by +depth dir separates the pair, so dir is our normal (A to B);
    // pos is libccd's contact position, taken as the midpoint of the witness points, which sit
    // depth/2 either side of it along dir (witness_a - witness_b = P n by construction).
    Eigen::Vector3d n(dir.v[0], dir.v[1], dir.v[2]);
    const double nn = n.norm();
    const Eigen::Vector3d p(pos.v[0], pos.v[1], pos.v[2]);
    if (!(nn > 0.0) || !std::isfinite(nn) || !std::isfinite(depth) || !all_finite(p)) return false;
    n /= nn;
    set_world_result(out, f, depth, n, p + 0.5 * depth * n, p - 0.5 * depth * n);
    out.overlap = true;
    out.status = ContactStatus::converged;
    out.residual = std::abs(overlap_along(f, n) - depth);
    return true;
  };

  ccd_real_t depth = 0.0;
  ccd_vec3_t dir{}, pos{};
  const bool mpr = options.method == ContactMethod::libccd_mpr;
  const int rc = mpr ? ccdMPRPenetration(&f.a, &f.b, &ccd, &depth, &dir, &pos)
                     : ccdGJKPenetration(&f.a, &f.b, &ccd, &depth, &dir, &pos);
  bool have = rc == 0 && from_libccd(depth, dir, pos, r);
  if (rc == -1) {
    // Separated according to libccd: libccd 2.1 returns no distance, so run our GJK distance on
    // the same support functions (same tolerance, units of L).
    const GjkDistanceResult g = gjk_distance(f, tol, gjk_distance_max_iterations);
    r.iterations = g.iterations;
    r.residual = g.gap;
    if (g.overlap) {
      // An overlap below libccd's GJK resolution (~1e-5 L, ECOSYSTEM §2) that ours encloses:
      // report touching along the best separating direction found.
      set_world_result(r, f, 0.0, g.normal, g.witness_a, g.witness_b);
      r.status = ContactStatus::not_converged;
    } else {
      set_world_result(r, f, -g.distance, g.normal, g.witness_a, g.witness_b);
      r.status = g.converged ? ContactStatus::converged : ContactStatus::not_converged;
    }
  } else if (have && !mpr && r.residual > 1e-2) {
    // EPA's direction is wrong, not just inaccurate: g(n) exceeds its depth by more than 1e-2 L.
    // Measured on libccd 2.1 for (i) grazing pairs below its resolution, where the nearest face
    // can point the wrong way (n flipped), and (ii) deep overlaps and near-coincident centres,
    // where EPA stops early (two unit spheres 1e-3 apart: depth 7e-16 instead of 1.8). Our GJK
    // tells them apart: separated -> its distance; touching (upper bound g(n) <= sqrt(tol) L) ->
    // that bound; deep -> libccd's MPR, whose centre-line depth is an upper bound of P, so an
    // overlap is never under-reported.
    const GjkDistanceResult g = gjk_distance(f, tol, gjk_distance_max_iterations);
    const double upper = overlap_along(f, g.normal);
    if (!g.overlap) {
      set_world_result(r, f, -g.distance, g.normal, g.witness_a, g.witness_b);
      r.residual = g.gap;
    } else if (upper <= std::sqrt(tol)) {
      set_world_result(r, f, std::max(upper, 0.0), g.normal, g.witness_a, g.witness_b);
      r.residual = g.gap;
    } else {
      ContactResult m;
      ccd_real_t mdepth = 0.0;
      ccd_vec3_t mdir{}, mpos{};
      if (ccdMPRPenetration(&f.a, &f.b, &ccd, &mdepth, &mdir, &mpos) == 0 && from_libccd(mdepth, mdir, mpos, m)) r = m;
    }
    r.iterations = g.iterations;
    r.status = ContactStatus::fallback_used;
  } else if (!have) {
    r = centre_line_guess(f);  // -2 (allocation failure inside libccd) or non-finite output
  }
  if (!result_finite(r)) r = centre_line_guess(f);
  if (options.compute_curvatures) fill_curvatures(r, a, pose_a, b, pose_b);
  count_result(counters, r);
  return r;
}

}  // namespace grainpack
