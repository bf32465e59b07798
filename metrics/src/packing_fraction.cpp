#include "grainpack/metrics/packing_fraction.hpp"

#include "ball_polyhedron.hpp"
#include "shape_extent.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace grainpack {
namespace {

constexpr double kHuge = 1e300;  // lateral bound of a slab: finite, so slab clipping never sees inf - inf

// Five-point Gauss-Legendre rule on [0, 1].
constexpr std::array<double, 5> kGlX{0.046910077030668004, 0.23076534494715845, 0.5, 0.76923465505284155,
                                     0.95308992296933200};
constexpr std::array<double, 5> kGlW{0.11846344252809454, 0.23931433524968324, 0.28444444444444444,
                                     0.23931433524968324, 0.11846344252809454};

/// [r_lo, r_hi] subset of [0, 1] of the ray c + r d inside the region (r_lo >= r_hi: empty).
inline void clip_ray(const Region& region, const Eigen::Vector3d& c, const Eigen::Vector3d& d, double& r_lo,
                     double& r_hi) {
  r_lo = 0.0;
  r_hi = 1.0;
  const int first_axis = region.kind == Region::Kind::box ? 0 : 2;
  for (int a = first_axis; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (c[a] < region.lower[a] || c[a] > region.upper[a]) {
        r_hi = -1.0;
        return;
      }
      continue;
    }
    const double inv = 1.0 / d[a];
    double t0 = (region.lower[a] - c[a]) * inv, t1 = (region.upper[a] - c[a]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    r_lo = std::max(r_lo, t0);
    r_hi = std::min(r_hi, t1);
  }
  if (region.kind == Region::Kind::cylinder) {
    const double qx = c.x() - region.axis_x, qy = c.y() - region.axis_y;
    const double A = d.x() * d.x() + d.y() * d.y();
    const double B = qx * d.x() + qy * d.y();
    const double C = qx * qx + qy * qy - region.radius * region.radius;
    if (A == 0.0) {
      if (C > 0.0) r_hi = -1.0;
      return;
    }
    const double disc = B * B - A * C;
    if (disc <= 0.0) {
      r_hi = -1.0;
      return;
    }
    const double sq = std::sqrt(disc);
    // Numerically stable roots of A r^2 + 2 B r + C.
    const double qq = -(B + std::copysign(sq, B));
    double t0 = qq / A, t1 = (qq != 0.0) ? C / qq : -t0;
    if (t0 > t1) std::swap(t0, t1);
    r_lo = std::max(r_lo, t0);
    r_hi = std::min(r_hi, t1);
  }
}

/// One octant of a posed poly-ellipsoid: x = c + M (s o u), M = R diag(a_oct), u in the positive
/// unit-ball octant.
struct Octant {
  Eigen::Vector3d centre;
  Eigen::Matrix3d map;  // R diag(s_k a_k)
  double jacobian;      // a1 a2 a3
};

/// Integrand of the octant volume in Duffy coordinates (s, t) in [0,1]^2.
inline double octant_integrand(const Octant& o, const Region& region, double s, double t) {
  const Eigen::Vector3d u(1.0 - s, s * (1.0 - t), s * t);
  const double n2 = u.squaredNorm();
  const double n = std::sqrt(n2);
  const Eigen::Vector3d d = o.map * (u / n);
  double r_lo = 0.0, r_hi = 0.0;
  clip_ray(region, o.centre, d, r_lo, r_hi);
  if (r_hi <= r_lo) return 0.0;
  return (r_hi * r_hi * r_hi - r_lo * r_lo * r_lo) / 3.0 * s / (n2 * n);
}

struct Cell {
  double s0, s1, t0, t1;
  double fine;  // sum of the four children's rules
  double diff;  // |fine - coarse|
  bool operator<(const Cell& o) const { return diff < o.diff; }
};

inline double gauss_cell(const Octant& o, const Region& region, double s0, double s1, double t0, double t1) {
  double sum = 0.0;
  const double hs = s1 - s0, ht = t1 - t0;
  for (int a = 0; a < 5; ++a) {
    const double s = s0 + hs * kGlX[a];
    double row = 0.0;
    for (int b = 0; b < 5; ++b) row += kGlW[b] * octant_integrand(o, region, s, t0 + ht * kGlX[b]);
    sum += kGlW[a] * row;
  }
  return sum * hs * ht;
}

inline Cell make_cell(const Octant& o, const Region& region, double s0, double s1, double t0, double t1, double coarse) {
  const double sm = 0.5 * (s0 + s1), tm = 0.5 * (t0 + t1);
  const double fine = gauss_cell(o, region, s0, sm, t0, tm) + gauss_cell(o, region, sm, s1, t0, tm) +
                      gauss_cell(o, region, s0, sm, tm, t1) + gauss_cell(o, region, sm, s1, tm, t1);
  return {s0, s1, t0, t1, fine, std::abs(fine - coarse)};
}

/// Globally adaptive cubature of one octant (cylinder regions, whose curved wall the slicing
/// method does not cover): the cell with the largest |coarse - fine| is split until the sum of
/// these differences is below `tol` (unit-ball units) or 20 000 cells are used; the sum is
/// returned in err (the kink along the region boundary makes the error O(h^2) overall).
double octant_volume(const Octant& o, const Region& region, double tol, double& err) {
  constexpr std::size_t kMaxCells = 20000;
  std::vector<Cell> heap;
  heap.push_back(make_cell(o, region, 0.0, 1.0, 0.0, 1.0, gauss_cell(o, region, 0.0, 1.0, 0.0, 1.0)));
  double total = heap[0].fine, total_err = heap[0].diff;
  while (total_err > tol && heap.size() < kMaxCells) {
    std::pop_heap(heap.begin(), heap.end());
    const Cell c = heap.back();
    heap.pop_back();
    total -= c.fine;
    total_err -= c.diff;
    const double sm = 0.5 * (c.s0 + c.s1), tm = 0.5 * (c.t0 + c.t1);
    const std::array<std::array<double, 4>, 4> kids{{{c.s0, sm, c.t0, tm}, {sm, c.s1, c.t0, tm},
                                                      {c.s0, sm, tm, c.t1}, {sm, c.s1, tm, c.t1}}};
    for (const auto& k : kids) {
      const Cell child = make_cell(o, region, k[0], k[1], k[2], k[3], gauss_cell(o, region, k[0], k[1], k[2], k[3]));
      total += child.fine;
      total_err += child.diff;
      heap.push_back(child);
      std::push_heap(heap.begin(), heap.end());
    }
  }
  err += std::max(0.0, total_err);
  return total;
}

/// Unit-ball volume below u_1 <= t: pi (t + 1)^2 (2 - t) / 3, clamped.
inline double unit_ball_below(double t) {
  if (t <= -1.0) return 0.0;
  if (t >= 1.0) return 4.0 * M_PI / 3.0;
  return M_PI * (t + 1.0) * (t + 1.0) * (2.0 - t) / 3.0;
}

/// Volume of a posed sphere/ellipsoid on the side n.x <= h of a plane (closed form: the affine map
/// to the unit ball turns the plane into the plane u . m = t, m = M^T n / |M^T n|).
inline double ellipsoid_below_plane(const PolyEllipsoid& shape, const Pose& pose, const Eigen::Vector3d& n, double h) {
  const auto& ax = shape.semi_axes();
  const Eigen::Vector3d a(ax[0], ax[2], ax[4]);
  const Eigen::Vector3d mtn = a.cwiseProduct(pose.rotation().transpose() * n);
  const double t = (h - n.dot(pose.position)) / mtn.norm();
  return a.prod() * unit_ball_below(t);
}

enum class Classification { inside, outside, cut };

Classification classify(const PolyEllipsoid& shape, const Pose& pose, const Region& region, int* single_face) {
  const auto [lo, hi] = detail::world_extent(shape, pose);
  for (int a = 0; a < 3; ++a)
    if (hi[a] <= region.lower[a] || lo[a] >= region.upper[a]) return Classification::outside;
  if (region.kind == Region::Kind::cylinder) {
    const double dx = pose.position.x() - region.axis_x, dy = pose.position.y() - region.axis_y;
    const double rho = std::sqrt(dx * dx + dy * dy);
    const double br = shape.bounding_radius();
    if (rho - br >= region.radius) return Classification::outside;
    const bool z_inside = lo.z() >= region.lower.z() && hi.z() <= region.upper.z();
    if (z_inside && rho + br <= region.radius) return Classification::inside;
    return Classification::cut;
  }
  int crossings = 0, face = -1;
  for (int a = 0; a < 3; ++a) {
    if (lo[a] < region.lower[a]) {
      ++crossings;
      face = 2 * a;
    }
    if (hi[a] > region.upper[a]) {
      ++crossings;
      face = 2 * a + 1;
    }
  }
  if (crossings == 0) return Classification::inside;
  if (single_face) *single_face = crossings == 1 ? face : -1;
  return Classification::cut;
}

double cut_volume(const PolyEllipsoid& shape, const Pose& pose, const Region& region, int single_face,
                  const PackingFractionOptions& options, double& err) {
  if (single_face >= 0 && shape.kind() != ShapeKind::poly_ellipsoid) {
    const int axis = single_face / 2;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    double h = 0.0;
    if (single_face % 2 == 0) {  // keep x_a >= lower: -x_a <= -lower
      n[axis] = -1.0;
      h = -region.lower[axis];
    } else {
      n[axis] = 1.0;
      h = region.upper[axis];
    }
    return ellipsoid_below_plane(shape, pose, n, h);
  }
  const Eigen::Matrix3d rot = pose.rotation();
  const bool poly = shape.kind() == ShapeKind::poly_ellipsoid;
  double total = 0.0;
  std::vector<detail::HalfSpace> planes;
  for (int oct = 0; oct < (poly ? 8 : 1); ++oct) {
    const Eigen::Vector3d s((oct & 1) ? -1.0 : 1.0, (oct & 2) ? -1.0 : 1.0, (oct & 4) ? -1.0 : 1.0);
    const Eigen::Vector3d a(shape.semi_axis(0, int(s[0])), shape.semi_axis(1, int(s[1])), shape.semi_axis(2, int(s[2])));
    Octant o{pose.position, rot * (s.cwiseProduct(a)).asDiagonal(), a.prod()};
    const double full = (poly ? M_PI / 6.0 : 4.0 * M_PI / 3.0);  // unit-ball octant or ball
    // Target: relative_tolerance of the particle volume, shared by the pieces.
    const double tol_unit = options.relative_tolerance * shape.volume() / (poly ? 8.0 : 1.0) / o.jacobian;
    if (region.kind == Region::Kind::box) {
      // The region's faces in u-space (x = c + M u): row_k(M) . u <= upper_k - c_k, etc.
      planes.clear();
      bool empty = false;
      for (int k = 0; k < 3 && !empty; ++k) {
        const Eigen::Vector3d m = o.map.row(k).transpose();
        const double mn = m.norm();
        const double t_hi = region.upper[k] - o.centre[k], t_lo = o.centre[k] - region.lower[k];
        if (t_hi < -mn || t_lo < -mn) empty = true;
        if (t_hi < mn) planes.push_back({m, t_hi});
        if (t_lo < mn) planes.push_back({-m, t_lo});
      }
      if (empty) continue;
      if (planes.empty()) {
        total += o.jacobian * full;
        continue;
      }
      if (poly)
        for (int k = 0; k < 3; ++k) planes.push_back({-Eigen::Vector3d::Unit(k), 0.0});  // u_k >= 0
      double e = 0.0;
      total += o.jacobian * detail::ball_polyhedron_volume(planes, tol_unit, e);
      err += o.jacobian * e;
      continue;
    }
    // Cylinder: octant ellipsoid's extent decides fully-inside; otherwise 2-D cubature.
    const Eigen::Vector3d half = (o.map).rowwise().norm();
    const Eigen::Vector3d lo = pose.position - half, hi = pose.position + half;
    bool inside = (lo.array() >= region.lower.array()).all() && (hi.array() <= region.upper.array()).all();
    if (inside) {
      const double dx = pose.position.x() - region.axis_x, dy = pose.position.y() - region.axis_y;
      inside = std::sqrt(dx * dx + dy * dy) + a.maxCoeff() <= region.radius;
    }
    if (inside) {
      total += o.jacobian * full;
      continue;
    }
    if (!poly) {
      // The 2-D cubature works per octant: run it on the eight octants of the ellipsoid.
      for (int q = 0; q < 8; ++q) {
        const Eigen::Vector3d sq((q & 1) ? -1.0 : 1.0, (q & 2) ? -1.0 : 1.0, (q & 4) ? -1.0 : 1.0);
        Octant oq{pose.position, rot * (sq.cwiseProduct(a)).asDiagonal(), a.prod()};
        double e = 0.0;
        total += oq.jacobian * octant_volume(oq, region, tol_unit / 8.0, e);
        err += oq.jacobian * e;
      }
      continue;
    }
    double e = 0.0;
    total += o.jacobian * octant_volume(o, region, tol_unit, e);
    err += o.jacobian * e;
  }
  return total;
}

}  // namespace

double sphere_cap_volume(double radius, double height) {
  const double h = std::clamp(height, 0.0, 2.0 * radius);
  return M_PI * h * h * (3.0 * radius - h) / 3.0;
}

double particle_volume_in_region(const PolyEllipsoid& shape, const Pose& pose, const Region& region,
                                 const PackingFractionOptions& options, double* error) {
  int face = -1;
  double err = 0.0;
  double v = 0.0;
  switch (classify(shape, pose, region, &face)) {
    case Classification::inside:
      v = shape.volume();
      break;
    case Classification::outside:
      v = 0.0;
      break;
    case Classification::cut:
      v = cut_volume(shape, pose, region, face, options, err);
      break;
  }
  if (error) *error = err;
  return v;
}

double particle_volume_below(const PolyEllipsoid& shape, const Pose& pose, double height,
                             const PackingFractionOptions& options) {
  if (shape.kind() != ShapeKind::poly_ellipsoid) return ellipsoid_below_plane(shape, pose, Eigen::Vector3d::UnitZ(), height);
  const Region half = Region::box({-kHuge, -kHuge, -kHuge}, {kHuge, kHuge, height});
  return particle_volume_in_region(shape, pose, half, options);
}

PackingFractionResult packing_fraction(const Packing& packing, const Region& region,
                                       const PackingFractionOptions& options) {
  region.validate();
  if (!(options.relative_tolerance > 0.0))
    throw std::invalid_argument("packing_fraction: relative_tolerance must be > 0");
  const auto shifts = detail::periodic_shifts(packing.domain);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(packing.size());
  std::vector<double> vol(n, 0.0), err(n, 0.0);
  std::vector<unsigned char> inside(n, 0), cut(n, 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto& shape = packing.shapes[i];
    for (const auto& sh : shifts) {
      const Pose pose(packing.poses[i].position + sh, packing.poses[i].orientation);
      int face = -1;
      switch (classify(shape, pose, region, &face)) {
        case Classification::inside:
          vol[i] += shape.volume();
          inside[i] = 1;
          break;
        case Classification::outside:
          break;
        case Classification::cut: {
          double e = 0.0;
          vol[i] += cut_volume(shape, pose, region, face, options, e);
          err[i] += e;
          cut[i] += 1;
          break;
        }
      }
    }
  }
  PackingFractionResult r;
  r.region_volume = region.volume();
  for (std::ptrdiff_t i = 0; i < n; ++i) {  // serial sum: independent of the thread count
    r.solid_volume += vol[i];
    r.error_bound += err[i];
    r.particles_inside += inside[i];
    r.particles_cut += cut[i];
  }
  r.packing_fraction = r.solid_volume / r.region_volume;
  return r;
}

PackingFractionProfile packing_fraction_profile(const Packing& packing, const Region& region, int bins,
                                                const PackingFractionOptions& options) {
  region.validate();
  if (bins < 1) throw std::invalid_argument("packing_fraction_profile: bins must be >= 1");
  PackingFractionProfile p;
  const double z0 = region.lower.z(), z1 = region.upper.z();
  p.bin_height = (z1 - z0) / bins;
  p.z.resize(bins);
  p.phi.assign(bins, 0.0);
  for (int b = 0; b < bins; ++b) p.z[b] = z0 + (b + 0.5) * p.bin_height;
  const auto shifts = detail::periodic_shifts(packing.domain);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(packing.size());
  // Per-particle bin contributions, summed serially afterwards for thread-count independence.
  std::vector<std::vector<std::pair<int, double>>> contrib(n);
  const double area = region.volume() / (z1 - z0);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto& shape = packing.shapes[i];
    for (const auto& sh : shifts) {
      const Pose pose(packing.poses[i].position + sh, packing.poses[i].orientation);
      const auto [lo, hi] = detail::world_extent(shape, pose);
      if (hi.z() <= z0 || lo.z() >= z1) continue;
      // Laterally: whole particle inside the region's cross-section?
      Region lateral = region;
      lateral.lower.z() = -kHuge;
      lateral.upper.z() = kHuge;
      int face = -1;
      const Classification lat = classify(shape, pose, lateral, &face);
      if (lat == Classification::outside) continue;
      const int b0 = std::max(0, int(std::floor((lo.z() - z0) / p.bin_height)));
      const int b1 = std::min(bins - 1, int(std::floor((hi.z() - z0) / p.bin_height)));
      double below_prev = (lat == Classification::inside) ? particle_volume_below(shape, pose, z0 + b0 * p.bin_height, options) : 0.0;
      for (int b = b0; b <= b1; ++b) {
        double v = 0.0;
        if (lat == Classification::inside) {
          const double below = particle_volume_below(shape, pose, z0 + (b + 1) * p.bin_height, options);
          v = below - below_prev;
          below_prev = below;
        } else {
          Region slab = region;
          slab.lower.z() = z0 + b * p.bin_height;
          slab.upper.z() = z0 + (b + 1) * p.bin_height;
          v = particle_volume_in_region(shape, pose, slab, options);
        }
        if (v != 0.0) contrib[i].emplace_back(b, v);
      }
    }
  }
  for (std::ptrdiff_t i = 0; i < n; ++i)
    for (const auto& [b, v] : contrib[i]) p.phi[b] += v;
  for (int b = 0; b < bins; ++b) p.phi[b] /= area * p.bin_height;
  return p;
}

}  // namespace grainpack
