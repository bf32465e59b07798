#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace grainpack {
namespace {

constexpr double pi = 3.14159265358979323846264338327950288;
constexpr const char* axis_names[6] = {"a1+", "a1-", "a2+", "a2-", "a3+", "a3-"};

ShapeKind classify(const SemiAxes& a) {
  const bool symmetric = a[0] == a[1] && a[2] == a[3] && a[4] == a[5];
  if (!symmetric) return ShapeKind::poly_ellipsoid;
  return (a[0] == a[2] && a[0] == a[4]) ? ShapeKind::sphere : ShapeKind::ellipsoid;
}

// Closed-form mass properties per unit density (ALGORITHMS §2.2). Second moments S_ij = int x_i x_j dV
// about the geometric centre, then the parallel-axis shift to the centroid,
// I_cm = tr(S) 1 - S - V (|c|^2 1 - c c^T)  (note the minus: I_geo + m c^2 is a known bug).
MassProperties closed_form_mass_properties(const SemiAxes& a) {
  const double sum[3] = {a[0] + a[1], a[2] + a[3], a[4] + a[5]};
  const double diff2[3] = {a[0] * a[0] - a[1] * a[1], a[2] * a[2] - a[3] * a[3], a[4] * a[4] - a[5] * a[5]};
  const double cube_sum[3] = {a[0] * a[0] * a[0] + a[1] * a[1] * a[1], a[2] * a[2] * a[2] + a[3] * a[3] * a[3],
                              a[4] * a[4] * a[4] + a[5] * a[5] * a[5]};
  MassProperties m;
  m.volume = pi / 6.0 * sum[0] * sum[1] * sum[2];
  for (int k = 0; k < 3; ++k) m.centroid[k] = 0.375 * (a[2 * k] - a[2 * k + 1]);

  Eigen::Matrix3d s;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    s(k, k) = pi / 30.0 * cube_sum[k] * sum[i] * sum[j];
    // Product moment of the two axes other than k: (1/15) diff2_i diff2_j sum_k.
    s(i, j) = s(j, i) = diff2[i] * diff2[j] * sum[k] / 15.0;
  }
  const Eigen::Vector3d& c = m.centroid;
  m.inertia = s.trace() * Eigen::Matrix3d::Identity() - s -
              m.volume * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());

  const double scale = m.inertia.trace();
  const double off = std::abs(m.inertia(0, 1)) + std::abs(m.inertia(0, 2)) + std::abs(m.inertia(1, 2));
  if (off <= 1e-15 * scale) {
    // Body axes are principal: keep their order so that principal_rotation is the identity.
    m.principal_moments = m.inertia.diagonal();
    m.principal_rotation = Eigen::Quaterniond::Identity();
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.inertia);
    Eigen::Matrix3d r = eig.eigenvectors();
    if (r.determinant() < 0) r.col(2) = -r.col(2);
    m.principal_moments = eig.eigenvalues();
    m.principal_rotation = Eigen::Quaterniond(r).normalized();
  }
  return m;
}

// --- the farthest surface point from the centroid ---------------------------------------------
//
// R = max over the surface of |x - c|. The surface is stratified into 8 open octant patches, 12
// open seam arcs (one coordinate zero) and 6 axis tips; the maximiser x* is a critical point of
// |x - c|^2 on its stratum, and by the first-order condition of maximising a convex function over
// a convex body, x* - c = t grad F(x*) / 2 with t > 0 (the surface is C^1, so the normal cone is
// a ray). On a seam x_k = 0 the normal has no k component, hence c_k = 0: seams and tips matter
// only on axes where the centroid is central. On a stratum with free coordinates K and octant
// semi-axes alpha_k, x_k (1 - t / alpha_k^2) = c_k; for c_k != 0 this gives x_k = c_k alpha_k^2 /
// (alpha_k^2 - t) and the constraint sum (x_k / alpha_k)^2 = 1 is the secular equation
//   g(t) = sum_k w_k / (p_k - t)^2 = 1,  w_k = (c_k alpha_k)^2, p_k = alpha_k^2,
// restricted to the interval where every x_k has the octant's sign and t > 0. g is strictly
// convex there (a sum of convex terms), so there are at most two roots: one when the interval is
// unbounded on one side (g monotone), zero to two between two poles (found either side of g's
// minimum). A free coordinate with c_k = 0 forces t = alpha_k^2 and leaves x_k free; the others
// then follow in closed form and |x - c|^2 = sum (x_l - c_l)^2 + t (1 - sum (x_l/alpha_l)^2).

struct SecularEquation {
  int m = 0;
  std::array<double, 3> w{};
  std::array<double, 3> p{};
  /// g(t), g'(t) and the largest 1 / |p_l - t| (one division for all terms: the semi-axes are
  /// scaled to max 1 before, so the product of the m <= 3 differences cannot underflow).
  void eval(double t, double& g, double& g1, double& r_max) const {
    std::array<double, 3> d{1.0, 1.0, 1.0};
    for (int l = 0; l < m; ++l) d[l] = p[l] - t;
    const double inv = 1.0 / (d[0] * d[1] * d[2]);
    const std::array<double, 3> r{d[1] * d[2] * inv, d[0] * d[2] * inv, d[0] * d[1] * inv};
    g = g1 = r_max = 0.0;
    for (int l = 0; l < m; ++l) {
      const double wr2 = w[l] * r[l] * r[l];
      g += wr2;
      g1 += wr2 * r[l];
      r_max = std::max(r_max, std::abs(r[l]));
    }
    g1 *= 2.0;
  }
};

// Root of g(t) = 1 by Newton on h(t) = g(t)^(-1/2) = 1, starting from t with h(t) <= 1 and moving
// in direction dir (+1: towards larger t), never beyond `limit`. On a pole-free interval h is
// concave (|p_l - t| / sqrt(w_l) is affine in t and (sum v_l^-2)^(-1/2) is a concave power mean),
// so every tangent lies above h: the iterates approach the nearest root monotonically, without
// overshooting, at Newton's quadratic rate. Returns false when h stops increasing along dir or
// the step leaves the interval before h reaches 1: then there is no root on that side.
bool secular_root(const SecularEquation& s, double t, double dir, double limit, double& root) {
  for (int it = 0; it < 64; ++it) {
    double g, g1, r_max;
    s.eval(t, g, g1, r_max);
    // h = g^(-1/2), h' = -g' h / (2 g); the Newton step (1 - h) / h' = -2 g (sqrt(g) - 1) / g'.
    if (!(-g1 * dir > 0.0)) return false;
    const double step = -2.0 * g * (std::sqrt(g) - 1.0) / g1;
    const double next = t + step;
    if (!((next - limit) * dir < 0.0)) return false;
    // Converged when the step is 1e-8 of the distance to the nearest pole: the error left after
    // it is of the order of its square (quadratic convergence), 1e-16 relative in every x_k.
    if (std::abs(step) * r_max <= 1e-8) {
      root = next;
      return true;
    }
    t = next;
  }
  root = t;
  return true;
}

// max |x - c|^2 over the surface of the poly-ellipsoid with semi-axes ax, for c = its centroid
// (every c_k is zero or has the sign of a_k+ - a_k-, which the octant bookkeeping relies on).
double farthest_squared_from(const SemiAxes& ax, const Eigen::Vector3d& c) {
  double best = 0.0;
  for (int k = 0; k < 3; ++k)  // the six tips: surface points, so lower bounds in any case
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      x[k] = side ? -ax[2 * k + 1] : ax[2 * k];
      best = std::max(best, (x - c).squaredNorm());
    }
  // Strata with at least two free coordinates, K containing every axis with c_k != 0, each with
  // an upper bound of |x - c|^2 over it: with y_k = x_k / alpha_k on the unit sphere,
  // |x - c|^2 <= max alpha^2 + 2 |(alpha_k c_k) over the axes where x_k and c_k differ in sign| + |c|^2.
  struct Stratum {
    int mask, signs;
    double bound;
  };
  std::array<Stratum, 20> strata{};
  int count = 0;
  int need = 0;
  for (int k = 0; k < 3; ++k)
    if (c[k] != 0.0) need |= 1 << k;
  const double c2 = c.squaredNorm();
  for (int mask = 3; mask < 8; ++mask) {
    if (mask == 4 || (mask & need) != need) continue;
    for (int signs = 0; signs < 8; ++signs) {
      if (signs & ~mask) continue;
      // With y_k = x_k / alpha_k (unit vector, y_k >= 0 in the octant's sense) and c~_k = +-|c_k|
      // (+ when x_k is on the centroid's side): |x - c|^2 = sum alpha_k^2 y_k^2 - 2 alpha_k c~_k y_k
      // + |c|^2 <= sum D_k y_k^2 + 2 b_k y_k + |c|^2 with D_k = alpha_k^2 - 2 alpha_k |c_k|, b_k = 0
      // on the centroid's side (y >= y^2) and D_k = alpha_k^2, b_k = alpha_k |c_k| on the other;
      // for any mu > max D, 2 b y <= b^2 / (mu - D) + (mu - D) y^2 gives <= mu + sum b^2 / (mu - D).
      double d_max = 0.0, b2 = 0.0;
      std::array<double, 3> d{}, b{};
      for (int k = 0; k < 3; ++k) {
        if (!(mask & (1 << k))) continue;
        const bool negative = signs & (1 << k);
        const double alpha = negative ? ax[2 * k + 1] : ax[2 * k];
        const bool same = c[k] != 0.0 && (c[k] < 0.0) == negative;
        d[k] = same ? alpha * alpha - 2.0 * alpha * std::abs(c[k]) : alpha * alpha;
        b[k] = same ? 0.0 : alpha * std::abs(c[k]);
        d_max = std::max(d_max, d[k]);
        b2 += b[k] * b[k];
      }
      double bound = d_max;
      if (b2 > 0.0) {
        const double mu = d_max + std::sqrt(b2);
        bound = mu;
        for (int k = 0; k < 3; ++k)
          if (b[k] > 0.0) bound += b[k] * b[k] / (mu - d[k]);
      }
      bound += c2;
      int at = count++;
      while (at > 0 && strata[at - 1].bound < bound) {  // insertion sort, descending bound
        strata[at] = strata[at - 1];
        --at;
      }
      strata[at] = {mask, signs, bound};
    }
  }
  for (int si = 0; si < count; ++si) {
    const Stratum& st = strata[si];
    if (st.bound * (1.0 + 1e-12) <= best) break;
    int free[3], m = 0;
    double alpha[3], sign[3];
    for (int k = 0; k < 3; ++k) {
      if (!(st.mask & (1 << k))) continue;
      sign[m] = (st.signs & (1 << k)) ? -1.0 : 1.0;
      alpha[m] = sign[m] > 0.0 ? ax[2 * k] : ax[2 * k + 1];
      free[m++] = k;
    }
    double off = 0.0;  // |c|^2 over the fixed (zero) coordinates
    for (int k = 0; k < 3; ++k)
      if (!(st.mask & (1 << k))) off += c[k] * c[k];
    // A free coordinate with c_k = 0 forces t = alpha_k^2 (all such alpha equal, or no critical point).
    double forced = 0.0;
    bool feasible = true;
    for (int q = 0; q < m; ++q) {
      if (c[free[q]] != 0.0) continue;
      const double t = alpha[q] * alpha[q];
      if (forced == 0.0) forced = t;
      else if (t != forced) feasible = false;
    }
    if (!feasible) continue;
    if (forced > 0.0) {
      double rho = 1.0, f = off;
      for (int q = 0; q < m && feasible; ++q) {
        const int k = free[q];
        if (c[k] == 0.0) continue;
        const double p = alpha[q] * alpha[q];
        const double x = c[k] * p / (p - forced);
        if (!(x * sign[q] > 0.0) || !std::isfinite(x)) feasible = false;
        rho -= (x / alpha[q]) * (x / alpha[q]);
        f += (x - c[k]) * (x - c[k]);
      }
      if (feasible && rho > 0.0) best = std::max(best, f + forced * rho);
      continue;
    }
    SecularEquation s;
    s.m = m;
    double lo = 0.0, hi = std::numeric_limits<double>::infinity(), w_sum = 0.0;
    bool has_same = false, has_opp = false;
    for (int q = 0; q < m; ++q) {
      const int k = free[q];
      s.p[q] = alpha[q] * alpha[q];
      s.w[q] = (c[k] * alpha[q]) * (c[k] * alpha[q]);
      w_sum += s.w[q];
      if ((c[k] > 0.0) == (sign[q] > 0.0)) {  // x_k on the centroid's side: t < p_k
        hi = std::min(hi, s.p[q]);
        has_same = true;
      } else {  // the other side: t > p_k
        lo = std::max(lo, s.p[q]);
        has_opp = true;
      }
    }
    if (!(lo < hi)) continue;
    double w_lo = 0.0, w_hi = 0.0;  // the weight at the bounding poles
    for (int q = 0; q < m; ++q) {
      if (s.p[q] == lo) w_lo += s.w[q];
      if (s.p[q] == hi) w_hi += s.w[q];
    }
    auto consider = [&](double t) {
      // The critical point, projected radially onto the octant's surface (a surface point, so a
      // lower bound of R^2 whatever the residual; |x - c|^2 is stationary there, so the residual
      // enters squared).
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      double norm = 0.0;
      for (int q = 0; q < m; ++q) {
        const int k = free[q];
        x[k] = c[k] * s.p[q] / (s.p[q] - t);
        norm += (x[k] / alpha[q]) * (x[k] / alpha[q]);
      }
      x /= std::sqrt(norm);
      for (int q = 0; q < m; ++q)
        if (!(x[free[q]] * sign[q] > 0.0)) return;  // not on this stratum
      if (x.allFinite()) best = std::max(best, (x - c).squaredNorm());
    };
    // Starting points: the weight at the nearest pole alone puts the root at least sqrt(w) away
    // from it, so h <= 1 there.
    double root = 0.0;
    if (!has_same) {
      if (secular_root(s, lo + std::sqrt(w_lo), 1.0, std::numeric_limits<double>::infinity(), root)) consider(root);
    } else if (!has_opp) {
      double g, g1, r_max;
      s.eval(0.0, g, g1, r_max);
      if (g >= 1.0) continue;  // the root would have t <= 0
      if (secular_root(s, hi - std::sqrt(w_hi), -1.0, 0.0, root)) consider(root);
    } else {
      // Between two poles: no root if even the two bounding terms stay above 1 (the minimum of
      // w_lo/(t-lo)^2 + w_hi/(hi-t)^2 is (w_lo^(1/3) + w_hi^(1/3))^3 / (hi-lo)^2).
      const double cl = std::cbrt(w_lo), ch = std::cbrt(w_hi);
      if ((cl + ch) * (cl + ch) * (cl + ch) >= (hi - lo) * (hi - lo) * (1.0 + 1e-12)) continue;
      const double t_left = lo + std::sqrt(w_lo), t_right = hi - std::sqrt(w_hi);
      if (!(t_left < t_right)) continue;
      if (secular_root(s, t_left, 1.0, hi, root)) {
        consider(root);
        if (secular_root(s, t_right, -1.0, lo, root)) consider(root);
      }
    }
  }
  return best;
}

/// Radius about the centroid of the sphere that contains the body (see above). Axes whose two
/// semi-axes differ by less than 2.7e-9 of the largest (|c_k| < 1e-9 a_max) are evaluated as
/// symmetric, with both set to the larger: that body contains this one, so its radius plus the
/// centroid shift |c_k| bounds this one's from above (by at most 1.75 |a+ - a-| too much); it
/// avoids the secular equation's pole at t = a_k^2 where t cannot resolve the tiny c_k. The
/// result is rounded up by 1e-13 relative, which covers the residual of the root finder (the
/// squared-distance error is second order in it) and the round-off of the evaluation.
double centroid_bounding_radius(const SemiAxes& a, const Eigen::Vector3d& centroid, double max_axis) {
  SemiAxes ax = a;
  Eigen::Vector3d c = centroid;
  double shift = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (c[k] != 0.0 && std::abs(c[k]) < 1e-9 * max_axis) {
      ax[2 * k] = ax[2 * k + 1] = std::max(a[2 * k], a[2 * k + 1]);
      shift += c[k] * c[k];
      c[k] = 0.0;
    }
  }
  // Scale-free: work on the axes divided by the largest.
  const double inv = 1.0 / max_axis;
  for (double& v : ax) v *= inv;
  const double r = max_axis * (std::sqrt(farthest_squared_from(ax, c * inv)) + std::sqrt(shift) * inv);
  return std::min(r * (1.0 + 1e-13), centroid.norm() + max_axis);
}

}  // namespace

PolyEllipsoid::PolyEllipsoid(const SemiAxes& semi_axes) : axes_(semi_axes) {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(axes_[i]) || !(axes_[i] > 0.0)) {
      std::ostringstream msg;
      msg.precision(17);
      msg << "semi-axis " << axis_names[i] << " must be a finite positive length, got " << axes_[i];
      throw std::invalid_argument(msg.str());
    }
  }
  kind_ = classify(axes_);
  max_axis_ = *std::max_element(axes_.begin(), axes_.end());
  min_axis_ = *std::min_element(axes_.begin(), axes_.end());
  mass_ = closed_form_mass_properties(axes_);
  equivalent_radius_ = kind_ == ShapeKind::sphere ? axes_[0] : std::cbrt(3.0 * mass_.volume / (4.0 * pi));

  // Farthest surface point from the centroid: closed form per stratum plus a 1-D secular root
  // (centroid_bounding_radius above), about 1 us instead of the 26-start fixed-point iteration's
  // ~50 us (bench/geometry_construct.cpp).
  centroid_bounding_radius_ = kind_ == ShapeKind::poly_ellipsoid
                                  ? centroid_bounding_radius(axes_, mass_.centroid, max_axis_)
                                  : max_axis_;
}

PolyEllipsoid PolyEllipsoid::sphere(double radius) { return PolyEllipsoid({radius, radius, radius, radius, radius, radius}); }

PolyEllipsoid PolyEllipsoid::ellipsoid(double a1, double a2, double a3) { return PolyEllipsoid({a1, a1, a2, a2, a3, a3}); }

Eigen::Vector3d PolyEllipsoid::octant_axes(const Eigen::Vector3d& x) const {
  return {x[0] >= 0.0 ? axes_[0] : axes_[1], x[1] >= 0.0 ? axes_[2] : axes_[3], x[2] >= 0.0 ? axes_[4] : axes_[5]};
}

double PolyEllipsoid::implicit(const Eigen::Vector3d& x) const {
  if (kind_ == ShapeKind::sphere) return x.squaredNorm() / (axes_[0] * axes_[0]) - 1.0;
  return x.cwiseQuotient(octant_axes(x)).squaredNorm() - 1.0;
}

Eigen::Vector3d PolyEllipsoid::gradient(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d a = octant_axes(x);
  return 2.0 * x.cwiseQuotient(a.cwiseProduct(a));
}

Eigen::Matrix3d PolyEllipsoid::hessian(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d a = octant_axes(x);
  return (2.0 * a.cwiseProduct(a).cwiseInverse()).asDiagonal();
}

Eigen::Vector3d PolyEllipsoid::normal(const Eigen::Vector3d& x) const {
  if (kind_ == ShapeKind::sphere) return x.normalized();
  const Eigen::Vector3d a = octant_axes(x);
  return x.cwiseQuotient(a.cwiseProduct(a)).normalized();
}

Eigen::Vector3d PolyEllipsoid::support(const Eigen::Vector3d& d) const {
  if (kind_ == ShapeKind::sphere) return axes_[0] * d.normalized();
  const Eigen::Vector3d a = octant_axes(d);
  const Eigen::Vector3d a2d = a.cwiseProduct(a).cwiseProduct(d);
  return a2d / std::sqrt(a2d.dot(d));
}

double PolyEllipsoid::support_value(const Eigen::Vector3d& d) const {
  if (kind_ == ShapeKind::sphere) return axes_[0] * d.norm();
  return octant_axes(d).cwiseProduct(d).norm();
}

Eigen::Vector3d PolyEllipsoid::radial_surface_point(const Eigen::Vector3d& dir) const {
  // F + 1 is homogeneous of degree 2 along a ray (the ray stays in one octant).
  return dir / dir.cwiseQuotient(octant_axes(dir)).norm();
}

PrincipalCurvatures PolyEllipsoid::curvatures(const Eigen::Vector3d& surface_point) const {
  PrincipalCurvatures pc;
  const Eigen::Vector3d x = radial_surface_point(surface_point);
  const Eigen::Vector3d a = octant_axes(x);
  const Eigen::Vector3d a2 = a.cwiseProduct(a);
  const Eigen::Vector3d g = 2.0 * x.cwiseQuotient(a2);
  const double g_norm = g.norm();
  const Eigen::Vector3d n = g / g_norm;
  // Orthonormal tangent basis: t1 from the coordinate axis least aligned with n.
  Eigen::Vector3d helper = Eigen::Vector3d::Zero();
  int least = 0;
  n.cwiseAbs().minCoeff(&least);
  helper[least] = 1.0;
  const Eigen::Vector3d t1 = (helper - helper.dot(n) * n).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  const Eigen::Vector3d h = 2.0 * a2.cwiseInverse();  // Hessian diagonal
  // Second fundamental form in the tangent basis, divided by |grad F|.
  const double m11 = t1.cwiseProduct(h).dot(t1) / g_norm;
  const double m22 = t2.cwiseProduct(h).dot(t2) / g_norm;
  const double m12 = t1.cwiseProduct(h).dot(t2) / g_norm;
  const double mean = 0.5 * (m11 + m22);
  const double half_diff = 0.5 * (m11 - m22);
  const double root = std::hypot(half_diff, m12);
  pc.kappa_max = mean + root;
  pc.kappa_min = mean - root;
  // Eigenvector of [[m11, m12], [m12, m22]] for kappa_max; the angle form avoids 0/0 at umbilics.
  const double theta = 0.5 * std::atan2(2.0 * m12, m11 - m22);
  pc.direction_max = std::cos(theta) * t1 + std::sin(theta) * t2;
  pc.direction_min = n.cross(pc.direction_max);
  return pc;
}

// --- presets -------------------------------------------------------------------------------------

const std::array<ShapePreset, 5>& shape_presets() {
  static const std::array<ShapePreset, 5> presets = {{
      {"sphere", {1, 1, 1, 1, 1, 1}},
      {"prolate", {1, 1, 0.5, 0.5, 0.5, 0.5}},
      {"oblate", {1, 1, 1, 1, 0.5, 0.5}},
      {"carrot", {1, 0.4, 0.4, 0.4, 0.4, 0.4}},
      {"half-dome", {1, 1, 1, 1, 1, 0.4}},
  }};
  return presets;
}

const ShapePreset& shape_preset(const std::string& name) {
  std::string key = name;
  std::replace(key.begin(), key.end(), '_', '-');
  for (const auto& p : shape_presets())
    if (p.name == key) return p;
  throw std::invalid_argument("unknown shape '" + name +
                              "': expected one of sphere, prolate, oblate, carrot, half-dome, or six "
                              "comma-separated semi-axes a1+,a1-,a2+,a2-,a3+,a3-");
}

PolyEllipsoid scaled_shape(const SemiAxes& ratios, double major_semi_length) {
  if (!std::isfinite(major_semi_length) || !(major_semi_length > 0.0)) {
    std::ostringstream msg;
    msg.precision(17);
    msg << "major semi-length must be a finite positive length, got " << major_semi_length;
    throw std::invalid_argument(msg.str());
  }
  SemiAxes a;
  for (int i = 0; i < 6; ++i) a[i] = ratios[i] * major_semi_length;
  return PolyEllipsoid(a);
}

PolyEllipsoid make_preset_shape(const std::string& name, double major_semi_length) {
  return scaled_shape(shape_preset(name).ratios, major_semi_length);
}

SemiAxes parse_shape_ratios(const std::string& text) {
  if (text.find(',') == std::string::npos) return shape_preset(text).ratios;
  SemiAxes a{};
  std::istringstream in(text);
  std::string field;
  int count = 0;
  while (std::getline(in, field, ',')) {
    if (count == 6) throw std::invalid_argument("shape '" + text + "': expected exactly six semi-axes, got more");
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < field.size() && std::isspace(static_cast<unsigned char>(field[used]))) ++used;
    if (used == 0 || used != field.size())
      throw std::invalid_argument("shape '" + text + "': semi-axis " + axis_names[count] + " '" + field +
                                  "' is not a number");
    a[count++] = value;
  }
  if (count != 6)
    throw std::invalid_argument("shape '" + text + "': expected six semi-axes a1+,a1-,a2+,a2-,a3+,a3-, got " +
                                std::to_string(count));
  PolyEllipsoid validated(a);  // throws on non-positive or non-finite values, naming the axis
  const double m = validated.max_semi_axis();
  for (double& v : a) v /= m;
  return a;
}

}  // namespace grainpack
