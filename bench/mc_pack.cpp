// Monte Carlo packer benchmarks and the single-run driver used by scripts/bench-mc.sh.
//
//   bench_mc_pack run [--shape S] [--n N] [--sigma 0.25] [--diameters FILE] [--seed S] [--threads T]
//                     [--tolerance X] [--phi0 P] [--growth-rate K] [--growth-window W]
//                     [--growth-stall F] [--split spec|com] [--combine sum|average]
//                     [--rotation as_written|normalised|none] [--relaxation W] [--max-sweeps M]
//                     [--max-seconds S] [--boundary periodic|container] [--margin M]
//                     [--contact-tolerance T]
//     packs one assembly and prints one JSON line (time, sweeps, phi, overlaps, ...).
//     --diameters reads one diameter per line (PackingGeneration's diameters.txt, written by
//     /work/shared/peers/mc/gen_input.py) so that both programs pack the very same spheres.
//   bench_mc_pack [google benchmark flags]
//     time to converge for spheres and the presets at N = 1000 (Google Benchmark).
#include "grainpack/geometry/packing.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"
#include "grainpack/packing/mc.hpp"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using namespace grainpack;

// Truncated log-normal of the major semi-length (ln r ~ N(0, sigma) on [0.2, 2.5], rejection),
// Box-Muller on 53-bit uniforms; sigma = 0: all r = 1.
Packing make_set(const std::string& shape, std::size_t n, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  Packing p;
  p.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    double r = 1.0;
    if (sigma > 0.0) do {
        r = std::exp(sigma * std::sqrt(-2.0 * std::log(u())) * std::cos(6.283185307179586 * u()));
      } while (r < 0.2 || r > 2.5);
    p.add(static_cast<std::int64_t>(i), shape, make_preset_shape(shape, r), Pose{});
  }
  return p;
}

Packing read_diameters(const std::string& shape, const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file);
  Packing p;
  double d;
  std::int64_t id = 0;
  while (in >> d) p.add(id++, shape, make_preset_shape(shape, 0.5 * d), Pose{});
  return p;
}

int run_one(int argc, char** argv) {
  std::string shape = "sphere", diameters, split = "spec", combine = "sum", rotation = "normalised",
              boundary = "periodic";
  std::size_t n = 1000;
  double sigma = 0.25;
  McOptions o;
  o.rotation = McRotation::normalised;
  for (int a = 2; a < argc; ++a) {
    const std::string k = argv[a];
    if (a + 1 >= argc) throw std::invalid_argument("missing value for " + k);
    const std::string v = argv[++a];
    if (k == "--shape") shape = v;
    else if (k == "--n") n = std::stoul(v);
    else if (k == "--sigma") sigma = std::stod(v);
    else if (k == "--diameters") diameters = v;
    else if (k == "--seed") o.seed = std::stoull(v);
    else if (k == "--threads") o.threads = std::stoi(v);
    else if (k == "--tolerance") o.tolerance = std::stod(v);
    else if (k == "--phi0") o.phi0 = std::stod(v);
    else if (k == "--growth-rate") o.growth_rate = std::stod(v);
    else if (k == "--growth-window") o.growth_window = std::stoi(v);
    else if (k == "--growth-stall") o.growth_stall_fraction = std::stod(v);
    else if (k == "--relaxation") o.relaxation = std::stod(v);
    else if (k == "--max-sweeps") o.max_sweeps = std::stoll(v);
    else if (k == "--max-seconds") o.max_seconds = std::stod(v);
    else if (k == "--margin") o.verlet_margin = std::stod(v);
    else if (k == "--contact-tolerance") o.contact_tolerance = std::stod(v);
    else if (k == "--split") split = v;
    else if (k == "--combine") combine = v;
    else if (k == "--rotation") rotation = v;
    else if (k == "--boundary") boundary = v;
    else throw std::invalid_argument("unknown option " + k);
  }
  o.mass_split = split == "com" ? McMassSplit::centre_of_mass : McMassSplit::spec;
  o.combine = combine == "average" ? McCombine::average : McCombine::sum;
  o.rotation = rotation == "as_written" ? McRotation::as_written
               : rotation == "none"     ? McRotation::none
                                        : McRotation::normalised;
  o.boundary = boundary == "container" ? McBoundary::container : McBoundary::periodic;
  const Packing a = diameters.empty() ? make_set(shape, n, sigma, 20240611) : read_diameters(shape, diameters);
  Packing out;
  const McResult r = pack_mc(a, o, out);
  int threads = 1;
#ifdef _OPENMP
  threads = o.threads > 0 ? o.threads : omp_get_max_threads();
#endif
  nlohmann::json j = {{"shape", shape},
                      {"n", a.size()},
                      {"sigma", diameters.empty() ? sigma : -1.0},
                      {"input", diameters.empty() ? "grainpack log-normal" : diameters},
                      {"threads", threads},
                      {"tolerance", o.tolerance},
                      {"phi0", o.phi0},
                      {"growth_rate", o.growth_rate},
                      {"growth_window", o.growth_window},
                      {"growth_stall", o.growth_stall_fraction},
                      {"split", to_string(o.mass_split)},
                      {"combine", to_string(o.combine)},
                      {"rotation", to_string(o.rotation)},
                      {"relaxation", o.relaxation},
                      {"boundary", to_string(o.boundary)},
                      {"converged", r.converged},
                      {"stop", r.stop_reason},
                      {"sweeps", r.sweeps},
                      {"growths", r.growths},
                      {"rebuilds", r.rebuilds},
                      {"phi", r.phi},
                      {"mean_overlap", r.mean_overlap},
                      {"max_overlap", r.max_overlap},
                      {"pairs", r.overlapping_pairs},
                      {"seconds", r.seconds_total},
                      {"seconds_broad", r.seconds_broad},
                      {"seconds_narrow", r.seconds_narrow},
                      {"seconds_update", r.seconds_update},
                      {"contact_queries", r.contact_counters.queries},
                      {"contact_failures", r.contact_counters.failures},
                      {"contact_fallbacks", r.contact_counters.fallbacks},
                      {"contact_iterations", r.contact_counters.iterations},
                      {"rejected_previous_normal", r.rejected_previous_normal},
                      {"rejected_centre_line", r.rejected_centre_line},
                      {"solver_separated", r.solver_separated},
                      {"candidate_pairs", r.candidate_pairs}};
  std::cout << j.dump() << std::endl;
  return 0;
}

void BM_McPack(benchmark::State& state, const std::string& shape, double sigma) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Packing a = make_set(shape, n, sigma, 20240611);
  McOptions o;
  o.rotation = McRotation::normalised;
  McResult r;
  for (auto _ : state) {
    Packing out;
    r = pack_mc(a, o, out);
    benchmark::DoNotOptimize(out.poses.data());
  }
  state.counters["phi"] = r.phi;
  state.counters["sweeps"] = static_cast<double>(r.sweeps);
  state.counters["converged"] = r.converged ? 1 : 0;
}

}  // namespace

BENCHMARK_CAPTURE(BM_McPack, sphere_lognormal, std::string("sphere"), 0.25)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_McPack, sphere_mono, std::string("sphere"), 0.0)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_McPack, prolate, std::string("prolate"), 0.25)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_McPack, oblate, std::string("oblate"), 0.25)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_McPack, carrot, std::string("carrot"), 0.25)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_McPack, half_dome, std::string("half-dome"), 0.25)->Arg(1000)->Unit(benchmark::kSecond)->Iterations(1);

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "run") == 0) {
    try {
      return run_one(argc, argv);
    } catch (const std::exception& e) {
      std::cerr << "bench_mc_pack: " << e.what() << "\n";
      return 2;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
