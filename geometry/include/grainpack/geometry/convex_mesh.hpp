#pragma once
/// @file
/// Convex triangle meshes of a shape's surface, for FCL/libccd narrow-phase cross-checks and for
/// rendering. Vertices lie on the analytic surface (inscribed mesh), unless rescaled to the exact
/// volume (FCL's depths on inscribed meshes are biased by the mesh sag, ECOSYSTEM §3).

#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace grainpack {

struct ConvexMesh {
  std::vector<Eigen::Vector3d> vertices;          ///< body frame unless transformed, m
  std::vector<std::array<int, 3>> triangles;      ///< counter-clockwise seen from outside
  /// Enclosed volume by the divergence theorem (signed; positive for outward orientation).
  [[nodiscard]] double volume() const;
};

struct MeshOptions {
  int vertices = 1024;               ///< target vertex count (resolution), >= 12
  bool rescale_to_volume = false;    ///< scale about the centroid so the mesh volume equals the shape's
  bool check_convexity = true;       ///< verify with CGAL's exact is_strongly_convex_3 (throws if not)
};

/// A closed, outward-oriented convex mesh of the shape in its body frame.
/// Throws std::invalid_argument for a resolution below 12 vertices.
ConvexMesh make_convex_mesh(const PolyEllipsoid& shape, const MeshOptions& options = {});

/// CGAL exact-predicate convexity check (is_strongly_convex_3 on a Surface_mesh); also false for a
/// mesh that is not closed or not outward-oriented. Lives in an isolated CGAL translation unit.
bool is_strongly_convex(const ConvexMesh& mesh);

}  // namespace grainpack
