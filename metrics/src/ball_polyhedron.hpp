#pragma once
// Volume of the unit ball intersected with a convex polyhedron {u : m_k . u <= t_k}, by slicing.
//
// Each slice u_3 = z is a disc of radius sqrt(1 - z^2) cut by the half-planes of the polyhedron;
// the area of a disc intersected with a convex polygon is exact (signed disc-triangle areas from
// the centre). A(z) is analytic between the heights where the slice topology changes: a plane
// tangent to the slice circle, an edge of the polyhedron piercing the sphere, a vertex of the
// polyhedron, a plane normal to u_3. These breakpoints are computed in closed form and each piece
// is integrated by adaptive Gauss-Kronrod (7-15), so the only remaining non-smoothness is the
// (z - z0)^{3/2} onset of a circular segment at a piece end, which the adaptivity resolves.

#include <Eigen/Core>

#include <vector>

namespace grainpack::detail {

struct HalfSpace {
  Eigen::Vector3d m;  ///< not necessarily unit
  double t;           ///< m . u <= t
};

/// Volume of {|u| <= 1} intersected with the half-spaces, to an absolute tolerance `tol` (the unit
/// ball has volume 4.19). `err` accumulates the Gauss-Kronrod error estimate.
double ball_polyhedron_volume(const std::vector<HalfSpace>& planes, double tol, double& err);

}  // namespace grainpack::detail
