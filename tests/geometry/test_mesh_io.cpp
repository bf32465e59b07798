// Mesh export round trips: what each writer puts in a file comes back through the reader with
// the vertex count, closedness, world-frame placement and per-particle attributes intact.

#include "grainpack/geometry/mesh_io.hpp"

#include "grainpack/geometry/convex_mesh.hpp"
#include "grainpack/geometry/packing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <unistd.h>

namespace grainpack {
namespace {

namespace fs = std::filesystem;

fs::path scratch_root() {
  return fs::temp_directory_path() / ("grainpack_test_mesh_io_" + std::to_string(::getpid()));
}

/// Removes this process's scratch files when the test program ends.
struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    fs::remove_all(scratch_root(), ec);
  }
} scratch_cleanup;

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = scratch_root() / name;
  fs::create_directories(dir);
  return dir;
}

/// Closed and consistently oriented: each directed edge once, its reverse once.
bool closed_and_consistent(const std::vector<std::array<int, 3>>& triangles) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : triangles) {
    for (int e = 0; e < 3; ++e) ++directed[{t[static_cast<std::size_t>(e)], t[static_cast<std::size_t>((e + 1) % 3)]}];
  }
  for (const auto& [edge, count] : directed) {
    if (count != 1 || directed.count({edge.second, edge.first}) != 1) return false;
  }
  return true;
}

bool has_comment_containing(const MeshFileData& d, const std::string& text) {
  for (const auto& c : d.comments) {
    if (c.find(text) != std::string::npos) return true;
  }
  return false;
}

double signed_volume(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& t) {
  double six_v = 0.0;
  for (const auto& f : t) {
    six_v += v[static_cast<std::size_t>(f[0])].dot(v[static_cast<std::size_t>(f[1])].cross(v[static_cast<std::size_t>(f[2])]));
  }
  return six_v / 6.0;
}

class SingleMeshRoundTrip : public ::testing::TestWithParam<MeshFormat> {};

TEST_P(SingleMeshRoundTrip, GeometryAndProvenance) {
  const MeshFormat format = GetParam();
  const PolyEllipsoid shape = make_preset_shape("half-dome", 2.5);
  MeshOptions opt;
  opt.vertices = 300;
  const ConvexMesh mesh = make_convex_mesh(shape, opt);
  MeshProvenance prov;
  prov.shape_name = "half-dome";
  prov.semi_axes = shape.semi_axes();
  prov.resolution = opt.vertices;
  prov.comments = {"command: grainpack mesh --shape half-dome --size 2.5"};
  const fs::path file = scratch_dir("single") / (std::string("m.") + mesh_format_name(format));
  write_mesh(file, mesh, format, prov);
  const MeshFileData d = read_mesh_file(file);

  ASSERT_EQ(d.vertices.size(), mesh.vertices.size());  // STL too: welding undoes the soup exactly
  ASSERT_EQ(d.triangles.size(), mesh.triangles.size());
  EXPECT_TRUE(closed_and_consistent(d.triangles));
  // float64 formats and shortest-round-trip OBJ text are exact; STL stores float32, whose
  // relative rounding is 2^-24 = 6e-8 of the coordinate (below).
  if (format != MeshFormat::stl) {
    for (std::size_t i = 0; i < d.vertices.size(); ++i) ASSERT_EQ(d.vertices[i], mesh.vertices[i]) << "vertex " << i;
    EXPECT_EQ(d.triangles, mesh.triangles);
    EXPECT_EQ((ConvexMesh{d.vertices, d.triangles}.volume()), mesh.volume());
    EXPECT_TRUE(has_comment_containing(d, "semi_axes (a1+,a1-,a2+,a2-,a3+,a3-) = 2.5,2.5,2.5,2.5,2.5,1"));
    EXPECT_TRUE(has_comment_containing(d, "resolution 300 vertices"));
    EXPECT_TRUE(has_comment_containing(d, "command: grainpack mesh"));
  } else {
    // STL is a triangle soup; the reader welds equal float32 corners in order of appearance, so
    // match each read vertex to its nearest original.
    for (const auto& x : d.vertices) {
      double best = 1e300;
      for (const auto& y : mesh.vertices) best = std::min(best, (x - y).cwiseAbs().maxCoeff());
      ASSERT_LE(best, 6e-8 * shape.max_semi_axis());
    }
    ASSERT_EQ(d.comments.size(), 1U);
    EXPECT_EQ(d.comments[0].rfind("grainpack", 0), 0U);  // not "solid": binary STL readers agree
    EXPECT_NEAR(signed_volume(d.vertices, d.triangles) / mesh.volume(), 1.0, 1e-6);
  }
  if (format == MeshFormat::vtp) {
    ASSERT_EQ(d.field_strings.count("shape_names"), 1U);
    EXPECT_EQ(d.field_strings.at("shape_names"), std::vector<std::string>{"half-dome"});
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, SingleMeshRoundTrip,
                         ::testing::Values(MeshFormat::obj, MeshFormat::ply, MeshFormat::stl, MeshFormat::vtp),
                         [](const ::testing::TestParamInfo<MeshFormat>& info) {
                           return std::string(mesh_format_name(info.param));
                         });

/// Three particles: two presets at different sizes and a custom shape, rotated and translated,
/// with ids that are not 0..N-1.
Packing three_particle_packing() {
  Packing p;
  p.add(7, "prolate", make_preset_shape("prolate", 0.2), Pose({1.0, 2.0, 3.0}, uniform_quaternion(0.1, 0.2, 0.3)));
  p.add(42, "half_dome", make_preset_shape("half-dome", 2.5),
        Pose({-4.0, 0.5, 0.0}, uniform_quaternion(0.7, 0.4, 0.9)));
  p.add(-3, "custom", PolyEllipsoid({1.0, 0.1, 0.3, 0.3, 0.1, 0.2}),
        Pose({0.0, 0.0, 10.0}, Eigen::Quaterniond::Identity()));
  return p;
}

class PackingRoundTrip : public ::testing::TestWithParam<MeshFormat> {};

TEST_P(PackingRoundTrip, WorldFrameAndAttributes) {
  const MeshFormat format = GetParam();
  const Packing packing = three_particle_packing();
  PackingExportOptions opt;
  opt.mesh.vertices = 128;
  const fs::path file = scratch_dir("packing") / (std::string("p.") + mesh_format_name(format));
  const PackingExportSummary summary = write_packing_mesh(file, packing, format, opt);
  EXPECT_EQ(summary.particles, 3U);
  EXPECT_EQ(summary.vertices, 3U * 128U);
  EXPECT_EQ(summary.triangles, 3U * (2U * 128U - 4U));
  EXPECT_EQ(summary.unique_shapes, 3U);
  const MeshFileData d = read_mesh_file(file);
  ASSERT_EQ(d.vertices.size(), 3U * 128U);
  ASSERT_EQ(d.triangles.size(), 3U * 252U);
  EXPECT_TRUE(closed_and_consistent(d.triangles));

  // World placement: particle p's vertices are pose.to_world of its body mesh, in order, and each
  // lies on the posed analytic surface (checked in the body frame through to_body).
  const double tol = format == MeshFormat::stl ? 1e-6 : 1e-12;  // float32 coordinates of size ~10
  for (std::size_t p = 0; p < packing.size(); ++p) {
    const ConvexMesh body = make_convex_mesh(packing.shapes[p], opt.mesh);
    for (std::size_t i = 0; i < body.vertices.size(); ++i) {
      const Eigen::Vector3d expected = packing.poses[p].to_world(body.vertices[i]);
      if (format != MeshFormat::stl) {
        ASSERT_EQ(d.vertices[p * 128 + i], expected) << "particle " << p << " vertex " << i;
      }
    }
    // every file vertex of this particle's block is on the posed surface
    if (format != MeshFormat::stl) {
      for (std::size_t i = 0; i < 128; ++i) {
        const Eigen::Vector3d xb = packing.poses[p].to_body(d.vertices[p * 128 + i]);
        ASSERT_LT(std::abs(packing.shapes[p].implicit(xb)), tol * 1e3) << "particle " << p;
      }
    }
  }
  // Each particle's triangles enclose its analytic volume up to the inscribed deficit (~5e-2 at
  // 128 vertices, docs/mesh-accuracy.md) and not more.
  const double total_mesh_volume = signed_volume(d.vertices, d.triangles);
  EXPECT_LT(total_mesh_volume, packing.solid_volume());
  EXPECT_GT(total_mesh_volume, 0.9 * packing.solid_volume());

  if (format == MeshFormat::ply || format == MeshFormat::vtp) {
    for (const char* key : {"id", "shape", "size", "equivalent_radius"}) {
      ASSERT_EQ(d.cell_data.count(key), 1U) << key;
      ASSERT_EQ(d.cell_data.at(key).size(), d.triangles.size()) << key;
    }
    const std::vector<double> ids = {7, 42, -3};
    const std::vector<double> codes = {1, 4, 5};  // prolate, half-dome (alias "half_dome"), first extra
    for (std::size_t f = 0; f < d.triangles.size(); ++f) {
      const std::size_t p = f / 252;
      ASSERT_EQ(d.cell_data.at("id")[f], ids[p]);
      ASSERT_EQ(d.cell_data.at("shape")[f], codes[p]);
      ASSERT_EQ(d.cell_data.at("size")[f], packing.shapes[p].max_semi_axis());
      ASSERT_EQ(d.cell_data.at("equivalent_radius")[f], packing.shapes[p].equivalent_radius());
    }
    const std::string a3neg = format == MeshFormat::vtp ? "semi_axes_5" : "a3_neg";
    ASSERT_EQ(d.cell_data.count(a3neg), 1U);
    EXPECT_EQ(d.cell_data.at(a3neg)[252], 2.5 * 0.4);  // half-dome's flattened base
  }
  if (format == MeshFormat::vtp) {
    const std::vector<std::string> names = {"sphere", "prolate", "oblate", "carrot", "half-dome", "custom"};
    EXPECT_EQ(d.field_strings.at("shape_names"), names);
  }
  if (format == MeshFormat::obj) {
    EXPECT_EQ(d.triangle_group.front(), "particle_7");
    EXPECT_EQ(d.triangle_group[252], "particle_42");
    EXPECT_EQ(d.triangle_group.back(), "particle_-3");
    EXPECT_TRUE(has_comment_containing(d, "particle id=42 shape=half-dome shape_code=4 size=2.5"));
  }
  if (format != MeshFormat::stl) {
    EXPECT_TRUE(has_comment_containing(d, "shape codes: 0=sphere 1=prolate 2=oblate 3=carrot 4=half-dome 5=custom"));
    EXPECT_TRUE(has_comment_containing(d, "resolution 128 vertices per particle"));
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, PackingRoundTrip,
                         ::testing::Values(MeshFormat::obj, MeshFormat::ply, MeshFormat::stl, MeshFormat::vtp),
                         [](const ::testing::TestParamInfo<MeshFormat>& info) {
                           return std::string(mesh_format_name(info.param));
                         });

TEST(PackingMesh, SharesMeshesBetweenEqualShapes) {
  Packing p;
  for (int i = 0; i < 5; ++i) {
    p.add(i, "sphere", make_preset_shape("sphere", 1.0), Pose({3.0 * i, 0.0, 0.0}, Eigen::Quaterniond::Identity()));
  }
  MeshOptions opt;
  opt.vertices = 64;
  const PackingMesh m = make_packing_mesh(p, opt);
  EXPECT_EQ(m.unique_shapes, 1U);
  ASSERT_EQ(m.vertex_begin.size(), 6U);
  // translation only: block i is block 0 shifted by (3i, 0, 0), exactly (3i is exact)
  for (std::size_t i = 0; i < 64; ++i) {
    EXPECT_EQ(m.vertices[4 * 64 + i] - m.vertices[i], Eigen::Vector3d(12.0, 0.0, 0.0));
  }
}

TEST(MeshFormat, NamesAndExtensions) {
  EXPECT_EQ(parse_mesh_format("VTP"), MeshFormat::vtp);
  EXPECT_EQ(parse_mesh_format(".obj"), MeshFormat::obj);
  EXPECT_THROW((void)parse_mesh_format("vtk"), std::invalid_argument);
  EXPECT_EQ(mesh_format_from_extension("a/b.PLY"), MeshFormat::ply);
  EXPECT_EQ(mesh_format_from_extension("x.stl"), MeshFormat::stl);
  EXPECT_FALSE(mesh_format_from_extension("x.off").has_value());
  EXPECT_FALSE(mesh_format_from_extension("noext").has_value());
}

TEST(MeshIo, FailedWriteLeavesNothingBehind) {
  const PolyEllipsoid shape = PolyEllipsoid::sphere(1.0);
  MeshOptions opt;
  opt.vertices = 32;
  const ConvexMesh mesh = make_convex_mesh(shape, opt);
  const fs::path dir = scratch_dir("atomic");
  EXPECT_THROW(write_mesh(dir / "missing" / "m.obj", mesh, MeshFormat::obj, {}), std::runtime_error);
  // An existing file is replaced whole, and no temporary file stays in the directory.
  const fs::path file = dir / "m.ply";
  { std::ofstream(file) << "old"; }
  write_mesh(file, mesh, MeshFormat::ply, {});
  EXPECT_EQ(read_mesh_file(file).vertices.size(), 32U);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  ConvexMesh broken = mesh;
  broken.triangles[0][1] = 999;
  EXPECT_THROW(write_mesh(file, broken, MeshFormat::ply, {}), std::invalid_argument);
  EXPECT_EQ(read_mesh_file(file).vertices.size(), 32U);  // untouched
}

TEST(MeshIo, ReaderRejectsMalformedObjWithLine) {
  const fs::path file = scratch_dir("bad") / "bad.obj";
  { std::ofstream(file) << "# ok\nv 0 0 0\nv 1 0\n"; }
  try {
    (void)read_mesh_file(file);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grainpack
