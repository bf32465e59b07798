// Metrics of real Monte Carlo packings (ALGORITHMS validation cases 12 and 17), measured rather
// than timed: every benchmark packs one assembly with grainpack's MC (packing/, the study's
// settings: centre-of-mass split, sum, normalised rotation, tolerance 1e-4 unless varied), then
// reports the metrics as counters. scripts/bench-metrics.sh (ONLY=mc) turns the JSON output into
// the "MC packings" tables of docs/metrics.md.
//
//   BM_McSpheres/dist/kappa_x1e4/tol_exp/N/seed : coordination Z(eps) with and without rattlers,
//       the contact-only Z of the overlapping pairs, g(r) peaks (x = r/(R_i+R_j)), phi; dist 0 =
//       monodisperse (r = 1), 1 = the spec's truncated log-normal (sigma 0.25 on [0.2, 2.5]).
//   BM_McFabric/shape/N/seed : contact-normal and orientation fabric anisotropy of a periodic MC
//       packing of a preset (0 sphere, 1 prolate, 2 oblate, 3 carrot, 4 half-dome) and of its
//       random initial orientations, with the number of contacts.
#include "grainpack/geometry/assembly.hpp"
#include "grainpack/metrics/contact_network.hpp"
#include "grainpack/metrics/fabric.hpp"
#include "grainpack/metrics/rdf.hpp"
#include "grainpack/packing/mc.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

using namespace grainpack;

namespace {

constexpr const char* shape_names[] = {"sphere", "prolate", "oblate", "carrot", "half-dome"};

AssemblySpec assembly_spec(const std::string& shape, bool monodisperse, std::size_t n, std::uint64_t seed) {
  AssemblySpec s;
  s.shape_name = shape;
  s.shape_ratios = parse_shape_ratios(shape);
  s.count = n;
  s.seed = seed;
  if (monodisperse) {
    s.sizes.kind = SizeDistribution::Kind::constant;
    s.sizes.constant = 1.0;
  }  // else the spec's default: truncated log-normal r0 = 1, sigma = 0.25 on [0.2, 2.5]
  return s;
}

McOptions study_mc(double kappa, double tolerance, std::uint64_t seed) {
  McOptions o;  // the study's settings (apps/grainpack/study.cpp default_study_mc)
  o.seed = seed;
  o.threads = 1;  // deterministic and a fair CPU time
  o.mass_split = McMassSplit::centre_of_mass;
  o.rotation = McRotation::normalised;
  o.growth_rate = kappa;
  o.tolerance = tolerance;
  o.progress_interval = 1e9;
  return o;
}

double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

// The gap tolerances of the coordination sweep; counter names z_<k>, znr_<k>, rat_<k>.
const std::vector<double> kEps = {1e-6, 1e-5, 1e-4, 1e-3, 1e-2};

void BM_McSpheres(benchmark::State& state) {
  const bool mono = state.range(0) == 0;
  const double kappa = double(state.range(1)) * 1e-4;
  const double tol = std::pow(10.0, -double(state.range(2)));
  const auto n = std::size_t(state.range(3));
  const auto seed = std::uint64_t(state.range(4));
  const Packing assembly = make_assembly(assembly_spec("sphere", mono, n, seed));
  Packing p;
  McResult r;
  double cpu = 0.0;
  for (auto _ : state) {
    const double c0 = cpu_seconds();
    r = pack_mc(assembly, study_mc(kappa, tol, seed), p);
    cpu = cpu_seconds() - c0;
  }
  ContactNetworkOptions co;
  co.max_relative_gap = kEps.back();
  const ContactNetwork net = find_contacts(p, co);
  const auto sweep = coordination_vs_tolerance(net, kEps, 4);
  for (std::size_t k = 0; k < kEps.size(); ++k) {
    const std::string e = std::to_string(int(std::lround(-std::log10(kEps[k]))));
    state.counters["z_" + e] = sweep[k].mean;
    state.counters["znr_" + e] = sweep[k].mean_without_rattlers;
    state.counters["rat_" + e] = double(sweep[k].rattlers) / double(n);
  }
  // Contacts that are overlaps (gap < 0): the network the packer itself sees.
  std::size_t overlaps = 0;
  for (const ContactPair& c : net.pairs) overlaps += c.relative_gap < 0.0 ? 1 : 0;
  state.counters["z_overlap"] = 2.0 * double(overlaps) / double(n);
  const CoordinationResult at0 = coordination_number(net, 0.0, 4);
  state.counters["znr_overlap"] = at0.mean_without_rattlers;
  state.counters["rat_overlap"] = double(at0.rattlers) / double(n);
  // g(x), x = r / (R_i + R_j) = r / d for equal spheres; bins of 0.01.
  RdfOptions ro;
  ro.normalise_by_radii = true;
  ro.r_max = 3.0;
  ro.bins = 300;
  const Rdf g = radial_distribution(p, ro);
  const double p1 = rdf_peak(g, 0.9, 1.3), p2a = rdf_peak(g, 1.6, 1.85), p2b = rdf_peak(g, 1.9, 2.15);
  auto g_at = [&](double x) {
    const auto it = std::min_element(g.r.begin(), g.r.end(), [&](double a, double b) { return std::abs(a - x) < std::abs(b - x); });
    return g.g[std::size_t(it - g.r.begin())];
  };
  double g_min = 1e300;  // the dip between the two parts of the second peak
  for (std::size_t b = 0; b < g.r.size(); ++b)
    if (g.r[b] > p2a && g.r[b] < p2b) g_min = std::min(g_min, g.g[b]);
  state.counters["rdf_peak1"] = p1;
  state.counters["rdf_g1"] = g_at(p1);
  state.counters["rdf_peak2a"] = p2a;
  state.counters["rdf_g2a"] = g_at(p2a);
  state.counters["rdf_peak2b"] = p2b;
  state.counters["rdf_g2b"] = g_at(p2b);
  state.counters["rdf_gmin2"] = g_min;
  state.counters["phi"] = r.phi;
  state.counters["sweeps"] = double(r.sweeps);
  state.counters["growths"] = double(r.growths);
  state.counters["converged"] = r.converged ? 1.0 : 0.0;
  state.counters["mean_overlap"] = r.mean_overlap;
  state.counters["max_overlap"] = r.max_overlap;
  state.counters["cpu_s"] = cpu;
  state.counters["particles"] = double(n);
  state.counters["kappa"] = kappa;
  state.counters["tolerance"] = tol;
  state.counters["seed"] = double(seed);
  const FabricTensor f = contact_normal_fabric(net, 1e-3);
  state.counters["anisotropy"] = f.anisotropy;
  state.SetLabel(mono ? "monodisperse" : "log-normal");
}

void BM_McFabric(benchmark::State& state) {
  const int shape = int(state.range(0));
  const auto n = std::size_t(state.range(1));
  const auto seed = std::uint64_t(state.range(2));
  const Packing assembly = make_assembly(assembly_spec(shape_names[shape], false, n, seed));
  const McOptions o = study_mc(0.05, 1e-4, seed);
  Packing p;
  McResult r;
  double cpu = 0.0;
  for (auto _ : state) {
    const double c0 = cpu_seconds();
    r = pack_mc(assembly, o, p);
    cpu = cpu_seconds() - c0;
  }
  ContactNetworkOptions co;
  co.max_relative_gap = 1e-3;
  const ContactNetwork net = find_contacts(p, co);
  const FabricTensor f = contact_normal_fabric(net, 1e-3);
  std::size_t nc = 0;
  for (const ContactPair& c : net.pairs) nc += c.relative_gap <= 1e-3 ? 1 : 0;
  const FabricTensor u = orientation_fabric(p);
  const FabricTensor u0 = orientation_fabric(make_mc_initial_state(assembly, o));
  state.counters["anisotropy"] = f.anisotropy;
  state.counters["contacts"] = double(nc);
  state.counters["orientation_anisotropy"] = u.anisotropy;
  state.counters["initial_orientation_anisotropy"] = u0.anisotropy;
  state.counters["phi"] = r.phi;
  state.counters["converged"] = r.converged ? 1.0 : 0.0;
  state.counters["cpu_s"] = cpu;
  state.counters["particles"] = double(n);
  state.counters["seed"] = double(seed);
  state.SetLabel(shape_names[shape]);
}

void sphere_args(benchmark::internal::Benchmark* b) {
  // Z against the growth rate kappa (x 1e-4): monodisperse N = 2000, three seeds.
  for (int seed = 1; seed <= 3; ++seed)
    for (int k : {2000, 1000, 500, 200, 100, 50}) b->Args({0, k, 4, 2000, seed});
  b->Args({0, 20, 4, 2000, 1});
  // The stopping tolerance (1e-6 instead of 1e-4) at the study's kappa = 0.05.
  for (int seed = 1; seed <= 3; ++seed) b->Args({0, 500, 6, 2000, seed});
  // The study's assembly (log-normal), the same kappa sweep, one seed.
  for (int k : {2000, 500, 100, 50}) b->Args({1, k, 4, 2000, 1});
  // Larger N at the study's settings.
  b->Args({0, 500, 4, 10000, 1});
  b->Args({1, 500, 4, 10000, 1});
}

void fabric_args(benchmark::internal::Benchmark* b) {
  // Against N (spheres, oblate, carrot; four seeds, two at 4000, one at 8000).
  for (int shape : {0, 2, 3})
    for (int n : {500, 1000, 2000, 4000})
      for (int seed = 1; seed <= (n >= 4000 ? 2 : 4); ++seed) b->Args({shape, n, seed});
  for (int shape : {2, 3}) b->Args({shape, 8000, 1});
  // The study's N = 1000 over more seeds: 12 for oblate and carrot, 6 for prolate and half-dome.
  for (int shape : {2, 3})
    for (int seed = 5; seed <= 12; ++seed) b->Args({shape, 1000, seed});
  for (int shape : {1, 4})
    for (int seed = 1; seed <= 6; ++seed) b->Args({shape, 1000, seed});
}

}  // namespace

BENCHMARK(BM_McSpheres)->Apply(sphere_args)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_McFabric)->Apply(fabric_args)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

BENCHMARK_MAIN();
