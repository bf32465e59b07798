// The CGAL translation unit of grainpack::geometry: convex hull and the exact convexity check.
// Kept alone in src/cgal/ so that CGAL's compile cost and flags (-frounding-math) stay out of the
// rest of the library (ECOSYSTEM §1, §4(c)).

#include "cgal/convex_hull_cgal.hpp"

#include "grainpack/geometry/convex_mesh.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/convex_hull_3.h>
#include <CGAL/convexity_check_3.h>

#include <stdexcept>
#include <vector>

namespace grainpack {
namespace {

// Exact predicates on the double coordinates, which is all a hull and a convexity test need:
// every orientation decision is made exactly for the points as stored.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

}  // namespace

namespace detail {

void cgal_convex_hull(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& vertices,
                      std::vector<std::array<int, 3>>& triangles) {
  std::vector<Point> cgal_points;
  cgal_points.reserve(points.size());
  for (const auto& p : points) cgal_points.emplace_back(p.x(), p.y(), p.z());

  Mesh hull;
  CGAL::convex_hull_3(cgal_points.begin(), cgal_points.end(), hull);
  if (hull.number_of_faces() < 4 || !CGAL::is_triangle_mesh(hull)) {
    throw std::invalid_argument("convex hull: the points span fewer than three dimensions");
  }

  // Compact index map: Surface_mesh indices are dense after convex_hull_3 (no removed elements),
  // but go through an explicit map so that this stays correct if that ever changes.
  std::vector<int> index(hull.num_vertices(), -1);
  vertices.clear();
  vertices.reserve(hull.number_of_vertices());
  for (const Mesh::Vertex_index v : hull.vertices()) {
    const Point& p = hull.point(v);
    index[static_cast<std::size_t>(v)] = static_cast<int>(vertices.size());
    vertices.emplace_back(p.x(), p.y(), p.z());
  }
  triangles.clear();
  triangles.reserve(hull.number_of_faces());
  for (const Mesh::Face_index f : hull.faces()) {
    std::array<int, 3> tri{};
    int k = 0;
    for (const Mesh::Vertex_index v : CGAL::vertices_around_face(hull.halfedge(f), hull)) {
      tri[static_cast<std::size_t>(k++)] = index[static_cast<std::size_t>(v)];
    }
    triangles.push_back(tri);
  }
}

}  // namespace detail

bool is_strongly_convex(const ConvexMesh& mesh) {
  const auto n = static_cast<int>(mesh.vertices.size());
  if (n < 4 || mesh.triangles.size() < 4) return false;
  Mesh sm;
  sm.reserve(static_cast<Mesh::size_type>(n), static_cast<Mesh::size_type>(3 * mesh.triangles.size() / 2),
             static_cast<Mesh::size_type>(mesh.triangles.size()));
  std::vector<Mesh::Vertex_index> vid;
  vid.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) vid.push_back(sm.add_vertex(Point(p.x(), p.y(), p.z())));
  for (const auto& t : mesh.triangles) {
    for (const int i : t) {
      if (i < 0 || i >= n) return false;
    }
    // add_face refuses (returns null) a face that would make the surface non-manifold or whose
    // orientation is inconsistent with its neighbours (e.g. a flipped face).
    if (sm.add_face(vid[static_cast<std::size_t>(t[0])], vid[static_cast<std::size_t>(t[1])],
                    vid[static_cast<std::size_t>(t[2])]) == Mesh::null_face()) {
      return false;
    }
  }
  // Isolated vertices would pass the face tests silently; a closed convex mesh has none.
  for (const Mesh::Vertex_index v : sm.vertices()) {
    if (sm.is_isolated(v)) return false;
  }
  if (!CGAL::is_closed(sm)) return false;
  // Local convexity at every edge with the face planes oriented by the CCW order (so an inside-out
  // mesh fails), an interior point on the inner side of every face, and a ray test against
  // self-overlap: CGAL's definition of a strongly convex polyhedron.
  return CGAL::is_strongly_convex_3(sm, Kernel());
}

}  // namespace grainpack
