/// @file
/// ContactEngine: every contact method behind one call, and the one place that shows which pair
/// takes which path (STYLE §3).
///
///  method          | sphere-sphere          | ellipsoid pair             | poly-ellipsoid pair
///  ----------------|------------------------|----------------------------|----------------------------
///  analytic        | closed form            | support-function solver    | support-function solver
///                  | (contact_analytic)     | (fallback: libccd inside)  | (fallback: libccd inside)
///  libccd_gjk_epa  | contact_libccd: GJK+EPA on the analytic support functions, our GJK distance if apart
///  libccd_mpr      | contact_libccd: MPR (depth along the centre line!), our GJK distance if apart
///  fcl_mesh        | fcl::distance (signed, GST_LIBCCD) on cached fcl::Convexd meshes, rescaled to volume
///  fcl_ellipsoid   | fcl::Ellipsoidd        | fcl::Ellipsoidd            | std::invalid_argument
///
/// The table is symmetric: each method treats (A, B) and (B, A) the same way up to n -> -n.

#include "contact_backend_util.hpp"
#include "contact_fcl_cache.hpp"

#include <stdexcept>

namespace grainpack {

ContactEngine::ContactEngine() : fcl_(std::make_unique<FclCache>()) {}
ContactEngine::~ContactEngine() = default;
ContactEngine::ContactEngine(ContactEngine&&) noexcept = default;
ContactEngine& ContactEngine::operator=(ContactEngine&&) noexcept = default;

ContactResult ContactEngine::query(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                   const Pose& pose_b, const ContactOptions& options) {
  switch (options.method) {
    case ContactMethod::analytic: return contact_analytic(a, pose_a, b, pose_b, options, &counters_);
    case ContactMethod::libccd_gjk_epa:
    case ContactMethod::libccd_mpr: return contact_libccd(a, pose_a, b, pose_b, options, &counters_);
    case ContactMethod::fcl_mesh:
    case ContactMethod::fcl_ellipsoid: {
      if (!fcl_) fcl_ = std::make_unique<FclCache>();  // a moved-from engine stays usable
      ContactResult r = fcl_->query(a, pose_a, b, pose_b, options);
      if (options.compute_curvatures) detail::fill_curvatures(r, a, pose_a, b, pose_b);
      detail::count_result(&counters_, r);
      return r;
    }
  }
  throw std::invalid_argument("unknown contact method");
}

}  // namespace grainpack
