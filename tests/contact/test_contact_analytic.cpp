// Known-answer tests for the analytic narrow phase (closed forms and the support-function solver).
#include "grainpack/geometry/contact.hpp"
#include "contact_oracle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

}  // namespace
}  // namespace grainpack
