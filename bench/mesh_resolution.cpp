// What mesh accuracy costs in time: for each preset (r = 1) and resolution N = 64 ... 16384,
//  * BM_MeshBuild: make_convex_mesh without the convexity check (surface points + CGAL hull);
//    counters: volume_error = 1 - V_mesh / V (inscribed), max_deviation and
//    rescaled_max_deviation (see below, relative to the major semi-length r);
//  * BM_ConvexityCheck: CGAL is_strongly_convex_3 on the same mesh (exact predicates).
// scripts/bench-mesh.sh runs this with JSON output and writes the table in docs/mesh-accuracy.md.
//
// Max surface deviation: over every triangle, points on a barycentric grid (8 subdivisions per
// edge, 45 points including the corners and edge points) are projected radially from the
// geometric centre onto the analytic surface (PolyEllipsoid::radial_surface_point), and the
// deviation is | |s| - |p| |, the distance along that ray. For a convex body the radial
// distance bounds the normal distance from above, and the grid resolves the maximum of the sag
// (a smooth function on each triangle) to within (1/8)^2 of the triangle's own sag variation.

#include "grainpack/geometry/convex_mesh.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace {

using grainpack::ConvexMesh;
using grainpack::MeshOptions;
using grainpack::PolyEllipsoid;

double max_radial_deviation(const ConvexMesh& mesh, const PolyEllipsoid& shape) {
  constexpr int k = 8;
  double worst = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    for (int i = 0; i <= k; ++i) {
      for (int j = 0; i + j <= k; ++j) {
        const Eigen::Vector3d p = (static_cast<double>(k - i - j) * a + static_cast<double>(i) * b +
                                   static_cast<double>(j) * c) /
                                  static_cast<double>(k);
        const double rp = p.norm();
        if (rp == 0.0) continue;
        const double rs = shape.radial_surface_point(p).norm();
        worst = std::max(worst, std::abs(rs - rp));
      }
    }
  }
  return worst;
}

PolyEllipsoid preset(int index) {
  return grainpack::make_preset_shape(grainpack::shape_presets()[static_cast<std::size_t>(index)].name, 1.0);
}

void BM_MeshBuild(benchmark::State& state) {
  const int index = static_cast<int>(state.range(0));
  const PolyEllipsoid shape = preset(index);
  MeshOptions opt;
  opt.vertices = static_cast<int>(state.range(1));
  opt.check_convexity = false;
  for (auto _ : state) {
    ConvexMesh mesh = grainpack::make_convex_mesh(shape, opt);
    benchmark::DoNotOptimize(mesh.triangles.data());
  }
  const ConvexMesh mesh = grainpack::make_convex_mesh(shape, opt);
  MeshOptions rescaled = opt;
  rescaled.rescale_to_volume = true;
  const ConvexMesh mesh_v = grainpack::make_convex_mesh(shape, rescaled);
  const double r = shape.max_semi_axis();
  state.counters["vertices"] = static_cast<double>(mesh.vertices.size());
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
  state.counters["volume_error"] = 1.0 - mesh.volume() / shape.volume();
  state.counters["max_deviation"] = max_radial_deviation(mesh, shape) / r;
  state.counters["rescaled_max_deviation"] = max_radial_deviation(mesh_v, shape) / r;
  state.SetLabel(grainpack::shape_presets()[static_cast<std::size_t>(index)].name);
}

void BM_ConvexityCheck(benchmark::State& state) {
  const int index = static_cast<int>(state.range(0));
  const PolyEllipsoid shape = preset(index);
  MeshOptions opt;
  opt.vertices = static_cast<int>(state.range(1));
  opt.check_convexity = false;
  const ConvexMesh mesh = grainpack::make_convex_mesh(shape, opt);
  bool ok = true;
  for (auto _ : state) {
    ok = grainpack::is_strongly_convex(mesh) && ok;
    benchmark::DoNotOptimize(ok);
  }
  if (!ok) state.SkipWithError("CGAL rejected the mesh");
  state.SetLabel(grainpack::shape_presets()[static_cast<std::size_t>(index)].name);
}

void resolutions(benchmark::internal::Benchmark* b) {
  for (int p = 0; p < 5; ++p) {
    for (const int n : {64, 256, 1024, 4096, 16384}) b->Args({p, n});
  }
  b->ArgNames({"preset", "N"})->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_MeshBuild)->Apply(resolutions);
BENCHMARK(BM_ConvexityCheck)->Apply(resolutions);

}  // namespace

BENCHMARK_MAIN();
