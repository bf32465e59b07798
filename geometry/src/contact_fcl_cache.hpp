#pragma once
/// @file
/// Private: the FCL side of ContactEngine (defined in contact_fcl.cpp, which is the only
/// translation unit that includes FCL's heavy headers). Not installed.

#include "grainpack/geometry/contact.hpp"

#include <map>
#include <memory>
#include <utility>

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace grainpack {

/// Collision geometries per (semi-axes, resolution), built once and reused: an fcl::Convexd from
/// make_convex_mesh(..., rescale_to_volume = true) for fcl_mesh, an fcl::Ellipsoidd for
/// fcl_ellipsoid (resolution key 0).
struct ContactEngine::FclCache {
  std::map<std::pair<SemiAxes, int>, std::shared_ptr<const fcl::CollisionGeometry<double>>> geometries;

  /// The cached geometry; builds it on first use. Throws std::invalid_argument for fcl_ellipsoid
  /// on a shape that is not an ellipsoid or sphere.
  const fcl::CollisionGeometry<double>& geometry(const PolyEllipsoid& shape, ContactMethod method, int vertices);

  /// One signed-distance query (see contact_fcl.cpp for conventions and tolerance clamping).
  ContactResult query(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                      const ContactOptions& options);
};

namespace detail {
/// The smallest relative FCL distance tolerance we hand to FCL. Below it FCL 0.7's EPA trips
/// `assert(isOutsidePolytopeFace)` in libfcl.so (Debian builds keep asserts), which aborts the
/// process: ECOSYSTEM §3 measured 1-7 aborts in 200 calls at 1e-8 and none in 800 at 1e-6.
inline constexpr double fcl_min_relative_tolerance = 1e-6;
}  // namespace detail

}  // namespace grainpack
