// Broad phase timing (grainpack only): build + candidate_pairs of the cell hierarchy for
// log-normal spheres (ln r ~ N(0, 0.25) on [0.2, 2.5], bounding-radius ratio up to 12.5) at
// packing fraction 0.64 in a periodic cube, N = 1e3 ... 1e5, margin 0.1 of the mean radius.
#include "grainpack/geometry/neighbour_search.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

struct Cloud {
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  grainpack::Domain domain;
};

Cloud make_cloud(std::size_t n) {
  std::mt19937_64 rng(42);
  auto u = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  Cloud c;
  double volume = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double r;
    do {
      r = std::exp(0.25 * std::sqrt(-2.0 * std::log(u())) * std::cos(6.283185307179586 * u()));
    } while (r < 0.2 || r > 2.5);
    c.radii.push_back(r);
    volume += 4.18879020478639 * r * r * r;
  }
  const double L = std::cbrt(volume / 0.64);
  for (std::size_t i = 0; i < n; ++i) c.centres.emplace_back(L * u(), L * u(), L * u());
  c.domain = grainpack::Domain::periodic(Eigen::Vector3d::Constant(L));
  return c;
}

void BM_BuildAndPairs(benchmark::State& state) {
  const Cloud c = make_cloud(static_cast<std::size_t>(state.range(0)));
  auto search = grainpack::make_cell_hierarchy_search();
  search->set_threads(static_cast<int>(state.range(1)));
  std::vector<grainpack::CandidatePair> pairs;
  for (auto _ : state) {
    search->build(c.centres, c.radii, c.domain, 0.1);
    search->candidate_pairs(pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["pairs_per_particle"] = static_cast<double>(pairs.size()) / static_cast<double>(state.range(0));
  state.counters["ns_per_particle"] = benchmark::Counter(static_cast<double>(state.range(0)),
                                                         benchmark::Counter::kIsIterationInvariantRate |
                                                             benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_BuildAndPairs)->ArgsProduct({{1000, 10000, 100000}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
