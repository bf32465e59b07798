// DEM benchmarks (issue 5 goals), run by scripts/bench-dem.sh, which writes docs/dem.md:
//  * BM_PeerScene/N/threads/friction: the peer deposition of ../shared/peers/dem.md (the very
//    assembly of gen_assembly.py, E = 1e7 Pa, nu = 0.3, e = 0.5, mu = 0.5, dt = 3.5639e-3 s,
//    4209 steps); particle-steps/s of the time loop; the final state is written as
//    id,x,y,z,r,vx,vy,vz CSV for the peers' analyze.py (same phi/CN definitions as LIGGGHTS').
//    Environment: DEM_PEER_INIT (folder with init_N<N>.csv/.json), DEM_BENCH_OUT (output folder),
//    DEM_STEPS (override the step count).
//  * BM_ShapeCost/shape: the same number of particles of each preset, deposited for 2 s of
//    simulated time: particle-steps/s per shape (the cost of non-spherical contacts).
//  * BM_SafetyFactor/percent: accuracy vs cost of the time step: two-body restitution and energy
//    error, settled phi and Z of a small bed, wall time.
//  * BM_MachineCeiling: what two threads can give on this machine at this moment, independent of
//    the DEM code: the wall-clock speed-up of a compute-only loop (no memory traffic, no
//    synchronisation) and the cost of an OpenMP fork/join and of a barrier (with the run's
//    OMP_WAIT_POLICY), the two synchronisations of a DEM step.

#include "grainpack/dem/simulation.hpp"

#include <benchmark/benchmark.h>
#include <omp.h>

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

namespace {

using namespace grainpack;
using Eigen::Quaterniond;
using Eigen::Vector3d;

/// CPU seconds of this process (all threads). On a shared machine the wall time of a run depends
/// on what else runs; the CPU time much less, so the tables give both.
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string env(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : fallback;
}

struct PeerInit {
  Packing packing;
  double width = 0.0;
};

PeerInit read_peer_init(int n) {
  const std::filesystem::path dir = env("DEM_PEER_INIT", "peer-runs/init");
  const auto csv = dir / ("init_N" + std::to_string(n) + ".csv");
  const auto json = dir / ("init_N" + std::to_string(n) + ".json");
  std::ifstream in(csv);
  if (!in) throw std::runtime_error("cannot read " + csv.string() + " (run gen_assembly.py -n " + std::to_string(n) + ")");
  PeerInit p;
  std::string line;
  std::getline(in, line);  // header id,x,y,z,r
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string f;
    double v[5];
    for (double& x : v) {
      std::getline(ss, f, ',');
      x = std::stod(f);
    }
    p.packing.add(std::int64_t(v[0]), "sphere", PolyEllipsoid::sphere(v[4]),
                  Pose(Vector3d(v[1], v[2], v[3]), Quaterniond::Identity()));
  }
  std::ifstream jin(json);
  std::stringstream js;
  js << jin.rdbuf();
  const std::string text = js.str();
  const auto k = text.find("\"W\":");
  if (k == std::string::npos) throw std::runtime_error("no W in " + json.string());
  p.width = std::stod(text.substr(k + 4));
  return p;
}

DemScene peer_scene(bool friction, int threads, double mean_radius) {
  DemScene s;
  s.effects = DemEffects{true, true, true, friction, false, true};
  s.material.young = 1.0e7;
  s.material.poisson = 0.3;
  s.material.density = 2650.0;
  s.material.restitution = 0.5;
  s.material.friction = 0.5;
  s.material.wall_friction = 0.5;
  s.accuracy.time_step = 3.5639e-3;
  s.accuracy.skin = 0.4 / mean_radius;  // LIGGGHTS `neighbor 0.4 bin`
  s.output.progress_interval = 0.0;
  s.threads = threads;
  return s;
}

DemBoundary box(double w) {
  DemBoundary b;
  b.planes.push_back(Plane{Vector3d::UnitZ(), 0.0});
  b.planes.push_back(Plane{Vector3d::UnitX(), 0.0});
  b.planes.push_back(Plane{-Vector3d::UnitX(), -w});
  b.planes.push_back(Plane{Vector3d::UnitY(), 0.0});
  b.planes.push_back(Plane{-Vector3d::UnitY(), -w});
  b.domain.kind = Domain::Kind::box_container;
  b.domain.upper = Vector3d(w, w, 100.0);
  return b;
}

void BM_PeerScene(benchmark::State& state) {
  const int n = int(state.range(0));
  const int threads = int(state.range(1));
  const bool friction = state.range(2) != 0;
  PeerInit init;
  try {
    init = read_peer_init(n);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  double rmean = 0.0;
  for (const auto& s : init.packing.shapes) rmean += s.max_semi_axis();
  rmean /= double(init.packing.size());
  const std::uint64_t steps = std::stoull(env("DEM_STEPS", "4209"));
  for (auto _ : state) {
    DemSystem sys(init.packing, peer_scene(friction, threads, rmean), box(init.width));
    const double cpu0 = process_cpu_seconds();
    sys.step(steps);
    const double cpu = process_cpu_seconds() - cpu0;
    const DemTimings& t = sys.timings();
    state.SetIterationTime(t.total);
    state.counters["particle_steps_per_s"] = double(n) * double(steps) / t.total;
    state.counters["cpu_s"] = cpu;
    state.counters["wall_s"] = t.total;
    state.counters["particle_steps_per_cpu_s"] = double(n) * double(steps) / cpu;
    state.counters["forces_s"] = t.forces;
    state.counters["neighbour_s"] = t.neighbour;
    state.counters["integrate_s"] = t.integrate;
    state.counters["builds"] = double(t.neighbour_builds);
    const std::filesystem::path out = env("DEM_BENCH_OUT", ".");
    std::filesystem::create_directories(out);
    const auto file = out / ("grainpack_N" + std::to_string(n) + "_t" + std::to_string(threads) +
                             (friction ? "" : "_frictionless") + ".csv");
    std::ofstream f(file);
    f << "id,x,y,z,r,vx,vy,vz\n";
    f.precision(12);
    for (std::size_t i = 0; i < sys.size(); ++i) {
      const Vector3d x = sys.centroid(i), v = sys.velocity(i);
      f << init.packing.ids[i] << ',' << x.x() << ',' << x.y() << ',' << x.z() << ','
        << init.packing.shapes[i].max_semi_axis() << ',' << v.x() << ',' << v.y() << ',' << v.z() << '\n';
    }
  }
}
BENCHMARK(BM_PeerScene)
    ->ArgNames({"N", "threads", "friction"})
    ->Args({1000, 1, 1})
    ->Args({1000, 1, 0})
    ->Args({5000, 1, 1})
    ->Args({20000, 1, 1})
    ->Args({20000, 2, 1})
    ->Args({20000, 1, 0})
    ->Args({5000, 2, 1})
    ->Args({5000, 1, 0})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

void BM_ShapeCost(benchmark::State& state) {
  static const char* names[5] = {"sphere", "prolate", "oblate", "carrot", "half-dome"};
  const char* shape = names[state.range(0)];
  DemScene s;
  s.assembly.shape_name = shape;
  s.assembly.shape_ratios = shape_preset(shape).ratios;
  s.assembly.count = std::size_t(std::stoul(env("DEM_SHAPE_COUNT", "300")));
  s.assembly.seed = 3;
  s.material.young = 1e7;
  s.output.progress_interval = 0.0;
  s.rest.max_time = 2.0;  // fixed simulated time: the fall and the first impacts
  s.rest.kinetic_ratio = 1e-30;  // never "at rest" before max_time
  for (auto _ : state) {
    const double cpu0 = process_cpu_seconds();
    const DepositionResult r = run_deposition(s);
    const double cpu = process_cpu_seconds() - cpu0;
    state.SetIterationTime(r.timings.total);
    const double ps = double(r.steps) * double(r.packing.size());
    state.counters["particle_steps_per_s"] = ps / r.timings.total;
    // Includes placement and the rest checks (small next to the time loop).
    state.counters["particle_steps_per_cpu_s"] = ps / cpu;
    state.counters["steps"] = double(r.steps);
    state.counters["dt"] = r.time_step;
    state.counters["contacts"] = double(r.contacts.size());
    state.counters["narrow_queries"] = double(r.contact_counters.queries);
    state.SetLabel(shape);
  }
}
BENCHMARK(BM_ShapeCost)->DenseRange(0, 4)->UseManualTime()->Iterations(1)->Unit(benchmark::kSecond);

/// Two-body impact at safety factor f: |e_measured - e| / e and, for e = 1, the energy error.
void impact_errors(double f, double& e_err, double& energy_err) {
  for (double e : {0.5, 1.0}) {
    DemScene s;
    s.effects = DemEffects{false, true, true, false, false, false};
    s.material.young = 1e7;
    s.material.restitution = e;
    s.accuracy.safety_factor = f;
    s.output.progress_interval = 0.0;
    Packing p;
    p.add(0, "sphere", PolyEllipsoid::sphere(1.0), Pose(Vector3d(0, 0, 0), Quaterniond::Identity()));
    p.add(1, "sphere", PolyEllipsoid::sphere(1.0), Pose(Vector3d(2.001, 0, 0), Quaterniond::Identity()));
    DemSystem sys(p, s, DemBoundary{});
    sys.set_velocity(0, Vector3d(1, 0, 0));
    sys.set_velocity(1, Vector3d(-1, 0, 0));
    const double e0 = sys.energy().mechanical();
    bool touched = false;
    for (int k = 0; k < 1000000; ++k) {
      sys.step();
      const double gap = (sys.centroid(1) - sys.centroid(0)).norm() - 2.0;
      if (gap < 0) touched = true;
      if (touched && gap >= 0) break;
    }
    const double em = (sys.velocity(1).x() - sys.velocity(0).x()) / 2.0;
    if (e < 1.0)
      e_err = std::abs(em - e) / e;
    else
      energy_err = std::abs(sys.energy().mechanical() - e0) / e0;
  }
}

void BM_SafetyFactor(benchmark::State& state) {
  const double f = double(state.range(0)) / 100.0;
  for (auto _ : state) {
    double e_err = 0, en_err = 0;
    impact_errors(f, e_err, en_err);
    DemScene s;
    s.assembly.shape_name = "sphere";
    s.assembly.count = 250;
    s.assembly.sizes.kind = SizeDistribution::Kind::constant;
    s.assembly.sizes.constant = 0.005;
    s.assembly.seed = 7;
    s.material.young = 1e7;
    s.container.periodic_sides = true;
    s.container.width = 0.05;
    s.placement.column_fraction = 0.3;
    s.rest.max_time = 3.0;
    s.accuracy.safety_factor = f;
    s.accuracy.max_safety_factor = std::max(0.5, f);
    s.output.progress_interval = 0.0;
    double phi = std::nan(""), z = std::nan(""), wall = 0.0;
    bool ok = true;
    try {
      const DepositionResult r = run_deposition(s);
      wall = r.timings.total;
      double top = 0.0;
      for (const auto& p : r.packing.poses) top = std::max(top, p.position.z());
      const double lo = 0.03, hi = top - 0.02, rr = 0.005;
      double v = 0.0;
      std::size_t inside = 0, pairs = 0;
      for (const auto& p : r.packing.poses) {
        const double zc = p.position.z();
        auto below = [&](double zz) {
          const double h = std::clamp(zz - (zc - rr), 0.0, 2 * rr);
          return M_PI * h * h * (3 * rr - h) / 3.0;
        };
        v += std::max(0.0, below(hi) - below(lo));
        if (zc > lo && zc < hi) ++inside;
      }
      phi = v / (0.05 * 0.05 * (hi - lo));
      // Z: particle-particle contacts of particles with centre in [lo, hi], both ends counted.
      std::map<std::int64_t, double> zpos;
      for (std::size_t i = 0; i < r.packing.size(); ++i) zpos[r.packing.ids[i]] = r.packing.poses[i].position.z();
      for (const auto& c : r.contacts) {
        if (c.wall >= 0) continue;
        const double za = zpos[c.id_a], zb = zpos[c.id_b];
        pairs += (za > lo && za < hi) + (zb > lo && zb < hi);
      }
      z = inside ? double(pairs) / double(inside) : 0.0;
      state.counters["settled"] = r.settled;
    } catch (const std::exception& e) {
      ok = false;
    }
    state.SetIterationTime(std::max(wall, 1e-9));
    state.counters["restitution_error"] = e_err;
    state.counters["energy_error"] = en_err;
    state.counters["phi"] = phi;
    state.counters["Z"] = z;
    state.counters["wall_s"] = wall;
    state.counters["stable"] = ok;
  }
}
BENCHMARK(BM_SafetyFactor)
    ->Arg(10)
    ->Arg(20)
    ->Arg(30)
    ->Arg(50)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

/// Work of one thread in BM_MachineCeiling: eight independent multiply-add chains (enough to keep a
/// core's floating-point pipes busy), registers only. Returns the sum so that it is not optimised
/// away.
double compute_only(long iterations) {
  double c[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  for (long k = 0; k < iterations; ++k)
    for (double& x : c) x = x * 0.999999999 + 1e-9;
  double s = 0.0;
  for (double x : c) s += x;
  return s;
}

void BM_MachineCeiling(benchmark::State& state) {
  constexpr long kIterations = 100'000'000;  // ~0.4 s per thread at 2 GHz
  constexpr int kRegions = 20000;             // fork/joins and barriers timed
  for (auto _ : state) {
    double wall[3] = {0, 0, 0};
    double sink = 0.0;
    for (int t = 1; t <= 2; ++t) {
      const double t0 = omp_get_wtime();
#pragma omp parallel num_threads(t) reduction(+ : sink)
      sink += compute_only(kIterations);  // the same work per thread: ideal time is constant
      wall[t] = omp_get_wtime() - t0;
    }
    // Fork/join: an almost empty region (one store per thread), as a DEM step opens each.
    std::vector<double> slot(16 * 2, 0.0);  // one cache line per thread
    double t0 = omp_get_wtime();
    for (int k = 0; k < kRegions; ++k) {
#pragma omp parallel num_threads(2)
      slot[16 * omp_get_thread_num()] += 1.0;
    }
    const double fork_join = (omp_get_wtime() - t0) / kRegions;
    // Barrier inside one region, as between the drift, pair and particle passes.
    t0 = omp_get_wtime();
#pragma omp parallel num_threads(2)
    for (int k = 0; k < kRegions; ++k) {
      slot[16 * omp_get_thread_num()] += 1.0;
#pragma omp barrier
    }
    const double barrier = (omp_get_wtime() - t0) / kRegions;
    benchmark::DoNotOptimize(sink);
    benchmark::DoNotOptimize(slot.data());
    state.SetIterationTime(wall[1] + wall[2]);
    // Two threads did twice the work of one: speed-up = 2 t1 / t2 (2 on two free cores).
    state.counters["compute_speedup_2"] = 2.0 * wall[1] / wall[2];
    state.counters["fork_join_us"] = 1e6 * fork_join;
    state.counters["barrier_us"] = 1e6 * barrier;
  }
}
BENCHMARK(BM_MachineCeiling)->UseManualTime()->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
