// Known-answer tests for the analytic narrow phase (closed forms and the support-function solver).
#include "grainpack/geometry/contact.hpp"
#include "contact_oracle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace grainpack {
namespace {

Pose at(double x, double y, double z) { return Pose(Eigen::Vector3d(x, y, z), Eigen::Quaterniond::Identity()); }

TEST(ContactAnalytic, ToStringNamesEveryEnumerator) {
  EXPECT_STREQ(to_string(ContactMethod::analytic), "analytic");
  EXPECT_STREQ(to_string(ContactMethod::libccd_gjk_epa), "libccd_gjk_epa");
  EXPECT_STREQ(to_string(ContactMethod::libccd_mpr), "libccd_mpr");
  EXPECT_STREQ(to_string(ContactMethod::fcl_mesh), "fcl_mesh");
  EXPECT_STREQ(to_string(ContactMethod::fcl_ellipsoid), "fcl_ellipsoid");
  EXPECT_STREQ(to_string(ContactStatus::converged), "converged");
  EXPECT_STREQ(to_string(ContactStatus::fallback_used), "fallback_used");
  EXPECT_STREQ(to_string(ContactStatus::not_converged), "not_converged");
  EXPECT_STREQ(to_string(ContactStatus::failed), "failed");
}

TEST(ContactAnalytic, SphereSphereClosedForm) {
  const auto a = PolyEllipsoid::sphere(0.5);
  const auto b = PolyEllipsoid::sphere(1.25);
  // Centres 3-4-5 apart: |d| = 1.5, P = 0.5 + 1.25 - 1.5 = 0.25 (exact in binary up to round-off).
  const Pose pa = at(1.0, 2.0, 3.0);
  const Pose pb = at(1.0 + 0.9, 2.0 + 1.2, 3.0);
  const ContactResult r = contact_analytic(a, pa, b, pb);
  EXPECT_EQ(r.status, ContactStatus::converged);
  EXPECT_TRUE(r.overlap);
  EXPECT_NEAR(r.penetration, 0.25, 1e-15);
  EXPECT_NEAR(r.normal.x(), 0.6, 1e-15);
  EXPECT_NEAR(r.normal.y(), 0.8, 1e-15);
  EXPECT_NEAR(r.normal.z(), 0.0, 1e-15);
  EXPECT_NEAR((r.witness_a - r.witness_b - r.penetration * r.normal).norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.witness_a - pa.position).norm(), 0.5, 1e-15);
  EXPECT_NEAR((r.witness_b - pb.position).norm(), 1.25, 1e-15);

  // Separated: P = -(distance).
  const ContactResult s = contact_analytic(a, pa, b, at(1.0, 2.0, 3.0 + 2.0));
  EXPECT_FALSE(s.overlap);
  EXPECT_NEAR(s.penetration, -0.25, 1e-15);
  EXPECT_NEAR(s.normal.z(), 1.0, 0.0);
}

TEST(ContactAnalytic, SphereSphereCoincidentCentresHaveNoNaN) {
  const auto a = PolyEllipsoid::sphere(0.3);
  const auto b = PolyEllipsoid::sphere(0.7);
  for (const double eps : {0.0, 1e-300, 4.9e-324, 1e-160}) {
    const ContactResult r = contact_analytic(a, at(0, 0, 0), b, at(eps, 0, 0));
    EXPECT_TRUE(std::isfinite(r.penetration));
    EXPECT_NEAR(r.penetration, 1.0, 1e-15);
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-15);
    EXPECT_TRUE(r.witness_a.allFinite() && r.witness_b.allFinite());
  }
}

TEST(ContactAnalytic, SpherePlaneClosedForm) {
  const auto a = PolyEllipsoid::sphere(0.4);
  const Plane floor;  // z = 0, normal +z
  const ContactResult r = contact_plane(a, at(5.0, -2.0, 0.3), floor);
  EXPECT_TRUE(r.overlap);
  EXPECT_NEAR(r.penetration, 0.1, 1e-15);
  EXPECT_NEAR((r.normal + Eigen::Vector3d::UnitZ()).norm(), 0.0, 0.0);
  EXPECT_NEAR((r.witness_a - Eigen::Vector3d(5.0, -2.0, -0.1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.witness_b - Eigen::Vector3d(5.0, -2.0, 0.0)).norm(), 0.0, 1e-15);
  const ContactResult s = contact_plane(a, at(0, 0, 1.0), floor);
  EXPECT_FALSE(s.overlap);
  EXPECT_NEAR(s.penetration, -0.6, 1e-15);
}

TEST(ContactAnalytic, EllipsoidPlaneClosedFormAndCurvature) {
  // A tilted wall n = (0, sin t, cos t) against an axis-aligned ellipsoid (1, 0.5, 0.25):
  // h(-n) = sqrt(b^2 sin^2 t + c^2 cos^2 t) is the exact depth of the lowest point below the centre.
  const auto e = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.25);
  const double t = 0.3;
  Plane wall;
  wall.normal = Eigen::Vector3d(0.0, std::sin(t), std::cos(t));
  wall.offset = -0.1;
  const Eigen::Vector3d c(0.2, 0.1, 0.05);
  const double h = std::sqrt(0.25 * std::sin(t) * std::sin(t) + 0.0625 * std::cos(t) * std::cos(t));
  ContactOptions opt;
  opt.compute_curvatures = true;
  const ContactResult r = contact_plane(e, Pose(c, Eigen::Quaterniond::Identity()), wall, opt);
  const double expected = -(wall.normal.dot(c) - wall.offset - h);
  EXPECT_NEAR(r.penetration, expected, 1e-15);
  // The witness on the plane, and on the ellipsoid's surface.
  EXPECT_NEAR(wall.normal.dot(r.witness_b) - wall.offset, 0.0, 1e-15);
  EXPECT_NEAR(e.implicit(r.witness_a - c), 0.0, 1e-14);
  EXPECT_NEAR((r.witness_a - r.witness_b - r.penetration * r.normal).norm(), 0.0, 1e-15);
  EXPECT_GT(r.curvature_a.kappa_max, 0.0);
  EXPECT_EQ(r.curvature_b.kappa_max, 0.0);
}

TEST(ContactAnalytic, FormatConfigurationRoundTripsAtFullPrecision) {
  const PolyEllipsoid a(SemiAxes{1.0, 0.4, 0.4, 0.4, 0.4, 0.4});
  const auto b = PolyEllipsoid::sphere(0.1);
  const Pose pa(Eigen::Vector3d(0.1, 1e6 + 1.0 / 3.0, -2.0), Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5));
  const Pose pb(Eigen::Vector3d(std::nextafter(1.0, 2.0), 0, 0), Eigen::Quaterniond::Identity());
  const std::string text = format_contact_configuration(a, pa, b, pb);
  EXPECT_NE(text.find("1000000.3333333334"), std::string::npos) << text;
  EXPECT_NE(text.find("1.0000000000000002"), std::string::npos) << text;
  EXPECT_NE(text.find("grainpack::SemiAxes{1, 0.40000000000000002"), std::string::npos) << text;
  Pose bad = pb;
  bad.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(format_contact_configuration(a, pa, b, bad).find("quiet_NaN()"), std::string::npos);
}

TEST(ContactAnalytic, NonFiniteInputGivesFailedStatusNotNaN) {
  const auto a = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.5);
  Pose bad = at(0, 0, 0);
  bad.position.y() = std::numeric_limits<double>::infinity();
  ContactCounters counters;
  const ContactResult r = contact_analytic(a, at(0, 0, 0), a, bad, {}, &counters);
  EXPECT_EQ(r.status, ContactStatus::failed);
  EXPECT_TRUE(std::isfinite(r.penetration));
  EXPECT_TRUE(r.normal.allFinite() && r.witness_a.allFinite() && r.witness_b.allFinite());
  EXPECT_EQ(counters.failures, 1u);
  EXPECT_EQ(counters.queries, 1u);
}

TEST(ContactOracle, BruteForceRecoversExactConstructions) {
  // The oracle itself must reproduce the exact constructions before it may judge anything else.
  std::mt19937_64 rng(7);
  const PolyEllipsoid a(SemiAxes{1.0, 0.4, 0.4, 0.4, 0.4, 0.4});
  const auto b = PolyEllipsoid::ellipsoid(0.6, 0.5, 0.3);
  const double limit = test::exact_depth_limit(a, b);
  for (int i = 0; i < 5; ++i) {
    const Pose pa(Eigen::Vector3d(0.3, -0.2, 0.1), test::random_rotation(rng));
    const double delta = (i - 2) * 0.4 * limit;
    const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng), delta);
    const auto o = test::brute_force_contact(a, pa, b, e.pose_b);
    // Compass refinement to 1e-9 rad: the depth is exact to round-off (~1e-15 of the size).
    EXPECT_NEAR(o.penetration, delta, 1e-13);
    EXPECT_LT((o.normal - e.normal).norm(), 1e-6);
  }
}

/// Preset shapes at mixed scales plus random six-axis poly-ellipsoids (plus fraction in [0.2, 0.8]
/// of each axis, as the Regueiro-group generator does).
std::vector<PolyEllipsoid> test_shapes(std::mt19937_64& rng) {
  std::vector<PolyEllipsoid> shapes;
  for (const char* name : {"sphere", "prolate", "oblate", "carrot", "half-dome"})
    shapes.push_back(make_preset_shape(name, 1.0));
  shapes.push_back(PolyEllipsoid::ellipsoid(0.7, 0.3, 0.45));
  std::uniform_real_distribution<double> len(0.3, 1.0), frac(0.2, 0.8);
  for (int i = 0; i < 4; ++i) {
    SemiAxes ax;
    for (int k = 0; k < 3; ++k) {
      const double total = 2.0 * len(rng), f = frac(rng);
      ax[2 * k] = total * f;
      ax[2 * k + 1] = total * (1.0 - f);
    }
    shapes.emplace_back(ax);
  }
  return shapes;
}

void expect_matches_exact(const PolyEllipsoid& a, const Pose& pa, const PolyEllipsoid& b, const test::ExactContact& e,
                          const ContactResult& r, double length) {
  const std::string config = format_contact_configuration(a, pa, b, e.pose_b);
  ASSERT_EQ(r.status, ContactStatus::converged) << config;
  // The goal is 1e-10 of the smaller size; the solver reaches round-off (~1e-15), so 1e-10 has
  // five orders of margin and still catches any wrong local minimum or sloppy stop.
  EXPECT_NEAR(r.penetration, e.penetration, 1e-10 * length) << config;
  EXPECT_EQ(r.overlap, e.penetration > 0.0) << config;
  // Normal and witnesses: an angle error theta moves the witnesses by ~ curvature radius * theta and
  // P by ~ radius * theta^2, so depth 1e-15 implies angle ~1e-8 at worst; 1e-7 leaves margin.
  EXPECT_LT((r.normal - e.normal).norm(), 1e-7) << config;
  EXPECT_LT((r.witness_a - e.witness_a).norm(), 1e-6 * length) << config;
  EXPECT_LT((r.witness_b - e.witness_b).norm(), 1e-6 * length) << config;
  EXPECT_LT((r.witness_a - r.witness_b - r.penetration * r.normal).norm(), 1e-7 * length) << config;
}

TEST(ContactAnalytic, ExactConstructionsEllipsoidsAndPolyEllipsoids) {
  std::mt19937_64 rng(2026);
  const auto shapes = test_shapes(rng);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int cases = 0;
  for (const auto& a : shapes)
    for (const auto& b : shapes) {
      const double length = std::min(a.min_semi_axis(), b.min_semi_axis());
      const double limit = test::exact_depth_limit(a, b);
      for (int i = 0; i < 6; ++i) {
        const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
        // Separations down to -length, overlaps up to the exactness limit.
        const double delta = -length + (limit + length) * u(rng);
        const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng), delta);
        ContactCounters counters;
        const ContactResult r = contact_analytic(a, pa, b, e.pose_b, {}, &counters);
        expect_matches_exact(a, pa, b, e, r, length);
        EXPECT_EQ(counters.queries, 1u);
        ++cases;
      }
    }
  EXPECT_EQ(cases, 600);
}

TEST(ContactAnalytic, CurvaturesAtTheWitnessPoints) {
  // Axis-aligned ellipsoids touching along x: the witness of A is the tip (a1, 0, 0) with principal
  // curvatures a1/a2^2 and a1/a3^2; B touches with its -x tip.
  const auto a = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.25);
  const auto b = PolyEllipsoid::ellipsoid(0.4, 0.8, 0.6);
  ContactOptions opt;
  opt.compute_curvatures = true;
  const ContactResult r = contact_analytic(a, at(0, 0, 0), b, at(1.0 + 0.4 - 0.01, 0, 0), opt);
  ASSERT_EQ(r.status, ContactStatus::converged);
  EXPECT_NEAR(r.penetration, 0.01, 1e-14);
  EXPECT_NEAR(r.curvature_a.kappa_max, 1.0 / 0.0625, 1e-9);
  EXPECT_NEAR(r.curvature_a.kappa_min, 1.0 / 0.25, 1e-9);
  EXPECT_NEAR(std::abs(r.curvature_a.direction_max.z()), 1.0, 1e-9);
  EXPECT_NEAR(r.curvature_b.kappa_max, 0.4 / 0.36, 1e-9);
  EXPECT_NEAR(r.curvature_b.kappa_min, 0.4 / 0.64, 1e-9);
  EXPECT_NEAR(std::abs(r.curvature_b.direction_min.y()), 1.0, 1e-9);
}

TEST(ContactAnalytic, FallbackWhenThePrimaryRunIsCutShortAndCountersAddUp) {
  // One Newton step cannot converge from a cold start; the dense fallback (ten times the cap, many
  // starts) must, and the counters must say so.
  std::mt19937_64 rng(99);
  const auto a = make_preset_shape("carrot", 1.0);
  const auto b = make_preset_shape("oblate", 0.8);
  ContactOptions opt;
  opt.max_iterations = 1;
  ContactCounters counters;
  int fallbacks = 0;
  std::uint64_t iterations = 0;
  for (int i = 0; i < 20; ++i) {
    const Pose pa(Eigen::Vector3d(0.1, 0.2, 0.3), test::random_rotation(rng));
    const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng),
                                            0.05 * (i - 10) * 0.4);
    const ContactResult r = contact_analytic(a, pa, b, e.pose_b, opt, &counters);
    iterations += static_cast<std::uint64_t>(r.iterations);
    if (r.status == ContactStatus::fallback_used) ++fallbacks;
    ASSERT_NE(r.status, ContactStatus::failed) << format_contact_configuration(a, pa, b, e.pose_b);
    if (r.status != ContactStatus::not_converged) {
      EXPECT_NEAR(r.penetration, e.penetration, 1e-10 * 0.32) << format_contact_configuration(a, pa, b, e.pose_b);
    }
  }
  EXPECT_GT(fallbacks, 10);
  EXPECT_EQ(counters.queries, 20u);
  EXPECT_EQ(counters.fallbacks, static_cast<std::uint64_t>(fallbacks));
  EXPECT_EQ(counters.iterations, iterations);
  EXPECT_EQ(counters.failures, 0u);
}

}  // namespace
}  // namespace grainpack
