#pragma once
/// @file
/// Narrow-phase contact between two posed convex particles, and between a particle and a plane.
/// One result type for every method (analytic, libccd, FCL) so that they can be compared.
///
/// Conventions (all world frame, metres):
///  * penetration P > 0: the minimum translation distance that separates the pair;
///    P < 0: minus their Euclidean distance. P = min over unit n of h_A(n) + h_B(-n), h the support
///    function including the centre.
///  * normal n: unit, from A to B (translating B by +P n separates an overlapping pair).
///  * witness_a: point of A's surface deepest inside B (closest to B when separated) = s_A(n);
///    witness_b: point of B's surface deepest inside A = s_B(-n). For overlap,
///    witness_a - witness_b = P n to solver tolerance. The MC's overlap vector is
///    Delta = witness_b - witness_a, and d_i = witness_a - centroid_A.
///  * contact_point: midpoint of the witness points.

#include "grainpack/geometry/poly_ellipsoid.hpp"
#include "grainpack/geometry/pose.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>

namespace grainpack {

/// A plane wall: the points x with normal . x = offset. Particles live on the side normal . x > offset,
/// so the normal points into the domain (a floor at z = 0 has normal (0,0,1), offset 0).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit
  double offset = 0.0;
};

enum class ContactMethod : unsigned char {
  analytic,        ///< closed form (sphere-sphere, particle-plane) or the support-function solver
  libccd_gjk_epa,  ///< libccd GJK + EPA on the analytic support function (no mesh)
  libccd_mpr,      ///< libccd MPR on the analytic support function (depth along the centre line!)
  fcl_mesh,        ///< FCL on exported convex meshes (GST_LIBCCD, signed distance)
  fcl_ellipsoid,   ///< FCL's analytic Ellipsoid primitive (ellipsoids and spheres only)
};

enum class ContactStatus : unsigned char {
  converged,      ///< residual below tolerance
  fallback_used,  ///< the primary solver failed; a fallback produced the result
  not_converged,  ///< iteration cap reached; result is the best iterate (finite)
  failed,         ///< no usable result; fields hold a conservative guess (never NaN)
};

[[nodiscard]] const char* to_string(ContactMethod m);
[[nodiscard]] const char* to_string(ContactStatus s);

struct ContactResult {
  bool overlap = false;
  double penetration = 0.0;                           ///< signed, see file comment
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< from A to B
  Eigen::Vector3d witness_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d witness_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();
  PrincipalCurvatures curvature_a;  ///< at witness_a, world-frame directions (only if requested)
  PrincipalCurvatures curvature_b;  ///< at witness_b (only if requested; zero for a plane)
  ContactStatus status = ContactStatus::converged;
  int iterations = 0;
  /// Method-specific, relative to the smaller particle size. Analytic: |tangential part of
  /// (witness_a - witness_b)| / (smaller minimum semi-axis); 0 for the closed forms.
  double residual = 0.0;
};

/// Accuracy knobs of the narrow phase, all scale-free (relative to the smaller particle's
/// minimum semi-axis) so that the same settings work for 0.2 m and 2.5 m particles.
struct ContactOptions {
  ContactMethod method = ContactMethod::analytic;
  /// Analytic solver: stop when the angle between n and (witness_a - witness_b) and the relative
  /// change of P fall below this. Implemented as |tangential part of (witness_a - witness_b)| /
  /// L <= tolerance, L the smaller minimum semi-axis: that is the angle times |P| / L, well defined
  /// at grazing contact where the angle itself is 0/0, and it bounds the remaining change of P by
  /// ~tolerance^2 L (Newton is quadratic there). See docs/contact.md.
  double relative_tolerance = 1e-12;
  int max_iterations = 50;
  /// libccd EPA/MPR tolerance, relative to the smaller minimum semi-axis.
  double libccd_relative_tolerance = 1e-10;
  /// FCL: mesh vertices per particle and signed-distance tolerance (relative).
  int fcl_mesh_vertices = 1024;
  double fcl_relative_tolerance = 1e-6;
  /// Fill curvature_a / curvature_b (costs two small eigen-solves).
  bool compute_curvatures = false;
  /// Warm start: a previous normal (from A to B), or nullptr.
  const Eigen::Vector3d* initial_normal = nullptr;
};

/// Failure counters, per solver instance or per thread (no global state).
struct ContactCounters {
  std::uint64_t queries = 0;
  std::uint64_t fallbacks = 0;
  std::uint64_t not_converged = 0;
  std::uint64_t failures = 0;
  std::uint64_t iterations = 0;
};

/// The analytic method: closed form for sphere-sphere; the support-function minimisation
/// otherwise. Never returns NaN. Thread-safe (pure). `counters` may be nullptr.
ContactResult contact_analytic(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                               const ContactOptions& options = {}, ContactCounters* counters = nullptr);

/// Particle against a plane wall, closed form: the deepest point is s(-normal).
/// witness_a on the particle, witness_b on the plane; normal = -plane.normal (from particle to wall).
ContactResult contact_plane(const PolyEllipsoid& a, const Pose& pose_a, const Plane& plane,
                            const ContactOptions& options = {});

/// libccd on the analytic support functions (no mesh): GJK+EPA when options.method is
/// libccd_gjk_epa, MPR when libccd_mpr. Tolerance = options.libccd_relative_tolerance times the
/// smaller minimum semi-axis. Also the analytic solver's fallback.
ContactResult contact_libccd(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                             const ContactOptions& options, ContactCounters* counters = nullptr);

/// Every method behind one call. FCL needs meshes and collision geometries per shape, which this
/// object caches (keyed by the semi-axes and resolution); it is not thread-safe: use one per thread.
class ContactEngine {
 public:
  ContactEngine();
  ~ContactEngine();
  ContactEngine(ContactEngine&&) noexcept;
  ContactEngine& operator=(ContactEngine&&) noexcept;
  ContactResult query(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                      const ContactOptions& options);
  [[nodiscard]] const ContactCounters& counters() const { return counters_; }

 private:
  struct FclCache;
  std::unique_ptr<FclCache> fcl_;
  ContactCounters counters_;
};

/// The configuration at full precision as C++ that can be pasted into a regression test.
std::string format_contact_configuration(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                         const Pose& pose_b);

}  // namespace grainpack
