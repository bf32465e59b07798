// `grainpack contact` and `grainpack validate-contacts` end to end: the built binary
// (GRAINPACK_CLI) on a small packing with known contacts, including a periodic image, bad input
// (exit code 2, one line on stderr), and the validation suite's JSON.
#include "grainpack/geometry/packing_io.hpp"

#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>


#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const grainpack::test::ScratchDirectory scratch_directory("grainpack_test_cli_contact");
fs::path work_dir() { return scratch_directory.path(); }

grainpack::test::CliRun run(const std::string& args) { return grainpack::test::run_cli(args, work_dir()); }

/// Rows of a contact CSV keyed by "i:j", each a column-name -> text map.
std::map<std::string, std::map<std::string, std::string>> read_rows(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<std::string> header;
  std::map<std::string, std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (header.empty()) {
      header = f;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < f.size() && k < header.size(); ++k) row[header[k]] = f[k];
    rows[row["i"] + ":" + row["j"]] = row;
  }
  return rows;
}

/// Three spheres and an ellipsoid with ids 10, 20, 30, 40 in a 10 m periodic box:
/// 10-20 overlap by 0.1 (radii 1 and 0.5, centres 1.4 apart along x); 30 is far from both;
/// 40 (radius 0.5) overlaps 10 through the periodic image across x = 0 / 10 by 0.2.
fs::path write_test_packing() {
  const fs::path dir = work_dir() / "packing";
  grainpack::Packing p;
  p.add(10, "sphere", grainpack::PolyEllipsoid::sphere(1.0), grainpack::Pose(Eigen::Vector3d(1.2, 5, 5), Eigen::Quaterniond::Identity()));
  p.add(20, "sphere", grainpack::PolyEllipsoid::sphere(0.5), grainpack::Pose(Eigen::Vector3d(2.6, 5, 5), Eigen::Quaterniond::Identity()));
  p.add(30, "prolate", grainpack::PolyEllipsoid::ellipsoid(1.0, 0.5, 0.5), grainpack::Pose(Eigen::Vector3d(5, 1.5, 5), Eigen::Quaterniond::Identity()));
  p.add(40, "sphere", grainpack::PolyEllipsoid::sphere(0.5), grainpack::Pose(Eigen::Vector3d(9.9, 5, 5), Eigen::Quaterniond::Identity()));
  p.domain = grainpack::Domain::periodic(Eigen::Vector3d(10, 10, 10));
  grainpack::write_packing(dir, p, nlohmann::json::object());
  return dir;
}

TEST(CliContact, ListedPairsHaveTheClosedFormAnswer) {
  const fs::path dir = write_test_packing();
  const fs::path out = work_dir() / "pairs.csv";
  for (const char* method : {"analytic", "libccd", "libccd-mpr", "fcl-ellipsoid"}) {
    const grainpack::test::CliRun r = run("contact " + dir.string() + " --pairs 10:20,20:30,10:40 --method " + method + " --output " +
                         out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto rows = read_rows(out);
    ASSERT_EQ(rows.size(), 3u);
    const auto& a = rows.at("10:20");
    // Spheres: P = 1 + 0.5 - 1.4 = 0.1 exactly for the analytic and MPR paths; EPA and FCL to
    // their measured accuracy (1e-4 L, L = 0.5).
    EXPECT_NEAR(std::stod(a.at("penetration")), 0.1, 5e-5) << method;
    EXPECT_NEAR(std::stod(a.at("nx")), 1.0, 1e-3) << method;
    EXPECT_NEAR(std::stod(a.at("wi_x")), 2.2, 1e-2) << method;  // on particle 10's surface
    EXPECT_NEAR(std::stod(a.at("wj_x")), 2.1, 1e-2) << method;
    EXPECT_EQ(a.at("overlap"), "1");
    EXPECT_LT(std::stod(rows.at("20:30").at("penetration")), 0.0);
    // 40 sits at x = 9.9, its image at -0.1 overlaps 10 (reach 0.2) by 1.5 - 1.3 = 0.2.
    const auto& w = rows.at("10:40");
    EXPECT_NEAR(std::stod(w.at("penetration")), 0.2, 5e-5) << method;
    EXPECT_NEAR(std::stod(w.at("shift_x")), -10.0, 1e-12);
    EXPECT_NEAR(std::stod(w.at("nx")), -1.0, 1e-3);
  }
}

TEST(CliContact, AllCandidatesFindsTheBroadPhasePairs) {
  const fs::path dir = write_test_packing();
  const fs::path out = work_dir() / "all.csv";
  const grainpack::test::CliRun r = run("contact " + (dir / "packing.csv").string() + " --all-candidates --output " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_rows(out);
  EXPECT_EQ(rows.count("10:20"), 1u);
  EXPECT_EQ(rows.count("10:40"), 1u);
  EXPECT_EQ(rows.count("10:30"), 0u);  // bounding spheres 1 + 1 < distance 4.8
  EXPECT_NE(r.out.find("2 overlapping"), std::string::npos) << r.out;
}

TEST(CliContact, BadInputIsAUsageError) {
  const fs::path dir = write_test_packing();
  const std::string out = " --output " + (work_dir() / "bad.csv").string();
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--pairs 10:99", "unknown particle id 99"},
      {"--pairs 10-20", "expected i:j"},
      {"--pairs 10:x", "expected i:j"},
      {"--pairs 10:10", "itself"},
      {"--pairs 10:20 --all-candidates", "exactly one of"},
      {"--pairs 10:20 --method magic", "unknown method"},
      {"--pairs 10:20 --periodic 1,2", "three lengths"},
      {"--pairs 10:30 --method fcl-ellipsoid --periodic 10,10,-1", "positive length"},
  };
  for (const auto& c : cases) {
    const grainpack::test::CliRun r = run("contact " + dir.string() + " " + c.args + out);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST(CliValidateContacts, JsonReportsEveryMethodWithoutNaN) {
  const grainpack::test::CliRun r = run("validate-contacts --shape prolate --shape carrot --size 1 --size 0.5 --pairs 64 --seed 3 "
                       "--mesh-vertices 256 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("pairs"), 64);
  EXPECT_EQ(j.at("seed"), 3);
  int rows = 0;
  for (const auto& m : j.at("methods")) {
    EXPECT_EQ(m.at("nan_results"), 0) << m.at("method");
    ++rows;
  }
  // analytic vs exact + (libccd_gjk_epa, libccd_mpr, fcl_mesh) x (analytic, exact); no
  // fcl_ellipsoid for a poly-ellipsoid.
  EXPECT_EQ(rows, 7);
  const grainpack::test::CliRun table = run("validate-contacts --shape sphere --pairs 16");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("libccd_gjk_epa"), std::string::npos);
  EXPECT_NE(table.out.find("fcl_ellipsoid"), std::string::npos);
  EXPECT_EQ(run("validate-contacts --shape sphere --pairs 0").exit_code, 2);
  EXPECT_EQ(run("validate-contacts --shape banana --pairs 4").exit_code, 2);
}

}  // namespace
