/// @file
/// The FCL method: fcl::distance with enable_signed_distance and nearest points under
/// GST_LIBCCD (FCL's own GJK + EPA), on fcl::Convexd meshes of each shape (fcl_mesh) or on the
/// analytic fcl::Ellipsoidd primitive (fcl_ellipsoid). This is the only translation unit that
/// includes FCL. Pitfalls of the Debian FCL 0.7 handled here (ECOSYSTEM §3):
///  * GST_INDEP is never used: it returns meaningless depths for ellipsoids and Convex and then
///    aborts in signed distance;
///  * Convexd's face list must carry the count prefix [3, i, j, k, ...] or the constructor
///    segfaults;
///  * tight distance tolerances trip asserts that abort the process: the relative tolerance is
///    clamped to >= detail::fcl_min_relative_tolerance (1e-6) of the smaller minimum semi-axis;
///  * collide()'s contacts are MPR (centre-line depth): we never use them for depths.
/// Queries run in a frame translated to A's centre (translation invariance at 1e6 m); FCL's
/// stopping rules compare lengths with lengths, so an absolute tolerance of rel * L is scale-free.

#include "contact_backend_util.hpp"
#include "contact_fcl_cache.hpp"
#include "grainpack/geometry/convex_mesh.hpp"

#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace grainpack {
namespace {

std::shared_ptr<const fcl::CollisionGeometry<double>> build_geometry(const PolyEllipsoid& shape, ContactMethod method,
                                                                     int vertices) {
  if (method == ContactMethod::fcl_ellipsoid) {
    if (shape.kind() == ShapeKind::poly_ellipsoid)
      throw std::invalid_argument(
          "method fcl_ellipsoid needs ellipsoids or spheres (a_k+ = a_k- on every axis); use fcl_mesh for "
          "poly-ellipsoids");
    const SemiAxes& s = shape.semi_axes();
    auto g = std::make_shared<fcl::Ellipsoidd>(s[0], s[2], s[4]);
    g->computeLocalAABB();
    return g;
  }
  MeshOptions mo;
  mo.vertices = vertices;
  // Inscribed meshes lose 8.9 % (64 vertices) to 0.15 % (4096) of the volume and bias every depth
  // by the sag; rescaled to the exact volume the bias is centred (ECOSYSTEM §3).
  mo.rescale_to_volume = true;
  const ConvexMesh mesh = make_convex_mesh(shape, mo);
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
  verts->reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) verts->push_back(v);
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(4 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    faces->push_back(3);  // the count prefix FCL requires
    faces->push_back(t[0]);
    faces->push_back(t[1]);
    faces->push_back(t[2]);
  }
  auto g = std::make_shared<fcl::Convexd>(verts, static_cast<int>(mesh.triangles.size()), faces, false);
  g->computeLocalAABB();
  return g;
}

fcl::Transform3d transform_in(const Pose& pose, const Eigen::Vector3d& origin) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = pose.orientation.normalized().toRotationMatrix();
  tf.translation() = pose.position - origin;
  return tf;
}

}  // namespace

const fcl::CollisionGeometry<double>& ContactEngine::FclCache::geometry(const PolyEllipsoid& shape,
                                                                       ContactMethod method, int vertices) {
  const int key_res = method == ContactMethod::fcl_ellipsoid ? 0 : vertices;
  auto key = std::make_pair(shape.semi_axes(), key_res);
  auto it = geometries.find(key);
  if (it == geometries.end()) it = geometries.emplace(key, build_geometry(shape, method, vertices)).first;
  return *it->second;
}

ContactResult ContactEngine::FclCache::query(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                             const Pose& pose_b, const ContactOptions& options) {
  using namespace detail;
  if (!poses_finite(pose_a, pose_b)) return non_finite_pose_result(a, b);
  ContactResult r;
  if (options.method == ContactMethod::fcl_mesh && options.fcl_mesh_vertices < 12)
    throw std::invalid_argument("fcl_mesh_vertices must be >= 12, got " + std::to_string(options.fcl_mesh_vertices));
  const auto& ga = geometry(a, options.method, options.fcl_mesh_vertices);
  const auto& gb = geometry(b, options.method, options.fcl_mesh_vertices);
  const PairFrame f(a, pose_a, b, pose_b);
  double rel = options.fcl_relative_tolerance;
  if (!std::isfinite(rel)) rel = 1e-6;
  rel = std::clamp(rel, fcl_min_relative_tolerance, 1e-2);
  const double tol = rel * f.scale;

  {
    // FCL's EPA has no iteration cap and a linear nearest-face search, so its cost grows like
    // faces^2 with faces ~ P / s when the Minkowski difference is nearly a sphere centred near
    // the origin (measured, two spheres of radii 1 and 0.8 at centre distance s: 0.7 ms at s = 0.5,
    // 57 ms at 0.1, 5.3 s at 0.01, and effectively a hang below; 1024-vertex meshes of the same
    // spheres at s = 7.5e-4: 0.65 s, bounded only by the vertex count). The spread of the distance
    // from the origin to the boundary of A - B is at least (max - min semi-axis of A and of B)
    // plus s; when it is below a fifth of the overlap, FCL is not called and the query reports
    // `failed` with the centre-line answer (exact for two spheres, an upper bound otherwise).
    const double s = f.b.centre.norm() * f.scale;
    const double spread = (a.max_semi_axis() - a.min_semi_axis()) + (b.max_semi_axis() - b.min_semi_axis()) + s;
    const double upper = (s > 0.0 ? overlap_along(f, f.b.centre / f.b.centre.norm())
                                  : overlap_along(f, Eigen::Vector3d::UnitZ())) * f.scale;
    if (spread < 0.2 * upper) {
      r = centre_line_guess(f);
      return r;
    }
  }
  const fcl::Transform3d tfa = transform_in(pose_a, f.origin);
  const fcl::Transform3d tfb = transform_in(pose_b, f.origin);
  fcl::DistanceRequestd request(true, true, 0.0, 0.0, tol, fcl::GST_LIBCCD);
  fcl::DistanceResultd result;
  fcl::distance(&ga, tfa, &gb, tfb, request, result);
  const double d = result.min_distance;
  const Eigen::Vector3d p1 = result.nearest_points[0];
  const Eigen::Vector3d p2 = result.nearest_points[1];
  // FCL leaves min_distance at DBL_MAX when its solver gives up.
  if (!std::isfinite(d) || std::abs(d) > 1e6 * (a.bounding_radius() + b.bounding_radius()) || !all_finite(p1) ||
      !all_finite(p2)) {
    r = centre_line_guess(f);
    return r;
  }
  // Normal from A to B: for overlap p1 (A's point deepest in B) lies further along n than p2,
  // p1 - p2 = P n; when separated p2 - p1 = |P| n. A zero-length difference (touching, or a
  // vertex-vertex degenerate case) falls back to the centre line.
  Eigen::Vector3d diff = d < 0.0 ? Eigen::Vector3d(p1 - p2) : Eigen::Vector3d(p2 - p1);
  const double len = diff.norm();
  Eigen::Vector3d n;
  if (len > 1e-14 * f.scale) {
    n = diff / len;
  } else {
    n = f.b.centre.norm() > 0.0 ? Eigen::Vector3d(f.b.centre.normalized()) : Eigen::Vector3d::UnitZ();
  }
  r.penetration = -d;
  r.overlap = d < 0.0;
  r.normal = n;
  r.witness_a = f.origin + p1;
  r.witness_b = f.origin + p2;
  r.contact_point = 0.5 * (r.witness_a + r.witness_b);
  r.status = ContactStatus::converged;
  r.iterations = 0;  // FCL reports none
  // Against the exact support functions: g(n) >= P_true; the mesh error and the EPA error both
  // show up here (units of L).
  r.residual = std::abs(overlap_along(f, n) - r.penetration / f.scale);
  if (!result_finite(r)) r = centre_line_guess(f);
  return r;
}

}  // namespace grainpack
