#pragma once
/// @file
/// A packing: particles (shape + pose) and the domain that holds them. This is the in-memory
/// form of the interchange format (packing.csv + meta.json, see packing_io.hpp) that every module
/// reads and writes: assembly -> generator -> packing -> metrics.
///
/// Particle data are parallel arrays indexed by particle (0..size()-1), not an array of objects,
/// so that generators can keep their own state arrays beside them with the same indexing.

#include "grainpack/geometry/poly_ellipsoid.hpp"
#include "grainpack/geometry/pose.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace grainpack {

/// Where the particles live. Lengths in metres, world frame.
struct Domain {
  enum class Kind : unsigned char {
    unbounded,           ///< no boundary (e.g. an assembly before packing)
    periodic_box,        ///< periodic in x, y, z over [lower, upper)
    box_container,       ///< walls at x, y = lower/upper and floor z = lower.z; open top (upper.z informative)
    cylinder_container,  ///< vertical cylinder: axis through (centre.x, centre.y), radius; floor z = lower.z; open top
  };
  Kind kind = Kind::unbounded;
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();
  Eigen::Vector3d upper = Eigen::Vector3d::Zero();
  double cylinder_radius = 0.0;  ///< only for cylinder_container; axis at the centre of lower/upper in x, y
  /// Periodic in x and y as well (box_container with periodic side boundaries).
  bool periodic_sides = false;

  [[nodiscard]] Eigen::Vector3d lengths() const { return upper - lower; }
  [[nodiscard]] bool is_periodic(int axis) const {
    return kind == Kind::periodic_box || (periodic_sides && axis < 2 && kind == Kind::box_container);
  }
  static Domain periodic(const Eigen::Vector3d& lengths) {
    Domain d;
    d.kind = Kind::periodic_box;
    d.upper = lengths;
    return d;
  }
};

/// Particle arrays. Invariant: all vectors have the same length.
struct Packing {
  std::vector<std::int64_t> ids;          ///< user-visible ids (unique, not necessarily 0..N-1)
  std::vector<std::string> shape_names;   ///< preset name or "custom"
  std::vector<PolyEllipsoid> shapes;      ///< body-frame shapes
  std::vector<Pose> poses;                ///< body -> world; position = world geometric centre
  Domain domain;

  [[nodiscard]] std::size_t size() const { return shapes.size(); }
  void reserve(std::size_t n) {
    ids.reserve(n);
    shape_names.reserve(n);
    shapes.reserve(n);
    poses.reserve(n);
  }
  void add(std::int64_t id, std::string shape_name, const PolyEllipsoid& shape, const Pose& pose) {
    ids.push_back(id);
    shape_names.push_back(std::move(shape_name));
    shapes.push_back(shape);
    poses.push_back(pose);
  }
  /// World position of particle i's centroid.
  [[nodiscard]] Eigen::Vector3d world_centroid(std::size_t i) const { return poses[i].to_world(shapes[i].centroid()); }
  /// Sum of particle volumes, m^3.
  [[nodiscard]] double solid_volume() const {
    double v = 0.0;
    for (const auto& s : shapes) v += s.volume();
    return v;
  }
};

}  // namespace grainpack
