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
  /// Centroid of the enclosed solid (divergence theorem), same frame as the vertices.
  /// Precondition: non-zero volume.
  [[nodiscard]] Eigen::Vector3d centroid() const;
};

struct MeshOptions {
  int vertices = 1024;               ///< target vertex count (resolution), >= 12
  bool rescale_to_volume = false;    ///< scale about the centroid so the mesh volume equals the shape's
  bool check_convexity = true;       ///< verify with CGAL's exact is_strongly_convex_3 (throws if not)
};

/// The surface point set a mesh of `count` vertices is built from (body frame, exactly on the
/// analytic surface up to round-off): points on the three octant seams (great circles x_k = 0 of
/// the unit sphere, including the six axis points) plus a Fibonacci spiral set with the points
/// nearer than half a spacing to a seam removed, each unit vector u mapped octant-wise by
/// x_k = a_k^{sign u_k} u_k, so that sum_k (x_k / a_k)^2 = |u|^2 = 1. Deterministic; exactly
/// `count` distinct points. Throws std::invalid_argument for count < 12.
std::vector<Eigen::Vector3d> mesh_surface_points(const PolyEllipsoid& shape, int count);

/// A closed, outward-oriented convex mesh of the shape in its body frame: the CGAL convex hull of
/// mesh_surface_points(shape, options.vertices), so it has exactly options.vertices vertices and
/// 2 * vertices - 4 triangles. Inscribed: the volume falls short of the shape's by O(1/vertices)
/// (docs/mesh-accuracy.md) unless options.rescale_to_volume, which scales the vertices about the
/// shape's centroid by (V_shape / V_mesh)^(1/3).
/// Throws std::invalid_argument for a resolution below 12 vertices, std::runtime_error if the
/// convexity check was requested and fails (it never should: report it as a bug with the shape).
ConvexMesh make_convex_mesh(const PolyEllipsoid& shape, const MeshOptions& options = {});

/// CGAL exact-predicate convexity check (is_strongly_convex_3 on a Surface_mesh); also false for a
/// mesh that is not closed or not outward-oriented. Lives in an isolated CGAL translation unit.
bool is_strongly_convex(const ConvexMesh& mesh);

}  // namespace grainpack
