// The FCL method through ContactEngine: fcl::distance (signed, GST_LIBCCD) on the analytic
// fcl::Ellipsoidd and on cached fcl::Convexd meshes, against exact constructions. Bounds are the
// measured accuracy (docs/contact-methods.md, ECOSYSTEM §3) with a margin, never loosened to pass:
// at the clamped distance tolerance 1e-6 L, FCL's EPA depth error is <= ~4e-5 L on ellipsoids; on
// meshes the mesh sag dominates (~1e-3 L at 1024 vertices).
#include "contact_oracle.hpp"
#include "grainpack/geometry/contact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

namespace {

using grainpack::ContactEngine;
using grainpack::ContactMethod;
using grainpack::ContactOptions;
using grainpack::ContactResult;
using grainpack::ContactStatus;
using grainpack::PolyEllipsoid;
using grainpack::Pose;
namespace gt = grainpack::test;

using grainpack::test::angle_between;
using grainpack::test::result_finite;

ContactOptions fcl_options(ContactMethod m, int vertices = 1024) {
  ContactOptions o;
  o.method = m;
  o.fcl_mesh_vertices = vertices;
  return o;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(ContactFcl, EllipsoidPrimitiveMatchesExactConstructions) {
  ContactEngine engine;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const PolyEllipsoid a = PolyEllipsoid::ellipsoid(1.0, 0.6, 0.4);
  const PolyEllipsoid b = PolyEllipsoid::ellipsoid(0.7, 0.7, 0.35);
  const double l = 0.35;
  for (int k = 0; k < 60; ++k) {
    const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), gt::random_rotation(rng));
    // Overlaps 1e-3 .. 0.1 L and gaps 1e-3 .. 0.3 L (the exact range of the construction).
    const double delta = (k % 2 ? 1.0 : -3.0) * l * std::pow(10.0, -3.0 + 2.0 * u(rng));
    const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
    const ContactResult r = engine.query(a, pa, b, e.pose_b, fcl_options(ContactMethod::fcl_ellipsoid));
    ASSERT_TRUE(result_finite(r));
    EXPECT_EQ(r.overlap, delta > 0.0);
    EXPECT_NEAR(r.penetration, delta, 1e-4 * l) << grainpack::format_contact_configuration(a, pa, b, e.pose_b);
    EXPECT_LT(angle_between(r.normal, e.normal), 2e-2);
    EXPECT_LT((r.witness_a - e.witness_a).norm(), 1e-2 * l);
  }
  EXPECT_EQ(engine.counters().queries, 60u);
}

TEST(ContactFcl, MeshErrorFallsWithResolution) {
  ContactEngine engine;
  const PolyEllipsoid a = grainpack::make_preset_shape("prolate", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("prolate", 0.8);
  const double l = 0.4;
  std::vector<double> err64, err1024;
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 40; ++k) {
    const Pose pa(Eigen::Vector3d::Zero(), gt::random_rotation(rng));
    const double delta = l * (0.01 + 0.2 * u(rng));
    const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
    const ContactResult r64 = engine.query(a, pa, b, e.pose_b, fcl_options(ContactMethod::fcl_mesh, 64));
    const ContactResult r1k = engine.query(a, pa, b, e.pose_b, fcl_options(ContactMethod::fcl_mesh, 1024));
    ASSERT_TRUE(result_finite(r64) && result_finite(r1k));
    err64.push_back(std::abs(r64.penetration - delta) / l);
    err1024.push_back(std::abs(r1k.penetration - delta) / l);
    EXPECT_LT(angle_between(r1k.normal, e.normal), 0.1);
  }
  // Sag of a 1024-vertex mesh of the prolate is ~1e-3 L (measured median 1e-3, ECOSYSTEM §3: 1 %
  // relative at P = 0.1 a_min); 64 vertices are ~30x coarser in area.
  EXPECT_LT(median(err1024), 5e-3);
  EXPECT_GT(median(err64), 3.0 * median(err1024));
}

TEST(ContactFcl, MeshesHandlePolyEllipsoidsAndTheEllipsoidPrimitiveRefusesThem) {
  ContactEngine engine;
  const PolyEllipsoid a = grainpack::make_preset_shape("carrot", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("half-dome", 0.8);
  const double l = 0.32;
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Pose pa(Eigen::Vector3d::Zero(), gt::random_rotation(rng));
    const double delta = l * (-0.2 + 0.4 * u(rng));
    const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
    const ContactResult r = engine.query(a, pa, b, e.pose_b, fcl_options(ContactMethod::fcl_mesh, 1024));
    ASSERT_TRUE(result_finite(r));
    // The carrot's tip (curvature radius 0.16) makes the sag of a 1024-vertex mesh ~1e-2 L there.
    EXPECT_NEAR(r.penetration, delta, 3e-2 * l);
  }
  EXPECT_THROW((void)engine.query(a, Pose(), b, Pose(), fcl_options(ContactMethod::fcl_ellipsoid)), std::invalid_argument);
  ContactOptions bad = fcl_options(ContactMethod::fcl_mesh, 4);
  EXPECT_THROW((void)engine.query(a, Pose(), b, Pose(), bad), std::invalid_argument);
}

TEST(ContactFcl, TightTolerancesAreClampedSoTheProcessNeverAborts) {
  // FCL 0.7 asserts (abort) in its EPA at distance tolerances ~1e-8 (1-7 aborts per 200 calls,
  // ECOSYSTEM §3). Asking for 1e-12 must be clamped to 1e-6 L: this test dies if it is not.
  ContactEngine engine;
  const PolyEllipsoid a = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.3);
  const PolyEllipsoid b = PolyEllipsoid::ellipsoid(0.6, 0.6, 0.4);
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ContactOptions o = fcl_options(ContactMethod::fcl_ellipsoid);
  o.fcl_relative_tolerance = 1e-12;
  for (int k = 0; k < 300; ++k) {
    const Pose pa(Eigen::Vector3d::Zero(), gt::random_rotation(rng));
    const double delta = 0.3 * std::pow(10.0, -3.0 + 2.5 * u(rng));
    const auto e = gt::make_exact_contact(a, pa, b, gt::random_rotation(rng), gt::random_direction(rng), delta);
    const ContactResult r = engine.query(a, pa, b, e.pose_b, o);
    ASSERT_TRUE(result_finite(r));
    EXPECT_NEAR(r.penetration, delta, 1e-4 * 0.3);
  }
}

TEST(ContactFcl, NearConcentricSpheresDoNotHangFclsEpa) {
  // FCL's EPA cost grows like (P / s)^2 for two spheres at centre distance s (5 s at s = 0.01):
  // the engine refuses such queries (status failed) with the exact centre-line answer.
  ContactEngine engine;
  const PolyEllipsoid a = PolyEllipsoid::sphere(1.0), b = PolyEllipsoid::sphere(0.8);
  for (double s : {0.0, 1e-9, 1e-3, 0.1}) {
    const auto t0 = std::chrono::steady_clock::now();
    const ContactResult r =
        engine.query(a, Pose(), b, Pose(Eigen::Vector3d(s, 0, 0), Eigen::Quaterniond::Identity()),
                     fcl_options(ContactMethod::fcl_ellipsoid));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(seconds, 1.0);  // a hang guard, not a timing assertion
    EXPECT_EQ(r.status, ContactStatus::failed);
    EXPECT_NEAR(r.penetration, 1.8 - s, 1e-12);
  }
  // Far enough apart FCL runs and is accurate.
  const ContactResult r = engine.query(a, Pose(), b, Pose(Eigen::Vector3d(1.0, 0.5, 0), Eigen::Quaterniond::Identity()),
                                       fcl_options(ContactMethod::fcl_ellipsoid));
  EXPECT_EQ(r.status, ContactStatus::converged);
  EXPECT_NEAR(r.penetration, 1.8 - std::sqrt(1.25), 1e-4);
}

TEST(ContactFcl, NearestPointsAreWorldFrameAndTranslationInvariant) {
  ContactEngine engine;
  const PolyEllipsoid a = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.5), b = PolyEllipsoid::sphere(0.5);
  const Eigen::Vector3d far(1e6, 2e6, -3e6);
  for (const Eigen::Vector3d& origin : {Eigen::Vector3d(Eigen::Vector3d::Zero()), far}) {
    const Pose pa(origin, Eigen::Quaterniond::Identity());
    const Pose pb(origin + Eigen::Vector3d(1.7, 0, 0), Eigen::Quaterniond::Identity());
    const ContactResult r = engine.query(a, pa, b, pb, fcl_options(ContactMethod::fcl_ellipsoid));
    EXPECT_NEAR(r.penetration, -0.2, 1e-5);
    EXPECT_LT(angle_between(r.normal, Eigen::Vector3d::UnitX()), 1e-3);
    EXPECT_LT((r.witness_a - (origin + Eigen::Vector3d(1.0, 0, 0))).norm(), 1e-3);
    EXPECT_LT((r.witness_b - (origin + Eigen::Vector3d(1.2, 0, 0))).norm(), 1e-3);
  }
}

}  // namespace
