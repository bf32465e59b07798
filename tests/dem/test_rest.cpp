// The rest criterion (DemRestCriterion, dem/include/grainpack/dem/rest.hpp): a bed with a free
// rolling grain ends by the rattler criterion in bounded simulated time (and never by the strict
// one); a bed still settling does not end early (phi at "rest" equals phi after extra simulated
// time); the new scene keys parse, round-trip and are validated.

#include "dem_test_util.hpp"

#include "grainpack/dem/rest.hpp"
#include "grainpack/geometry/json_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace grainpack {
namespace {

using Eigen::Vector3d;

constexpr double kR = 0.005;  // sphere radius, m (1 cm grains)

/// A hand-built bed on the floor of a periodic box (14 d x 14 d, floor only): a 5 x 5 square
/// layer of touching spheres in x, y in [0, 5 d] and a second layer of 4 x 4 in its hollows (each
/// on four spheres; held by friction mu = 0.5), plus one sphere on the floor at x = 9.5 d, far from
/// the bed and its periodic images (>= 4 d of clearance), which the test sets rolling along y.
struct RollerBed {
  Packing packing;
  DemBoundary boundary;
  std::size_t roller = 0;
};

RollerBed roller_bed() {
  const double d = 2.0 * kR;
  test::SmallBed bed = test::two_layer_sphere_bed(kR);
  RollerBed b{std::move(bed.packing), std::move(bed.boundary)};
  b.roller = b.packing.size();
  b.packing.add(std::int64_t(b.roller), "sphere", PolyEllipsoid::sphere(kR),
                Pose(Vector3d(9.5 * d, 2.5 * d, kR), Eigen::Quaterniond::Identity()));
  return b;
}

DemScene roller_scene(DemRestCriterion::Mode mode) {
  DemScene s = test::bare_scene(true, true, true, true);
  s.material.friction = s.material.wall_friction = 0.5;
  s.rest.mode = mode;
  s.rest.max_time = 2.0;  // ~90 sqrt(r/g): the bed itself is quiet after a few sqrt(r/g)
  return s;
}

/// The roller starts rolling without slip along +y at v0 = 0.2 sqrt(g r) (20 x the rest speed):
/// with Hertz-Mindlin + Coulomb and no rolling resistance nothing dissipates pure rolling, so it
/// never stops.
DepositionObserver rolling_start(std::size_t roller, double speed_ratio = 0.2) {
  DepositionObserver obs;
  obs.prepare = [roller, speed_ratio](DemSystem& sys) {
    const double v0 = speed_ratio * std::sqrt(9.81 * kR);
    sys.set_velocity(roller, Vector3d(0.0, v0, 0.0));
    sys.set_angular_velocity(roller, Vector3d(-v0 / kR, 0.0, 0.0));  // v + w x (-r e_z) = 0
  };
  return obs;
}

TEST(DemRest, FreeRollingGrainEndsByTheRattlerCriterionInBoundedTime) {
  const RollerBed b = roller_bed();
  RestOutcome out;
  const DepositionResult r =
      run_deposition(roller_scene(DemRestCriterion::Mode::rattlers), b.packing, b.boundary, rolling_start(b.roller), out);
  ASSERT_TRUE(r.settled) << out.reason << " after " << r.simulated_time << " s";
  EXPECT_EQ(out.reason, "rest_with_rattlers");
  // Bounded: the bed's settling (a few sqrt(r/g) = 0.023 s) plus the quiet window (5 sqrt(r/g)),
  // with a generous margin for the first contacts' oscillations; far below the 2 s cap.
  EXPECT_LT(r.simulated_time, 0.5);
  EXPECT_EQ(out.rattlers, 1u);
  ASSERT_EQ(out.moving, 1u);
  ASSERT_EQ(out.moving_grains.size(), 1u);
  const MovingGrain& m = out.moving_grains[0];
  EXPECT_EQ(m.id, b.packing.ids[b.roller]);
  EXPECT_EQ(m.particle_contacts, 0);
  EXPECT_EQ(m.wall_contacts, 1);
  EXPECT_TRUE(m.on_floor);
  // Still rolling at its initial speed (no rolling resistance): |v| r = |w| r within 1 %.
  const double v0 = 0.2 * std::sqrt(9.81 * kR);
  EXPECT_NEAR(m.speed, v0, 0.01 * v0);
  EXPECT_NEAR(m.spin * kR, m.speed, 0.01 * v0);
  const nlohmann::json j = rest_outcome_to_json(out);
  EXPECT_EQ(j.at("reason"), "rest_with_rattlers");
  EXPECT_EQ(j.at("moving_at_end"), 1);
  EXPECT_EQ(j.at("moving_grains").size(), 1u);
}

TEST(DemRest, FreeRollingGrainKeepsTheStrictCriterionFromEnding) {
  const RollerBed b = roller_bed();
  DemScene s = roller_scene(DemRestCriterion::Mode::all);
  s.rest.max_time = 0.5;
  RestOutcome out;
  const DepositionResult r = run_deposition(s, b.packing, b.boundary, rolling_start(b.roller), out);
  EXPECT_FALSE(r.settled);
  EXPECT_EQ(out.reason, "max_time");
  EXPECT_EQ(out.mode, "all");
  EXPECT_EQ(out.moving, 1u);
  EXPECT_GE(r.simulated_time, 0.5);
}

TEST(DemRest, SlowRollerBelowTheRestSpeedIsLeftOutByItsDrift) {
  // Rolling at 0.7 x the rest speed v_rest = 0.01 sqrt(g r) (s_i includes the spin:
  // sqrt(1.4) x 0.7 = 0.83 < 1), so it is never "moving"; but over the 5 sqrt(r/g) window it
  // rolls 0.035 r, beyond the 0.01 r drift bound: only the drift rule tells it from the bed.
  // With one contact (the floor) it is a rattler.
  const RollerBed b = roller_bed();
  RestOutcome out;
  const DepositionResult r = run_deposition(roller_scene(DemRestCriterion::Mode::rattlers), b.packing, b.boundary,
                                            rolling_start(b.roller, 0.007), out);
  ASSERT_TRUE(r.settled) << out.reason;
  EXPECT_EQ(out.reason, "rest_with_rattlers");
  EXPECT_EQ(out.rattlers, 1u);
  EXPECT_EQ(out.moving, 0u);  // below the rest speed throughout
  EXPECT_LT(r.simulated_time, 0.5);
}

TEST(DemRest, TwoFreeGrainsAreMoreThanTheRattlerBoundAllows) {
  // 42 grains allow max(floor(0.02 x 42), 1) = 1 rattler: a second roller keeps the run going.
  // (Both roll on the floor: with the floor-rattler class, floor(0.25 x 27) = 6 of them would be
  // left out, so it is switched off here; test_rest_rocking.cpp tests that class.)
  RollerBed b = roller_bed();
  const std::size_t second = b.packing.size();
  b.packing.add(1000, "sphere", PolyEllipsoid::sphere(kR),
                Pose(Vector3d(9.5 * 2 * kR, 9.5 * 2 * kR, kR), Eigen::Quaterniond::Identity()));
  DemScene s = roller_scene(DemRestCriterion::Mode::rattlers);
  s.rest.max_time = 0.5;
  s.rest.floor_rattler_fraction = 0.0;
  DepositionObserver obs = rolling_start(b.roller);
  obs.prepare = [first = b.roller, second](DemSystem& sys) {
    const double v0 = 0.2 * std::sqrt(9.81 * kR);
    for (std::size_t i : {first, second}) {
      sys.set_velocity(i, Vector3d(0.0, v0, 0.0));
      sys.set_angular_velocity(i, Vector3d(-v0 / kR, 0.0, 0.0));
    }
  };
  RestOutcome out;
  const DepositionResult r = run_deposition(s, b.packing, b.boundary, obs, out);
  EXPECT_FALSE(r.settled);
  EXPECT_EQ(out.reason, "max_time");
  EXPECT_EQ(out.rattlers_allowed, 1u);
  EXPECT_EQ(out.moving, 2u);
}

/// Packing fraction of a periodic sphere bed in the slab [lo, hi] (exact sphere-slab volumes).
double slab_fraction(const Packing& p, double width, double lo, double hi) {
  double v = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    v += test::sphere_slab_volume(p.shapes[i].max_semi_axis(), p.poses[i].position.z(), lo, hi);
  return v / (width * width * (hi - lo));
}

TEST(DemRest, SettlingBedDoesNotEndEarly) {
  // A random frictional deposition (300 monodisperse spheres, periodic 6 d box): phi of the
  // central slab when the default criterion says "at rest" and after 1 s (44 sqrt(r/g)) more.
  DemScene s = test::bare_scene(true, true, true, true);
  s.material.friction = s.material.wall_friction = 0.5;
  s.assembly.shape_name = "sphere";
  s.assembly.count = 300;
  s.assembly.sizes.kind = SizeDistribution::Kind::constant;
  s.assembly.sizes.constant = kR;
  s.assembly.seed = 11;
  s.container.periodic_sides = true;
  s.container.width = 0.06;
  s.placement.column_fraction = 0.3;
  s.rest.max_time = 4.0;
  Packing at_rest;
  DepositionObserver obs;
  obs.run_on = 1.0;
  obs.check = [&](const RestCheck& ck, const DemSystem& sys) {
    if (ck.rest_reached) at_rest = sys.packing();
  };
  const Packing assembly = make_assembly(s.assembly);
  const DemBoundary boundary = make_dem_boundary(s, assembly);
  const Packing column = place_in_column(assembly, s, boundary, s.assembly.seed);
  RestOutcome out;
  const DepositionResult r = run_deposition(s, column, boundary, obs, out);
  ASSERT_TRUE(r.settled) << out.reason;
  ASSERT_EQ(at_rest.size(), column.size());
  EXPECT_GE(r.simulated_time, out.rest_time + out.window + 1.0 - 1e-9);
  double top = 0.0;
  for (const auto& p : at_rest.poses) top = std::max(top, p.position.z());
  const double d = 2.0 * kR, lo = 3.0 * d, hi = top - 2.0 * d;
  ASSERT_GT(hi - lo, 2.0 * d);
  const double phi_rest = slab_fraction(at_rest, 0.06, lo, hi);
  const double phi_later = slab_fraction(r.packing, 0.06, lo, hi);
  // 1e-3: the brief's bound for "the structure no longer changes"; a bed declared at rest while
  // still compacting changes phi by ~1e-2 (the settling from the strict criterion's view).
  EXPECT_NEAR(phi_rest, phi_later, 1e-3);
  // And no grain of the bed moved by more than the drift bound meanwhile (rattlers aside).
  std::size_t drifted = 0;
  for (std::size_t i = 0; i < r.packing.size(); ++i)
    drifted += (r.packing.poses[i].position - at_rest.poses[i].position).norm() > 0.01 * kR ? 1 : 0;
  EXPECT_LE(drifted, out.rattlers_allowed);
  std::cout << "rest at " << out.rest_time << " s (" << out.reason << ", rattlers " << out.rattlers
            << "), phi " << phi_rest << " -> " << phi_later << " after 1 s more, drifted " << drifted << "\n";
}

TEST(DemRest, OutcomeOfASmallDepositionIsReported) {
  // 24 spheres (fewer than 20 would allow no rattler): the scene's own assembly and placement.
  DemScene s = test::bare_scene(true, true, true, true);
  s.assembly.shape_name = "sphere";
  s.assembly.count = 24;
  s.assembly.sizes.kind = SizeDistribution::Kind::constant;
  s.assembly.sizes.constant = 0.01;
  s.assembly.seed = 5;
  s.rest.max_time = 3.0;
  RestOutcome out;
  const DepositionResult r = run_deposition(s, DepositionObserver{}, out);
  ASSERT_TRUE(r.settled);
  EXPECT_EQ(out.reason, "rest_with_rattlers");
  EXPECT_EQ(out.mode, "rattlers");
  EXPECT_EQ(out.rattlers_allowed, 1u);  // max(floor(0.02 x 24), 1)
  EXPECT_DOUBLE_EQ(r.rest_time, out.rest_time);
  // The run ends one window after rest_time (to a check interval).
  EXPECT_NEAR(out.end_time - out.rest_time, out.window, s.rest.check_interval + 1e-9);
  EXPECT_NEAR(out.speed_threshold, 0.01 * std::sqrt(9.81 * 0.01), 1e-12);
  const nlohmann::json j = rest_outcome_to_json(out);
  for (const char* key : {"reason", "mode", "rest_time", "end_time", "window_s", "rattlers", "moving_at_end",
                          "moving_grains", "drift_over_r"})
    EXPECT_TRUE(j.contains(key)) << key;
}

TEST(DemRest, SceneKeysRoundTripAndAreValidated) {
  const auto dir = std::filesystem::temp_directory_path() / "grainpack_dem_rest_scene_test";
  std::filesystem::create_directories(dir);
  DemScene s = test::bare_scene(true, true, true, true);
  s.rest.mode = DemRestCriterion::Mode::all;
  s.rest.rattler_contacts = 3;
  s.rest.rattler_fraction = 0.005;
  s.rest.window = 7.5;
  s.rest.displacement_ratio = 0.02;
  s.rest.floor_rattler_fraction = 0.1;
  std::ofstream(dir / "a.json") << dem_scene_to_json(s).dump(1);
  const DemScene back = read_dem_scene(dir / "a.json");
  EXPECT_EQ(back.rest.mode, DemRestCriterion::Mode::all);
  EXPECT_EQ(back.rest.rattler_contacts, 3);
  EXPECT_EQ(back.rest.rattler_fraction, 0.005);
  EXPECT_EQ(back.rest.window, 7.5);
  EXPECT_EQ(back.rest.displacement_ratio, 0.02);
  EXPECT_EQ(back.rest.floor_rattler_fraction, 0.1);
  EXPECT_EQ(DemScene{}.rest.mode, DemRestCriterion::Mode::rattlers);  // the default
  nlohmann::json j = dem_scene_to_json(s);
  j["rest"]["mode"] = "some";
  std::ofstream(dir / "b.json") << j.dump(1);
  try {
    (void)read_dem_scene(dir / "b.json");
    FAIL() << "unknown rest.mode accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mode"), std::string::npos) << e.what();
  }
  j["rest"]["mode"] = "rattlers";
  j["rest"]["rattler_fraction"] = 0.5;
  std::ofstream(dir / "c.json") << j.dump(1);
  try {
    (void)read_dem_scene(dir / "c.json");
    FAIL() << "rattler_fraction 0.5 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rattler_fraction"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace grainpack
