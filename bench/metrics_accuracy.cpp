// What accuracy costs: set-Voronoi points per particle and OpenVDB voxel size against the local-phi
// error, the phi error and the time. References: the exact Laguerre cells for equal spheres (where
// set-Voronoi = Voronoi), the finest set-Voronoi for ellipsoids, the exact packing fraction for
// voxels. scripts/bench-metrics.sh writes the docs/metrics.md tables from the JSON output.
#include "grainpack/metrics/metrics.hpp"

#include "metrics_common.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

using namespace grainpack;

namespace {

const Packing& spheres() {
  // 216 equal spheres (r = 0.42) on a jittered lattice of spacing 1: phi ~ 0.31.
  static const Packing p = bench::jittered_shapes(PolyEllipsoid::sphere(0.42), 6, 1.0, 0.12, 5);
  return p;
}
const Packing& prolates() {
  static const Packing p = bench::jittered_shapes(PolyEllipsoid::ellipsoid(0.5, 0.25, 0.25), 5, 1.02, 0.05, 6);
  return p;
}
const Packing& carrots() {
  static const Packing p = bench::jittered_shapes(PolyEllipsoid({0.5, 0.2, 0.2, 0.2, 0.2, 0.2}), 5, 1.02, 0.05, 7);
  return p;
}
constexpr int kReferencePoints = 3200;

const LocalPackingFraction& reference(int which) {
  static const LocalPackingFraction sph = local_packing_fraction(spheres());
  static const LocalPackingFraction pro = [] {
    VoronoiOptions o;
    o.points_per_particle = kReferencePoints;
    return local_packing_fraction(prolates(), o);
  }();
  static const LocalPackingFraction car = [] {
    VoronoiOptions o;
    o.points_per_particle = kReferencePoints;
    return local_packing_fraction(carrots(), o);
  }();
  return which == 0 ? sph : which == 1 ? pro : car;
}

void BM_SetVoronoiAccuracy(benchmark::State& state) {
  const int which = int(state.range(0));
  const Packing& p = which == 0 ? spheres() : which == 1 ? prolates() : carrots();
  const LocalPackingFraction& ref = reference(which);
  VoronoiOptions o;
  o.method = VoronoiOptions::Method::set_voronoi;
  o.points_per_particle = int(state.range(1));
  LocalPackingFraction r;
  for (auto _ : state) r = local_packing_fraction(p, o);
  double max_err = 0.0, mean_err = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = std::abs(r.local_phi[i] - ref.local_phi[i]) / ref.local_phi[i];
    max_err = std::max(max_err, e);
    mean_err += e / double(p.size());
  }
  state.counters["particles"] = double(p.size());
  state.counters["points_per_particle"] = double(o.points_per_particle);
  state.counters["local_phi_mean_rel_error"] = mean_err;
  state.counters["local_phi_max_rel_error"] = max_err;
  state.counters["mean_local_phi_error"] = std::abs(r.mean - ref.mean);
  state.counters["global_phi_error"] = std::abs(r.global_phi - ref.global_phi);
  state.counters["us_per_point"] = benchmark::Counter(double(r.points) * 1e-6, benchmark::Counter::kIsIterationInvariantRate |
                                                                               benchmark::Counter::kInvert);
  state.SetLabel(which == 0 ? "spheres vs exact Laguerre"
                            : which == 1 ? "prolate 2:1:1 vs 3200 pts" : "carrot vs 3200 pts");
}

void BM_VoxelAccuracy(benchmark::State& state) {
  const int which = int(state.range(0));
  const Packing& p = which == 1 ? prolates() : carrots();
  const Region r = Region::box(p.domain.lower, p.domain.upper);
  const double exact = packing_fraction(p, r).packing_fraction;
  double amin = 1e300;
  for (const auto& s : p.shapes) amin = std::min(amin, s.min_semi_axis());
  VoxelOptions o;
  o.voxel_size = amin / double(state.range(1));
  o.boundary_samples = int(state.range(2));
  VoxelPackingFraction v;
  for (auto _ : state) v = voxel_packing_fraction(p, r, o);
  state.counters["particles"] = double(p.size());
  state.counters["amin_over_h"] = double(state.range(1));
  state.counters["boundary_samples"] = double(state.range(2));
  state.counters["phi_rel_error"] = (v.packing_fraction - exact) / exact;
  state.counters["active_voxels"] = double(v.active_voxels);
  state.SetLabel(which == 1 ? "prolate 2:1:1" : "carrot");
}

void BM_ExactPhiTolerance(benchmark::State& state) {
  // Cut-particle cubature: requested relative tolerance vs achieved error (against 1e-12) and time.
  const Packing& p = carrots();
  const Region r = Region::box({0.3, 0.3, 0.3}, {4.0, 3.9, 4.2});
  static const double ref = packing_fraction(p, r, {1e-12}).solid_volume;
  PackingFractionOptions o;
  o.relative_tolerance = std::pow(10.0, -double(state.range(0)));
  PackingFractionResult res;
  for (auto _ : state) res = packing_fraction(p, r, o);
  state.counters["tolerance_exp"] = -double(state.range(0));
  state.counters["cut_particles"] = double(res.particles_cut);
  state.counters["solid_volume_rel_error"] = std::abs(res.solid_volume - ref) / ref;
  state.counters["error_bound_rel"] = res.error_bound / ref;
}

}  // namespace

BENCHMARK(BM_SetVoronoiAccuracy)
    ->ArgsProduct({{0, 1, 2}, {50, 100, 200, 400, 800, 1600}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_VoxelAccuracy)
    ->ArgsProduct({{1, 2}, {2, 4, 8, 16}, {4}})
    ->Args({1, 8, 2})
    ->Args({1, 8, 8})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_ExactPhiTolerance)->DenseRange(4, 10, 2)->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();
