// `grainpack mesh` and `grainpack export` end to end: the built binary (GRAINPACK_CLI) writes each
// format, the files read back with the expected vertex counts and attributes, and bad input
// exits with code 2 and one line on stderr.

#include "grainpack/geometry/convex_mesh.hpp"
#include "grainpack/geometry/mesh_io.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include "cli_runner.hpp"

#include <gtest/gtest.h>


#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace grainpack {
namespace {

namespace fs = std::filesystem;

const grainpack::test::ScratchDirectory scratch_directory("grainpack_test_cli_mesh");
fs::path work_dir() { return scratch_directory.path(); }

grainpack::test::CliRun run_cli(const std::string& args) { return grainpack::test::run_cli(args, work_dir()); }

int line_count(const std::string& s) {
  int n = 0;
  for (const char c : s) n += c == '\n' ? 1 : 0;
  return n;
}

class CliMesh : public ::testing::Test {
 protected:
  void SetUp() override {
    // A missing binary is a failure, not a skip: ctest runs after the full build, where the CLI
    // must exist (build the `grainpack` target when running this suite alone).
    if (!fs::exists(GRAINPACK_CLI)) GTEST_FAIL() << "CLI not built: " << GRAINPACK_CLI;
  }
};

TEST_F(CliMesh, EveryFormatOfEveryPreset) {
  for (const auto& preset : shape_presets()) {
    for (const char* ext : {"obj", "ply", "stl", "vtp"}) {
      const fs::path file = work_dir() / (preset.name + "." + ext);
      const grainpack::test::CliRun r = run_cli("mesh --shape " + preset.name + " --size 2.5 --resolution 200 --output '" +
                            file.string() + "'");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_NE(r.out.find("200 vertices, 396 triangles"), std::string::npos) << r.out;
      const MeshFileData d = read_mesh_file(file);
      ASSERT_EQ(d.vertices.size(), 200U) << file;
      ASSERT_EQ(d.triangles.size(), 396U) << file;
      // The file holds the same mesh the library builds (body frame, R = 2.5): compare volumes.
      // STL stores float32 (relative 6e-8 per coordinate), so its volume agrees to ~1e-6.
      ConvexMesh m{d.vertices, d.triangles};
      MeshOptions opt;
      opt.vertices = 200;
      const double expected = make_convex_mesh(make_preset_shape(preset.name, 2.5), opt).volume();
      const double tol = std::string(ext) == "stl" ? 1e-6 : 1e-14;
      EXPECT_NEAR(m.volume() / expected, 1.0, tol) << file;
      if (std::string(ext) != "stl") {
        bool found = false;
        for (const auto& c : d.comments) found |= c.find("shape " + preset.name + " semi_axes") != std::string::npos;
        EXPECT_TRUE(found) << file;
      }
    }
  }
}

TEST_F(CliMesh, CustomShapeExactVolume) {
  const fs::path file = work_dir() / "custom.vtp";
  const grainpack::test::CliRun r = run_cli("mesh --shape 1,0.4,0.6,0.5,0.7,0.3 --size 0.2 --resolution 500 --exact-volume --output '" +
                        file.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MeshFileData d = read_mesh_file(file);
  const PolyEllipsoid shape = scaled_shape({1, 0.4, 0.6, 0.5, 0.7, 0.3}, 0.2);
  EXPECT_NEAR((ConvexMesh{d.vertices, d.triangles}.volume()) / shape.volume(), 1.0, 1e-12);
  EXPECT_EQ(d.field_strings.at("shape_names"), std::vector<std::string>{"custom"});
}

TEST_F(CliMesh, BadInputExitsTwoWithOneLine) {
  const std::string out = (work_dir() / "bad.obj").string();
  for (const std::string& args :
       {std::string("mesh --shape sphere --resolution 100 --output '") + (work_dir() / "x.off").string() + "'",
        "mesh --shape sphere --resolution 100 --output '" + (work_dir() / "noext").string() + "'",
        "mesh --shape banana --output '" + out + "'", "mesh --shape 1,2,3 --output '" + out + "'",
        "mesh --shape 1,1,1,1,1,-1 --output '" + out + "'", "mesh --shape sphere --size -1 --output '" + out + "'",
        "mesh --shape sphere --size nan --output '" + out + "'",
        "mesh --shape sphere --resolution 11 --output '" + out + "'",
        "mesh --shape sphere --resolution abc --output '" + out + "'", std::string("mesh --shape sphere"),
        "mesh --shape sphere --output '" + (work_dir() / "no" / "dir.obj").string() + "'"}) {
    const grainpack::test::CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(line_count(r.err), 1) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

TEST_F(CliMesh, HelpOnBothSubcommands) {
  for (const char* sub : {"mesh", "export"}) {
    const grainpack::test::CliRun r = run_cli(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("--output"), std::string::npos) << sub;
    EXPECT_NE(r.out.find("--resolution"), std::string::npos) << sub;
  }
}

/// A hand-written packing.csv (independent of the library's writer): two presets, a custom
/// shape, rotations, ids not 0..N-1.
fs::path write_packing_csv_by_hand() {
  const fs::path dir = work_dir() / "packing";
  fs::create_directories(dir);
  std::ofstream f(dir / "packing.csv");
  f << "# grainpack packing format 1\n# units: m\n"
       "id,shape,a1_pos,a1_neg,a2_pos,a2_neg,a3_pos,a3_neg,x,y,z,qw,qx,qy,qz\n"
       "10,sphere,0.5,0.5,0.5,0.5,0.5,0.5,0,0,0,1,0,0,0\n"
       "11,carrot,1,0.4,0.4,0.4,0.4,0.4,2,0,0,0.7071067811865476,0,0.7071067811865476,0\n"
       "12,custom,1,0.1,0.3,0.3,0.1,0.2,0,3,1,0.5,0.5,0.5,0.5\n";
  return dir / "packing.csv";
}

TEST_F(CliMesh, ExportEveryFormat) {
  const fs::path csv = write_packing_csv_by_hand();
  for (const char* ext : {"obj", "ply", "stl", "vtp"}) {
    const fs::path file = work_dir() / (std::string("packing.") + ext);
    const grainpack::test::CliRun r = run_cli("export '" + csv.string() + "' --format " + ext + " --resolution 64 --output '" +
                          file.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const MeshFileData d = read_mesh_file(file);
    ASSERT_EQ(d.vertices.size(), 3U * 64U) << ext;
    ASSERT_EQ(d.triangles.size(), 3U * 124U) << ext;
    if (std::string(ext) == "vtp" || std::string(ext) == "ply") {
      const auto& id = d.cell_data.at("id");
      const auto& shape = d.cell_data.at("shape");
      EXPECT_EQ(id.front(), 10);
      EXPECT_EQ(id[124], 11);
      EXPECT_EQ(id.back(), 12);
      EXPECT_EQ(shape.front(), 0);   // sphere
      EXPECT_EQ(shape[124], 3);      // carrot
      EXPECT_EQ(shape.back(), 5);    // first non-preset name
      EXPECT_EQ(d.cell_data.at("size")[124], 1.0);
    }
    if (std::string(ext) == "obj") {
      EXPECT_EQ(d.triangle_group[124], "particle_11");
    }
    // The carrot (rotated +90 deg about y: body +x1 -> world -z) reaches z = -1 at its tip, so its
    // world vertices span z in [-1, 0.4] around its centre at (2, 0, 0).
    double zmin = 1e300;
    for (std::size_t i = 64; i < 128; ++i) zmin = std::min(zmin, d.vertices[i].z());
    // tolerance: the quaternion is given to 16 digits (|q| = 1 + 2e-16) and STL stores float32
    EXPECT_NEAR(zmin, -1.0, std::string(ext) == "stl" ? 1e-7 : 1e-12) << ext;
  }
  // Directory argument and --format taken from the extension.
  const grainpack::test::CliRun r = run_cli("export '" + csv.parent_path().string() + "' --output '" +
                        (work_dir() / "fromdir.vtp").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_mesh_file(work_dir() / "fromdir.vtp").vertices.size(), 3U * 256U);  // default resolution 256
}

TEST_F(CliMesh, ExportBadInputExitsTwo) {
  const fs::path csv = write_packing_csv_by_hand();
  const fs::path bad = work_dir() / "bad.csv";
  {
    std::ofstream f(bad);
    f << "id,shape,a1_pos,a1_neg,a2_pos,a2_neg,a3_pos,a3_neg,x,y,z,qw,qx,qy,qz\n1,sphere,1,1,1,1,1,oops,0,0,0,1,0,0,0\n";
  }
  const std::string out = (work_dir() / "e.vtp").string();
  for (const std::string& args :
       {"export '" + csv.string() + "' --format vtk --output '" + out + "'",
        "export '" + csv.string() + "' --format obj --output '" + out + "'",  // extension says vtp
        "export '" + csv.string() + "' --output '" + (work_dir() / "e.txt").string() + "'",
        "export '" + (work_dir() / "missing.csv").string() + "' --output '" + out + "'",
        "export '" + csv.string() + "' --resolution 3 --output '" + out + "'",
        "export '" + bad.string() + "' --output '" + out + "'"}) {
    const grainpack::test::CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(line_count(r.err), 1) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace grainpack
