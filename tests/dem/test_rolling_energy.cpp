// Rolling resistance against closed forms (constant-torque model, contact_law.hpp) and the
// closure of the energy budget for frictional impacts, sliding, rolling and a small deposition.
//
// Closed forms (rigid sphere of mass m, radius r, I = (2/5) m r^2, rolling without slip about a
// contact point at lever arm l below the centroid, normal load N, rolling torque M_r = mu_r R* N
// with R* = r against a wall):
//   translation   m a = m g sin(theta) - F_t
//   rotation      I a / l = F_t l - M_r
//   =>            a = g (l^2 sin(theta) - mu_r r l cos(theta)) / (I/m + l^2)
// i.e. a = -(5/7) mu_r g on the level floor and a = (5/7) g (sin - mu_r cos) on an incline for
// l = r (Ai, Chen, Rotter & Ooi 2011, Powder Technol. 206:269, model A); the sphere stays put for
// tan(theta) < mu_r r / l. The lever arm of a sphere-wall contact in the stepper is
// l = r - delta/2 (the midpoint of the overlap), so the tests use the exact l.

#include "dem_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace grainpack {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kG = 9.81;

DemScene rolling_scene(double mu_r) {
  DemScene s = test::bare_scene(true, true, true, true);
  s.effects.rolling_resistance = true;
  s.material.young = 1e8;  // delta / r = 1.3e-2 at rest for r = 1 m: l = r - delta/2 enters below
  s.material.friction = s.material.wall_friction = 0.5;
  s.material.rolling_friction = s.material.wall_rolling_friction = mu_r;
  s.material.restitution = 0.3;
  s.accuracy.safety_factor = 0.1;
  return s;
}

/// The lever arm l = r - delta/2 of a sphere resting on the floor.
double lever_arm(DemSystem& sys, double r) {
  const auto c = sys.contacts();
  EXPECT_EQ(c.size(), 1u);
  return r - 0.5 * (c.empty() ? 0.0 : c.front().overlap);
}

double rolling_acceleration(double tan_theta, double mu_r, double r, double l) {
  const double th = std::atan(tan_theta);
  return kG * (l * l * std::sin(th) - mu_r * r * l * std::cos(th)) / (0.4 * r * r + l * l);
}

TEST(DemRolling, SphereRollingOnTheFloorDeceleratesAtFiveSeventhsMuRG) {
  const double mu_r = 0.05, r = 1.0;
  DemSystem sys(test::one_body(PolyEllipsoid::sphere(r), Pose(Vector3d(0, 0, r), Quaterniond::Identity())),
                rolling_scene(mu_r), test::floor_only());
  sys.step(std::uint64_t(1.0 / sys.time_step()));  // settle
  const double l = lever_arm(sys, r);
  const double v0 = 0.5;
  sys.set_velocity(0, Vector3d(v0, 0, 0));
  sys.set_angular_velocity(0, Vector3d(0, v0 / l, 0));  // rolling without slip
  const EnergyBudget e0 = sys.energy();
  sys.step(std::uint64_t(0.2 / sys.time_step()));  // let the tangential spring load
  const double a = test::mean_acceleration_x(sys, 0.8);
  const double expected = rolling_acceleration(0.0, mu_r, r, l);
  // l / r = 0.9935 moves the closed form 0.3 % off the textbook (5/7) mu_r g.
  EXPECT_NEAR(expected, -5.0 / 7.0 * mu_r * kG, 5e-3 * 5.0 / 7.0 * mu_r * kG);
  // 0.5 %: the residual oscillation of the tangential spring (period ~ t_c, damped) modulates
  // F_t around its mean; the least-squares slope over 0.8 s averages it out to this level.
  EXPECT_NEAR(a, expected, 5e-3 * std::abs(expected));
  // The still rolling sphere (v = 0.5 - 0.35 t > 0): the budget closes on the rolling term.
  const EnergyBudget e = sys.energy();
  const double rolled = e.dissipated_rolling - e0.dissipated_rolling;
  ASSERT_GT(sys.velocity(0).x(), 0.0);
  ASSERT_GT(rolled, 0.0);
  // Work of M_r = mu_r r m g over the rolled angle, the closed form of the dissipation.
  const double x_rolled = sys.centroid(0).x();
  // 5e-3: the normal load and the lever arm oscillate with the contact (measured 0.27 %).
  EXPECT_NEAR(rolled, mu_r * r * sys.mass(0) * kG * x_rolled / l, 5e-3 * rolled);
  // 1e-3 of what rolling dissipated: the balance error of the whole run so far is far smaller.
  EXPECT_LT(std::abs(e.balance_error() - e0.balance_error()), 1e-3 * rolled);
}

/// A sphere on the floor under gravity tilted slowly to theta; returns the mean x acceleration
/// over the following second and (through v_out) the speed at the end.
double incline_rolling(double tan_theta, double mu_r, double r, double* l_out, double* v_out, double* dt_out) {
  DemScene s = rolling_scene(mu_r);
  DemSystem sys(test::one_body(PolyEllipsoid::sphere(r), Pose(Vector3d(0, 0, r), Quaterniond::Identity())), s,
                test::floor_only());
  sys.step(std::uint64_t(1.0 / sys.time_step()));
  *l_out = lever_arm(sys, r);
  const double th = std::atan(tan_theta);
  const int ramp = int(2.0 / sys.time_step());
  for (int k = 1; k <= ramp; ++k) {
    const double a = th * double(k) / ramp;
    sys.set_gravity(kG * Vector3d(std::sin(a), 0, -std::cos(a)));
    sys.step();
  }
  sys.step(std::uint64_t(0.3 / sys.time_step()));
  const double acc = test::mean_acceleration_x(sys, 1.0);
  *v_out = sys.velocity(0).x();
  *dt_out = sys.time_step();
  return acc;
}

TEST(DemRolling, InclineRollsAboveTanThetaEqualsMuROnly) {
  const double mu_r = 0.05, r = 1.0;
  double l = 0, v = 0, dt = 0;
  // Below the threshold the torque balances gravity: no acceleration, and the only motion left
  // is the creep of the regularised torque, v* = l^2 m g sin(theta) dt / I (contact_law.hpp).
  const double tan_lo = 0.8 * mu_r;
  const double a_lo = incline_rolling(tan_lo, mu_r, r, &l, &v, &dt);
  EXPECT_LT(std::abs(a_lo), 1e-4 * kG);
  const double th_lo = std::atan(tan_lo);
  const double creep = l * l * kG * std::sin(th_lo) * dt / (0.4 * r * r);
  EXPECT_LT(std::abs(v), 1.5 * creep) << "creep closed form " << creep;
  // Above it the sphere rolls with the closed-form acceleration.
  const double tan_hi = 1.5 * mu_r;
  const double a_hi = incline_rolling(tan_hi, mu_r, r, &l, &v, &dt);
  const double expected = rolling_acceleration(tan_hi, mu_r, r, l);
  ASSERT_GT(expected, 0.0);
  // 1 %: as on the floor, plus the spring's transient from the end of the tilt ramp.
  EXPECT_NEAR(a_hi, expected, 1e-2 * expected);
}

// --- energy budget -------------------------------------------------------------------------------

/// |balance error| / dissipated of a system after `seconds`.
double closure(DemSystem& sys, double seconds) {
  sys.step(std::uint64_t(seconds / sys.time_step()));
  const EnergyBudget e = sys.energy();
  EXPECT_GT(e.dissipated(), 0.0);
  return std::abs(e.balance_error()) / e.dissipated();
}

double oblique_impact_closure(double safety, bool friction) {
  DemScene s = test::bare_scene(false, true, friction, false);
  s.material.friction = 0.3;
  s.accuracy.safety_factor = safety;
  Packing p;
  p.add(0, "sphere", PolyEllipsoid::sphere(1.0), Pose(Vector3d(0, 0, 0), Quaterniond::Identity()));
  p.add(1, "sphere", PolyEllipsoid::sphere(0.8), Pose(Vector3d(1.8 + 1e-3, 0.8, 0), Quaterniond::Identity()));
  DemSystem sys(p, s, DemBoundary{});
  sys.set_velocity(1, Vector3d(-2.0, 0.0, 0.3));
  sys.set_angular_velocity(1, Vector3d(0.0, 0.0, 1.0));
  return closure(sys, 1.0);
}

TEST(DemEnergy, FrictionalObliqueImpactBudgetClosesToSecondOrder) {
  // Before the booking fix (contact_law.hpp, "Energy booking"): 11 % (friction) and 8 %
  // (frictionless) of the dissipation at the default f = 0.2, falling only as O(dt), with a
  // 3 % floor from the k_t(delta) term. Measured after: 1.1 % at f = 0.2, 0.33 % at f = 0.1,
  // 0.02 % at f = 0.05: second order. Bounds: the measured values with ~40 % margin, and the
  // halving of dt must gain at least 2.5x (O(dt) would gain 2x, O(dt^2) 4x).
  const double coarse = oblique_impact_closure(0.2, true), fine = oblique_impact_closure(0.1, true);
  std::cout << "oblique impact closure: f = 0.2 " << coarse << ", f = 0.1 " << fine << "\n";
  EXPECT_LT(coarse, 1.5e-2);
  EXPECT_LT(fine, 5e-3);
  EXPECT_LT(fine, coarse / 2.5);
  EXPECT_LT(oblique_impact_closure(0.2, false), 1.5e-2);
}

/// A sphere launched without spin slides, friction spins it up, then it rolls: Coulomb sliding,
/// the stick transition and tangential damping, against the floor. Returns the closure.
double sliding_closure(double safety) {
  DemScene s = test::bare_scene(true, true, true, true);
  s.material.young = 1e8;
  s.material.wall_friction = 0.3;
  s.accuracy.safety_factor = safety;
  DemSystem sys(test::one_body(PolyEllipsoid::sphere(1.0), Pose(Vector3d(0, 0, 1.0), Quaterniond::Identity())), s,
                test::floor_only());
  sys.step(std::uint64_t(0.5 / sys.time_step()));
  const double l = lever_arm(sys, 1.0);
  const EnergyBudget e0 = sys.energy();
  sys.set_velocity(0, Vector3d(2.0, 0, 0));
  const EnergyBudget e1 = sys.energy();
  sys.step(std::uint64_t(1.5 / sys.time_step()));
  // Closed form: sliding ends when v = w l; angular momentum about the contact point is
  // conserved, m v0 l = (m l^2 + I) v / l, so v = 2 / (1 + 0.4 r^2 / l^2) (5/7 v0 for l = r).
  EXPECT_NEAR(sys.velocity(0).x(), 2.0 / (1.0 + 0.4 / (l * l)), 1e-3 * 2.0);
  const EnergyBudget e = sys.energy();
  const double dissipated = e.dissipated() - e1.dissipated();
  EXPECT_GT(dissipated, 0.0);
  return std::abs(e.balance_error() - e0.balance_error()) / dissipated;
}

TEST(DemEnergy, SlidingSphereBudgetCloses) {
  const double coarse = sliding_closure(0.2), fine = sliding_closure(0.1);
  std::cout << "sliding closure: f = 0.2 " << coarse << ", f = 0.1 " << fine << "\n";
  // Before the fix 0.9 % (the sliding phase is short). The sliding force's work is booked at
  // the half-step velocity (no own-force correction, which is wrong for long-held sliding
  // contacts in a bed): an O(dt) remainder, measured 2.0 % at f = 0.2 and 0.58 % at
  // f = 0.1. Bounds: the measured value with 50 % margin, and at least first-order convergence.
  EXPECT_LT(coarse, 3e-2);
  EXPECT_LT(fine, 0.65 * coarse);
}

TEST(DemEnergy, SmallFrictionalDepositionBudgetCloses) {
  DemScene s = test::bare_scene(true, true, true, true);
  s.material.friction = s.material.wall_friction = 0.5;
  s.assembly.shape_name = "sphere";
  s.assembly.count = 60;
  s.assembly.sizes.kind = SizeDistribution::Kind::constant;
  s.assembly.sizes.constant = 0.005;
  s.assembly.seed = 7;
  s.container.periodic_sides = true;
  s.container.width = 0.06;
  s.placement.column_fraction = 0.3;
  s.rest.max_time = 0.4;
  double err[2];
  const double fs[2] = {0.2, 0.1};
  for (int k = 0; k < 2; ++k) {
    s.accuracy.safety_factor = fs[k];
    const DepositionResult r = run_deposition(s);
    const EnergyBudget& e = r.energy;
    err[k] = std::abs(e.balance_error()) / e.dissipated();
    std::cout << "deposition closure f = " << fs[k] << ": " << err[k] << "\n";
  }
  // Before the fix: 7.6 % at f = 0.2 and 4.1 % at f = 0.05, i.e. a 3 % floor that did not go
  // away with the step. After: 0.74 % at f = 0.2, 0.42 % at f = 0.1 (0.23 % at
  // f = 0.05). In many-contact collisions the own-force
  // estimate of the velocity change is only approximate, so an O(dt) part remains; the bounds
  // are the measured values with ~30 % margin and first-order convergence.
  EXPECT_LT(err[0], 1e-2);
  EXPECT_LT(err[1], 0.65 * err[0]);
}

}  // namespace
}  // namespace grainpack
