// The default measurement region of compute_metrics: a band of 2 mean diameters removed next to
// walls and the bed top, narrowed for small beds so the statistics rest on at least
// min_region_particles centroids. Counts are exact for a simple-cubic stack in a box container.
#include "grainpack/metrics/metrics.hpp"

#include "lattices.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

using namespace grainpack;

namespace {

// n^3 spheres of diameter d = 0.9 on a simple-cubic lattice of spacing 1 at centres 0.6 + i, in a
// box container [0, n + 0.2]^2 (floor at z = 0, open top); the bed top is n + 0.05. The default
// band is 2 d = 1.8, tried in steps of d / 4 = 0.225; no centre lies on a boundary of any band tried.
Packing sc_stack(int n) {
  Packing p = test::lattice_packing(test::Lattice::sc, n, 1.0, 0.6);
  for (auto& s : p.shapes) s = PolyEllipsoid::sphere(0.45);
  p.domain = Domain{};
  p.domain.kind = Domain::Kind::box_container;
  p.domain.upper = Eigen::Vector3d(n + 0.2, n + 0.2, n + 5.0);
  return p;
}

MetricsOptions no_voronoi() {
  MetricsOptions o;
  o.compute_voronoi = false;
  return o;
}

}  // namespace

TEST(MetricsRegion, SmallBedNarrowsTheWallBandToKeepFiftyParticles) {
  const Packing p = sc_stack(6);  // 216 spheres
  const PackingMetrics m = compute_metrics(p, no_voronoi());
  EXPECT_NEAR(m.mean_diameter, 0.9, 1e-12);
  // Band 1.8: x, y in [1.8, 4.4] hold centres 2.6, 3.6; z in [1.8, 4.25] the same: 2^3 = 8.
  EXPECT_EQ(m.particles_in_default_region, 8u);
  // Band 1.575: x, y keep 1.6 ... 4.6 (4 each), z in [1.575, 4.475] keeps 3: 48 < 50, rejected.
  // Band 1.35 (1.5 d): z in [1.35, 4.7] keeps 4: 4^3 = 64 >= 50.
  EXPECT_NEAR(m.wall_band, 1.35, 1e-12);
  EXPECT_EQ(m.particles_in_region, 64u);
  // One note states the narrowing (the 6-layer bed is also too thin for g(r) to 3 diameters,
  // which adds its own note).
  const auto note = std::find_if(m.notes.begin(), m.notes.end(),
                                 [](const std::string& n) { return n.find("wall band") != std::string::npos; });
  ASSERT_NE(note, m.notes.end());
  EXPECT_NE(note->find("leaves 8 particles"), std::string::npos) << *note;
  EXPECT_NE(note->find("1.5 mean diameters (64 particles)"), std::string::npos) << *note;
  const nlohmann::json j = to_json(m, p);
  EXPECT_EQ(j["particles_in_default_region"].get<std::size_t>(), 8u);
  EXPECT_NEAR(j["wall_band_diameters"].get<double>(), 1.5, 1e-12);
}

TEST(MetricsRegion, LargeBedKeepsTheDefaultBandAndAnExplicitBandIsKept) {
  MetricsOptions o = no_voronoi();
  // Band 1.8: x, y in [1.8, 8.4] and z in [1.8, 8.25] keep centres 2.6 ... 7.6: 6^3 = 216.
  const PackingMetrics m = compute_metrics(sc_stack(10), o);
  EXPECT_NEAR(m.wall_band, 1.8, 1e-12);
  EXPECT_EQ(m.particles_in_region, 216u);
  EXPECT_EQ(m.particles_in_default_region, 216u);
  EXPECT_TRUE(std::none_of(m.notes.begin(), m.notes.end(),
                           [](const std::string& n) { return n.find("wall band") != std::string::npos; }));

  // An explicit band is the caller's choice: never narrowed, even if it leaves few particles.
  o.wall_band = 1.8;
  const PackingMetrics small = compute_metrics(sc_stack(6), o);
  EXPECT_DOUBLE_EQ(small.wall_band, 1.8);
  EXPECT_EQ(small.particles_in_region, 8u);
}

TEST(MetricsRegion, PeriodicPackingUsesTheWholeBox) {
  const PackingMetrics m = compute_metrics(test::lattice_packing(test::Lattice::fcc, 2), no_voronoi());
  EXPECT_DOUBLE_EQ(m.wall_band, 0.0);
  EXPECT_EQ(m.particles_in_region, 32u);
  EXPECT_EQ(m.particles_in_default_region, 32u);
  EXPECT_TRUE(m.notes.empty());
}

TEST(MetricsRegion, StretchedFccOfEllipsoidsKeepsTwelveTouchingNeighbours) {
  // The benchmark's dense non-sphere packing (a linear map of touching FCC spheres) is a
  // known-answer case too: every prolate spheroid 2:1:1 touches its 12 FCC neighbours, and the
  // packing fraction is the FCC value pi sqrt(2) / 6.
  test::LatticeOptions lo;
  lo.stretch = Eigen::Vector3d(2.0, 1.0, 1.0);
  const Packing p = test::lattice_packing(test::Lattice::fcc, 2, lo);
  const PackingMetrics m = compute_metrics(p, no_voronoi());
  // Particles cut by the periodic faces are integrated to 1e-9 of their volume each (the default
  // cubature tolerance); 1e-8 bounds the sum over the 32 bodies.
  EXPECT_NEAR(m.packing_fraction.packing_fraction, M_PI * std::sqrt(2.0) / 6.0, 1e-8);
  EXPECT_DOUBLE_EQ(m.coordination.mean, 12.0);
}

TEST(MetricsRegion, PeriodicBoxCountsAParticleWhoseCentroidIsAcrossAFace) {
  // A carrot (1, 0.4, 0.4, 0.4, 0.4, 0.4) has its centroid 3/8 (a1+ - a1-) = 0.225 from its
  // geometric centre along its long half. Turned by 180 degrees about z with the centre at
  // x = 0.1, the centroid sits at x = -0.125: outside [0, L) but inside the periodic box.
  Packing p;
  const PolyEllipsoid carrot({1.0, 0.4, 0.4, 0.4, 0.4, 0.4});
  const Eigen::Quaterniond flip(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  p.add(0, "carrot", carrot, Pose(Eigen::Vector3d(0.1, 2.0, 2.0), flip));
  p.add(1, "carrot", carrot, Pose(Eigen::Vector3d(2.5, 2.0, 2.0), Eigen::Quaterniond::Identity()));
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(4.0));
  ASSERT_LT(p.world_centroid(0).x(), 0.0);
  const PackingMetrics m = compute_metrics(p, no_voronoi());
  EXPECT_EQ(m.particles_in_region, 2u);
}
