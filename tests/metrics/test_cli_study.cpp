// `grainpack study` end to end on a small sphere study (non-spherical DEM beds take tens of seconds,
// too long for ctest; `grainpack study` with its default scene exercises them): the report and every output exist, the
// numbers land in the published ranges that hold even at small N, and bad input exits with 2.
#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using grainpack::test::run_cli;

namespace {

const grainpack::test::ScratchDirectory scratch_root("grainpack_test_cli_study");

fs::path scratch(const std::string& name) {
  const fs::path p = scratch_root.path() / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

}  // namespace

TEST(CliStudy, SphereStudyWritesTheReportWithPlausibleNumbers) {
  if (!fs::exists(GRAINPACK_CLI)) GTEST_FAIL() << "CLI not built: " << GRAINPACK_CLI;
  const fs::path dir = scratch("run");
  const auto r = run_cli("study --shapes sphere --count 150 --seed 3 --output '" + (dir / "out").string() + "'",
                         dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"report.html", "metrics.json", "summary.csv", "figures/size_distribution.svg",
                        "figures/sphere_rdf.svg", "figures/sphere_rose_dem.svg", "images/sphere_mc.png",
                        "images/sphere_dem.png", "sphere/assembly/packing.csv", "sphere/mc/packing.csv",
                        "sphere/dem/packing.csv", "sphere/dem/contacts.csv", "sphere/mc/metrics.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;

  std::ifstream in(dir / "out" / "metrics.json");
  const nlohmann::json m = nlohmann::json::parse(in);
  const auto& sphere = m.at("shapes").at("sphere");
  // The MC run must reach its tolerance, and its spheres land near random close packing: 150
  // log-normal spheres in a periodic box end between random loose and the dense limit (0.58-0.67;
  // the narrower 0.62-0.66 band is asserted on 2000 spheres in tests/packing).
  EXPECT_TRUE(sphere.at("mc").at("run").at("converged").get<bool>());
  const double phi_mc = sphere.at("mc").at("metrics").at("packing_fraction").get<double>();
  EXPECT_GT(phi_mc, 0.58);
  EXPECT_LT(phi_mc, 0.67);
  EXPECT_LT(sphere.at("mc").at("run").at("mean_relative_overlap").get<double>(), 1e-4);
  // The DEM bed comes to rest, with elastic overlaps far below the particle size.
  EXPECT_TRUE(sphere.at("dem").at("run").at("settled").get<bool>());
  EXPECT_LT(sphere.at("dem").at("run").at("mean_overlap_ratio").get<double>(), 0.005);
  std::ifstream a(dir / "out" / "summary.csv");
  std::string line;
  int rows = 0;
  while (std::getline(a, line)) ++rows;
  EXPECT_EQ(rows, 1 + 2) << "header + mc + dem";

  // The DEM measurement region of a 150-grain bed: the default band of 2 mean diameters keeps too
  // few grains, so it is narrowed until at least 50 remain, and the report says so.
  const auto& dem_metrics = sphere.at("dem").at("metrics");
  EXPECT_GE(dem_metrics.at("particles_in_region").get<std::size_t>(), 50u);
  EXPECT_LE(dem_metrics.at("wall_band_diameters").get<double>(), 2.0);
  // A frictional bed keeps a load-bearing network under its rattler rule (< 2 contacts).
  EXPECT_GT(dem_metrics.at("coordination_number").at("mean_without_rattlers").get<double>(), 3.0);

  // --reanalyze recomputes the metrics from the packings on disk: the same packings give the same
  // numbers (the metrics are deterministic for a given thread count), and the run facts are kept.
  const auto again = run_cli("study --shapes sphere --count 150 --seed 3 --reanalyze --output '" +
                                 (dir / "out").string() + "'",
                             dir);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  std::ifstream in2(dir / "out" / "metrics.json");
  const nlohmann::json m2 = nlohmann::json::parse(in2);
  const auto& sphere2 = m2.at("shapes").at("sphere");
  // packing.csv holds 17 significant digits (exact round trip); 4 ulp allow for a renormalised quaternion.
  EXPECT_DOUBLE_EQ(sphere2.at("mc").at("metrics").at("packing_fraction").get<double>(), phi_mc);
  EXPECT_EQ(sphere2.at("dem").at("metrics").at("coordination_number").at("mean").get<double>(),
            sphere.at("dem").at("metrics").at("coordination_number").at("mean").get<double>());
  EXPECT_TRUE(sphere2.at("dem").at("run").at("reanalysed").get<bool>());
  EXPECT_EQ(sphere2.at("dem").at("run").at("steps"), sphere.at("dem").at("run").at("steps"));

  // Reanalysing a directory without a study in it names the missing packing and exits 1.
  const auto missing = run_cli("study --shapes sphere --reanalyze --output '" + (dir / "empty").string() + "'", dir);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("packing.csv"), std::string::npos) << missing.err;
}

TEST(CliStudy, BadSceneKeyAndBadShapeExitWithTwoNamingTheProblem) {
  if (!fs::exists(GRAINPACK_CLI)) GTEST_FAIL() << "CLI not built: " << GRAINPACK_CLI;
  const fs::path dir = scratch("bad");
  {
    std::ofstream s(dir / "scene.json");
    s << R"({"count": 100, "mc": {"tolerence": 1e-4}})";
  }
  auto r = run_cli("study --scene '" + (dir / "scene.json").string() + "' --output '" + (dir / "o").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("mc.tolerence"), std::string::npos) << r.err;
  r = run_cli("study --shapes 'sphere;cube' --output '" + (dir / "o2").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cube"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o2" / "report.html"));
}

// The study reads `sizes` with the assembly parser and the MC choices in the `pack mc` spellings;
// the older study spellings still parse. A trailing unknown key stops the run after everything
// before it was read, so these cases cost no packing.
TEST(CliStudy, SceneSizesAndMcChoicesUseTheSharedSpellings) {
  if (!fs::exists(GRAINPACK_CLI)) GTEST_FAIL() << "CLI not built: " << GRAINPACK_CLI;
  const fs::path dir = scratch("spellings");
  const auto run_scene = [&](const std::string& name, const std::string& text) {
    {
      std::ofstream s(dir / (name + ".json"));
      s << text;
    }
    return run_cli("study --scene '" + (dir / (name + ".json")).string() + "' --output '" + (dir / name).string() + "'",
                   dir);
  };
  // Canonical and old spellings both get past sizes and mc: the error is the unknown key at the end.
  for (const char* scene :
       {R"({"sizes": {"kind": "truncated_lognormal", "r0": 1, "sigma": 0.25}, "mc": {"mass_split": "centre_of_mass", "rotation": "as_written"}, "zzz": 1})",
        R"({"sizes": {"distribution": "lognormal", "r0": 1, "sigma": 0.25}, "mc": {"mass_split": "centre-of-mass", "rotation": "as-written"}, "zzz": 1})"}) {
    const auto r = run_scene("accepted", scene);
    EXPECT_EQ(r.exit_code, 2) << scene;
    EXPECT_NE(r.err.find("'zzz'"), std::string::npos) << scene << "\n" << r.err;
  }
  auto r = run_scene("badkind", R"({"sizes": {"kind": "gaussian"}})");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("sizes.kind"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gaussian"), std::string::npos) << r.err;
  r = run_scene("both", R"({"sizes": {"kind": "constant", "distribution": "lognormal"}})");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not both"), std::string::npos) << r.err;
  r = run_scene("badkey", R"({"sizes": {"kind": "uniform", "sigma": 0.3}})");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("sizes.sigma"), std::string::npos) << r.err;
  r = run_scene("badsplit", R"({"mc": {"mass_split": "half"}})");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("mc.mass_split"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "accepted" / "report.html"));
}
