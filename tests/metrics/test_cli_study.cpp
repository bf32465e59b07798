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
