// ALGORITHMS validation case 12 end to end: `grainpack pack mc` packs 2000 equal frictionless
// spheres in a periodic cube, `grainpack analyze` measures them. Two independent programs: the
// packer (packing/) and the metrics (contacts from the true signed distance, recursive rattler
// removal, g(r)). The growth rate is kappa = 0.02: Z without rattlers rises with falling kappa
// (Jodrey-Tory: Z -> 6 only as the contraction rate -> 0), and docs/metrics.md "MC packings"
// measures Z_nr(1e-3) = 5.50-5.52 at the study's kappa = 0.05 (the lower edge of the case's 5.5-6.5)
// but 5.82-5.84 at kappa = 0.02 (three seeds, N = 2000), so the range below is asserted where the
// packer reaches it with a margin of 0.3 (the seed-to-seed sd is 0.01). One MC thread: the result
// does not depend on the thread count, and OpenMP's spinning threads cost ~8x the CPU time on a
// busy 2-core machine (3.5 s CPU for the packing with one thread).
#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using grainpack::test::run_cli;

namespace {

const grainpack::test::ScratchDirectory scratch_root("grainpack_test_cli_mc_spheres");

// Position of the largest g in [lo, hi] (bin centres).
double peak(const nlohmann::json& x, const nlohmann::json& g, double lo, double hi) {
  double best = -1.0, at = 0.0;
  for (std::size_t b = 0; b < x.size(); ++b) {
    const double xb = x[b].get<double>(), gb = g[b].get<double>();
    if (xb >= lo && xb <= hi && gb > best) {
      best = gb;
      at = xb;
    }
  }
  return at;
}

double g_at(const nlohmann::json& x, const nlohmann::json& g, double where) {
  std::size_t best = 0;
  for (std::size_t b = 0; b < x.size(); ++b)
    if (std::abs(x[b].get<double>() - where) < std::abs(x[best].get<double>() - where)) best = b;
  return g[best].get<double>();
}

}  // namespace

TEST(CliMcSpheres, MonodisperseRandomCloseCase12CoordinationAndRdf) {
  if (!fs::exists(GRAINPACK_CLI)) GTEST_FAIL() << "CLI not built: " << GRAINPACK_CLI;
  const fs::path dir = scratch_root.path() / "case12";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream s(dir / "scene.json");
    s << R"({"name": "case-12", "assembly": {"shape": "sphere", "count": 2000, "seed": 1,
             "sizes": {"kind": "constant", "radius": 1.0}},
             "mc": {"seed": 1, "threads": 1, "mass_split": "centre_of_mass", "combine": "sum",
                    "rotation": "normalised", "growth": {"rate": 0.02}}})";
  }
  auto r = run_cli("pack mc --scene '" + (dir / "scene.json").string() + "' --output '" + (dir / "mc").string() + "'",
                   dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("analyze '" + (dir / "mc" / "packing.csv").string() + "' --no-voronoi --rdf-bins 300 --output '" +
                  (dir / "metrics").string() + "'",
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "metrics" / "metrics.json");
  const nlohmann::json m = nlohmann::json::parse(in);

  // Case 12: phi in [0.62, 0.65] (0.641-0.642 measured for three seeds).
  const double phi = m.at("packing_fraction").get<double>();
  EXPECT_GT(phi, 0.62);
  EXPECT_LT(phi, 0.65);
  // Z of non-rattlers at eps = 1e-3 in 5.5-6.5; the headline tolerance is 1e-3 and the sweep
  // holds the same value.
  const auto& cn = m.at("coordination_number");
  EXPECT_DOUBLE_EQ(cn.at("tolerance").get<double>(), 1e-3);
  const double z_nr = cn.at("mean_without_rattlers").get<double>();
  EXPECT_GT(z_nr, 5.5);
  EXPECT_LT(z_nr, 6.5);
  bool found = false;
  double z_prev = -1.0;
  for (const auto& p : cn.at("vs_tolerance")) {
    // Z grows with the tolerance (a filter on the same stored gaps).
    EXPECT_GE(p.at("mean").get<double>(), z_prev);
    z_prev = p.at("mean").get<double>();
    if (p.at("tolerance").get<double>() == 1e-3) {
      found = true;
      EXPECT_DOUBLE_EQ(p.at("mean_without_rattlers").get<double>(), z_nr);
    }
  }
  EXPECT_TRUE(found);
  // g(x), x = r / d: contact peak at 1 and the split second peak at sqrt(3) and 2, each within
  // +-0.03 (bins of 0.01, so the bin centre is within 0.005 of the true peak at best); the
  // dip between the two parts must be below both (a split, not one broad peak).
  const auto& x = m.at("rdf_normalised").at("x");
  const auto& g = m.at("rdf_normalised").at("g");
  const double p1 = peak(x, g, 0.9, 1.3), p2a = peak(x, g, 1.6, 1.85), p2b = peak(x, g, 1.9, 2.15);
  EXPECT_NEAR(p1, 1.0, 0.03);
  EXPECT_NEAR(p2a, std::sqrt(3.0), 0.03);
  EXPECT_NEAR(p2b, 2.0, 0.03);
  double dip = 1e300;
  for (std::size_t b = 0; b < x.size(); ++b)
    if (x[b].get<double>() > p2a && x[b].get<double>() < p2b) dip = std::min(dip, g[b].get<double>());
  EXPECT_LT(dip, g_at(x, g, p2a));
  EXPECT_LT(dip, g_at(x, g, p2b));
  // The contact peak dominates: a random close packing has g(1) >> 1 (21-25 measured).
  EXPECT_GT(g_at(x, g, p1), 10.0);
}
