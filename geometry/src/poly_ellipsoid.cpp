#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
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

  // Farthest surface point from the centroid: it is a support point s(d) with d along (s(d) - c),
  // and the iteration d <- s(d) - c increases |s(d) - c| monotonically (|x - c|^2 is convex). Start
  // from the 26 directions of a cube's faces, edges and corners, which cover every octant.
  if (kind_ != ShapeKind::poly_ellipsoid) {
    centroid_bounding_radius_ = max_axis_;
  } else {
    const Eigen::Vector3d& c = mass_.centroid;
    double best = 0.0;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          if (i == 0 && j == 0 && k == 0) continue;
          Eigen::Vector3d d(i, j, k);
          double r = 0.0;
          for (int it = 0; it < 200; ++it) {
            const Eigen::Vector3d x = support(d);
            const double r_new = (x - c).norm();
            d = x - c;
            if (r_new <= r * (1.0 + 1e-15)) { r = std::max(r, r_new); break; }
            r = r_new;
          }
          best = std::max(best, r);
        }
    // Never below what the triangle inequality allows to be exceeded by round-off.
    centroid_bounding_radius_ = std::min(best * (1.0 + 1e-12), c.norm() + max_axis_);
  }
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
