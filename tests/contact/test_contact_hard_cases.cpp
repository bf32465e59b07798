// The hard cases of issue 3 for the analytic solver, one named test each. Known answers come from
// the exact constructions of contact_oracle.hpp (P = delta exactly up to the rolling-ball limit);
// deeper overlaps are judged by the brute-force oracle, which shares no code with the solver.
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

constexpr double eps = std::numeric_limits<double>::epsilon();

Pose at(const Eigen::Vector3d& c, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) { return Pose(c, q); }

double smaller_size(const PolyEllipsoid& a, const PolyEllipsoid& b) {
  return std::min(a.min_semi_axis(), b.min_semi_axis());
}

/// Round-off of f itself: f = h'_A + h'_B - n.d sums terms of the size of the bodies and of |d|,
/// each with a few ulps of error, so no method can resolve P better than ~eps * that sum.
double roundoff(const PolyEllipsoid& a, const PolyEllipsoid& b, const Pose& pa, const Pose& pb) {
  return eps * (a.max_semi_axis() + b.max_semi_axis() + (pb.position - pa.position).norm());
}

bool all_finite(const ContactResult& r) {
  return std::isfinite(r.penetration) && r.normal.allFinite() && r.witness_a.allFinite() &&
         r.witness_b.allFinite() && r.contact_point.allFinite() && std::isfinite(r.residual) &&
         std::isfinite(r.curvature_a.kappa_max) && std::isfinite(r.curvature_b.kappa_min) &&
         r.curvature_a.direction_max.allFinite() && r.curvature_b.direction_min.allFinite();
}

const std::vector<PolyEllipsoid>& hard_shapes() {
  static const std::vector<PolyEllipsoid> shapes = {
      make_preset_shape("prolate", 1.0),   make_preset_shape("oblate", 1.0),
      make_preset_shape("carrot", 1.0),    make_preset_shape("half-dome", 1.0),
      PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1),  // aspect ratio 10, prolate
      PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1),  // aspect ratio 10, oblate
      PolyEllipsoid(SemiAxes{0.9, 0.3, 0.5, 0.25, 0.6, 0.35}),
  };
  return shapes;
}

TEST(ContactHardCases, GrazingContactBothSignsNoFlicker) {
  std::mt19937_64 rng(11);
  for (const auto& a : hard_shapes())
    for (const auto& b : hard_shapes()) {
      const double length = smaller_size(a, b);
      const Pose pa(Eigen::Vector3d(0.3, -0.1, 0.2), test::random_rotation(rng));
      const Eigen::Quaterniond qb = test::random_rotation(rng);
      const Eigen::Vector3d n = test::random_direction(rng);
      for (int k = -12; k <= -6; ++k)
        for (const double sign : {-1.0, 1.0}) {
          const double delta = sign * length * std::pow(10.0, k);
          const auto e = test::make_exact_contact(a, pa, b, qb, n, delta);
          const ContactResult r = contact_analytic(a, pa, b, e.pose_b);
          const std::string config = format_contact_configuration(a, pa, b, e.pose_b);
          ASSERT_EQ(r.status, ContactStatus::converged) << config;
          // Correct sign and value down to 1e-12 of the size: the error is round-off of f (the
          // placement of B itself is rounded), 64 eps of the sizes, far below |delta|.
          EXPECT_EQ(r.overlap, sign > 0) << config;
          EXPECT_NEAR(r.penetration, delta, 64.0 * roundoff(a, b, pa, e.pose_b)) << config;
        }
      // Continuity through zero: translate B along n in steps of 1e-13 of the size. P is 1-Lipschitz
      // in a translation of B and here decreases by exactly the step; the sequence must be
      // monotone (no flicker) and each step within round-off of the translation.
      const auto e0 = test::make_exact_contact(a, pa, b, qb, n, -10e-13 * length);
      double previous = -std::numeric_limits<double>::infinity();
      int sign_changes = 0;
      bool previous_overlap = false;
      for (int step = 0; step <= 20; ++step) {
        Pose pb = e0.pose_b;
        pb.position -= (step * 1e-13 * length) * e0.normal;
        const ContactResult r = contact_analytic(a, pa, b, pb);
        const double expected = (-10.0 + step) * 1e-13 * length;
        EXPECT_NEAR(r.penetration, expected, 64.0 * roundoff(a, b, pa, pb)) << format_contact_configuration(a, pa, b, pb);
        if (step > 0) {
          EXPECT_GT(r.penetration, previous) << "P not monotone at step " << step;
          if (r.overlap != previous_overlap) ++sign_changes;
        }
        previous = r.penetration;
        previous_overlap = r.overlap;
      }
      EXPECT_LE(sign_changes, 1);
    }
}

TEST(ContactHardCases, DeepOverlapUpToHalfTheSmallerSize) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int beyond_limit = 0;
  for (const auto& a : hard_shapes())
    for (const auto& b : hard_shapes()) {
      const double length = smaller_size(a, b);
      for (int i = 0; i < 4; ++i) {
        const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
        const double delta = length * (0.25 + 0.25 * u(rng));
        const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng), delta);
        const ContactResult r = contact_analytic(a, pa, b, e.pose_b);
        const std::string config = format_contact_configuration(a, pa, b, e.pose_b);
        ASSERT_NE(r.status, ContactStatus::failed) << config;
        if (delta <= test::exact_depth_limit(a, b)) {
          EXPECT_NEAR(r.penetration, delta, 1e-10 * length) << config;
        } else {
          ++beyond_limit;
          // Past the rolling-ball limit the construction only bounds P from above (f(n) = delta);
          // the oracle (sampling + compass refinement, ~1e-15 accurate) decides. 1e-10 is the goal.
          const auto o = test::brute_force_contact(a, pa, b, e.pose_b, 8000, 8);
          EXPECT_LE(r.penetration, delta + 1e-12 * length) << config;
          EXPECT_NEAR(r.penetration, o.penetration, 1e-10 * length) << config;
        }
        EXPECT_LT((r.witness_a - r.witness_b - r.penetration * r.normal).norm(), 1e-8 * length) << config;
      }
    }
  EXPECT_GT(beyond_limit, 10);  // the aspect-10 shapes put many cases past the exact limit
}

TEST(ContactHardCases, CoincidentAndNearlyCoincidentCentres) {
  std::mt19937_64 rng(13);
  // Identical ellipsoids, same orientation, same centre: P = min width = 2 a_min, known exactly.
  for (const auto& shape : {PolyEllipsoid::ellipsoid(1.0, 0.5, 0.25), make_preset_shape("prolate", 2.0),
                            PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1)}) {
    const Eigen::Quaterniond q = test::random_rotation(rng);
    for (const double offset : {0.0, 1e-300, 1e-15, 1e-9}) {
      const Pose pa(Eigen::Vector3d(1.0, 2.0, 3.0), q);
      const Pose pb(Eigen::Vector3d(1.0 + offset, 2.0, 3.0), q);
      const ContactResult r = contact_analytic(shape, pa, shape, pb);
      ASSERT_TRUE(all_finite(r));
      EXPECT_EQ(r.status, ContactStatus::converged);
      // P = 2 a_min - (offset along the thin axis), |change| <= offset; round-off ~1e-15.
      EXPECT_NEAR(r.penetration, 2.0 * shape.min_semi_axis(), offset + 1e-13) << format_contact_configuration(shape, pa, shape, pb);
    }
  }
  // Different shapes and orientations: the oracle decides.
  for (const auto& a : hard_shapes())
    for (const auto& b : hard_shapes()) {
      const Pose pa(Eigen::Vector3d(-0.5, 0.25, 0.125), test::random_rotation(rng));
      for (const double offset : {0.0, 1e-12}) {
        const Pose pb(pa.position + offset * test::random_direction(rng), test::random_rotation(rng));
        const ContactResult r = contact_analytic(a, pa, b, pb);
        ASSERT_TRUE(all_finite(r));
        const auto o = test::brute_force_contact(a, pa, b, pb, 4000, 6);
        EXPECT_NEAR(r.penetration, o.penetration, 1e-10 * smaller_size(a, b)) << format_contact_configuration(a, pa, b, pb);
      }
    }
}

TEST(ContactHardCases, FlatOnFlatOblateAndHalfDomeFaces) {
  const auto oblate = make_preset_shape("oblate", 1.0);       // (1, 1, 0.5): flat faces along +-x3
  const auto dome = make_preset_shape("half-dome", 1.0);      // flattened base along -x3 (a3- = 0.4)
  // Dome upside down (base facing +z): rotate by pi about x.
  const Eigen::Quaterniond flip(Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()));
  struct Case {
    const PolyEllipsoid* a;
    Eigen::Quaterniond qa;
    const PolyEllipsoid* b;
    double reach_a, reach_b;  // support along +z of A and along -z of B
  };
  const Case cases[] = {{&oblate, Eigen::Quaterniond::Identity(), &oblate, 0.5, 0.5},
                        {&dome, flip, &dome, 0.4, 0.4},
                        {&oblate, Eigen::Quaterniond::Identity(), &dome, 0.5, 0.4}};
  for (const Case& c : cases) {
    const double length = smaller_size(*c.a, *c.b);
    for (const double gap : {-1e-3, -1e-9, 0.0, 1e-9, 1e-3, 0.05}) {
      // Faces parallel and centred: P = reach_a + reach_b - distance exactly, n = +z.
      const Pose pa(Eigen::Vector3d(0.1, 0.2, 0.3), c.qa);
      const double dz = c.reach_a + c.reach_b - gap;
      for (const double slide : {0.0, 0.3}) {  // sideways offset: still face on face
        const Pose pb(Eigen::Vector3d(0.1 + slide, 0.2, 0.3 + dz), Eigen::Quaterniond::Identity());
        const ContactResult r = contact_analytic(*c.a, pa, *c.b, pb);
        const std::string config = format_contact_configuration(*c.a, pa, *c.b, pb);
        ASSERT_EQ(r.status, ContactStatus::converged) << config;
        if (slide == 0.0) {
          EXPECT_NEAR(r.penetration, gap, 64.0 * roundoff(*c.a, *c.b, pa, pb)) << config;
          // The normal is exact to ~sqrt(round-off / curvature radius) on flat faces.
          EXPECT_LT((r.normal - Eigen::Vector3d::UnitZ()).norm(), 1e-7) << config;
        } else {
          const auto o = test::brute_force_contact(*c.a, pa, *c.b, pb, 4000, 6);
          EXPECT_NEAR(r.penetration, o.penetration, 1e-10 * length) << config;
        }
      }
    }
  }
  // Slight tilts of face on face, exact constructions.
  std::mt19937_64 rng(14);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d n = (Eigen::Vector3d::UnitZ() + 1e-3 * test::random_direction(rng)).normalized();
    const Eigen::Quaterniond qb(Eigen::AngleAxisd(1e-3 * i, test::random_direction(rng)));
    const Pose pa(Eigen::Vector3d::Zero(), flip);
    const auto e = test::make_exact_contact(dome, pa, oblate, qb, n, 1e-4 * (i - 10));
    const ContactResult r = contact_analytic(dome, pa, oblate, e.pose_b);
    EXPECT_NEAR(r.penetration, e.penetration, 1e-10 * 0.4) << format_contact_configuration(dome, pa, oblate, e.pose_b);
  }
}

TEST(ContactHardCases, ContactPointsOnAndAcrossOctantSeams) {
  // Poly-ellipsoids whose witness points sit on octant planes (body direction components zero), or
  // that sweep across them: f is only C^1 there (its Hessian jumps), Newton must still converge.
  const PolyEllipsoid a(SemiAxes{0.9, 0.3, 0.5, 0.25, 0.6, 0.35});
  const auto carrot = make_preset_shape("carrot", 1.0);
  std::mt19937_64 rng(15);
  int cases = 0;
  for (const auto* b : {&a, &carrot}) {
    const double length = smaller_size(a, *b);
    const double limit = test::exact_depth_limit(a, *b);
    const Pose pa(Eigen::Vector3d(0.2, 0.3, -0.1), test::random_rotation(rng));
    const Eigen::Quaterniond qb = test::random_rotation(rng);
    // Body directions of A on the seams (one or two zero components) and a sweep across x1 = 0.
    std::vector<Eigen::Vector3d> body_dirs = {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {1, 1, 0}, {0, -1, 1}, {-1, 0, -1}};
    for (int k = -5; k <= 5; ++k) body_dirs.emplace_back(1e-6 * k, 0.6, -0.8);
    for (const auto& m : body_dirs) {
      const Eigen::Vector3d n = pa.orientation * m.normalized();
      for (const double delta : {-0.1 * length, 0.0, 0.5 * limit}) {
        const auto e = test::make_exact_contact(a, pa, *b, qb, n, delta);
        const ContactResult r = contact_analytic(a, pa, *b, e.pose_b);
        const std::string config = format_contact_configuration(a, pa, *b, e.pose_b);
        ASSERT_EQ(r.status, ContactStatus::converged) << config;
        EXPECT_NEAR(r.penetration, delta, 1e-10 * length) << config;
        EXPECT_LT((r.witness_a - e.witness_a).norm(), 1e-6 * length) << config;
        ++cases;
      }
    }
    // B's witness on B's seams too: place B so that its body direction -R_B^T n is on a seam.
    for (const Eigen::Vector3d& mb : {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(0, 0, -1)}) {
      const Eigen::Vector3d n = -(qb * mb.normalized());
      const auto e = test::make_exact_contact(a, pa, *b, qb, n, 0.3 * limit);
      const ContactResult r = contact_analytic(a, pa, *b, e.pose_b);
      EXPECT_NEAR(r.penetration, e.penetration, 1e-10 * length) << format_contact_configuration(a, pa, *b, e.pose_b);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 2 * (17 * 3 + 3));
}

TEST(ContactHardCases, SizeRatio12Point5) {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const char* big_name : {"sphere", "prolate", "oblate", "carrot", "half-dome"})
    for (const char* small_name : {"sphere", "prolate", "carrot", "half-dome"}) {
      const auto big = make_preset_shape(big_name, 2.5);
      const auto small = make_preset_shape(small_name, 0.2);
      const double length = smaller_size(big, small);
      const double limit = test::exact_depth_limit(big, small);
      for (int i = 0; i < 8; ++i) {
        const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
        const double delta = -length + (length + limit) * u(rng);
        // Both orders: the small one against the big one and the reverse.
        const auto e = test::make_exact_contact(big, pa, small, test::random_rotation(rng), test::random_direction(rng), delta);
        const ContactResult r = contact_analytic(big, pa, small, e.pose_b);
        EXPECT_NEAR(r.penetration, delta, 1e-10 * length) << format_contact_configuration(big, pa, small, e.pose_b);
        const ContactResult s = contact_analytic(small, e.pose_b, big, pa);
        EXPECT_NEAR(s.penetration, delta, 1e-10 * length) << format_contact_configuration(small, e.pose_b, big, pa);
      }
    }
}

TEST(ContactHardCases, AspectRatio10) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto needle = PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1);
  const auto disc = PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1);
  const PolyEllipsoid spike(SemiAxes{1.0, 0.1, 0.1, 0.1, 0.1, 0.1});  // poly: tapered needle
  for (const auto* a : {&needle, &disc, &spike})
    for (const auto* b : {&needle, &disc, &spike}) {
      const double length = smaller_size(*a, *b);
      const double limit = test::exact_depth_limit(*a, *b);
      for (int i = 0; i < 30; ++i) {
        const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
        const double delta = -length + (length + limit) * u(rng);
        const auto e = test::make_exact_contact(*a, pa, *b, test::random_rotation(rng), test::random_direction(rng), delta);
        const ContactResult r = contact_analytic(*a, pa, *b, e.pose_b);
        const std::string config = format_contact_configuration(*a, pa, *b, e.pose_b);
        ASSERT_EQ(r.status, ContactStatus::converged) << config;
        EXPECT_NEAR(r.penetration, delta, 1e-10 * length) << config;
        EXPECT_LT((r.normal - e.normal).norm(), 1e-6) << config;
      }
    }
}

TEST(ContactHardCases, SymmetryUnderSwappingAAndB) {
  std::mt19937_64 rng(18);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& a : hard_shapes())
    for (const auto& b : hard_shapes()) {
      const double length = smaller_size(a, b);
      for (int i = 0; i < 3; ++i) {
        const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
        const double delta = -length + 1.5 * length * u(rng);  // includes deep overlaps
        const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng), delta);
        const ContactResult ab = contact_analytic(a, pa, b, e.pose_b);
        const ContactResult ba = contact_analytic(b, e.pose_b, a, pa);
        const std::string config = format_contact_configuration(a, pa, b, e.pose_b);
        // Both are converged minima of the same function (f_BA(n) = f_AB(-n)); they agree to the
        // solver's accuracy, far inside the 1e-10 goal.
        EXPECT_NEAR(ab.penetration, ba.penetration, 1e-10 * length) << config;
        EXPECT_LT((ab.normal + ba.normal).norm(), 1e-6) << config;
        EXPECT_LT((ab.witness_a - ba.witness_b).norm(), 1e-5 * length) << config;
        EXPECT_LT((ab.witness_b - ba.witness_a).norm(), 1e-5 * length) << config;
      }
    }
}

TEST(ContactHardCases, InvarianceUnderCommonRotationAndTranslation) {
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& a : hard_shapes())
    for (const auto& b : hard_shapes()) {
      const double length = smaller_size(a, b);
      const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
      const double delta = -0.5 * length + length * u(rng);
      const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng), delta);
      const ContactResult r0 = contact_analytic(a, pa, b, e.pose_b);
      for (const double far : {0.0, 1e3, 1e6}) {
        const Pose t(far * test::random_direction(rng) + Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
        const Pose qa = t * pa, qb = t * e.pose_b;
        const ContactResult r = contact_analytic(a, qa, b, qb);
        // Achievable tolerance: the transformed positions are rounded to ulp(|c|) (1.2e-10 m at
        // 1e6 m) and P is 1-Lipschitz in each position, so |dP| <= ~4 eps |c| plus the solver's own
        // ~1e-13 of the size. At 1e6 m that is ~1e-9 m: the input, not the solver, limits it.
        const double tol = 8.0 * eps * (qa.position.norm() + qb.position.norm()) + 1e-12 * length;
        const std::string config = format_contact_configuration(a, qa, b, qb);
        EXPECT_NEAR(r.penetration, r0.penetration, tol) << config;
        EXPECT_LT((r.normal - t.orientation * r0.normal).norm(), 1e-6 + 1e-3 * tol / length) << config;
      }
    }
}

TEST(ContactHardCases, NoNaNEverReachesTheCaller) {
  std::mt19937_64 rng(20);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto e = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.2);
  const auto tiny = PolyEllipsoid(SemiAxes{1e-6, 2e-6, 1e-6, 1e-6, 3e-6, 1e-6});
  const auto huge = make_preset_shape("carrot", 1e3);
  ContactOptions curv;
  curv.compute_curvatures = true;
  int checked = 0;
  const auto check = [&](const PolyEllipsoid& a, const Pose& pa, const PolyEllipsoid& b, const Pose& pb) {
    for (const ContactOptions& opt : {ContactOptions{}, curv}) {
      const ContactResult r = contact_analytic(a, pa, b, pb, opt);
      EXPECT_TRUE(all_finite(r)) << format_contact_configuration(a, pa, b, pb);
      const ContactResult w = contact_plane(a, pa, Plane{}, opt);
      EXPECT_TRUE(all_finite(w)) << format_contact_configuration(a, pa, b, pb);
      ++checked;
    }
  };
  const Eigen::Quaterniond id = Eigen::Quaterniond::Identity();
  check(e, at({0, 0, 0}), e, at({nan, 0, 0}));
  check(e, at({inf, 0, 0}), e, at({0, 0, 0}));
  check(e, at({0, 0, 0}, Eigen::Quaterniond(0, 0, 0, 0)), e, at({0.5, 0, 0}));
  check(e, at({0, 0, 0}, Eigen::Quaterniond(nan, 0, 0, 0)), e, at({0.5, 0, 0}));
  check(e, at({0, 0, 0}, Eigen::Quaterniond(1e-200, 0, 0, 0)), e, at({0.5, 0, 0}, id));
  check(e, at({0, 0, 0}, Eigen::Quaterniond(3, 1, 0, 2)), e, at({0.5, 0, 0}, Eigen::Quaterniond(0.1, 0, 0, 0)));
  check(tiny, at({1e12, 0, 0}), tiny, at({1e12, 1e-6, 0}));
  check(tiny, at({0, 0, 0}), huge, at({500, 0, 0}));
  check(huge, at({1e300, 0, 0}), e, at({-1e300, 0, 0}));
  for (int i = 0; i < 300; ++i) {
    const auto& a = hard_shapes()[i % hard_shapes().size()];
    const auto& b = hard_shapes()[(i / 7) % hard_shapes().size()];
    const double scale = std::pow(10.0, -8.0 + 16.0 * u(rng));
    const Pose pa(scale * test::random_direction(rng), test::random_rotation(rng));
    const Pose pb(pa.position + 2.0 * u(rng) * test::random_direction(rng), test::random_rotation(rng));
    check(a, pa, b, pb);
  }
  EXPECT_EQ(checked, 2 * (9 + 300));
}

TEST(ContactHardCases, WarmStartGivesTheSameAnswerInFewerIterations) {
  // A DEM-like sequence: B moves by 1e-4 of the size per step and turns by 1e-4 rad; each query is
  // warm-started from the previous normal.
  std::mt19937_64 rng(21);
  long cold_iterations = 0, warm_iterations = 0;
  for (const auto& a : hard_shapes())
    for (const auto& b : hard_shapes()) {
      const double length = smaller_size(a, b);
      const Pose pa(Eigen::Vector3d(0.1, 0.2, 0.3), test::random_rotation(rng));
      const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng),
                                              0.05 * length);
      const Eigen::Vector3d velocity = 1e-4 * length * test::random_direction(rng);
      const Eigen::Quaterniond spin(Eigen::AngleAxisd(1e-4, test::random_direction(rng)));
      Pose pb = e.pose_b;
      Eigen::Vector3d previous = e.normal;
      for (int step = 0; step < 10; ++step) {
        pb.position += velocity;
        pb.orientation = (spin * pb.orientation).normalized();
        const ContactResult cold = contact_analytic(a, pa, b, pb);
        ContactOptions warm_options;
        warm_options.initial_normal = &previous;
        const ContactResult warm = contact_analytic(a, pa, b, pb, warm_options);
        const std::string config = format_contact_configuration(a, pa, b, pb);
        ASSERT_EQ(warm.status, ContactStatus::converged) << config;
        // Same minimum (shallow overlap: certified global), so the same P to round-off.
        EXPECT_NEAR(warm.penetration, cold.penetration, 1e-13 * length) << config;
        EXPECT_LE(warm.iterations, cold.iterations) << config;
        cold_iterations += cold.iterations;
        warm_iterations += warm.iterations;
        previous = warm.normal;
      }
    }
  // The cold start (the facing-octant scaled centre line) already lands within ~1e-2 of the
  // normal, so the saving is below the 2x measured with the older mean-axes start: measured
  // warm 990, cold 1910 iterations here (1.93x). 1.5x keeps the assertion meaningful (a warm start
  // that did not help would give 1x) with room for platform round-off in the iteration counts.
  EXPECT_LT(3 * warm_iterations, 2 * cold_iterations) << "warm " << warm_iterations << " cold " << cold_iterations;
}

TEST(ContactHardCases, AWrongWarmStartStillGivesTheGlobalMinimum) {
  // A stale or reversed previous normal must not trap the solver in a wrong local minimum: the
  // certificate fails there and the multi-start takes over.
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& a : hard_shapes())
    for (const auto& b : hard_shapes()) {
      const double length = smaller_size(a, b);
      const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
      const double delta = -0.3 * length + 0.3 * length * u(rng) + 0.5 * test::exact_depth_limit(a, b) * u(rng);
      const auto e = test::make_exact_contact(a, pa, b, test::random_rotation(rng), test::random_direction(rng), delta);
      for (const Eigen::Vector3d& guess : {Eigen::Vector3d(-e.normal), test::random_direction(rng)}) {
        ContactOptions opt;
        opt.initial_normal = &guess;
        const ContactResult r = contact_analytic(a, pa, b, e.pose_b, opt);
        const std::string config = format_contact_configuration(a, pa, b, e.pose_b);
        ASSERT_EQ(r.status, ContactStatus::converged) << config;
        EXPECT_NEAR(r.penetration, delta, 1e-10 * length) << config;
      }
    }
}

TEST(ContactHardCases, PolyEllipsoidWithEqualAxesEqualsEllipsoidBitForBit) {
  std::mt19937_64 rng(22);
  const auto ellipsoid = PolyEllipsoid::ellipsoid(0.8, 0.5, 0.3);
  const PolyEllipsoid as_poly(SemiAxes{0.8, 0.8, 0.5, 0.5, 0.3, 0.3});
  const auto other = make_preset_shape("carrot", 0.7);
  for (int i = 0; i < 50; ++i) {
    const Pose pa(test::random_direction(rng), test::random_rotation(rng));
    const Pose pb(pa.position + 1.2 * test::random_direction(rng), test::random_rotation(rng));
    const ContactResult r1 = contact_analytic(ellipsoid, pa, other, pb);
    const ContactResult r2 = contact_analytic(as_poly, pa, other, pb);
    EXPECT_EQ(r1.penetration, r2.penetration);
    EXPECT_EQ(r1.normal, r2.normal);
    EXPECT_EQ(r1.witness_a, r2.witness_a);
    EXPECT_EQ(r1.iterations, r2.iterations);
  }
}

TEST(ContactHardCases, SpherePlaneAndSphereSphereAreExactEverywhere) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double ra = 0.2 + 2.3 * u(rng), rb = 0.2 + 2.3 * u(rng);
    const Eigen::Vector3d n = test::random_direction(rng);
    const double gap = (u(rng) - 0.5) * ra;
    const Pose pa(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
    const Pose pb(pa.position + (ra + rb - gap) * n, test::random_rotation(rng));
    const ContactResult r = contact_analytic(PolyEllipsoid::sphere(ra), pa, PolyEllipsoid::sphere(rb), pb);
    // Closed form: only the rounding of the placement (a few eps of the distance) remains.
    EXPECT_NEAR(r.penetration, gap, 8.0 * eps * (ra + rb + pa.position.norm()));
    EXPECT_LT((r.normal - n).norm(), 16.0 * eps * (ra + rb + pa.position.norm()) / (ra + rb - gap));
    Plane wall;
    wall.normal = n;
    wall.offset = n.dot(pa.position) - ra + gap;
    const ContactResult w = contact_plane(PolyEllipsoid::sphere(ra), pa, wall);
    EXPECT_NEAR(w.penetration, gap, 8.0 * eps * (ra + pa.position.norm()));
  }
}

}  // namespace
}  // namespace grainpack
