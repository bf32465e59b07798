// Two-body physics of the Hertz-Mindlin law against closed forms: restitution, Hertz contact
// duration, static overlap, the Coulomb sliding threshold, and the life cycle of the history.

#include "dem_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace grainpack {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
using test::bare_scene;

struct ImpactResult {
  double restitution = 0.0;
  double duration = 0.0;
};

/// Head-on impact of two spheres (radius r) at relative speed v, no gravity.
ImpactResult sphere_sphere_impact(double e, double v, double safety) {
  DemScene s = bare_scene(false, true, false, false);
  s.material.restitution = e;
  s.accuracy.safety_factor = safety;
  Packing p;
  const double r = 1.0;
  p.add(0, "sphere", PolyEllipsoid::sphere(r), Pose(Vector3d(0, 0, 0), Quaterniond::Identity()));
  p.add(1, "sphere", PolyEllipsoid::sphere(r), Pose(Vector3d(2 * r + 1e-3, 0, 0), Quaterniond::Identity()));
  DemSystem sys(p, s, DemBoundary{});
  sys.set_velocity(0, Vector3d(0.5 * v, 0, 0));
  sys.set_velocity(1, Vector3d(-0.5 * v, 0, 0));
  double t_start = -1.0, t_end = -1.0;
  for (int k = 0; k < 200000 && t_end < 0.0; ++k) {
    sys.step();
    const double gap = (sys.centroid(1) - sys.centroid(0)).norm() - 2 * r;
    if (gap < 0.0 && t_start < 0.0) t_start = sys.time();
    if (gap >= 0.0 && t_start >= 0.0) t_end = sys.time();
  }
  ImpactResult out;
  out.duration = t_end - t_start;
  out.restitution = (sys.velocity(1).x() - sys.velocity(0).x()) / v;
  return out;
}

TEST(DemImpact, SphereSphereRestitutionWithinThreePercent) {
  for (double e : {0.3, 0.5, 0.8}) {
    const ImpactResult r = sphere_sphere_impact(e, 2.0, 0.02);
    // +-3 %: the brief's tolerance; LIGGGHTS' calibration of the same law gives 0.4997 for 0.5.
    EXPECT_NEAR(r.restitution, e, 0.03 * e) << "e = " << e;
  }
}

TEST(DemImpact, SphereSphereHertzDurationWithinTwoPercent) {
  const double v = 2.0;
  const ImpactResult r = sphere_sphere_impact(1.0, v, 0.01);
  Material m;
  m.young = 1e7;
  const double mass = m.density * 4.0 / 3.0 * std::numbers::pi;
  const double tc = hertz_contact_time(0.5 * mass, 0.5, m.effective_young(), v);
  // 2 %: the closed form's prefactor 2.87 is itself rounded (2.868...); dt is 0.5 % of t_c.
  EXPECT_NEAR(r.duration, tc, 0.02 * tc);
  EXPECT_NEAR(r.restitution, 1.0, 1e-3);  // elastic: energy returns to round-off + O(dt^2)
}

/// An ellipsoid (1, 0.7, 0.5) falls on its pole (0, 0, -0.5) onto the floor at speed v.
ImpactResult ellipsoid_wall_impact(double e, double v, double safety, double* r_star_out = nullptr) {
  DemScene s = bare_scene(false, true, false, true);
  s.material.restitution = e;
  s.accuracy.safety_factor = safety;
  const PolyEllipsoid shape = PolyEllipsoid::ellipsoid(1.0, 0.7, 0.5);
  DemSystem sys(test::one_body(shape, Pose(Vector3d(0, 0, 0.5 + 1e-3), Quaterniond::Identity())), s,
                test::floor_only());
  sys.set_velocity(0, Vector3d(0, 0, -v));
  double t_start = -1.0, t_end = -1.0;
  for (int k = 0; k < 200000 && t_end < 0.0; ++k) {
    sys.step();
    const double gap = sys.pose(0).position.z() - 0.5;
    if (gap < 0.0 && t_start < 0.0) t_start = sys.time();
    if (gap >= 0.0 && t_start >= 0.0) t_end = sys.time();
  }
  // Mean-curvature radius at the pole: 2 a^2 b^2 / (c (a^2 + b^2)) (ALGORITHMS validation #10).
  if (r_star_out) *r_star_out = 2.0 * 1.0 * 0.49 / (0.5 * 1.49);
  // Symmetric impact: no spin may appear.
  EXPECT_LT(sys.angular_velocity(0).norm(), 1e-9);
  return {sys.velocity(0).z() / v, t_end - t_start};
}

TEST(DemImpact, EllipsoidWallRestitutionAndDuration) {
  const ImpactResult damped = ellipsoid_wall_impact(0.5, 2.0, 0.02);
  EXPECT_NEAR(damped.restitution, 0.5, 0.03 * 0.5);
  double r_star = 0.0;
  const ImpactResult elastic = ellipsoid_wall_impact(1.0, 2.0, 0.01, &r_star);
  Material m;
  m.young = 1e7;
  const double mass = m.density * PolyEllipsoid::ellipsoid(1.0, 0.7, 0.5).volume();
  const double tc = hertz_contact_time(mass, r_star, m.effective_young(), 2.0);
  EXPECT_NEAR(elastic.duration, tc, 0.02 * tc);
}

/// Settles a body on the floor under gravity and returns its overlap with the floor.
double resting_overlap(const PolyEllipsoid& shape, double lowest, double* mass_out) {
  DemScene s = bare_scene(true, true, false, true);
  s.material.restitution = 0.1;  // strong damping: rest within a few contact periods
  DemSystem sys(test::one_body(shape, Pose(Vector3d(0, 0, lowest), Quaterniond::Identity())), s, test::floor_only());
  sys.step(std::uint64_t(3.0 / sys.time_step()));
  const auto c = sys.contacts();
  EXPECT_EQ(c.size(), 1u);
  *mass_out = sys.mass(0);
  return c.empty() ? 0.0 : c.front().overlap;
}

TEST(DemResting, SphereReachesHertzEquilibriumOverlap) {
  double m = 0.0;
  const double delta = resting_overlap(PolyEllipsoid::sphere(1.0), 1.0, &m);
  Material mat;
  mat.young = 1e7;
  const double expected = hertz_equilibrium_overlap(m * 9.81, 1.0, mat.effective_young());
  // The peer calibration's floor overlap under two stacked spheres (../shared/peers/dem.md): 0.0960 m.
  EXPECT_NEAR(hertz_equilibrium_overlap(2.0 * m * 9.81, 1.0, mat.effective_young()), 0.0960, 5e-4);
  // 1e-4 relative: the residual oscillation after 3 s of strong damping is far below this.
  EXPECT_NEAR(delta, expected, 1e-4 * expected);
}

TEST(DemResting, EllipsoidReachesHertzEquilibriumOverlapForPoleCurvature) {
  double m = 0.0;
  const double delta = resting_overlap(PolyEllipsoid::ellipsoid(1.0, 0.7, 0.5), 0.5, &m);
  Material mat;
  mat.young = 1e7;
  const double r_mean = 2.0 * 1.0 * 0.49 / (0.5 * 1.49);  // 1/H at the pole
  const double expected = hertz_equilibrium_overlap(m * 9.81, r_mean, mat.effective_young());
  // 1e-3: the pole curvature is evaluated at the deepest point of the overlapped body, which
  // sits at the pole by symmetry; the residual is the damped oscillation.
  EXPECT_NEAR(delta, expected, 1e-3 * expected);
  // And it is not the Gaussian-curvature value (those differ by 4 % here).
  const double r_gauss = std::sqrt(2.0 * 0.98);
  EXPECT_GT(std::abs(hertz_equilibrium_overlap(m * 9.81, r_gauss, mat.effective_young()) - expected),
            1e-2 * expected);
}

/// Sliding on an incline: a flat oblate ellipsoid (1, 1, 0.2) resting on its pole (pole radius
/// 5 > centroid height 0.2, so it rocks but cannot roll away) under gravity tilted slowly
/// (adiabatically, so the rocking mode is hardly excited) to theta. Returns the mean x
/// acceleration of the centroid over the following 1.5 s (least-squares slope of v_x).
double incline_acceleration(double tan_theta, double mu) {
  DemScene s = bare_scene(true, true, true, true);
  s.material.friction = mu;
  s.material.wall_friction = mu;
  s.material.restitution = 0.1;
  const PolyEllipsoid shape = PolyEllipsoid::ellipsoid(1.0, 1.0, 0.2);
  DemSystem sys(test::one_body(shape, Pose(Vector3d(0, 0, 0.2), Quaterniond::Identity())), s, test::floor_only());
  sys.step(std::uint64_t(1.0 / sys.time_step()));  // settle upright
  const double th = std::atan(tan_theta);
  const int ramp = int(3.0 / sys.time_step());
  for (int k = 1; k <= ramp; ++k) {
    const double a = th * double(k) / ramp;
    sys.set_gravity(9.81 * Vector3d(std::sin(a), 0, -std::cos(a)));
    sys.step();
  }
  sys.step(std::uint64_t(0.5 / sys.time_step()));
  return test::mean_acceleration_x(sys, 1.5);
}

TEST(DemFriction, SlidingThresholdAtTanThetaEqualsMu) {
  const double mu = 0.5;
  // Below the threshold the body sticks: what is left is the residual rocking (1e-3 of g).
  const double a_stick = incline_acceleration(0.9 * mu, mu);
  EXPECT_LT(std::abs(a_stick), 1e-2);
  // Above it slides with a = g (sin theta - mu cos theta).
  const double tan_th = 1.1 * mu;
  const double th = std::atan(tan_th);
  const double expected = 9.81 * (std::sin(th) - mu * std::cos(th));
  const double a_slide = incline_acceleration(tan_th, mu);
  // 2 %: the normal force still fluctuates with the residual rocking of the body.
  EXPECT_NEAR(a_slide, expected, 0.02 * expected);
}

TEST(DemFriction, HistorySurvivesPersistingContactAndIsDroppedWhenItEnds) {
  DemScene s = bare_scene(false, false, true, false);
  s.accuracy.safety_factor = 0.05;
  Packing p;
  p.add(0, "sphere", PolyEllipsoid::sphere(1.0), Pose(Vector3d(0, 0, 0), Quaterniond::Identity()));
  p.add(1, "sphere", PolyEllipsoid::sphere(1.0), Pose(Vector3d(2.0 + 1e-3, 0, 0), Quaterniond::Identity()));
  DemSystem sys(p, s, DemBoundary{});
  // An oblique elastic collision: B slides past A tangentially during the impact.
  sys.set_velocity(1, Vector3d(-0.2, 0.01, 0.005));
  Vector3d prev = Vector3d::Zero();
  int growing = 0, in_contact_steps = 0;
  for (int k = 0; k < 100000; ++k) {
    sys.step();
    const double gap = (sys.centroid(1) - sys.centroid(0)).norm() - 2.0;
    const auto h = sys.pair_history(0, 1);
    if (gap < 0.0) {
      ASSERT_TRUE(h.has_value());
      ++in_contact_steps;
      // The spring stays in the current tangent plane.
      const Vector3d n = (sys.centroid(1) - sys.centroid(0)).normalized();
      EXPECT_LT(std::abs(h->dot(n)), 1e-9 * std::max(h->norm(), 1e-30));
      if (h->norm() > prev.norm()) ++growing;
      prev = *h;
    } else if (in_contact_steps > 0) {
      // Separated: the history is gone (or the pair left the candidate list).
      EXPECT_TRUE(!h.has_value() || h->norm() == 0.0);
      break;
    }
  }
  EXPECT_GT(in_contact_steps, 10);
  EXPECT_GT(growing, in_contact_steps / 2);  // the spring accumulated over the persisting contact
  EXPECT_EQ(sys.active_histories(), 0u);
}

TEST(DemFriction, WallHistoryLifeCycle) {
  DemScene s = bare_scene(true, true, true, true);
  DemSystem sys(test::one_body(PolyEllipsoid::sphere(1.0), Pose(Vector3d(0, 0, 1.0), Quaterniond::Identity())), s,
                test::floor_only());
  sys.step(std::uint64_t(1.0 / sys.time_step()));
  sys.set_velocity(0, Vector3d(1e-3, 0, 0));  // a small push: the spring loads
  sys.step(10);
  ASSERT_TRUE(sys.wall_history(0, 0).has_value());
  EXPECT_GT(sys.wall_history(0, 0)->norm(), 0.0);
  sys.set_velocity(0, Vector3d(0, 0, 5.0));  // launch
  sys.step(std::uint64_t(0.3 / sys.time_step()));
  EXPECT_GT(sys.centroid(0).z(), 1.0);
  EXPECT_EQ(sys.wall_history(0, 0)->norm(), 0.0);
}

}  // namespace
}  // namespace grainpack
