// A tighter bounding sphere for the packer's broad phase (see mc.hpp, detail::enclosing_sphere).
//
// Why: the broad phase and the pair loop of run_mc test bounding spheres. The sphere about the
// centroid is loose for bodies whose centroid is far from the middle of their extent: the carrot
// (1, 0.4, 0.4, 0.4, 0.4, 0.4) r has its centroid at x1 = 0.225 r and a radius of 0.775 r about it,
// while the sphere about x1 = 0.3 r has radius 0.7 r, (0.775 / 0.7)^3 = 1.36 times fewer
// candidate pairs in the same volume.
//
// How: the farthest-point distance R(o) = max over the surface of |x - o| by branch and bound over
// each octant's patch x(theta, phi) = (s1 b1 cos theta, s2 b2 sin theta cos phi, s3 b3 sin theta sin phi)
// with a rigorous second-order bound (below), so R(o) is an upper bound within a set tolerance of the
// true value whatever the shape; then the centre with the smallest R among a few candidates.
#include "grainpack/packing/mc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace grainpack::detail {
namespace {

constexpr double half_pi = 1.5707963267948966;

struct Patch {
  double t, p;    // centre (theta, phi), rad
  double ht, hp;  // half-widths, rad
  double g, gt, gp;  // |x - o|^2 and its partial derivatives at the centre
};

// g = |x - o|^2 and dg/dtheta, dg/dphi at (t, p) on the octant patch with signed semi-axes sb.
inline void evaluate(const Eigen::Vector3d& sb, const Eigen::Vector3d& o, Patch& q) {
  const double ct = std::cos(q.t), st = std::sin(q.t), cp = std::cos(q.p), sp = std::sin(q.p);
  const Eigen::Vector3d x(sb[0] * ct, sb[1] * st * cp, sb[2] * st * sp);
  const Eigen::Vector3d xt(-sb[0] * st, sb[1] * ct * cp, sb[2] * ct * sp);
  const Eigen::Vector3d xp(0.0, -sb[1] * st * sp, sb[2] * st * cp);
  const Eigen::Vector3d d = x - o;
  q.g = d.squaredNorm();
  q.gt = 2.0 * d.dot(xt);
  q.gp = 2.0 * d.dot(xp);
}

// With a cutoff: stops as soon as a surface point farther than `cutoff` is found, and then returns
// a value >= cutoff (not an upper bound): enclosing_sphere needs to know only whether a candidate
// centre beats the best one so far.
double farthest_or_cutoff(const PolyEllipsoid& shape, const Eigen::Vector3d& point, double cutoff) {
  const SemiAxes& a = shape.semi_axes();
  const double a_max = shape.max_semi_axis();
  if (shape.kind() == ShapeKind::sphere) return (a_max + point.norm()) * (1.0 + 1e-15);
  // Tolerance on g = |x - o|^2: 1e-4 a_max^2, i.e. R(o) at most 1e-4 a_max / (2 R / a_max) above the
  // true value (R >= a_max / 2 for any centre inside the body: at most 1e-4 a_max; for a broad-phase radius a
  // finer answer buys nothing).
  const double tol = 1e-4 * a_max * a_max;
  const double cut2 = cutoff * cutoff;
  const double dist_bound = a_max + point.norm();  // |x - o| <= D on the whole surface
  // Budget of patch evaluations: the presets need a few thousand. A nearly spherical octant (g
  // almost constant) could use up any budget; when it is reached the largest remaining upper
  // bound is the answer (still an upper bound; with best-first order at most ~1e-4 a_max^2 above).
  constexpr std::size_t budget = 400000;
  struct Octant {
    Eigen::Vector3d sb;  // signed semi-axes
    double b = 0.0;      // largest semi-axis of the octant
  };
  std::array<Octant, 8> oct;
  double best = 0.0;  // largest g at a surface point seen so far: a lower bound of R^2
  // Best-first branch and bound over all octants: always split the patch with the largest upper
  // bound; stop when it is within tol of the best value found (every other patch is below it).
  struct Entry {
    double ub;
    Patch q;
    int o;
  };
  std::vector<Entry> h;
  auto less = [](const Entry& x, const Entry& y) { return x.ub < y.ub; };
  // Upper bound of g on a patch. Along (dt, dp) from the centre, with s = sin(theta) at the patch's
  // largest theta: |x'| <= b (|dt| + s |dp|) (|x_theta| <= b, |x_phi| <= b sin theta), and
  // |x''| <= b (dt^2 + 2 |dt dp| + s dp^2) (x_thth, x_thph, x_phph have norms <= b, b, b sin theta),
  // so g'' = 2 |x'|^2 + 2 (x - o) . x'' <= 2 b^2 (|dt| + s |dp|)^2 + 2 D b (dt^2 + 2 |dt dp| + s dp^2)
  // and by Taylor with the Lagrange remainder g <= g(c) + |g_t| h_t + |g_p| h_p + half of that.
  auto upper = [&](const Patch& q, double b) {
    const double s = std::sin(std::min(q.t + q.ht, half_pi));
    const double l = q.ht + s * q.hp;
    return q.g + std::abs(q.gt) * q.ht + std::abs(q.gp) * q.hp + b * b * l * l +
           dist_bound * b * (q.ht * q.ht + 2.0 * q.ht * q.hp + s * q.hp * q.hp);
  };
  constexpr int grid = 8;
  const double h0 = half_pi / (2 * grid);
  for (int k = 0; k < 8; ++k) {
    const double s0 = (k & 1) ? -1.0 : 1.0, s1 = (k & 2) ? -1.0 : 1.0, s2 = (k & 4) ? -1.0 : 1.0;
    const double b0 = a[s0 > 0 ? 0 : 1], b1 = a[s1 > 0 ? 2 : 3], b2 = a[s2 > 0 ? 4 : 5];
    oct[static_cast<std::size_t>(k)] = {Eigen::Vector3d(s0 * b0, s1 * b1, s2 * b2), std::max({b0, b1, b2})};
    if (b0 == b1 && b1 == b2) {
      // A spherical octant (g constant about its centre: no use for branching): closed form.
      // |x - o|^2 = b^2 - 2 b u.p + |o|^2 with x = b (s_k u_k), p_k = s_k o_k, u >= 0, |u| = 1;
      // min u.p is -|p^-| (p^- the negative part) if any p_k < 0, else min_k p_k (at a vertex).
      const Eigen::Vector3d p(s0 * point[0], s1 * point[1], s2 * point[2]);
      const Eigen::Vector3d neg = p.cwiseMin(0.0);
      const double min_up = neg.squaredNorm() > 0.0 ? -neg.norm() : p.minCoeff();
      best = std::max(best, b0 * b0 - 2.0 * b0 * min_up + point.squaredNorm());
      continue;
    }
    for (int it = 0; it < grid; ++it)
      for (int ip = 0; ip < grid; ++ip) {
        Patch q{(2 * it + 1) * h0, (2 * ip + 1) * h0, h0, h0, 0, 0, 0};
        evaluate(oct[static_cast<std::size_t>(k)].sb, point, q);
        best = std::max(best, q.g);
        h.push_back({upper(q, oct[static_cast<std::size_t>(k)].b), q, k});
      }
  }
  std::make_heap(h.begin(), h.end(), less);
  std::size_t evaluations = h.size();
  while (!h.empty() && h.front().ub > best + tol && evaluations < budget && best < cut2) {
    std::pop_heap(h.begin(), h.end(), less);
    const Entry e = h.back();
    h.pop_back();
    const Octant& oc = oct[static_cast<std::size_t>(e.o)];
    const Patch& q = e.q;
    // Split the side that contributes more to the bound (phi counts with sin theta).
    Patch c0 = q, c1 = q;
    if (q.ht >= std::sin(std::min(q.t + q.ht, half_pi)) * q.hp) {
      c0.ht = c1.ht = 0.5 * q.ht;
      c0.t = q.t - c0.ht;
      c1.t = q.t + c1.ht;
    } else {
      c0.hp = c1.hp = 0.5 * q.hp;
      c0.p = q.p - c0.hp;
      c1.p = q.p + c1.hp;
    }
    for (Patch* c : {&c0, &c1}) {
      evaluate(oc.sb, point, *c);
      best = std::max(best, c->g);
      h.push_back({upper(*c, oc.b), *c, e.o});
      std::push_heap(h.begin(), h.end(), less);
    }
    evaluations += 2;
  }
  const double top = h.empty() ? 0.0 : h.front().ub;
  // Round up for the evaluation's round-off.
  return std::sqrt(std::max(best, top)) * (1.0 + 1e-12);
}

}  // namespace

double farthest_surface_distance(const PolyEllipsoid& shape, const Eigen::Vector3d& point) {
  return farthest_or_cutoff(shape, point, std::numeric_limits<double>::infinity());
}

BoundingSphere enclosing_sphere(const PolyEllipsoid& shape) {
  const SemiAxes& a = shape.semi_axes();
  // The centroid's sphere is the reference (its radius exact to 1e-13, computed by the shape).
  BoundingSphere out{shape.centroid(), shape.bounding_radius_about_centroid()};
  if (shape.kind() != ShapeKind::poly_ellipsoid) return out;  // sphere, ellipsoid: centroid = centre
  // Candidates: per axis either the geometric centre (0) or the middle of the extent
  // (a_k+ - a_k-) / 2; R(o) is convex in o, so the minimum is near one of these for the presets
  // (the carrot's minimal sphere is centred at the middle of x1, the half-dome's at 0).
  const Eigen::Vector3d mid(0.5 * (a[0] - a[1]), 0.5 * (a[2] - a[3]), 0.5 * (a[4] - a[5]));
  for (int mask = 0; mask < 8; ++mask) {
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    bool distinct = false;
    for (int k = 0; k < 3; ++k)
      if (mask & (1 << k)) {
        o[k] = mid[k];
        distinct = distinct || mid[k] != 0.0;
      }
    if (mask != 0 && !distinct) continue;  // the same centre as a candidate already tried
    const double r = farthest_or_cutoff(shape, o, out.radius);
    if (r < out.radius) out = BoundingSphere{o, r};
  }
  return out;
}

}  // namespace grainpack::detail
