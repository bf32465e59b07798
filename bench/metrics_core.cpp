// Cost of the packing metrics at 100 000 particles (spheres and ellipsoids), each metric alone and
// all together (compute_metrics without set-Voronoi). scripts/bench-metrics.sh turns the JSON
// output into the docs/metrics.md tables.
#include "grainpack/metrics/metrics.hpp"

#include "metrics_common.hpp"

#include <benchmark/benchmark.h>

using namespace grainpack;

namespace {

// 25^3 FCC cells = 62 500 spheres; 29^3 * 4 = 97 556; use 29 (closest to 1e5 with FCC).
const Packing& spheres_100k() {
  static const Packing p = bench::fcc_spheres(29, 0.02, 1.0, 1);
  return p;
}
const Packing& ellipsoids_100k() {
  // 46^3 = 97 336 prolate spheroids 2:1:1 (a = 0.5), spacing 1.02: bounding spheres overlap, bodies
  // mostly do not, so the narrow phase runs the general solver on every candidate pair.
  static const Packing p = bench::jittered_shapes(PolyEllipsoid::ellipsoid(0.5, 0.25, 0.25), 46, 1.02, 0.05, 2);
  return p;
}

void set_counters(benchmark::State& state, const Packing& p) {
  state.counters["particles"] = double(p.size());
  state.counters["us_per_particle"] = benchmark::Counter(double(p.size()) * 1e-6,
                                                         benchmark::Counter::kIsIterationInvariantRate |
                                                             benchmark::Counter::kInvert);
}

const Packing& pick(int which) { return which == 0 ? spheres_100k() : ellipsoids_100k(); }
const char* label(int which) { return which == 0 ? "spheres" : "prolate 2:1:1"; }

void BM_PackingFractionCentral(benchmark::State& state) {
  const Packing& p = pick(int(state.range(0)));
  const Region r = domain_region(p).eroded(0.1 * domain_region(p).bounding_box().upper.x());
  for (auto _ : state) benchmark::DoNotOptimize(packing_fraction(p, r).packing_fraction);
  set_counters(state, p);
  state.SetLabel(label(int(state.range(0))));
}

void BM_Profile(benchmark::State& state) {
  const Packing& p = pick(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(packing_fraction_profile(p, domain_region(p), 40).phi[0]);
  set_counters(state, p);
  state.SetLabel(label(int(state.range(0))));
}

void BM_Contacts(benchmark::State& state) {
  const Packing& p = pick(int(state.range(0)));
  std::size_t pairs = 0;
  for (auto _ : state) pairs = find_contacts(p, {1e-2}).pairs.size();
  set_counters(state, p);
  state.counters["pairs"] = double(pairs);
  state.SetLabel(label(int(state.range(0))));
}

void BM_Rdf(benchmark::State& state) {
  const Packing& p = pick(int(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(radial_distribution(p).g[0]);
  set_counters(state, p);
  state.SetLabel(label(int(state.range(0))));
}

void BM_Laguerre(benchmark::State& state) {
  const Packing& p = spheres_100k();
  VoronoiOptions o;
  o.allow_periodic_triangulation = state.range(0) == 1;
  std::string method;
  for (auto _ : state) method = local_packing_fraction(p, o).method;
  set_counters(state, p);
  state.SetLabel(method);
}

void BM_AllMetrics(benchmark::State& state) {
  const Packing& p = pick(int(state.range(0)));
  MetricsOptions o;
  // Ellipsoids: set-Voronoi is reported separately (metrics_accuracy), per surface point.
  o.compute_voronoi = state.range(0) == 0;
  for (auto _ : state) benchmark::DoNotOptimize(compute_metrics(p, o).coordination.mean);
  set_counters(state, p);
  state.SetLabel(std::string(label(int(state.range(0)))) + (o.compute_voronoi ? " incl. Laguerre" : " no Voronoi"));
}

void BM_SetVoronoiCost(benchmark::State& state) {
  // Cost per surface point: 1000 prolates, points per particle from the argument.
  static const Packing p = bench::jittered_shapes(PolyEllipsoid::ellipsoid(0.5, 0.25, 0.25), 10, 1.02, 0.05, 3);
  VoronoiOptions o;
  o.points_per_particle = int(state.range(0));
  std::size_t points = 0;
  for (auto _ : state) points = local_packing_fraction(p, o).points;
  state.counters["points"] = double(points);
  state.counters["points_per_particle"] = double(state.range(0));
  state.counters["us_per_point"] =
      benchmark::Counter(double(points) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_PackingFractionCentral)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Profile)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Contacts)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Rdf)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Laguerre)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_AllMetrics)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_SetVoronoiCost)->Arg(100)->Arg(400)->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();
