#pragma once
/// @file
/// The one particle shape of grainpack: a poly-ellipsoid (Peters, Hopkins, Kala & Wahl 2009,
/// Eng. Comput. 26(6)) with six semi-axes. Each octant of the body frame is one octant of an
/// ordinary ellipsoid with semi-axes (a1^{s1}, a2^{s2}, a3^{s3}), s_k = sign(x_k). The compound
/// surface is continuous in position and normal (C^1) across the octant planes; its curvature jumps.
/// Spheres (all six equal) and ellipsoids (a_k^+ = a_k^- for every k) are special cases and take
/// fast paths where the algebra simplifies.
///
/// All quantities are in the *body frame*, whose origin is the geometric centre (the common
/// origin of the eight octants), not the centroid: the centroid sits at (3/8)(a_k^+ - a_k^-).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <string>

namespace grainpack {

/// The six semi-axes in the order used everywhere (files, APIs, docs):
/// (a1+, a1-, a2+, a2-, a3+, a3-); a_k+ bounds x_k > 0, a_k- bounds x_k < 0. Lengths in metres.
using SemiAxes = std::array<double, 6>;

/// Which algebra a shape admits. Decided once, from the semi-axes, at construction.
enum class ShapeKind : unsigned char {
  sphere,          ///< all six semi-axes equal
  ellipsoid,       ///< a_k+ = a_k- on every axis
  poly_ellipsoid,  ///< anything else
};

/// Principal curvatures (1/m) of a surface at a point, kappa_max >= kappa_min >= 0 for convex
/// bodies, and the unit principal directions in the frame the query was made in.
struct PrincipalCurvatures {
  double kappa_max = 0.0;
  double kappa_min = 0.0;
  Eigen::Vector3d direction_max = Eigen::Vector3d::UnitX();
  Eigen::Vector3d direction_min = Eigen::Vector3d::UnitY();
  /// Mean curvature (kappa_max + kappa_min) / 2.
  [[nodiscard]] double mean() const { return 0.5 * (kappa_max + kappa_min); }
  /// Gaussian curvature kappa_max * kappa_min.
  [[nodiscard]] double gaussian() const { return kappa_max * kappa_min; }
};

/// Mass properties per unit density (multiply by rho for kg, kg m^2).
struct MassProperties {
  double volume = 0.0;                                    ///< m^3
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();     ///< body frame, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      ///< about the centroid, body axes, m^5
  /// Moments of inertia in the principal frame, m^5 (ascending when the body axes are not
  /// already principal; in body-axis order when they are, so that principal_rotation is identity).
  Eigen::Vector3d principal_moments = Eigen::Vector3d::Zero();
  /// Rotation taking principal-frame vectors to body-frame vectors: inertia = R diag(moments) R^T.
  Eigen::Quaterniond principal_rotation = Eigen::Quaterniond::Identity();
};

/// A convex poly-ellipsoid. Small value type: the six semi-axes plus derived constants.
class PolyEllipsoid {
 public:
  /// Validates and stores the semi-axes. Throws std::invalid_argument naming the offending
  /// semi-axis if any is not a finite positive number.
  explicit PolyEllipsoid(const SemiAxes& semi_axes);

  static PolyEllipsoid sphere(double radius);
  static PolyEllipsoid ellipsoid(double a1, double a2, double a3);

  [[nodiscard]] const SemiAxes& semi_axes() const { return axes_; }
  /// a_k^+ (sign > 0) or a_k^- (sign < 0) for axis k in {0,1,2}.
  [[nodiscard]] double semi_axis(int axis, int sign) const { return axes_[2 * axis + (sign < 0 ? 1 : 0)]; }
  [[nodiscard]] ShapeKind kind() const { return kind_; }
  [[nodiscard]] double max_semi_axis() const { return max_axis_; }
  [[nodiscard]] double min_semi_axis() const { return min_axis_; }

  /// The semi-axes of the octant that contains body point x (x_k = 0 picks the + side; both sides
  /// give the same value, gradient and support there, which is what makes the surface C^1).
  [[nodiscard]] Eigen::Vector3d octant_axes(const Eigen::Vector3d& x) const;

  // --- implicit description ------------------------------------------------------------------
  /// F(x) = sum_k (x_k / a_k^{s_k})^2 - 1: negative inside, zero on the surface. Dimensionless.
  [[nodiscard]] double implicit(const Eigen::Vector3d& x) const;
  /// dF/dx = 2 x_k / a_k^2 (continuous across octant planes).
  [[nodiscard]] Eigen::Vector3d gradient(const Eigen::Vector3d& x) const;
  /// d2F/dx2 = diag(2 / a_k^2), octant-wise (jumps across octant planes).
  [[nodiscard]] Eigen::Matrix3d hessian(const Eigen::Vector3d& x) const;
  /// Outward unit normal at (or near) a surface point: gradient / |gradient|.
  [[nodiscard]] Eigen::Vector3d normal(const Eigen::Vector3d& x) const;

  // --- support description -------------------------------------------------------------------
  /// Support point s(d) = argmax_{x in body} d.x for a non-zero direction d (need not be unit):
  /// s_k = a_k^2 d_k / sqrt(sum_j a_j^2 d_j^2) with a_k = a_k^{sign d_k}.
  [[nodiscard]] Eigen::Vector3d support(const Eigen::Vector3d& d) const;
  /// Support value h(d) = max_{x in body} d.x = sqrt(sum_k a_k^2 d_k^2) for the octant of d.
  [[nodiscard]] double support_value(const Eigen::Vector3d& d) const;

  /// The surface point on the ray from the geometric centre in direction dir (non-zero).
  [[nodiscard]] Eigen::Vector3d radial_surface_point(const Eigen::Vector3d& dir) const;

  /// Principal curvatures at a surface point (body frame), from the octant's quadric:
  /// the shape operator P H P / |grad F| restricted to the tangent plane. The point is first
  /// projected radially onto the surface, so points within round-off of it are fine.
  [[nodiscard]] PrincipalCurvatures curvatures(const Eigen::Vector3d& surface_point) const;

  // --- mass and size ---------------------------------------------------------------------------
  /// V = (pi/6) prod_k (a_k^+ + a_k^-).
  [[nodiscard]] double volume() const { return mass_.volume; }
  /// Centroid in the body frame: (3/8)(a_k^+ - a_k^-).
  [[nodiscard]] const Eigen::Vector3d& centroid() const { return mass_.centroid; }
  /// Full mass properties per unit density (closed form, see ALGORITHMS §2.2).
  [[nodiscard]] const MassProperties& mass_properties() const { return mass_; }
  /// Radius of the volume-equivalent sphere, (3V / 4pi)^(1/3).
  [[nodiscard]] double equivalent_radius() const { return equivalent_radius_; }
  /// Radius of a sphere about the *geometric centre* that contains the body: max semi-axis.
  [[nodiscard]] double bounding_radius() const { return max_axis_; }
  /// Radius of a sphere about the *centroid* that contains the body: the farthest surface point
  /// from the centroid, conservative and tight. Exact up to a relative round-up of 1e-13 (per
  /// stratum of the surface, a closed form or one 1-D secular root, ~1 us at construction); on an
  /// axis whose two semi-axes differ by less than 2.7e-9 of the largest it is evaluated for the
  /// symmetric body that contains this one, over-estimating by at most 1.75 |a_k+ - a_k-|.
  /// Equal to max_semi_axis() for spheres and ellipsoids.
  [[nodiscard]] double bounding_radius_about_centroid() const { return centroid_bounding_radius_; }

  friend bool operator==(const PolyEllipsoid& a, const PolyEllipsoid& b) { return a.axes_ == b.axes_; }

 private:
  SemiAxes axes_;
  ShapeKind kind_;
  double max_axis_;
  double min_axis_;
  double equivalent_radius_;
  double centroid_bounding_radius_;
  MassProperties mass_;
};

/// Named shapes of the spec, scaled by the major semi-length r (= max semi-axis).
/// Defaults (issue 2; the spec gives no ratios), all as fractions of r in the SemiAxes order:
///  sphere    (1, 1, 1, 1, 1, 1)
///  prolate   (1, 1, 0.5, 0.5, 0.5, 0.5)    ellipsoid 2:1:1
///  oblate    (1, 1, 1, 1, 0.5, 0.5)        ellipsoid 1:1:0.5
///  carrot    (1, 0.4, 0.4, 0.4, 0.4, 0.4)  long tapered end along +x1
///  half-dome (1, 1, 1, 1, 1, 0.4)          a hemisphere on a flattened base along -x3
struct ShapePreset {
  std::string name;
  SemiAxes ratios;  ///< fractions of the major semi-length; max must be 1
};

/// The five built-in presets, in the order sphere, prolate, oblate, carrot, half-dome.
const std::array<ShapePreset, 5>& shape_presets();
/// Looks a preset up by name ("half-dome" and "half_dome" both accepted). Throws
/// std::invalid_argument listing the valid names.
const ShapePreset& shape_preset(const std::string& name);
/// The preset scaled so that its major semi-length is r.
PolyEllipsoid make_preset_shape(const std::string& name, double major_semi_length);
/// Ratios scaled by r: PolyEllipsoid(r * ratios).
PolyEllipsoid scaled_shape(const SemiAxes& ratios, double major_semi_length);
/// Parses "NAME" (a preset) or six comma-separated numbers "a1+,a1-,a2+,a2-,a3+,a3-" (ratios)
/// into ratios with max 1. Throws std::invalid_argument with a one-line message on bad input.
SemiAxes parse_shape_ratios(const std::string& text);

}  // namespace grainpack
