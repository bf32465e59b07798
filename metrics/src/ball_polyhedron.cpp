#include "ball_polyhedron.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>

namespace grainpack::detail {
namespace {

using V2 = Eigen::Vector2d;

// Gauss-Kronrod 7-15 on [-1, 1] (nodes x_k >= 0; x_1, x_3, x_5, x_7 are the Gauss nodes).
constexpr std::array<double, 8> kXgk{0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                                     0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                                     0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                                     0.207784955007898467600689403773245, 0.0};
constexpr std::array<double, 8> kWgk{0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                                     0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                                     0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                                     0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr std::array<double, 4> kWg{0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                                    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

inline double cross2(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Signed area of (disc of radius r at the origin) intersected with the triangle (0, a, b).
double disc_triangle(const V2& a, const V2& b, double r) {
  const V2 d = b - a;
  const double A = d.squaredNorm();
  if (A == 0.0) return 0.0;
  const double B = a.dot(d), C = a.squaredNorm() - r * r;
  std::array<V2, 4> pts;
  int n = 0;
  pts[n++] = a;
  const double disc = B * B - A * C;
  if (disc > 0.0) {
    const double sq = std::sqrt(disc);
    const double t0 = (-B - sq) / A, t1 = (-B + sq) / A;
    if (t0 > 0.0 && t0 < 1.0) pts[n++] = a + t0 * d;
    if (t1 > 0.0 && t1 < 1.0) pts[n++] = a + t1 * d;
  }
  pts[n++] = b;
  double area = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    const V2 &p = pts[k], &q = pts[k + 1];
    const V2 mid = 0.5 * (p + q);
    if (mid.squaredNorm() <= r * r)
      area += 0.5 * cross2(p, q);
    else
      area += 0.5 * r * r * std::atan2(cross2(p, q), p.dot(q));
  }
  return area;
}

/// Area of the slice u_3 = z: disc of radius sqrt(1 - z^2) within the half-planes.
double slice_area(const std::vector<HalfSpace>& planes, double z) {
  const double r2 = 1.0 - z * z;
  if (r2 <= 0.0) return 0.0;
  const double r = std::sqrt(r2);
  // Start from a square that contains the disc with room (its edges never touch the disc).
  std::array<V2, 32> buf_a, buf_b;
  V2* poly = buf_a.data();
  V2* next = buf_b.data();
  int n = 4;
  const double s = 1.5;
  poly[0] = {-s, -s};
  poly[1] = {s, -s};
  poly[2] = {s, s};
  poly[3] = {-s, s};
  for (const auto& h : planes) {
    const double a = h.m.x(), b = h.m.y(), c = h.t - h.m.z() * z;
    if (a == 0.0 && b == 0.0) {
      if (c < 0.0) return 0.0;
      continue;
    }
    // Sutherland-Hodgman against a x + b y <= c.
    int m = 0;
    for (int k = 0; k < n; ++k) {
      const V2& p = poly[k];
      const V2& q = poly[(k + 1) % n];
      const double fp = a * p.x() + b * p.y() - c, fq = a * q.x() + b * q.y() - c;
      if (fp <= 0.0) next[m++] = p;
      if ((fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0)) next[m++] = p + (fp / (fp - fq)) * (q - p);
      if (m >= 30) break;  // convex polygon of <= 4 + #planes vertices: never reached
    }
    std::swap(poly, next);
    n = m;
    if (n < 3) return 0.0;
  }
  double area = 0.0;
  for (int k = 0; k < n; ++k) area += disc_triangle(poly[k], poly[(k + 1) % n], r);
  return area;
}

void add_root(double z, std::vector<double>& out) {
  if (z > -1.0 && z < 1.0 && std::isfinite(z)) out.push_back(z);
}

void quadratic_roots(double a, double b, double c, std::vector<double>& out) {
  // a z^2 + b z + c = 0
  if (std::abs(a) < 1e-300) {
    if (b != 0.0) add_root(-c / b, out);
    return;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0.0) return;
  const double sq = std::sqrt(disc);
  const double q = -0.5 * (b + std::copysign(sq, b));
  add_root(q / a, out);
  if (q != 0.0) add_root(c / q, out);
}

double gauss_kronrod(const std::vector<HalfSpace>& planes, double a, double b, double& err_est) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = slice_area(planes, c);
  double k = kWgk[7] * fc, g = kWg[3] * fc;
  for (int j = 0; j < 7; ++j) {
    const double f1 = slice_area(planes, c - h * kXgk[j]);
    const double f2 = slice_area(planes, c + h * kXgk[j]);
    k += kWgk[j] * (f1 + f2);
    if (j % 2 == 1) g += kWg[j / 2] * (f1 + f2);
  }
  err_est = std::abs((k - g) * h);
  return k * h;
}

double adaptive(const std::vector<HalfSpace>& planes, double a, double b, double tol, double whole, int depth,
                double& err) {
  double e = 0.0;
  const double q = gauss_kronrod(planes, a, b, e);
  // The 7-point Gauss / 15-point Kronrod difference overestimates the Kronrod error on smooth
  // pieces; accept when below tolerance (or at the depth cap, counting the estimate).
  if (e <= tol || depth >= 40 || (b - a) < 1e-14) {
    err += e;
    return q;
  }
  const double m = 0.5 * (a + b);
  return adaptive(planes, a, m, 0.5 * tol, whole, depth + 1, err) +
         adaptive(planes, m, b, 0.5 * tol, whole, depth + 1, err);
}

}  // namespace

double ball_polyhedron_volume(const std::vector<HalfSpace>& planes, double tol, double& err) {
  std::vector<double> z{-1.0, 1.0};
  const std::size_t n = planes.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = planes[i];
    const double mxy2 = p.m.x() * p.m.x() + p.m.y() * p.m.y();
    const double m2 = p.m.squaredNorm();
    if (m2 == 0.0) continue;
    if (mxy2 <= 1e-24 * m2) {
      add_root(p.t / p.m.z(), z);  // horizontal plane: a z-bound
      continue;
    }
    // Plane tangent to the slice circle: (t - m_z z)^2 = |m_xy|^2 (1 - z^2).
    quadratic_roots(m2, -2.0 * p.t * p.m.z(), p.t * p.t - mxy2, z);
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto& q = planes[j];
      const Eigen::Vector3d d = p.m.cross(q.m);
      const double d2 = d.squaredNorm();
      if (d2 <= 1e-24 * m2 * q.m.squaredNorm()) continue;
      const double pq = p.m.dot(q.m);
      const Eigen::Vector3d p0 = ((p.t * q.m.squaredNorm() - q.t * pq) * p.m + (q.t * m2 - p.t * pq) * q.m) / d2;
      // Edge line p0 + s d pierces the sphere: |p0 + s d|^2 = 1.
      std::vector<double> s;
      quadratic_roots(d2, 2.0 * p0.dot(d), p0.squaredNorm() - 1.0, s);
      for (double sv : s) add_root(p0.z() + sv * d.z(), z);
      for (std::size_t k = j + 1; k < n; ++k) {
        const auto& r = planes[k];
        Eigen::Matrix3d M;
        M.row(0) = p.m;
        M.row(1) = q.m;
        M.row(2) = r.m;
        const double det = M.determinant();
        if (std::abs(det) < 1e-14 * std::sqrt(m2 * q.m.squaredNorm() * r.m.squaredNorm())) continue;
        const Eigen::Vector3d v = M.inverse() * Eigen::Vector3d(p.t, q.t, r.t);
        if (v.squaredNorm() < 1.0) add_root(v.z(), z);
      }
    }
  }
  std::sort(z.begin(), z.end());
  z.erase(std::unique(z.begin(), z.end()), z.end());
  double total = 0.0;
  const double per_piece = tol / double(z.size());
  for (std::size_t k = 0; k + 1 < z.size(); ++k) {
    if (z[k + 1] - z[k] <= 0.0) continue;
    total += adaptive(planes, z[k], z[k + 1], per_piece, 0.0, 0, err);
  }
  return total;
}

}  // namespace grainpack::detail
