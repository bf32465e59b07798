// Cost of the packing metrics at 100 000 particles (spheres and the four non-spherical presets in
// dense stretched-FCC packings), each metric alone and all together (compute_metrics; set-Voronoi
// of non-spheres separately, per surface point). scripts/bench-metrics.sh turns the JSON
// output into the docs/metrics.md tables.
#include "grainpack/metrics/metrics.hpp"

#include "metrics_common.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <utility>

using namespace grainpack;

namespace {

// The packings: 0 = spheres, 1-4 = prolate, oblate, carrot, half-dome. Each is 29^3 FCC cells
// = 97 556 particles (closest to 1e5 with FCC), centres jittered in the room freed by shrinking.
// Spheres: radii shrunk by up to 2 % (gaps up to ~2 %: few contacts at the 1e-3 tolerance, ~12
// candidates each). Non-spheres: the stretched FCC of bench::fcc_shapes shrunk by up to 0.2 %, so
// most FCC neighbours are within the 1e-3 contact tolerance (Z ~ 6-12 as in a dense packing; phi
// 0.52-0.74) and the narrow phase runs on every neighbour pair.
// `size` 1 is the 10^4 version (14^3 cells = 10 976 particles).
constexpr const char* shape_names[] = {"sphere", "prolate", "oblate", "carrot", "half-dome"};

const Packing& packing(int which, int size = 0) {
  static std::map<std::pair<int, int>, Packing> cache;
  auto it = cache.find({which, size});
  if (it == cache.end()) {
    const int n = size == 0 ? 29 : 14;
    Packing p = which == 0 ? bench::fcc_spheres(n, 0.02, 1.0, 1)
                           : bench::fcc_shapes(shape_names[which], n, 0.002, 1.0, unsigned(1 + which));
    it = cache.emplace(std::make_pair(which, size), std::move(p)).first;
  }
  return it->second;
}
const Packing& spheres_100k() { return packing(0); }

void set_counters(benchmark::State& state, const Packing& p) {
  state.counters["particles"] = double(p.size());
  state.counters["us_per_particle"] = benchmark::Counter(double(p.size()) * 1e-6,
                                                         benchmark::Counter::kIsIterationInvariantRate |
                                                             benchmark::Counter::kInvert);
}

const Packing& pick(int which) { return packing(which); }
std::string label(int which) { return which == 0 ? "spheres" : std::string(shape_names[which]) + " (aligned, FCC)"; }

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
  state.counters["pairs_per_particle"] = 2.0 * double(pairs) / double(p.size());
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
  const int which = int(state.range(0));
  const Packing& p = packing(which, int(state.range(1)));
  MetricsOptions o;
  // Non-spheres: set-Voronoi is reported separately (BM_SetVoronoiCost, per surface point).
  o.compute_voronoi = which == 0;
  double z = 0.0, phi = 0.0;
  for (auto _ : state) {
    const PackingMetrics m = compute_metrics(p, o);
    z = m.coordination.mean;
    phi = m.packing_fraction.packing_fraction;
  }
  set_counters(state, p);
  state.counters["z"] = z;
  state.counters["phi"] = phi;
  state.SetLabel(label(which) + (o.compute_voronoi ? " incl. Laguerre" : " no Voronoi"));
}

void BM_SetVoronoiCost(benchmark::State& state) {
  // Cost per surface point on the dense non-sphere packings: shape from range(0), FCC cells per
  // side from range(1) (8 -> 2048 particles, 14 -> 10 976), points per particle from range(2).
  const int which = int(state.range(0));
  static std::map<std::pair<int, int>, Packing> cache;
  const auto key = std::make_pair(which, int(state.range(1)));
  if (!cache.count(key))
    cache.emplace(key, bench::fcc_shapes(shape_names[which], int(state.range(1)), 0.002, 1.0, unsigned(10 + which)));
  const Packing& p = cache.at(key);
  VoronoiOptions o;
  o.points_per_particle = int(state.range(2));
  std::size_t points = 0;
  double mean = 0.0;
  for (auto _ : state) {
    const LocalPackingFraction l = local_packing_fraction(p, o);
    points = l.points;
    mean = l.mean;
  }
  state.counters["particles"] = double(p.size());
  state.counters["points"] = double(points);
  state.counters["points_per_particle"] = double(state.range(2));
  state.counters["local_phi_mean"] = mean;
  state.counters["us_per_point"] =
      benchmark::Counter(double(points) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(label(which));
}

}  // namespace

// Arg = packing (0 sphere, 1 prolate, 2 oblate, 3 carrot, 4 half-dome).
BENCHMARK(BM_PackingFractionCentral)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Profile)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Contacts)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Rdf)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Laguerre)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);
// Args = packing, size (0: 97 556 particles, 1: 10 976).
BENCHMARK(BM_AllMetrics)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0}})
    ->Args({1, 1})
    ->Args({3, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
// Args = shape, FCC cells per side, points per particle.
BENCHMARK(BM_SetVoronoiCost)
    ->Args({1, 8, 100})
    ->Args({1, 8, 400})
    ->Args({3, 8, 100})
    ->Args({3, 8, 400})
    ->Args({4, 8, 100})
    ->Args({1, 14, 100})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

BENCHMARK_MAIN();
