// The validation suite of `grainpack validate-contacts` in ctest: fixed seeds, every preset, size
// ratio 12.5, aspect ratio 10 and random six-axis poly-ellipsoids; every method against the
// analytic answer and against the exact construction. The bounds are the measured accuracy of
// each method (docs/contact-methods.md) with a 2-10x margin; each says where it comes from.
#include "grainpack/geometry/contact_validation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using grainpack::ContactCase;
using grainpack::ContactMethod;
using grainpack::ContactRegime;
using grainpack::MethodAgreement;
using grainpack::PolyEllipsoid;
using grainpack::ValidationReport;

struct PairSpec {
  std::string name;
  PolyEllipsoid a;
  PolyEllipsoid b;
};

std::vector<PairSpec> pair_specs() {
  std::vector<PairSpec> specs;
  for (const char* n : {"sphere", "prolate", "oblate", "carrot", "half-dome"})
    specs.push_back({n, grainpack::make_preset_shape(n, 1.0), grainpack::make_preset_shape(n, 0.8)});
  specs.push_back({"size_ratio_12_5", grainpack::make_preset_shape("sphere", 1.0), grainpack::make_preset_shape("prolate", 0.08)});
  specs.push_back({"aspect_ratio_10", PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1), PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1)});
  std::mt19937_64 rng(99);
  for (int k = 0; k < 3; ++k) {
    grainpack::SemiAxes x{}, y{};
    for (auto& v : x) v = 0.3 + 0.7 * static_cast<double>(rng() >> 11) * 0x1.0p-53;
    for (auto& v : y) v = 0.3 + 0.7 * static_cast<double>(rng() >> 11) * 0x1.0p-53;
    specs.push_back({"six_axis_" + std::to_string(k), PolyEllipsoid(x), PolyEllipsoid(y)});
  }
  return specs;
}

const MethodAgreement& row(const ValidationReport& r, ContactMethod m, const std::string& reference) {
  for (const auto& x : r.rows)
    if (x.method == m && x.reference == reference) return x;
  throw std::runtime_error(std::string("no row for ") + grainpack::to_string(m) + " vs " + reference);
}

class CrossValidation : public ::testing::TestWithParam<PairSpec> {};

TEST_P(CrossValidation, MethodsAgreeWithinTheirMeasuredAccuracy) {
  const PairSpec& spec = GetParam();
  const auto all = grainpack::make_validation_cases(spec.a, spec.b, 240, 20261213);
  // Near-coincident centres are judged separately: there libccd falls back to MPR's centre-line
  // depth (an upper bound) and FCL's ellipsoid path refuses concentric spheres.
  std::vector<ContactCase> regular, coincident;
  for (const auto& c : all) (c.regime == ContactRegime::near_coincident ? coincident : regular).push_back(c);
  grainpack::ValidationOptions opt;
  opt.contact.fcl_mesh_vertices = 1024;
  const ValidationReport rep = grainpack::validate_contacts(regular, opt);
  std::cout << format_table(rep);
  const bool ellipsoids = spec.a.kind() != grainpack::ShapeKind::poly_ellipsoid &&
                          spec.b.kind() != grainpack::ShapeKind::poly_ellipsoid;

  for (const auto& r : rep.rows) EXPECT_EQ(r.nan_results, 0u) << grainpack::to_string(r.method);

  // Analytic vs exact: the goal is 1e-10 relative; measured max 2e-14 (size ratio 12.5).
  const auto& an = row(rep, ContactMethod::analytic, "exact");
  EXPECT_LE(an.depth.max, 1e-10);
  EXPECT_LE(an.normal.max, 1e-8);   // measured <= 2e-12 rad
  EXPECT_LE(an.witness.max, 1e-8);  // measured <= 1e-12 L
  EXPECT_EQ(an.failures, 0u);
  EXPECT_EQ(an.sign_errors, 0u);

  // libccd GJK+EPA at tol 1e-10: EPA resolution sqrt(tol) = 1e-5 L, measured max 4e-5 L on
  // every pair but the spheres, where libccd 2.1's EPA stops early on deep overlaps (measured
  // 2.8e-4 L within the plausibility check's 1e-2 L; beyond it the MPR fallback takes over).
  for (const char* ref : {"analytic", "exact"}) {
    const auto& epa = row(rep, ContactMethod::libccd_gjk_epa, ref);
    EXPECT_LE(epa.depth.max, spec.name == "sphere" ? 1e-3 : 2e-4) << ref;
    EXPECT_LE(epa.depth.median, 2e-6) << ref;   // measured <= 1.7e-7 (separated pairs: duality gap)
    EXPECT_LE(epa.normal.p99, 3e-2) << ref;     // measured <= 7.4e-3 rad
    EXPECT_LE(epa.witness.median, 2e-3) << ref; // measured <= 4.7e-4 L (libccd's pos is an average)
    EXPECT_EQ(epa.failures, 0u);
    EXPECT_EQ(epa.sign_errors, 0u) << ref;      // beyond 1e-6 L
  }
  // MPR: centre-line depth, an upper bound of P; measured max 9e-2 L above it, median <= 2e-6 L.
  const auto& mpr = row(rep, ContactMethod::libccd_mpr, "analytic");
  EXPECT_LE(mpr.depth.max, 0.2);
  EXPECT_LE(mpr.depth.median, 2e-5);
  EXPECT_EQ(mpr.sign_errors, 0u);
  // FCL meshes, 1024 vertices rescaled to volume: the sag sets the error (measured median 1.2e-3
  // - 1.3e-2 L, max <= 5.1e-2 L; the small prolate of the 12.5 pair and the aspect-10 needle are
  // the coarsest relative to their L).
  const auto& mesh = row(rep, ContactMethod::fcl_mesh, "analytic");
  EXPECT_LE(mesh.depth.median, 3e-2);
  EXPECT_LE(mesh.depth.max, 0.1);
  EXPECT_EQ(mesh.failures, 0u);
  if (ellipsoids) {
    // FCL's Ellipsoid primitive at its clamped 1e-6 L tolerance: measured max 1.4e-4 L (aspect
    // 10) and 1.4e-3 L for the 12.5 size ratio (L is the small prolate's 0.04 minor semi-axis,
    // while FCL's EPA polytope is as coarse as the big sphere allows).
    const auto& fe = row(rep, ContactMethod::fcl_ellipsoid, "analytic");
    EXPECT_LE(fe.depth.max, spec.name == "size_ratio_12_5" ? 3e-3 : 5e-4);
    EXPECT_LE(fe.depth.median, 5e-6);  // measured <= 1e-6 L
    EXPECT_EQ(fe.failures, 0u);
  }

  // Near-coincident centres: finite everywhere; libccd (EPA falling back to MPR's centre-line
  // depth) does not under-report the overlap beyond MPR's portal tolerance: MPR's depth is the
  // distance to a portal inside A - B, measured up to 1e-3 relative below the directional depth.
  const ValidationReport near = grainpack::validate_contacts(coincident, opt);
  for (const auto& r : near.rows) EXPECT_EQ(r.nan_results, 0u) << grainpack::to_string(r.method);
  grainpack::ContactEngine engine;
  grainpack::ContactOptions o;
  for (const auto& c : coincident) {
    o.method = ContactMethod::analytic;
    const auto ra = engine.query(c.a, c.pose_a, c.b, c.pose_b, o);
    o.method = ContactMethod::libccd_gjk_epa;
    const auto rl = engine.query(c.a, c.pose_a, c.b, c.pose_b, o);
    const double l = std::min(c.a.min_semi_axis(), c.b.min_semi_axis());
    EXPECT_GE(rl.penetration, ra.penetration * (1.0 - 3e-3) - 1e-4 * l);
  }
}

// The same pairs over all nine regimes (30 cases each, seed 20261213), with bounds per regime.
// Measured (FCL meshes at 1024 vertices, over every pair of this suite), the bounds' sources:
//   analytic vs exact       depth median <= 5e-15 L, max <= 1.7e-14 L (size ratio 12.5), normal <= 1.1e-12 rad
//   libccd EPA vs analytic  grazing overlap max 4e-7 L; overlap regimes max 4.5e-5 L (sqrt(tol) = 1e-5)
//   libccd (our GJK) apart  max 3.8e-11 L: the duality-gap rule certifies <= tol = 1e-10 L
//   FCL meshes              max 5.1e-2 L in every regime (mesh sag; flat_on_flat and seam the worst)
//   FCL Ellipsoidd          moderate/deep max 9.5e-7 L (tol 1e-6 L); other regimes max 9.9e-5 L
TEST_P(CrossValidation, EveryRegimeWithinItsMeasuredAccuracy) {
  const PairSpec& spec = GetParam();
  const auto cases = grainpack::make_validation_cases(spec.a, spec.b, 270, 20261213, grainpack::all_contact_regimes());
  grainpack::ValidationOptions opt;
  opt.contact.fcl_mesh_vertices = 1024;
  const ValidationReport rep = grainpack::validate_contacts(cases, opt);
  const bool ellipsoids = spec.a.kind() != grainpack::ShapeKind::poly_ellipsoid &&
                          spec.b.kind() != grainpack::ShapeKind::poly_ellipsoid;
  for (const auto& r : rep.regime_rows) EXPECT_EQ(r.agreement.nan_results, 0u) << grainpack::to_string(r.regime);
  for (ContactRegime g : grainpack::all_contact_regimes()) {
    const std::string name = grainpack::to_string(g);
    ASSERT_EQ(rep.regime_cases[static_cast<int>(g)], 30) << name;
    const auto* epa = grainpack::find_regime_row(rep, g, ContactMethod::libccd_gjk_epa, "analytic");
    ASSERT_NE(epa, nullptr) << name;
    EXPECT_EQ(epa->queries, 30u) << name;
    if (g == ContactRegime::near_coincident) {
      // No exact answer; the analytic solver must not fail, and libccd's fallback stays finite.
      EXPECT_EQ(grainpack::find_regime_row(rep, g, ContactMethod::analytic, "exact"), nullptr);
      EXPECT_EQ(epa->failures, 0u);
      continue;
    }
    // Constructed cases are exact below the rolling-ball bound 0.9 (rho_A + rho_B): always for
    // |P| <= 1e-2 L; moderate and deep ones of the aspect-10 pair (rho = 0.1 L each) can exceed it.
    const int exact = rep.regime_exact_cases[static_cast<int>(g)];
    if (g != ContactRegime::deep && g != ContactRegime::moderate) EXPECT_EQ(exact, 30) << name;
    const auto* an = grainpack::find_regime_row(rep, g, ContactMethod::analytic, "exact");
    ASSERT_EQ(an == nullptr, exact == 0) << name;
    if (an != nullptr) {
      EXPECT_EQ(an->queries, static_cast<std::size_t>(exact)) << name;
      EXPECT_LE(an->depth.max, 1e-10) << name;     // the goal (measured <= 1.7e-14)
      EXPECT_LE(an->depth.median, 1e-13) << name;  // measured <= 5e-15
      EXPECT_LE(an->normal.max, 1e-8) << name;     // measured <= 1.1e-12 rad
      EXPECT_EQ(an->failures, 0u) << name;
      EXPECT_EQ(an->sign_errors, 0u) << name;
    }

    const bool apart = g == ContactRegime::separated || g == ContactRegime::grazing_separated;
    const double epa_bound = apart ? 1e-10                                       // certified by GJK's gap
                             : g == ContactRegime::grazing_overlap ? 4e-6         // measured 4e-7
                             : spec.name == "sphere" ? 1e-3 : 2e-4;              // as the all-cases bound
    EXPECT_LE(epa->depth.max, epa_bound) << name;
    EXPECT_EQ(epa->failures, 0u) << name;
    EXPECT_EQ(epa->sign_errors, 0u) << name;
    const auto* mpr = grainpack::find_regime_row(rep, g, ContactMethod::libccd_mpr, "analytic");
    ASSERT_NE(mpr, nullptr) << name;
    EXPECT_EQ(mpr->sign_errors, 0u) << name;  // MPR's depth is an upper bound when overlapping
    if (apart) EXPECT_LE(mpr->depth.max, 1e-10) << name;  // the same GJK distance as EPA's

    const auto* mesh = grainpack::find_regime_row(rep, g, ContactMethod::fcl_mesh, "analytic");
    ASSERT_NE(mesh, nullptr) << name;
    EXPECT_LE(mesh->depth.max, 0.1) << name;  // measured <= 5.1e-2 L
    EXPECT_EQ(mesh->failures, 0u) << name;
    // Deep overlaps (P >= 0.2 L) are 4x the worst mesh error: the sign cannot flip there.
    if (g == ContactRegime::deep) EXPECT_EQ(mesh->sign_errors, 0u);
    if (ellipsoids) {
      const auto* fe = grainpack::find_regime_row(rep, g, ContactMethod::fcl_ellipsoid, "analytic");
      ASSERT_NE(fe, nullptr) << name;
      const bool well_posed = g == ContactRegime::moderate || g == ContactRegime::deep;
      EXPECT_LE(fe->depth.max, well_posed ? 1e-5 : (spec.name == "size_ratio_12_5" ? 3e-3 : 5e-4)) << name;
      EXPECT_EQ(fe->failures, 0u) << name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, CrossValidation, ::testing::ValuesIn(pair_specs()),
                         [](const ::testing::TestParamInfo<PairSpec>& info) {
                           std::string n = info.param.name;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(CrossValidationCases, DeterministicForASeedAndCoverEveryRegime) {
  const PolyEllipsoid a = grainpack::make_preset_shape("carrot", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("oblate", 0.5);
  const auto x = grainpack::make_validation_cases(a, b, 64, 7);
  const auto y = grainpack::make_validation_cases(a, b, 64, 7);
  ASSERT_EQ(x.size(), 64u);
  int exact = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].pose_b.position, y[i].pose_b.position);
    // Without a regime list: the first eight regimes (all but flat_on_flat), as before it existed.
    EXPECT_EQ(static_cast<int>(x[i].regime), static_cast<int>(i % 8));
    exact += x[i].exact ? 1 : 0;
  }
  // With the full list, every regime in turn, and the same generator for the first eight.
  const auto all = grainpack::make_validation_cases(a, b, 18, 7, grainpack::all_contact_regimes());
  for (std::size_t i = 0; i < all.size(); ++i)
    EXPECT_EQ(static_cast<int>(all[i].regime), static_cast<int>(i % grainpack::contact_regime_count));
  EXPECT_EQ(all[0].pose_b.position, x[0].pose_b.position);
  EXPECT_THROW((void)grainpack::make_validation_cases(a, b, 4, 7, {}), std::invalid_argument);
  // All but near-coincident (1/8) and the deep ones beyond the rolling-ball bound are exact.
  EXPECT_GE(exact, 48);
  const auto z = grainpack::make_validation_cases(a, b, 64, 8);
  EXPECT_NE(x[3].pose_b.position, z[3].pose_b.position);
  // Seam cases put A's witness point on an octant plane of A's body frame.
  for (const auto& c : x) {
    if (c.regime != ContactRegime::seam) continue;
    const Eigen::Vector3d body = c.pose_a.to_body(c.witness_a);
    EXPECT_LT(body.cwiseAbs().minCoeff(), 1e-12);
  }
}

TEST(CrossValidationCases, FlatOnFlatPutsTheFlattestTipsFaceToFace) {
  // Oblate (1, 1, 0.5): the poles +-x3 (radius of curvature 1^2 / 0.5 = 2); half-dome
  // (1, 1, 1, 1, 1, 0.4): the flattened base -x3 (radius 1 / 0.4 = 2.5).
  const PolyEllipsoid a = grainpack::make_preset_shape("oblate", 1.0);
  const PolyEllipsoid b = grainpack::make_preset_shape("half-dome", 0.8);
  EXPECT_EQ(grainpack::flattest_direction(a), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(grainpack::flattest_direction(b), Eigen::Vector3d(0, 0, -1));
  const auto cases = grainpack::make_validation_cases(a, b, 40, 11, {ContactRegime::flat_on_flat});
  int parallel = 0;
  for (const auto& c : cases) {
    ASSERT_EQ(c.regime, ContactRegime::flat_on_flat);
    EXPECT_TRUE(c.exact);
    // A's witness point is its pole, B's lies at (or, tilted, within 1e-2 rad of) its base's centre.
    const Eigen::Vector3d wa = c.pose_a.to_body(c.witness_a);
    EXPECT_NEAR(std::abs(wa.z()), 0.5, 1e-12);
    const Eigen::Vector3d face_b = c.pose_b.orientation * Eigen::Vector3d(0, 0, -1);
    const double angle = std::atan2(face_b.cross(-c.normal).norm(), face_b.dot(-c.normal));
    EXPECT_LE(angle, 1.01e-2);
    parallel += angle < 1e-12 ? 1 : 0;
    EXPECT_LE(std::abs(c.penetration), 1e-2 * 0.32 * (1.0 + 1e-12));  // L = 0.32 (B's a3- = 0.4 * 0.8)
  }
  EXPECT_GE(parallel, 10);  // half of them exactly parallel, by a fair coin
  EXPECT_LE(parallel, 30);
}

TEST(CrossValidationCases, SummaryStatisticsAreNearestRank) {
  std::vector<double> e(100);
  for (int i = 0; i < 100; ++i) e[i] = i + 1;
  const auto s = grainpack::summarise_errors(e);
  EXPECT_DOUBLE_EQ(s.median, 50.5);
  EXPECT_DOUBLE_EQ(s.p99, 99.0);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_EQ(s.samples, 100u);
}

}  // namespace
