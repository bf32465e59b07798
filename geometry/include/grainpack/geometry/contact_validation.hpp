#pragma once
/// @file
/// The contact validation suite: random relative poses of two shapes across the hard regimes
/// (grazing of both signs, shallow, moderate and deep overlap, separation, near-coincident
/// centres, contacts on octant seams) and agreement statistics of every contact method against
/// the analytic answer and, where it is known in closed form, against the exact answer.
/// `grainpack validate-contacts` prints these; tests/contact/test_cross_validation.cpp asserts
/// bounds on them with fixed seeds.
///
/// Exact answers come from a Minkowski construction (docs/contact-methods.md): choose a unit n,
/// place B so that s_B(-n) = s_A(n) - delta n. For delta <= 0 the two support points are the
/// closest pair, so P = delta. For 0 < delta <= rho_A + rho_B (rho = smallest principal radius
/// of curvature anywhere on the surface) a ball of radius rho_A + rho_B rolls freely inside the
/// Minkowski difference (Blaschke's rolling theorem), so P = delta too.

#include "grainpack/geometry/contact.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace grainpack {

/// The hard regimes of issue 3, each drawn with its own distribution of the target penetration
/// delta (L = the smaller minimum semi-axis of the pair):
///  grazing_overlap    delta = +10^U(-12,-6) L
///  grazing_separated  delta = -10^U(-12,-6) L
///  shallow            delta = 10^U(-6,-2) L
///  moderate           delta = U(0.01, 0.2) L
///  deep               delta = U(0.2, 0.5) L (exact only below the rolling-ball bound)
///  separated          delta = -U(0.001, 0.5) L
///  near_coincident    centres |c_B - c_A| <= 1e-3 L, no construction (reference: analytic)
///  seam               A's witness point on one or two octant planes, delta = +-10^U(-8,-2) L
///  flat_on_flat       the flattest faces of A and B face each other (each shape's axis tip of
///                     largest smallest radius of curvature: the oblate's and half-dome's flat
///                     sides), exactly parallel in half the cases and tilted by 10^U(-8,-2) rad
///                     in the others, delta = +-10^U(-9,-2) L
/// Size ratio (12.5) and aspect ratio (10) are properties of the pair of shapes, not of the pose:
/// they are covered by the shapes the suite is run on (tests/contact/test_cross_validation.cpp).
enum class ContactRegime : unsigned char {
  grazing_overlap,
  grazing_separated,
  shallow,
  moderate,
  deep,
  separated,
  near_coincident,
  seam,
  flat_on_flat,
};
/// Number of regimes (all of them, flat_on_flat included).
inline constexpr int contact_regime_count = 9;
[[nodiscard]] const char* to_string(ContactRegime r);
/// Every regime, in enum order.
[[nodiscard]] std::vector<ContactRegime> all_contact_regimes();
/// The regime of a name as printed by to_string (also with '-' for '_'); false if unknown.
[[nodiscard]] bool parse_contact_regime(const std::string& name, ContactRegime& out);

/// One configuration of the suite, with the exact answer when the construction guarantees it.
struct ContactCase {
  PolyEllipsoid a;
  Pose pose_a;
  PolyEllipsoid b;
  Pose pose_b;
  ContactRegime regime = ContactRegime::moderate;
  bool exact = false;            ///< penetration/normal/witnesses below are the exact answer
  double penetration = 0.0;      ///< target delta (exact when `exact`), m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< A to B
  Eigen::Vector3d witness_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d witness_b = Eigen::Vector3d::Zero();
};

/// Smallest principal radius of curvature anywhere on the surface, m: over the eight octant
/// ellipsoids, min_k a_k^2 / max_k a_k.
[[nodiscard]] double min_curvature_radius(const PolyEllipsoid& shape);

/// B placed with the given orientation so that s_B(-n) = s_A(n) - delta n (n need not be unit).
/// `exact` is set when delta <= 0.9 (min_curvature_radius(a) + min_curvature_radius(b)) (the
/// rolling-ball bound with a 10 % margin against round-off in the placement).
[[nodiscard]] ContactCase make_constructed_case(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b,
                                                const Eigen::Quaterniond& orientation_b,
                                                const Eigen::Vector3d& normal, double delta);

/// `count` cases cycling through `regimes` (case k has regime regimes[k mod regimes.size()]),
/// uniform random orientations (Shoemake) and normals, A's centre uniform in [-L, L]^3.
/// Deterministic for a given seed and regime list (own uniform generator on top of
/// std::mt19937_64, no implementation-defined distributions). Throws std::invalid_argument on an
/// empty regime list.
[[nodiscard]] std::vector<ContactCase> make_validation_cases(const PolyEllipsoid& a, const PolyEllipsoid& b,
                                                             int count, std::uint64_t seed,
                                                             const std::vector<ContactRegime>& regimes);
/// The same, cycling through the first eight regimes (grazing_overlap ... seam: all but
/// flat_on_flat, which came later), so that the pair sets of bench/contact_accuracy.cpp and of
/// published seeds stay what they were. `grainpack validate-contacts` uses every regime.
[[nodiscard]] std::vector<ContactCase> make_validation_cases(const PolyEllipsoid& a, const PolyEllipsoid& b,
                                                             int count, std::uint64_t seed);

/// The body-frame unit direction of the shape's flattest axis tip: the tip +-e_k whose smallest
/// principal radius of curvature, min over the adjacent octants of (a_i^+-)^2 / a_k^s, is largest.
[[nodiscard]] Eigen::Vector3d flattest_direction(const PolyEllipsoid& shape);

/// Median, 99th percentile (nearest rank) and maximum of a set of errors.
struct ErrorSummary {
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  std::size_t samples = 0;
};
[[nodiscard]] ErrorSummary summarise_errors(std::vector<double> errors);

/// Agreement of one method with one reference ("analytic": every case; "exact": the exact cases).
struct MethodAgreement {
  ContactMethod method = ContactMethod::analytic;
  std::string reference;  ///< "analytic" or "exact"
  ErrorSummary depth;     ///< |P - P_ref| / L
  ErrorSummary normal;    ///< angle between n and n_ref, rad
  ErrorSummary witness;   ///< max(|w_a - w_a,ref|, |w_b - w_b,ref|) / L
  std::size_t queries = 0;
  std::size_t failures = 0;       ///< status failed, or a non-finite field
  std::size_t not_converged = 0;  ///< status not_converged
  std::size_t nan_results = 0;    ///< any non-finite field (must be 0)
  /// Opposite strict signs of P and P_ref where |P_ref| > sign_resolution L.
  std::size_t sign_errors = 0;
  double median_us = 0.0;  ///< median wall time per query, microseconds
};

/// One method's agreement restricted to the cases of one regime.
struct RegimeAgreement {
  ContactRegime regime = ContactRegime::moderate;
  MethodAgreement agreement;
};

struct ValidationOptions {
  /// Methods to compare; empty = every method applicable to the shapes (fcl_ellipsoid only when
  /// both are ellipsoids or spheres).
  std::vector<ContactMethod> methods;
  /// Accuracy knobs for every method (options.method is overwritten per method).
  ContactOptions contact;
  /// Sign errors are counted only where the reference |P| exceeds this fraction of L.
  double sign_resolution = 1e-6;
};

struct ValidationReport {
  std::string shape_a;  ///< semi-axes, as text
  std::string shape_b;
  int pairs = 0;
  std::uint64_t seed = 0;
  std::vector<MethodAgreement> rows;  ///< per method: vs analytic, then vs exact
  /// Per-regime case counts (index = ContactRegime) and how many of them are exact.
  std::vector<int> regime_cases;
  int exact_cases = 0;
  /// The worst case of each method vs analytic by depth error, as a pasteable configuration.
  std::vector<std::string> worst_configurations;
  /// Per regime (index = ContactRegime), how many of its cases are exact.
  std::vector<int> regime_exact_cases;
  /// The rows of `rows` broken down by regime: for every regime with cases, in regime order, each
  /// method vs analytic and vs exact (rows without a query, e.g. near_coincident vs exact, left out).
  std::vector<RegimeAgreement> regime_rows;
};

/// Runs every method on every case (one ContactEngine, curvature off) and summarises.
[[nodiscard]] ValidationReport validate_contacts(const std::vector<ContactCase>& cases,
                                                 const ValidationOptions& options = {});

/// The methods applicable to a pair of shapes, in the order analytic, libccd_gjk_epa,
/// libccd_mpr, fcl_mesh, fcl_ellipsoid.
[[nodiscard]] std::vector<ContactMethod> applicable_methods(const PolyEllipsoid& a, const PolyEllipsoid& b);

[[nodiscard]] nlohmann::json to_json(const ValidationReport& report);
/// A fixed-width human-readable table: all cases, then the same columns per regime.
[[nodiscard]] std::string format_table(const ValidationReport& report);
/// The agreement row of a method vs a reference ("analytic"/"exact") in one regime, or null.
[[nodiscard]] const MethodAgreement* find_regime_row(const ValidationReport& report, ContactRegime regime,
                                                     ContactMethod method, const std::string& reference);

}  // namespace grainpack
