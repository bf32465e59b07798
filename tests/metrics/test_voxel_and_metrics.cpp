// Voxel packing fraction against the exact one, the .vdb round trip, and the all-metrics call.
#include "grainpack/metrics/metrics.hpp"

#include "lattices.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace grainpack;

TEST(Voxel, VoxelFractionCrossChecksTheExactOne) {
  // Randomly oriented poly-ellipsoids crossing the periodic faces.
  const Packing p = test::jittered_particles(PolyEllipsoid({0.45, 0.3, 0.3, 0.25, 0.25, 0.2}), 3, 1.0, 0.2, 21);
  const Region whole = Region::box(p.domain.lower, p.domain.upper);
  const Region part = Region::box({0.3, 0.2, 0.1}, {2.6, 2.4, 1.7});
  for (const Region& r : {whole, part}) {
    const double exact = packing_fraction(p, r).packing_fraction;
    VoxelOptions o;
    o.voxel_size = 0.2 / 8.0;  // a_min / 8
    const VoxelPackingFraction v = voxel_packing_fraction(p, r, o);
    // ECOSYSTEM §5 measured ~5e-5 relative at a_min/h = 8 with 4^3 sub-samples for one ellipsoid;
    // with 27 particles the errors partly cancel: 5e-4 relative is a safe bound.
    EXPECT_NEAR(v.packing_fraction, exact, 5e-4 * exact) << r.describe();
    EXPECT_GT(v.active_voxels, 0u);
  }
}

TEST(Voxel, VdbRoundTripKeepsTheVolume) {
  const Packing p = test::lattice_packing(test::Lattice::sc, 2, 1.0, 0.5);
  const auto file = std::filesystem::temp_directory_path() / "grainpack_metrics_test.vdb";
  std::vector<double> phi(p.size(), 0.52);
  VoxelOptions o;
  o.voxel_size = 0.05;
  const std::size_t active = write_voxel_fields(file, p, o, &phi);
  EXPECT_GT(active, 0u);
  const double v = read_voxel_occupancy_volume(file);
  EXPECT_NEAR(v, p.solid_volume(), 2e-3 * p.solid_volume());  // r/h = 10, 4^3 sub-samples
  std::filesystem::remove(file);
}

TEST(Metrics, AllMetricsOfAnFccCrystal) {
  const Packing p = test::lattice_packing(test::Lattice::fcc, 3);
  const PackingMetrics m = compute_metrics(p);
  EXPECT_NEAR(m.packing_fraction.packing_fraction, M_PI * std::sqrt(2.0) / 6.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.coordination.mean, 12.0);
  ASSERT_TRUE(m.local_packing_fraction.has_value());
  EXPECT_NEAR(m.local_packing_fraction->mean, M_PI * std::sqrt(2.0) / 6.0, 1e-12);
  EXPECT_NEAR(m.contact_fabric.anisotropy, 0.0, 1e-10);
  const nlohmann::json j = to_json(m, p);
  for (const char* key : {"packing_fraction", "coordination_number", "rdf", "fabric", "local_packing_fraction"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["coordination_number"].contains("mean"));
  EXPECT_TRUE(j["coordination_number"].contains("histogram"));
  EXPECT_EQ(j["rdf"]["r"].size(), j["rdf"]["g"].size());
  EXPECT_EQ(j["fabric"]["contact_normal"].size(), 3u);
  EXPECT_EQ(j["fabric"]["orientation"][0].size(), 3u);
  EXPECT_TRUE(j["fabric"].contains("anisotropy"));
  EXPECT_EQ(j["local_packing_fraction"]["per_particle"].size(), p.size());
  EXPECT_TRUE(j["local_packing_fraction"].contains("std"));
}
