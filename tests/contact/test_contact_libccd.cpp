// The libccd method (GJK+EPA and MPR on the analytic support function, our GJK distance when
// apart) against exact constructions from contact_oracle.hpp. Tolerances come from libccd's
// stopping rules, measured in ECOSYSTEM §2 and in docs/contact-methods.md: at the default
// libccd_relative_tolerance = 1e-10, EPA's length accuracy is about sqrt(tol) = 1e-5 L; our
// GJK distance stops on the duality gap, so its error is bounded by tol = 1e-10 L.
#include "contact_oracle.hpp"
#include "grainpack/geometry/contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace {

using grainpack::ContactMethod;
using grainpack::ContactOptions;
using grainpack::ContactResult;
using grainpack::ContactStatus;
using grainpack::PolyEllipsoid;
using grainpack::Pose;
namespace gt = grainpack::test;

using grainpack::test::angle_between;
using grainpack::test::result_finite;

ContactOptions options(ContactMethod m, double tol = 1e-10) {
  ContactOptions o;
  o.method = m;
  o.libccd_relative_tolerance = tol;
  return o;
}

const char* const kPresets[] = {"sphere", "prolate", "oblate", "carrot", "half-dome"};

TEST(ContactLibccd, MprIsExactForSpheresAtAnyOverlap) {
  // Two spheres: MPR's portal lies on the centre line, which is the true normal (ECOSYSTEM §2:
  // exact to 1e-16). 1e-12 L allows the round-off of the pair-frame scaling.
  const PolyEllipsoid a = PolyEllipsoid::sphere(1.0), b = PolyEllipsoid::sphere(0.6);
  for (double delta : {1e-6, 1e-3, 0.1, 0.5}) {
    const Pose pa(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Quaterniond::Identity());
    const Eigen::Vector3d n = Eigen::Vector3d(1, 2, -0.5).normalized();
    const Pose pb(pa.position + (1.6 - delta) * n, Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5));
    const ContactResult r = grainpack::contact_libccd(a, pa, b, pb, options(ContactMethod::libccd_mpr));
    EXPECT_TRUE(r.overlap);
    EXPECT_NEAR(r.penetration, delta, 1e-12 * 0.6) << delta;
    EXPECT_LT(angle_between(r.normal, n), 1e-10);
    EXPECT_NEAR((r.witness_a - (pa.position + 1.0 * n)).norm(), 0.0, 1e-10);
  }
}

TEST(ContactLibccd, GjkEpaMatchesExactConstructionsOnPresets) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const char* name : kPresets) {
    const PolyEllipsoid a = grainpack::make_preset_shape(name, 1.0);
    const PolyEllipsoid b = grainpack::make_preset_shape(name, 0.8);
    const double l = std::min(a.min_semi_axis(), b.min_semi_axis());
    for (int k = 0; k < 40; ++k) {
      const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), gt::random_rotation(rng));
      const double delta = l * std::pow(10.0, -4.0 + 3.5 * u(rng));  // 1e-4 .. 0.3 L
      if (delta > gt::exact_depth_limit(a, b)) continue;
      const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
      const ContactResult r = grainpack::contact_libccd(a, pa, b, e.pose_b, options(ContactMethod::libccd_gjk_epa));
      ASSERT_TRUE(result_finite(r));
      EXPECT_TRUE(r.overlap) << name << " " << delta;
      // sqrt(tol) = 1e-5 L is EPA's resolution; 5e-5 covers the measured maximum (2.8e-5 L).
      EXPECT_NEAR(r.penetration, delta, 5e-5 * l) << name;
      // The normal of the nearest polytope face: measured <= 5e-3 rad above 1e-4 L.
      EXPECT_LT(angle_between(r.normal, e.normal), 2e-2) << name << " delta/L " << delta / l;
      // Witness points from libccd's pos (an average of polytope support points) +- P n / 2:
      // measured up to 1e-2 L; they are the weak part of this method.
      EXPECT_LT((r.witness_a - e.witness_a).norm(), 3e-2 * l) << name;
      EXPECT_NEAR((r.witness_a - r.witness_b).dot(r.normal), r.penetration, 1e-12 * l);
    }
  }
}

TEST(ContactLibccd, SeparatedDistanceIsBoundedByTheDualityGap) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const char* name : kPresets) {
    const PolyEllipsoid a = grainpack::make_preset_shape(name, 1.0);
    const PolyEllipsoid b = grainpack::make_preset_shape("carrot", 0.9);
    const double l = std::min(a.min_semi_axis(), b.min_semi_axis());
    for (int k = 0; k < 40; ++k) {
      const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), gt::random_rotation(rng));
      const double delta = -l * std::pow(10.0, -5.0 + 5.0 * u(rng));  // gaps 1e-5 .. 1 L
      const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
      for (ContactMethod m : {ContactMethod::libccd_gjk_epa, ContactMethod::libccd_mpr}) {
        const ContactResult r = grainpack::contact_libccd(a, pa, b, e.pose_b, options(m));
        ASSERT_TRUE(result_finite(r));
        EXPECT_FALSE(r.overlap);
        EXPECT_EQ(r.status, ContactStatus::converged) << grainpack::format_contact_configuration(a, pa, b, e.pose_b);
        // The duality gap |v| - v.w/|v| <= tol = 1e-10 L bounds the error; 1e-9 L leaves room for
        // the round-off of the construction itself.
        EXPECT_NEAR(r.penetration, delta, 1e-9 * l) << name;
        // Angle error theta costs ~ size * theta^2 in the distance: 1e-10 L allows ~1e-5 rad.
        EXPECT_LT(angle_between(r.normal, e.normal), 1e-4) << name;
        EXPECT_LT((r.witness_a - e.witness_a).norm(), 1e-4 * l) << name;
      }
    }
  }
}

TEST(ContactLibccd, GrazingContactNeverFlipsBeyondTheResolution) {
  // |P| from 1e-12 to 1e-6 L, both signs. libccd cannot resolve these (EPA ~ sqrt(tol) L, its
  // boolean GJK misses overlaps below ~1e-5 L): we require finite answers within 2e-5 L of the
  // truth, and a correct sign for every separated pair (our GJK certifies separation by a
  // positive lower bound).
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PolyEllipsoid a = grainpack::make_preset_shape("prolate", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("half-dome", 0.7);
  const double l = std::min(a.min_semi_axis(), b.min_semi_axis());
  for (int k = 0; k < 60; ++k) {
    const Pose pa(Eigen::Vector3d::Zero(), gt::random_rotation(rng));
    const double mag = l * std::pow(10.0, -12.0 + 6.0 * u(rng));
    const double delta = (k % 2 == 0) ? mag : -mag;
    const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
    const ContactResult r = grainpack::contact_libccd(a, pa, b, e.pose_b, options(ContactMethod::libccd_gjk_epa));
    ASSERT_TRUE(result_finite(r));
    EXPECT_NEAR(r.penetration, delta, 2e-5 * l);
    if (delta < 0.0 && mag > 1e-10 * l) EXPECT_LE(r.penetration, 0.0) << grainpack::format_contact_configuration(a, pa, b, e.pose_b);
    EXPECT_LT(angle_between(r.normal, e.normal), 0.05);
  }
}

TEST(ContactLibccd, MprDepthIsAlongTheCentreLineSoNeverBelowTheMinimum) {
  // Any directional separating distance is >= the minimum translation distance: MPR's depth is
  // an upper bound of P (to its tolerance) and, per ECOSYSTEM §2, up to ~40 % above it.
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PolyEllipsoid a = grainpack::make_preset_shape("prolate", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("oblate", 1.0);
  const double l = 0.5;
  int above = 0;
  for (int k = 0; k < 60; ++k) {
    const Pose pa(Eigen::Vector3d::Zero(), gt::random_rotation(rng));
    const double delta = l * (0.01 + 0.4 * u(rng));
    const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
    const ContactResult r = grainpack::contact_libccd(a, pa, b, e.pose_b, options(ContactMethod::libccd_mpr));
    ASSERT_TRUE(result_finite(r));
    EXPECT_TRUE(r.overlap);
    EXPECT_GE(r.penetration, delta - 1e-6 * l);
    EXPECT_LE(r.penetration, 2.0 * delta);
    above += r.penetration > delta * (1 + 1e-3) ? 1 : 0;
  }
  EXPECT_GT(above, 10);  // the centre-line bias is real: document it, do not hide it
}

TEST(ContactLibccd, SymmetryUnderSwap) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PolyEllipsoid a = grainpack::make_preset_shape("carrot", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("half-dome", 0.5);
  const double l = std::min(a.min_semi_axis(), b.min_semi_axis());
  for (int k = 0; k < 30; ++k) {
    const Pose pa(Eigen::Vector3d::Zero(), gt::random_rotation(rng));
    const double delta = l * (k % 3 == 0 ? -0.1 * u(rng) : 0.3 * u(rng));
    const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
    const auto o = options(ContactMethod::libccd_gjk_epa);
    const ContactResult ab = grainpack::contact_libccd(a, pa, b, e.pose_b, o);
    const ContactResult ba = grainpack::contact_libccd(b, e.pose_b, a, pa, o);
    // Each is within its own accuracy of the truth (5e-5 L for EPA), so of each other.
    EXPECT_NEAR(ab.penetration, ba.penetration, 1e-4 * l);
    EXPECT_LT(angle_between(ab.normal, -ba.normal), 2e-2);
  }
}

TEST(ContactLibccd, InvariantUnderCommonMotionAndScale) {
  const PolyEllipsoid a = grainpack::make_preset_shape("oblate", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("carrot", 0.8);
  std::mt19937_64 rng(16);
  const Pose pa(Eigen::Vector3d(0.1, 0.2, 0.3), gt::random_rotation(rng));
  const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), Eigen::Vector3d(1, -1, 0.5), 0.05);
  for (ContactMethod m : {ContactMethod::libccd_gjk_epa, ContactMethod::libccd_mpr}) {
    const ContactResult r0 = grainpack::contact_libccd(a, pa, b, e.pose_b, options(m));
    // A common translation to 1e6 m: the pair frame sees the same relative placement up to the
    // ~1e-10 m resolution of the coordinates.
    const Eigen::Vector3d far(1e6, -2e6, 3e5);
    const ContactResult r1 = grainpack::contact_libccd(a, Pose(pa.position + far, pa.orientation), b,
                                                       Pose(e.pose_b.position + far, e.pose_b.orientation), options(m));
    EXPECT_NEAR(r1.penetration, r0.penetration, 1e-8);
    EXPECT_LT(angle_between(r1.normal, r0.normal), 1e-6);
    EXPECT_LT((r1.witness_a - far - r0.witness_a).norm(), 1e-6);
    // Scale-free: everything x1000 gives exactly the same pair-frame problem.
    const PolyEllipsoid a3 = grainpack::make_preset_shape("oblate", 1000.0);
    const PolyEllipsoid b3 = grainpack::make_preset_shape("carrot", 800.0);
    const ContactResult r2 = grainpack::contact_libccd(a3, Pose(1000.0 * pa.position, pa.orientation), b3,
                                                       Pose(1000.0 * e.pose_b.position, e.pose_b.orientation), options(m));
    EXPECT_NEAR(r2.penetration, 1000.0 * r0.penetration, 1e-9 * 1000.0);
    EXPECT_LT(angle_between(r2.normal, r0.normal), 1e-9);
    // A common rotation: libccd's first direction changes with the frame, so the answers agree
    // only to the method's accuracy (5e-5 L EPA; MPR's centre-line depth is rotation-covariant).
    const Eigen::Quaterniond q = gt::random_rotation(rng);
    const ContactResult r3 =
        grainpack::contact_libccd(a, Pose(q * pa.position, q * pa.orientation), b,
                                  Pose(q * e.pose_b.position, q * e.pose_b.orientation), options(m));
    EXPECT_NEAR(r3.penetration, r0.penetration, 1e-4 * 0.4);
    EXPECT_LT(angle_between(r3.normal, q * r0.normal), 2e-2);
  }
}

TEST(ContactLibccd, NearlyCoincidentCentresGiveAFiniteDeepAnswer) {
  const PolyEllipsoid a = grainpack::make_preset_shape("prolate", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("prolate", 1.0);
  for (double eps : {0.0, 1e-12, 1e-6, 1e-3}) {
    const Pose pa(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
    const Pose pb(Eigen::Vector3d(eps, 0, 0), Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())));
    const gt::OracleResult o = gt::brute_force_contact(a, pa, b, pb, 4000, 6);
    for (ContactMethod m : {ContactMethod::libccd_gjk_epa, ContactMethod::libccd_mpr}) {
      const ContactResult r = grainpack::contact_libccd(a, pa, b, pb, options(m));
      ASSERT_TRUE(result_finite(r)) << eps;
      EXPECT_TRUE(r.overlap);
      // The true P is one minor axis. libccd 2.1's EPA stops early here (depth ~1e-16), which
      // the plausibility check catches: the GJK+EPA method then reports MPR's centre-line depth,
      // an upper bound (with the centres on top of each other the "centre line" is arbitrary, so
      // it can be up to twice P). Never an under-reported overlap.
      EXPECT_GE(r.penetration, o.penetration - 1e-4);
      EXPECT_LE(r.penetration, 2.5 * o.penetration);
    }
  }
}

TEST(ContactLibccd, BadInputNeverReturnsNaN) {
  const PolyEllipsoid a = PolyEllipsoid::sphere(1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Pose bad(Eigen::Vector3d(nan, 0, 0), Eigen::Quaterniond::Identity());
  grainpack::ContactCounters counters;
  const ContactResult r = grainpack::contact_libccd(a, Pose(), a, bad, options(ContactMethod::libccd_gjk_epa), &counters);
  EXPECT_EQ(r.status, ContactStatus::failed);
  EXPECT_TRUE(result_finite(r));
  EXPECT_EQ(counters.failures, 1u);
  // Tolerances outside libccd's workable range are clamped, not obeyed into a hang.
  for (double tol : {0.0, -1.0, nan, 1.0}) {
    const ContactResult q = grainpack::contact_libccd(a, Pose(), a, Pose(Eigen::Vector3d(1.5, 0, 0), Eigen::Quaterniond::Identity()),
                                                      options(ContactMethod::libccd_gjk_epa, tol));
    EXPECT_TRUE(result_finite(q));
    EXPECT_NEAR(q.penetration, 0.5, 1e-2);
  }
}

TEST(ContactLibccd, CurvaturesAreFilledOnRequest) {
  const PolyEllipsoid a = PolyEllipsoid::sphere(2.0), b = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.5);
  ContactOptions o = options(ContactMethod::libccd_gjk_epa);
  o.compute_curvatures = true;
  // B's tip (radius of curvature b^2/a = 0.25) touches A's side.
  const ContactResult r = grainpack::contact_libccd(a, Pose(), b, Pose(Eigen::Vector3d(2.99, 0, 0), Eigen::Quaterniond::Identity()), o);
  EXPECT_NEAR(r.curvature_a.kappa_max, 0.5, 1e-6);
  EXPECT_NEAR(r.curvature_b.kappa_max, 4.0, 1e-3);
}

}  // namespace
