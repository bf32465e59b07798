#pragma once
/// @file
/// Measurement regions for packing metrics: an axis-aligned box or a vertical cylinder, in world
/// coordinates (metres). Metrics restricted to a region count the part of each particle that lies
/// inside it (packing fraction) or only the particles whose centroid lies inside it (statistics).

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <string>

namespace grainpack {

struct Region {
  enum class Kind : unsigned char {
    box,       ///< [lower, upper] in x, y, z
    cylinder,  ///< vertical axis through (axis_x, axis_y), radius, z in [lower.z, upper.z]
  };
  Kind kind = Kind::box;
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();
  Eigen::Vector3d upper = Eigen::Vector3d::Zero();
  double axis_x = 0.0;  ///< cylinder only
  double axis_y = 0.0;  ///< cylinder only
  double radius = 0.0;  ///< cylinder only, m

  static Region box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper);
  static Region cylinder(double axis_x, double axis_y, double radius, double z_lower, double z_upper);

  /// m^3.
  [[nodiscard]] double volume() const;
  [[nodiscard]] bool contains(const Eigen::Vector3d& x) const;
  /// The region shrunk by `band` on every side (box: all six faces; cylinder: radius and both
  /// ends). Throws std::invalid_argument if nothing is left.
  [[nodiscard]] Region eroded(double band) const;
  /// Smallest axis-aligned box holding the region.
  [[nodiscard]] Region bounding_box() const;
  /// Throws std::invalid_argument naming the bad field (non-finite, upper <= lower, radius <= 0).
  void validate() const;
  [[nodiscard]] std::string describe() const;
};

/// Height of the top of the particle bed: max over particles of the highest surface point, m.
double bed_top(const Packing& packing);

/// The natural measurement region of a packing's domain:
///  * periodic_box: the box itself;
///  * box_container: the walls in x, y (the periodic box in x, y with periodic_sides) and z from the
///    floor to bed_top();
///  * cylinder_container: the cylinder from the floor to bed_top();
///  * unbounded: the axis-aligned bounding box of the particles (exact support extents).
Region domain_region(const Packing& packing);

/// domain_region() with a band of width `wall_band` (m) removed next to every wall and next to the
/// free surface (the bed top); periodic faces are not walls and keep their full extent. This is the
/// "central region" used to exclude the wall-ordered layers, e.g. wall_band = 3 mean diameters
/// (ALGORITHMS validation case 14). Throws std::invalid_argument if nothing is left.
Region central_region(const Packing& packing, double wall_band);

}  // namespace grainpack
