#pragma once
// Plain interface to the CGAL convex hull (the only CGAL-using translation unit of
// grainpack::geometry is convex_hull_cgal.cpp; nothing here includes CGAL).

#include <Eigen/Core>

#include <array>
#include <vector>

namespace grainpack::detail {

/// Convex hull of `points` with CGAL's exact predicates (Epick, convex_hull_3 into a
/// Surface_mesh). Output: the hull vertices (bitwise copies of the input points that are extreme)
/// and triangles indexing them, counter-clockwise seen from outside. Coplanar hull facets come out
/// triangulated. Throws std::invalid_argument if the points span less than three dimensions.
void cgal_convex_hull(const std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& vertices,
                      std::vector<std::array<int, 3>>& triangles);

}  // namespace grainpack::detail
