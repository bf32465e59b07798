#pragma once
/// @file
/// Rigid placement of a body frame in the world: x_world = position + R(orientation) x_body.
/// `position` is the world position of the body-frame origin, which for a PolyEllipsoid is its
/// geometric centre (the origin of the six semi-axes), not its centroid.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace grainpack {

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< unit; rotates body to world

  Pose() = default;
  Pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) : position(p), orientation(q) {}

  [[nodiscard]] Eigen::Matrix3d rotation() const { return orientation.toRotationMatrix(); }
  /// Body point -> world point.
  [[nodiscard]] Eigen::Vector3d to_world(const Eigen::Vector3d& x_body) const {
    return position + orientation * x_body;
  }
  /// World point -> body point.
  [[nodiscard]] Eigen::Vector3d to_body(const Eigen::Vector3d& x_world) const {
    return orientation.conjugate() * (x_world - position);
  }
  /// Body direction -> world direction (no translation).
  [[nodiscard]] Eigen::Vector3d direction_to_world(const Eigen::Vector3d& d_body) const {
    return orientation * d_body;
  }
  /// World direction -> body direction (no translation).
  [[nodiscard]] Eigen::Vector3d direction_to_body(const Eigen::Vector3d& d_world) const {
    return orientation.conjugate() * d_world;
  }
  /// The inverse placement (world frame seen from the body).
  [[nodiscard]] Pose inverse() const {
    const Eigen::Quaterniond qi = orientation.conjugate();
    return {-(qi * position), qi};
  }
  /// Composition: (this * other).to_world(x) == this->to_world(other.to_world(x)).
  [[nodiscard]] Pose operator*(const Pose& other) const {
    return {position + orientation * other.position, (orientation * other.orientation).normalized()};
  }
};

/// A unit quaternion drawn uniformly on SO(3) (Shoemake 1992) from three uniform numbers in [0,1).
/// Uniform Euler angles are *not* uniform on SO(3); this is.
inline Eigen::Quaterniond uniform_quaternion(double u1, double u2, double u3) {
  constexpr double two_pi = 6.283185307179586476925286766559;
  const double s1 = std::sqrt(1.0 - u1);
  const double s2 = std::sqrt(u1);
  return Eigen::Quaterniond(s2 * std::cos(two_pi * u3), s1 * std::sin(two_pi * u2), s1 * std::cos(two_pi * u2),
                            s2 * std::sin(two_pi * u3));
}

}  // namespace grainpack
