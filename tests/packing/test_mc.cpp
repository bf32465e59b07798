// The Monte Carlo packer: the formulas of one sweep in closed form, overlap removal, the packing
// fraction of monodisperse spheres in the random-close-packing range with the final overlaps
// re-checked by an independent contact method (libccd), polydispersity, presets, determinism.
#include "grainpack/geometry/contact.hpp"
#include "grainpack/geometry/neighbour_search.hpp"
#include "grainpack/packing/mc.hpp"
#include "mc_test_util.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstring>
#include <random>
#include <string>

using namespace grainpack;

namespace {

Packing spheres_in_box(const std::vector<std::pair<Eigen::Vector3d, double>>& balls, double L) {
  Packing p;
  std::int64_t id = 0;
  for (const auto& [x, r] : balls) p.add(id++, "sphere", PolyEllipsoid::sphere(r), Pose(x, Eigen::Quaterniond::Identity()));
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(L));
  return p;
}

McOptions one_sweep() {
  McOptions o;
  o.max_sweeps = 1;  // sweep 0 moves, sweep 1 only measures
  o.progress = nullptr;
  return o;
}

// Overlaps of the final state recomputed with libccd GJK+EPA (independent of the analytic solver).
struct Recheck {
  double sum = 0.0;
  double mean = 0.0;
  double max = 0.0;
  std::size_t pairs = 0;
};
Recheck recheck_with_libccd(const Packing& p) {
  auto search = make_cell_hierarchy_search();
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  for (std::size_t i = 0; i < p.size(); ++i) {
    centres.push_back(p.poses[i].position);
    radii.push_back(p.shapes[i].bounding_radius());
  }
  search->build(centres, radii, p.domain, 0.0);
  std::vector<CandidatePair> pairs;
  search->candidate_pairs(pairs);
  ContactOptions opt;
  opt.method = ContactMethod::libccd_gjk_epa;
  opt.libccd_relative_tolerance = 1e-10;
  Recheck out;
  double sum = 0.0;
  for (const auto& c : pairs) {
    Pose pj = p.poses[c.j];
    pj.position += c.shift;
    const ContactResult r = contact_libccd(p.shapes[c.i], p.poses[c.i], p.shapes[c.j], pj, opt);
    if (!r.overlap || r.penetration <= 0.0) continue;
    const double rel = relative_overlap(r.penetration, p.shapes[c.i].equivalent_radius(), p.shapes[c.j].equivalent_radius());
    sum += rel;
    out.max = std::max(out.max, rel);
    ++out.pairs;
  }
  out.sum = sum;
  out.mean = out.pairs ? sum / static_cast<double>(out.pairs) : 0.0;
  return out;
}

}  // namespace

TEST(McSweep, TwoSpheresSpecMassSplit) {
  // r_i = 1, r_j = 0.5, centres 1.2 apart: P = 0.3, Delta_ij = -0.3 x (from i's witness to j's).
  Packing p = spheres_in_box({{{5, 5, 5}, 1.0}, {{6.2, 5, 5}, 0.5}}, 20.0);
  const McResult r = run_mc(p, one_sweep());
  EXPECT_EQ(r.sweeps, 1);
  // Eq. 3 as written: i moves m_i/(m_i+m_j) = 8/9 of Delta, j moves 1/9 of -Delta.
  EXPECT_NEAR(p.poses[0].position.x(), 5.0 - 0.3 * 8.0 / 9.0, 1e-14);
  EXPECT_NEAR(p.poses[1].position.x(), 6.2 + 0.3 * 1.0 / 9.0, 1e-14);
  EXPECT_NEAR(p.poses[0].position.y(), 5.0, 1e-14);
  // The two moves add up to Delta: the pair touches exactly.
  EXPECT_NEAR(p.poses[1].position.x() - p.poses[0].position.x(), 1.5, 1e-14);
  EXPECT_TRUE(r.converged);
}

TEST(McSweep, TwoSpheresCentreOfMassSplit) {
  Packing p = spheres_in_box({{{5, 5, 5}, 1.0}, {{6.2, 5, 5}, 0.5}}, 20.0);
  McOptions o = one_sweep();
  o.mass_split = McMassSplit::centre_of_mass;
  const Eigen::Vector3d com0 = (8.0 * p.poses[0].position + 1.0 * p.poses[1].position) / 9.0;
  run_mc(p, o);
  EXPECT_NEAR(p.poses[0].position.x(), 5.0 - 0.3 / 9.0, 1e-14);
  EXPECT_NEAR(p.poses[1].position.x(), 6.2 + 0.3 * 8.0 / 9.0, 1e-14);
  const Eigen::Vector3d com1 = (8.0 * p.poses[0].position + 1.0 * p.poses[1].position) / 9.0;
  EXPECT_LT((com1 - com0).norm(), 1e-14);  // the point of this split
}

TEST(McSweep, ClosedFormWhateverTheMemoryOrder) {
  // The packer works on the particles in Morton order; here particle 0 is the one with the larger
  // x, so the internal order is the reverse of the packing order and the write-back must undo it.
  // Same pair as TwoSpheresSpecMassSplit with the indices swapped: P = 0.3 along x.
  Packing p = spheres_in_box({{{6.2, 5, 5}, 0.5}, {{5, 5, 5}, 1.0}}, 20.0);
  EXPECT_EQ(detail::morton_order(p), (std::vector<std::uint32_t>{1, 0}));
  const McResult r = run_mc(p, one_sweep());
  EXPECT_EQ(r.sweeps, 1);
  EXPECT_NEAR(p.poses[0].position.x(), 6.2 + 0.3 * 1.0 / 9.0, 1e-14);  // the light sphere: 1/9 of Delta
  EXPECT_NEAR(p.poses[1].position.x(), 5.0 - 0.3 * 8.0 / 9.0, 1e-14);  // the heavy one: 8/9 (Eq. 3 as written)
}

TEST(McInitial, MortonOrderOfCubeCorners) {
  // Corners of a cube listed in reverse Z-order: the key interleaves x (lowest bit), y, z, so the
  // order is by (z, y, x); corner k has (x, y, z) = bits of 7 - k.
  Packing p;
  for (int k = 0; k < 8; ++k) {
    const int c = 7 - k;
    p.add(k, "sphere", PolyEllipsoid::sphere(0.1),
          Pose(Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1), Eigen::Quaterniond::Identity()));
  }
  EXPECT_EQ(detail::morton_order(p), (std::vector<std::uint32_t>{7, 6, 5, 4, 3, 2, 1, 0}));
}

TEST(McSweep, SumVersusAverage) {
  // Equal spheres A - B - C on a line: B overlaps A by 0.2 and C by 0.1. With the 1/2 split,
  // B receives +0.1 (away from A) and -0.05 (away from C).
  auto chain = [] { return spheres_in_box({{{-1.8 + 10, 10, 10}, 1.0}, {{10, 10, 10}, 1.0}, {{11.9, 10, 10}, 1.0}}, 40.0); };
  Packing sum = chain();
  run_mc(sum, one_sweep());
  EXPECT_NEAR(sum.poses[1].position.x(), 10.0 + 0.1 - 0.05, 1e-14);
  Packing avg = chain();
  McOptions o = one_sweep();
  o.combine = McCombine::average;
  run_mc(avg, o);
  EXPECT_NEAR(avg.poses[1].position.x(), 10.0 + (0.1 - 0.05) / 2.0, 1e-14);
  // End particles have one contact each: the same move either way.
  EXPECT_NEAR(avg.poses[0].position.x(), sum.poses[0].position.x(), 1e-14);
  EXPECT_NEAR(sum.poses[0].position.x(), 10.0 - 1.8 - 0.1, 1e-14);
}

TEST(McSweep, PeriodicPairAcrossTheBoundary) {
  // The same pair as above, split by the periodic boundary at x = 0 / 20.
  Packing p = spheres_in_box({{{0.4, 5, 5}, 1.0}, {{19.2, 5, 5}, 1.0}}, 20.0);
  run_mc(p, one_sweep());
  // Separation 1.2, P = 0.8, each moves 0.4 apart through the boundary.
  EXPECT_NEAR(p.poses[0].position.x(), 0.8, 1e-13);
  EXPECT_NEAR(p.poses[1].position.x(), 18.8, 1e-13);
}

TEST(McRun, TwoSpheresToTolerance) {
  Packing p = spheres_in_box({{{5, 5, 5}, 1.0}, {{5.3, 5.4, 5.2}, 0.7}}, 12.0);
  McOptions o;
  o.mass_split = McMassSplit::centre_of_mass;
  const McResult r = run_mc(p, o);
  ASSERT_TRUE(r.converged) << r.stop_reason;
  const double dist = (p.poses[0].position - p.poses[1].position).norm();
  EXPECT_GE(dist, (1.7) * (1.0 - o.tolerance));
  EXPECT_LT(r.mean_overlap, o.tolerance);
}

TEST(McRun, TwoEllipsoidsToTolerance) {
  Packing p;
  p.add(0, "prolate", make_preset_shape("prolate", 1.0), Pose(Eigen::Vector3d(5, 5, 5), uniform_quaternion(0.1, 0.2, 0.3)));
  p.add(1, "prolate", make_preset_shape("prolate", 1.0), Pose(Eigen::Vector3d(5.8, 5.3, 5.1), uniform_quaternion(0.7, 0.4, 0.9)));
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(12.0));
  McOptions o;
  o.rotation = McRotation::normalised;
  const McResult r = run_mc(p, o);
  ASSERT_TRUE(r.converged) << r.stop_reason;
  // Independent check: libccd finds no overlap above the tolerance.
  const Recheck c = recheck_with_libccd(p);
  EXPECT_LT(c.max, 2 * o.tolerance);  // the max of one pair equals its mean; 2x for solver noise
}

TEST(McRun, MonodisperseSpheresRandomClosePacking) {
  // N = 2000 (the minimum); periodic; the spec's defaults.
  const Packing a = mc_test::assembly("sphere", 2000, 0.0, 7);
  McOptions o;
  o.seed = 3;
  o.threads = 1;  // ctest runs suites side by side; results do not depend on it (determinism test)
  Packing out;
  const McResult r = pack_mc(a, o, out);
  ASSERT_TRUE(r.converged) << r.stop_reason;
  // Random close packing of monodisperse spheres: 0.64 +- 0.02 (Berryman 1983, ALGORITHMS §6.1).
  EXPECT_GT(r.phi, 0.62);
  EXPECT_LT(r.phi, 0.66);
  const Recheck c = recheck_with_libccd(out);
  EXPECT_LT(c.mean, o.tolerance);
  // libccd's EPA depth error behaves like the square root of its tolerance (ECOSYSTEM §2): ~1e-5
  // of the size per pair at 1e-10, and pairs shallower than that are reported as touching and
  // drop out of its count. So the sums agree to 1e-5 per pair and the maxima to 1e-5.
  EXPECT_NEAR(c.sum, r.mean_overlap * static_cast<double>(r.overlapping_pairs),
              1e-5 * static_cast<double>(r.overlapping_pairs));
  EXPECT_NEAR(c.max, r.max_overlap, 1e-5);
  EXPECT_LE(static_cast<std::int64_t>(c.pairs), r.overlapping_pairs);
}

TEST(McRun, LogNormalPacksDenserThanMonodisperse) {
  McOptions o;
  o.seed = 5;
  // The centre-of-mass split: with Eq. 3 as written the big particles are pushed hardest and the
  // log-normal set ends *looser* than the monodisperse one (measured in docs/mc.md).
  o.mass_split = McMassSplit::centre_of_mass;
  o.threads = 1;
  Packing mono, poly;
  const McResult rm = pack_mc(mc_test::assembly("sphere", 1000, 0.0, 1), o, mono);
  const McResult rp = pack_mc(mc_test::assembly("sphere", 1000, 0.25, 1), o, poly);
  ASSERT_TRUE(rm.converged && rp.converged);
  // Polydispersity delta = 0.25 raises phi_RCP by ~0.015 (Desmond & Weeks 2014; ALGORITHMS §6.1).
  EXPECT_GT(rp.phi, rm.phi + 0.005);
}

TEST(McRun, DeterministicForSeedAndThreads) {
  const Packing a = mc_test::assembly("prolate", 60, 0.25, 2);
  McOptions o;
  o.seed = 11;
  o.tolerance = 1e-3;  // enough sweeps (hundreds) for any order dependence to show
  o.rotation = McRotation::normalised;
  o.threads = 2;
  Packing x, y, z;
  const McResult rx = pack_mc(a, o, x);
  const McResult ry = pack_mc(a, o, y);
  o.threads = 1;
  const McResult rz = pack_mc(a, o, z);
  EXPECT_EQ(rx.sweeps, ry.sweeps);
  EXPECT_EQ(rx.sweeps, rz.sweeps);
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Bitwise: memcmp of the doubles.
    EXPECT_EQ(0, std::memcmp(x.poses[i].position.data(), y.poses[i].position.data(), 3 * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(x.poses[i].position.data(), z.poses[i].position.data(), 3 * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(x.poses[i].orientation.coeffs().data(), z.poses[i].orientation.coeffs().data(),
                             4 * sizeof(double)));
  }
  EXPECT_EQ(0, std::memcmp(&rx.phi, &rz.phi, sizeof(double)));
}

TEST(McInitial, DomainFromEquationOneAndUniformOrientations) {
  const Packing a = mc_test::assembly("carrot", 4000, 0.25, 9);
  McOptions o;
  const Packing s = make_mc_initial_state(a, o);
  const double L0 = std::cbrt(a.solid_volume() / 0.86);
  EXPECT_NEAR(s.domain.lengths().x(), L0, 1e-12 * L0);
  EXPECT_NEAR(packing_fraction(s), 0.86, 1e-12);
  // Uniform on SO(3): the body x axis is uniform on the sphere, so its world z component has
  // mean 0 and mean square 1/3 (standard errors ~0.009 and ~0.005 at N = 4000; bounds at ~4 sigma).
  double m1 = 0, m2 = 0;
  for (const auto& pose : s.poses) {
    const double z = pose.direction_to_world(Eigen::Vector3d::UnitX()).z();
    m1 += z;
    m2 += z * z;
  }
  m1 /= 4000;
  m2 /= 4000;
  EXPECT_NEAR(m1, 0.0, 0.04);
  EXPECT_NEAR(m2, 1.0 / 3.0, 0.02);
}

TEST(McRun, EveryPresetConvergesWithTheSpecDefaults) {
  for (const auto& preset : shape_presets()) {
    SCOPED_TRACE(preset.name);
    const Packing a = mc_test::assembly(preset.name, 80, 0.25, 4);
    McOptions o;  // Eq. 3 split, sum, rotation as written, tolerance 1e-4
    o.seed = 2;
    o.threads = 1;
    o.max_sweeps = 50000;
    Packing out;
    const McResult r = pack_mc(a, o, out);
    EXPECT_TRUE(r.converged) << r.stop_reason;
    EXPECT_LT(r.mean_overlap, o.tolerance);
    EXPECT_EQ(r.contact_counters.failures, 0u);
    // Random packings of these shapes lie between random loose and the densest ellipsoid
    // packings (0.55 ... 0.74); a broken sweep ends far outside.
    EXPECT_GT(r.phi, 0.55);
    EXPECT_LT(r.phi, 0.76);
  }
}

TEST(McRun, ContainerWallsAreHardConstraints) {
  const Packing a = mc_test::assembly("sphere", 200, 0.25, 6);
  McOptions o;
  o.boundary = McBoundary::container;
  o.mass_split = McMassSplit::centre_of_mass;
  Packing out;
  const McResult r = pack_mc(a, o, out);
  ASSERT_TRUE(r.converged) << r.stop_reason;
  // No particle pokes through the floor or a side wall by more than the tolerance of its radius.
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double rad = out.shapes[i].semi_axes()[0];
    const Eigen::Vector3d& x = out.poses[i].position;
    const double slack = 2 * o.tolerance * rad;  // wall relative overlap is P / R_i < mean tol; 2x for the max
    EXPECT_GE(x.z() - rad, out.domain.lower.z() - 10 * slack);
    EXPECT_GE(x.x() - rad, out.domain.lower.x() - 10 * slack);
    EXPECT_LE(x.x() + rad, out.domain.upper.x() + 10 * slack);
    EXPECT_GE(x.y() - rad, out.domain.lower.y() - 10 * slack);
    EXPECT_LE(x.y() + rad, out.domain.upper.y() + 10 * slack);
  }
}

TEST(McRejection, NeverRejectsAnOverlappingPair) {
  // The separating-axis rejection that run_mc tries before the narrow phase, against the narrow
  // phase itself (the unrejected path) and libccd GJK+EPA (independent) on random poses of every
  // preset pair, centroid distances from deep overlap to just beyond the bounding spheres. The
  // previous normal is either a random direction or the solver's normal of a nearby pose (what
  // run_mc hands it: the last sweep's normal).
  std::mt19937_64 rng(77);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  auto unit = [&] {
    const Eigen::Vector3d v(u() - 0.5, u() - 0.5, u() - 0.5);
    return v.norm() > 1e-3 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::UnitX();
  };
  ContactOptions analytic;
  analytic.relative_tolerance = 1e-12;
  ContactOptions ccd;
  ccd.method = ContactMethod::libccd_gjk_epa;
  ccd.libccd_relative_tolerance = 1e-10;
  std::size_t rejected = 0, apart = 0, apart_rejected_with_own_normal = 0, tried = 0, pairs = 0;
  for (const auto& pa : shape_presets()) {
    for (const auto& pb : shape_presets()) {
      if (pa.name == std::string("sphere") && pb.name == std::string("sphere")) continue;  // not tested by run_mc
      for (int t = 0; t < 400; ++t) {
        const PolyEllipsoid a = make_preset_shape(pa.name, 0.3 + 2.0 * u());
        const PolyEllipsoid b = make_preset_shape(pb.name, 0.3 + 2.0 * u());
        const Pose pose_a(Eigen::Vector3d(u(), u(), u()), uniform_quaternion(u(), u(), u()));
        const Eigen::Quaterniond qb = uniform_quaternion(u(), u(), u());
        const double reach = a.bounding_radius_about_centroid() + b.bounding_radius_about_centroid();
        const Eigen::Vector3d cb = pose_a.to_world(a.centroid()) + (0.3 + 0.75 * u()) * reach * unit();
        const Pose pose_b(cb - qb * b.centroid(), qb);
        // A nearby pose's normal: b displaced by up to 2 % of the reach, turned by up to ~0.02 rad.
        const Pose near_b(pose_b.position + 0.02 * u() * reach * unit(),
                          (Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * u(), unit())) * qb).normalized());
        const Eigen::Vector3d near_normal = contact_analytic(a, pose_a, b, near_b, analytic).normal;
        const Eigen::Vector3d random_normal = unit();
        const ContactResult exact = contact_analytic(a, pose_a, b, pose_b, analytic);
        ASSERT_NE(exact.status, ContactStatus::failed);
        const bool overlap = exact.overlap && exact.penetration > 0.0;
        ++pairs;
        for (const Eigen::Vector3d* prev : {static_cast<const Eigen::Vector3d*>(nullptr), &near_normal, &random_normal}) {
          ++tried;
          const int verdict = detail::separating_axis_test(a, pose_a, b, pose_b, prev);
          if (verdict == 0) continue;
          ++rejected;
          EXPECT_FALSE(overlap) << pa.name << "-" << pb.name << " verdict " << verdict << " P " << exact.penetration << "\n"
                                << format_contact_configuration(a, pose_a, b, pose_b);
          const ContactResult check = contact_libccd(a, pose_a, b, pose_b, ccd);
          EXPECT_FALSE(check.overlap && check.penetration > 0.0) << pa.name << "-" << pb.name;
        }
        if (!overlap) {
          ++apart;
          // The pair's own separating normal always separates it (P = -distance < 0): verdict 1,
          // unless the gap is within the 1e-13 rounding guard.
          if (detail::separating_axis_test(a, pose_a, b, pose_b, &exact.normal) == 1) ++apart_rejected_with_own_normal;
          else EXPECT_LT(-exact.penetration, 1e-12 * reach);
        }
      }
    }
  }
  // The test must exercise both outcomes: many rejections, and enough overlapping pairs.
  EXPECT_GT(rejected, tried / 10);
  EXPECT_GT(apart, pairs / 10);
  EXPECT_LT(apart, pairs * 9 / 10);
  EXPECT_GT(apart_rejected_with_own_normal, apart * 99 / 100);
}

TEST(McRejection, CentreLineDecidesTwoSpheresExactly) {
  // A sphere is its own bounding sphere: along the centre line the test separates iff the
  // distance exceeds r_a + r_b (by more than the 1e-13 guard). Non-sphere pairs only in run_mc,
  // but the test function accepts spheres and makes this closed form checkable.
  const PolyEllipsoid a = PolyEllipsoid::sphere(1.0), b = PolyEllipsoid::sphere(0.5);
  const Pose pa(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  for (double d : {1.4, 1.499999, 1.5 + 1e-9, 1.6, 3.0}) {
    const Pose pb(Eigen::Vector3d(0.0, d * 0.6, d * 0.8), uniform_quaternion(0.3, 0.6, 0.9));
    EXPECT_EQ(detail::separating_axis_test(a, pa, b, pb, nullptr), d > 1.5 ? 2 : 0) << d;
  }
}
