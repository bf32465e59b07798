// Convex meshes of poly-ellipsoids: closed, outward, convex (CGAL exact predicates), vertices on
// the analytic surface, volume converging at the inscribed-mesh rate O(1/N), exact rescaling.

#include "grainpack/geometry/convex_mesh.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace grainpack {
namespace {

/// Every undirected edge is used by exactly two triangles, once in each direction (which is what
/// closed + consistently oriented means for a triangle soup).
void expect_closed_and_consistent(const ConvexMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[static_cast<std::size_t>(e)];
      const int b = t[static_cast<std::size_t>((e + 1) % 3)];
      ASSERT_NE(a, b);
      ++directed[{a, b}];
    }
  }
  for (const auto& [edge, count] : directed) {
    ASSERT_EQ(count, 1) << "directed edge " << edge.first << "->" << edge.second << " used " << count << " times";
    ASSERT_EQ(directed.count({edge.second, edge.first}), 1U)
        << "edge " << edge.first << "-" << edge.second << " is a boundary edge";
  }
  const auto v = static_cast<long>(mesh.vertices.size());
  const auto f = static_cast<long>(mesh.triangles.size());
  const auto e = static_cast<long>(directed.size() / 2);
  EXPECT_EQ(v - e + f, 2) << "Euler characteristic of a sphere-like closed surface";
  std::set<int> used;
  for (const auto& t : mesh.triangles) used.insert(t.begin(), t.end());
  EXPECT_EQ(used.size(), mesh.vertices.size()) << "isolated vertices";
}

/// Outward: each face normal points away from the body centroid. For a convex body every face
/// plane separates the centroid from the outside, so this holds face by face.
void expect_outward(const ConvexMesh& mesh, const Eigen::Vector3d& body_centroid) {
  EXPECT_GT(mesh.volume(), 0.0);
  int bad = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.dot((a + b + c) / 3.0 - body_centroid) <= 0.0) ++bad;
  }
  EXPECT_EQ(bad, 0) << "faces pointing inward";
}

double max_abs_implicit(const ConvexMesh& mesh, const PolyEllipsoid& shape) {
  double worst = 0.0;
  for (const auto& v : mesh.vertices) worst = std::max(worst, std::abs(shape.implicit(v)));
  return worst;
}

struct PresetCase {
  std::string preset;
  int vertices;
};

class PresetMesh : public ::testing::TestWithParam<PresetCase> {};

TEST_P(PresetMesh, ClosedOutwardConvexOnSurface) {
  const auto& [name, n] = GetParam();
  const PolyEllipsoid shape = make_preset_shape(name, 1.0);
  MeshOptions opt;
  opt.vertices = n;
  opt.check_convexity = false;  // checked explicitly below, so a failure names this assertion
  const ConvexMesh mesh = make_convex_mesh(shape, opt);
  EXPECT_EQ(static_cast<int>(mesh.vertices.size()), n);
  EXPECT_EQ(static_cast<int>(mesh.triangles.size()), 2 * n - 4);  // Euler with V - E + F = 2, 3F = 2E
  expect_closed_and_consistent(mesh);
  expect_outward(mesh, shape.centroid());
  EXPECT_TRUE(is_strongly_convex(mesh));
  // x_k = a_k u_k with |u| = 1 to round-off: F = |u|^2 - 1 is a few ulps.
  EXPECT_LT(max_abs_implicit(mesh, shape), 1e-12);
  // Inscribed: strictly less volume than the shape.
  EXPECT_LT(mesh.volume(), shape.volume());
}

std::vector<PresetCase> preset_cases() {
  std::vector<PresetCase> out;
  for (const auto& p : shape_presets()) {
    for (const int n : {12, 64, 1024}) out.push_back({p.name, n});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Presets, PresetMesh, ::testing::ValuesIn(preset_cases()),
                         [](const ::testing::TestParamInfo<PresetCase>& info) {
                           std::string s = info.param.preset + "_" + std::to_string(info.param.vertices);
                           for (auto& ch : s) {
                             if (ch == '-') ch = '_';
                           }
                           return s;
                         });

TEST(ConvexMesh, SeamPointsArePresent) {
  // The mesh follows the octant seams: every seam plane x_k = 0 carries vertices with x_k == 0
  // exactly, including the six axis points (+-a_k^{+-} e_k).
  const PolyEllipsoid shape({1.0, 0.4, 0.6, 0.5, 0.7, 0.3});
  MeshOptions opt;
  opt.vertices = 1024;
  const ConvexMesh mesh = make_convex_mesh(shape, opt);
  std::array<int, 3> on_seam{0, 0, 0};
  int axis_points = 0;
  for (const auto& v : mesh.vertices) {
    int zeros = 0;
    for (int k = 0; k < 3; ++k) {
      if (v[k] == 0.0) {
        ++on_seam[static_cast<std::size_t>(k)];
        ++zeros;
      }
    }
    if (zeros == 2) {
      ++axis_points;
      int axis = 0;
      for (int k = 0; k < 3; ++k) {
        if (v[k] != 0.0) axis = k;
      }
      EXPECT_EQ(std::abs(v[axis]), shape.semi_axis(axis, v[axis] > 0.0 ? 1 : -1));
    }
  }
  EXPECT_EQ(axis_points, 6);
  // sqrt(pi * 1024) / 4 = 14.2 -> 56 points per great circle, of which 4 are axis points.
  for (int k = 0; k < 3; ++k) EXPECT_EQ(on_seam[static_cast<std::size_t>(k)], 56) << "seam " << k;
}

TEST(ConvexMesh, VolumeConvergesAtInscribedRate) {
  // The sag of an inscribed mesh with edge length h is O(h^2 kappa), h^2 ~ area / N, so the
  // volume deficit is c / N. Quadrupling N divides it by 4. The constant c fluctuates a little
  // with the point set (the Fibonacci set is not nested): measured ratios are 3.97-4.19 over the
  // presets at 256 -> 1024 -> 4096; +-0.4 (10 %) still rejects O(1/sqrt(N)) (ratio 2) and
  // O(1/N^2) (ratio 16).
  for (const auto& p : shape_presets()) {
    const PolyEllipsoid shape = make_preset_shape(p.name, 1.0);
    double previous = 0.0;
    for (const int n : {256, 1024, 4096}) {
      MeshOptions opt;
      opt.vertices = n;
      opt.check_convexity = false;  // covered above; the quadratic CGAL check would dominate here
      const double deficit = 1.0 - make_convex_mesh(shape, opt).volume() / shape.volume();
      EXPECT_GT(deficit, 0.0);
      if (previous > 0.0) {
        EXPECT_NEAR(previous / deficit, 4.0, 0.4) << p.name << " N=" << n << " deficit " << deficit;
      }
      previous = deficit;
    }
  }
}

TEST(ConvexMesh, SphereDeficitMatchesSagEstimate) {
  // Independent magnitude check on the unit sphere. An equilateral triangle with circumradius rho
  // inscribed in the sphere sags below it by (rho^2 - r^2) / 2 at distance r from its centre; the
  // mean of r^2 over the triangle is rho^2 / 4, so the mean sag is 3 rho^2 / 8. F = 2N triangles
  // of area (3 sqrt(3) / 4) rho^2 tile 4 pi, so rho^2 = 8 pi / (3 sqrt(3) N) and the relative
  // deficit is 4 pi (3 rho^2 / 8) / (4 pi / 3) = 9 rho^2 / 8 = sqrt(3) pi / N (leading order).
  // Equilateral triangles are the best case; a real point set has irregular triangles that sag
  // more, so the measured deficit must lie at or above the ideal and (measured 1.10x at both N)
  // within 1.25x of it.
  const PolyEllipsoid shape = PolyEllipsoid::sphere(1.0);
  for (const int n : {1024, 4096}) {
    MeshOptions opt;
    opt.vertices = n;
    opt.check_convexity = false;
    const double deficit = 1.0 - make_convex_mesh(shape, opt).volume() / shape.volume();
    const double ideal = std::sqrt(3.0) * M_PI / n;
    EXPECT_GE(deficit / ideal, 1.0) << "N=" << n;
    EXPECT_LE(deficit / ideal, 1.25) << "N=" << n;
  }
}

TEST(ConvexMesh, EllipsoidDeficitEqualsSphereDeficit) {
  // For an ellipsoid every point is x = diag(a) u of the sphere's point u, and a linear map scales
  // all volumes by det = a1 a2 a3; the hull of the mapped points is the mapped hull (generic
  // position), so the *relative* volume deficit is the same as the unit sphere's to round-off.
  // A cross-check of the point mapping and of the volume sum that knows nothing of the sag.
  MeshOptions opt;
  opt.vertices = 777;
  opt.check_convexity = false;
  const PolyEllipsoid sphere = PolyEllipsoid::sphere(1.0);
  const double sphere_ratio = make_convex_mesh(sphere, opt).volume() / sphere.volume();
  for (const PolyEllipsoid& e : {PolyEllipsoid::ellipsoid(1.0, 0.5, 0.5), PolyEllipsoid::ellipsoid(2.5, 0.25, 1.0),
                                 PolyEllipsoid::ellipsoid(0.2, 0.02, 0.1)}) {
    const double ratio = make_convex_mesh(e, opt).volume() / e.volume();
    EXPECT_NEAR(ratio, sphere_ratio, 1e-13);  // ~1500 terms of relative round-off 1e-16 each
  }
}

TEST(ConvexMesh, RescaledVolumeIsExact) {
  for (const auto& p : shape_presets()) {
    for (const double r : {0.2, 1.0, 2.5}) {
      const PolyEllipsoid shape = make_preset_shape(p.name, r);
      MeshOptions opt;
      opt.vertices = 256;
      opt.rescale_to_volume = true;
      const ConvexMesh mesh = make_convex_mesh(shape, opt);  // includes the CGAL convexity check
      // s^3 V_mesh with s = cbrt(V / V_mesh): a handful of roundings, ~1e-15 relative.
      EXPECT_NEAR(mesh.volume() / shape.volume(), 1.0, 1e-12) << p.name << " r=" << r;
      // Scaled about the shape centroid: the vertices now lie slightly outside (F > 0).
      for (const auto& v : mesh.vertices) ASSERT_GT(shape.implicit(v), 0.0);
    }
  }
}

TEST(ConvexMesh, CentroidApproachesShapeCentroid) {
  // Mesh centroid by the divergence theorem vs the closed form (3/8)(a+ - a-): both describe the
  // same solid up to the O(1/N) sag, which at N = 4096 is ~1e-3 of the size.
  const PolyEllipsoid shape({1.0, 0.4, 0.6, 0.5, 0.7, 0.3});
  MeshOptions opt;
  opt.vertices = 4096;
  opt.check_convexity = false;
  const ConvexMesh mesh = make_convex_mesh(shape, opt);
  EXPECT_LT((mesh.centroid() - shape.centroid()).norm(), 1e-3 * shape.max_semi_axis());
}

TEST(ConvexMesh, HardCasesAspectRatioTenAndScales) {
  // Aspect ratio 10 both ways (needle and disc), a 10:1 poly-ellipsoid, and r = 0.2 / 2.5: the
  // checks are all scale-free, so the same tolerances apply.
  const std::vector<SemiAxes> ratios = {{1, 1, 0.1, 0.1, 0.1, 0.1},
                                        {1, 1, 1, 1, 0.1, 0.1},
                                        {1, 0.1, 0.3, 0.3, 0.1, 0.2}};
  for (const auto& ratio : ratios) {
    for (const double r : {0.2, 2.5}) {
      const PolyEllipsoid shape = scaled_shape(ratio, r);
      MeshOptions opt;
      opt.vertices = 2000;
      const ConvexMesh mesh = make_convex_mesh(shape, opt);  // CGAL check on
      EXPECT_EQ(mesh.vertices.size(), 2000U);
      expect_closed_and_consistent(mesh);
      expect_outward(mesh, shape.centroid());
      EXPECT_LT(max_abs_implicit(mesh, shape), 1e-12);
      const double deficit = 1.0 - mesh.volume() / shape.volume();
      EXPECT_GT(deficit, 0.0);
      EXPECT_LT(deficit, 0.01);  // ~2.4/N ~ 1.2e-3 on the sphere; elongation costs at most a few x
    }
  }
}

TEST(ConvexMesh, AspectRatioHundredAndEveryCoarseResolution) {
  // Beyond the hard cases: a 100:1 needle, a 100:1 one-sided flattening, and every vertex
  // count from the minimum 12 up to 100 (small N exercises the seam/Fibonacci split limits).
  const std::vector<SemiAxes> ratios = {{1, 1, 0.01, 0.01, 0.01, 0.01}, {1, 0.01, 1, 1, 1, 1}};
  for (const auto& ratio : ratios) {
    const PolyEllipsoid shape(ratio);
    for (int n = 12; n <= 100; ++n) {
      MeshOptions opt;
      opt.vertices = n;
      const ConvexMesh mesh = make_convex_mesh(shape, opt);  // CGAL check on
      ASSERT_EQ(static_cast<int>(mesh.vertices.size()), n);
      ASSERT_EQ(static_cast<int>(mesh.triangles.size()), 2 * n - 4);
      ASSERT_GT(mesh.volume(), 0.0);
      ASSERT_LT(mesh.volume(), shape.volume());
    }
  }
}

TEST(ConvexMesh, RejectsTooFewVertices) {
  const PolyEllipsoid shape = PolyEllipsoid::sphere(1.0);
  MeshOptions opt;
  opt.vertices = 11;
  EXPECT_THROW((void)make_convex_mesh(shape, opt), std::invalid_argument);
  opt.vertices = -5;
  EXPECT_THROW((void)make_convex_mesh(shape, opt), std::invalid_argument);
}

TEST(ConvexMesh, Deterministic) {
  const PolyEllipsoid shape = make_preset_shape("carrot", 1.0);
  MeshOptions opt;
  opt.vertices = 500;
  opt.check_convexity = false;
  const ConvexMesh a = make_convex_mesh(shape, opt);
  const ConvexMesh b = make_convex_mesh(shape, opt);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) ASSERT_EQ(a.vertices[i], b.vertices[i]);
  EXPECT_EQ(a.triangles, b.triangles);
}

TEST(IsStronglyConvex, RejectsDentBulgeFlipAndHole) {
  const PolyEllipsoid shape = PolyEllipsoid::ellipsoid(1.0, 0.7, 0.5);
  MeshOptions opt;
  opt.vertices = 200;
  const ConvexMesh good = make_convex_mesh(shape, opt);
  ASSERT_TRUE(is_strongly_convex(good));

  ConvexMesh dent = good;
  dent.vertices[37] *= 0.99;  // 1 % inward: a concave vertex
  EXPECT_FALSE(is_strongly_convex(dent));

  ConvexMesh flipped = good;
  std::swap(flipped.triangles[5][1], flipped.triangles[5][2]);
  EXPECT_FALSE(is_strongly_convex(flipped));

  ConvexMesh inside_out = good;
  for (auto& t : inside_out.triangles) std::swap(t[1], t[2]);
  EXPECT_FALSE(is_strongly_convex(inside_out));

  ConvexMesh open = good;
  open.triangles.pop_back();
  EXPECT_FALSE(is_strongly_convex(open));

  ConvexMesh bad_index = good;
  bad_index.triangles[0][0] = static_cast<int>(good.vertices.size());
  EXPECT_FALSE(is_strongly_convex(bad_index));
}

}  // namespace
}  // namespace grainpack
