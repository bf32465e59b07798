// Flat grains rocking on the floor (issue 5: the 1000- and 2000-grain half-dome beds of the study
// never reached rest). A half-dome lying on its base rocks on the curved base (radius of curvature
// a^2 / c = 2.5 r at the pole, centroid 0.625 r above the floor: stable) by rolling without slip,
// which the Hertz-Mindlin + Coulomb law with viscous damping does not dissipate: no slip, almost
// no normal velocity. The tests pin that physics down (no energy gain, almost no loss) and the
// rest criterion's floor-rattler class that recognises such grains without letting a bed that
// still moves pass.

#include "dem_test_util.hpp"

#include "grainpack/dem/rest.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace grainpack {
namespace {

using Eigen::Vector3d;

/// The half-dome preset of major semi-length r lying on its base, tilted by `tilt` about x and
/// touching the floor (lowest point at z = 0) at (x, y).
Pose tilted_half_dome(const PolyEllipsoid& shape, double tilt, double x, double y) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(tilt, Vector3d::UnitX()));
  const double h = shape.support_value(q.conjugate() * Vector3d(0.0, 0.0, -1.0));
  return Pose(Vector3d(x, y, h), q);
}

TEST(DemRestRocking, RockingHalfDomeNeitherGainsNorLosesMuchEnergy) {
  // The study's material (E = 1e9 Pa, mu = 0.5, e = 0.5) and a 1 m half-dome released at a tilt
  // of 0.2 rad: it rocks at up to ~0.6 m/s (20 x the rest speed 0.01 sqrt(g r)).
  DemScene scene = default_dem_scene();
  scene.output.progress_interval = 0.0;
  const PolyEllipsoid shape = make_preset_shape("half-dome", 1.0);
  const Packing p = test::one_body(shape, tilted_half_dome(shape, 0.2, 5.0, 5.0));
  DemSystem sys(p, scene, test::floor_only());
  // Rest height of the centroid: base pole 0.4 r below the centre, centroid 0.225 r above it.
  const double mg = sys.mass(0) * 9.81;
  // The first 0.5 s seat it into its Hertz overlap (released untouched: the seating impact
  // dissipates ~2.5 % of the rocking energy); the rocking energy above rest is taken after it, J.
  sys.step(std::uint64_t(0.5 / sys.time_step()));
  const double e_rock0 = sys.energy().mechanical() - mg * 0.625;
  ASSERT_GT(e_rock0, 0.0);
  double e_max = 0.0, v_max = 0.0;
  const int per = int(0.25 / sys.time_step());
  for (int k = 0; k < 40; ++k) {  // 10 s, ~5 rocking periods
    sys.step(per);
    const EnergyBudget e = sys.energy();
    e_max = std::max(e_max, e.mechanical() - mg * 0.625);
    v_max = std::max(v_max, sys.velocity(0).norm());
  }
  const double e_rock = sys.energy().mechanical() - mg * 0.625;
  // Rocking and not settling: it still moves at > 10 x the rest speed.
  EXPECT_GT(v_max, 10.0 * 0.01 * std::sqrt(9.81 * 1.0));
  // No energy injection (a seam or curvature term that pumps the rocking would show as a gain):
  // 1e-3 of the rocking energy covers the elastic energy's step-to-step noise (overlap ~3e-3 m).
  EXPECT_LT(e_max, e_rock0 * (1.0 + 1e-3));
  // And almost no loss: the law dissipates < 2 % of it in 10 s (measured 0.5 %): this grain does
  // not stop in any simulated time a deposition can afford, so the rest criterion must leave it out.
  EXPECT_GT(e_rock, 0.98 * e_rock0);
}

/// tests/dem/test_rest.cpp's bed (41 touching spheres of r = 5 mm in a periodic 14 d box, floor
/// only), here with `rockers` half-domes of r = 5 mm on the floor at x = 9.5 d, tilted 0.2 rad.
struct RockerBed {
  Packing packing;
  DemBoundary boundary;
  std::size_t first_rocker = 0;
};

constexpr double kR = 0.005;

RockerBed rocker_bed(int rockers) {
  const double d = 2.0 * kR;
  test::SmallBed bed = test::two_layer_sphere_bed(kR);
  RockerBed b{std::move(bed.packing), std::move(bed.boundary)};
  b.first_rocker = b.packing.size();
  const PolyEllipsoid dome = make_preset_shape("half-dome", kR);
  // y = 1.5, 4.5, 7.5, 10.5 d: 3 d apart (rocking moves a centroid by ~0.5 r) and >= 3.5 d from
  // the bed's periodic images.
  for (int k = 0; k < rockers; ++k)
    b.packing.add(std::int64_t(b.first_rocker) + k, "half-dome", dome,
                  tilted_half_dome(dome, 0.2, 9.5 * d, (1.5 + 3.0 * k) * d));
  return b;
}

DemScene rocker_scene() {
  DemScene s = test::bare_scene(true, true, true, true);
  s.material.friction = s.material.wall_friction = 0.5;
  s.rest.max_time = 2.0;  // ~90 sqrt(r/g); the bed itself is quiet after a few sqrt(r/g)
  return s;
}

TEST(DemRestRocking, RockingFlatGrainsOnTheFloorEndAsFloorRattlers) {
  // 44 grains allow 1 rattler by the 2 % bound; 3 half-domes rock on the floor for ever. Before
  // the floor-rattler class this bed ran to the cap (as the study's half-dome beds did); the
  // floor layer has 28 grains, so floor(0.25 x 28) = 7 floor rattlers may be left out.
  const RockerBed b = rocker_bed(3);
  RestOutcome out;
  const DepositionResult r = run_deposition(rocker_scene(), b.packing, b.boundary, DepositionObserver{}, out);
  ASSERT_TRUE(r.settled) << out.reason << " after " << r.simulated_time << " s";
  EXPECT_EQ(out.reason, "rest_with_rattlers");
  EXPECT_EQ(out.rattlers_allowed, 1u);
  EXPECT_EQ(out.floor_rattlers_allowed, 7u);
  EXPECT_EQ(out.rattlers, 3u);
  EXPECT_EQ(out.floor_rattlers, 3u);
  // Bounded: settling plus the window, far below the cap.
  EXPECT_LT(r.simulated_time, 0.5);
  // The three rockers are still rocking (and nothing else moves), each touching the floor only.
  ASSERT_EQ(out.moving, 3u);
  for (const MovingGrain& m : out.moving_grains) {
    EXPECT_GE(m.id, std::int64_t(b.first_rocker));
    EXPECT_TRUE(m.on_floor);
    EXPECT_EQ(m.particle_contacts, 0);
  }
}

TEST(DemRestRocking, MoreFloorRattlersThanTheirBoundKeepTheRunGoing) {
  // The same bed with floor_rattler_fraction = 0.05: floor(0.05 x 28) = 1 < 3 rockers, and the 2 %
  // bound allows 1: the run goes to the cap. The class is a bound, not a loophole.
  const RockerBed b = rocker_bed(3);
  DemScene s = rocker_scene();
  s.rest.max_time = 0.4;  // > 3 windows after the bed's settling
  s.rest.floor_rattler_fraction = 0.05;
  RestOutcome out;
  const DepositionResult r = run_deposition(s, b.packing, b.boundary, DepositionObserver{}, out);
  EXPECT_FALSE(r.settled);
  EXPECT_EQ(out.reason, "max_time");
  EXPECT_EQ(out.moving, 3u);
}

TEST(DemRestRocking, OneRockerNeedsNoFloorClass) {
  // A single rocker is within the 2 % bound (1 of 42): at rest with or without the class, as
  // before it existed (the class never makes the criterion stricter).
  const RockerBed b = rocker_bed(1);
  for (double fraction : {0.0, 0.25}) {
    DemScene s = rocker_scene();
    s.rest.floor_rattler_fraction = fraction;
    RestOutcome out;
    const DepositionResult r = run_deposition(s, b.packing, b.boundary, DepositionObserver{}, out);
    ASSERT_TRUE(r.settled) << "fraction " << fraction << ": " << out.reason;
    EXPECT_EQ(out.rattlers, 1u);
    EXPECT_LT(r.simulated_time, 0.5);
  }
}

}  // namespace
}  // namespace grainpack
