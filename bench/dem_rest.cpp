// When is a deposited bed at rest (issue 5)? One deposition per (shape, N, seed) of the study's
// DEM scene (default_dem_scene: spec sizes, E = 1e9 Pa, mu = 0.5, e = 0.5, box), run past the
// default (`rattlers`) rest criterion by REST_RUN_ON simulated seconds (default 10) and capped at
// REST_MAX_TIME (default 60). At every check it records both criteria, so one run gives
//   * t_all:      when the criterion of sessions 1-2 (mode `all`, two consecutive quiet checks)
//                 first held (NaN = not before the run ended),
//   * t_rattlers: when the default criterion held (start of its quiet window),
//   * phi and Z at each of the two and at the end of the run (extra simulated time), and
//   * the moving grains at the end: count, height in the bed, contacts, speed and spin.
// phi: central region of the bed (metrics::central_region, a band of 2 mean diameters removed at
// the walls, floor and top; exact cut volumes). Z: DEM contacts (overlap > 0, particles and walls)
// per grain whose centroid lies in that region.
// Args: shape index (sphere, prolate, oblate, carrot, half-dome), N, seed, rolling (0: the spec's
// Hertz-Mindlin + Coulomb; k > 0: rolling resistance mu_r = k / 1000).
// Not a timing benchmark: the figures are simulated times and structure; wall and CPU seconds are
// recorded for the cost of the runs only.

#include "grainpack/dem/rest.hpp"
#include "grainpack/dem/scene.hpp"
#include "grainpack/dem/simulation.hpp"
#include "grainpack/geometry/assembly.hpp"
#include "grainpack/metrics/packing_fraction.hpp"
#include "grainpack/metrics/region.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace {

using namespace grainpack;

const char* const kShapes[] = {"sphere", "prolate", "oblate", "carrot", "half-dome"};

double env_number(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}

struct Snapshot {
  double phi = std::numeric_limits<double>::quiet_NaN();
  double z = std::numeric_limits<double>::quiet_NaN();
};

Snapshot structure(const Packing& p, const std::vector<ContactRecord>& contacts) {
  double d_mean = 0.0;
  for (const auto& s : p.shapes) d_mean += 2.0 * s.max_semi_axis();
  d_mean /= double(p.size());
  // As the study: a band of 2 mean diameters, narrower (1.5, 1, 0.5 d) only if that leaves fewer
  // than 50 grains (small beds are only ~5 d tall).
  Region region = domain_region(p);
  for (double band : {2.0, 1.5, 1.0, 0.5}) {
    try {
      region = central_region(p, band * d_mean);
    } catch (const std::invalid_argument&) {
      continue;
    }
    std::size_t inside = 0;
    for (std::size_t i = 0; i < p.size(); ++i) inside += region.contains(p.world_centroid(i)) ? 1 : 0;
    if (inside >= 50) break;
  }
  Snapshot out;
  out.phi = packing_fraction(p, region).packing_fraction;
  std::unordered_map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < p.size(); ++i) index.emplace(p.ids[i], i);
  std::vector<int> count(p.size(), 0);
  for (const auto& c : contacts) {
    ++count[index.at(c.id_a)];
    if (c.wall < 0) ++count[index.at(c.id_b)];
  }
  double sum = 0.0;
  std::size_t inside = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (region.contains(p.world_centroid(i))) {
      sum += count[i];
      ++inside;
    }
  out.z = inside ? sum / double(inside) : std::numeric_limits<double>::quiet_NaN();
  return out;
}

void BM_Rest(benchmark::State& state) {
  const char* shape = kShapes[state.range(0)];
  const std::size_t count = std::size_t(state.range(1));
  const std::uint64_t seed = std::uint64_t(state.range(2));
  const double mu_r = double(state.range(3)) / 1000.0;
  DemScene scene = default_dem_scene();
  scene.assembly.shape_name = shape;
  scene.assembly.shape_ratios = shape_preset(shape).ratios;
  scene.assembly.count = count;
  scene.assembly.seed = seed;
  scene.output.progress_interval = 0.0;
  scene.rest.max_time = env_number("REST_MAX_TIME", 60.0);
  if (mu_r > 0.0) {
    scene.effects.rolling_resistance = true;
    scene.material.rolling_friction = scene.material.wall_rolling_friction = mu_r;
  }
  const Packing assembly = make_assembly(scene.assembly);
  const DemBoundary boundary = make_dem_boundary(scene, assembly);
  const Packing column = place_in_column(assembly, scene, boundary, seed);

  Snapshot at_all, at_rattlers, at_end;
  double t_all = std::numeric_limits<double>::quiet_NaN();
  bool prev_quiet = false;
  double quiet_since = 0.0;
  std::size_t max_rattlers_seen = 0;
  DepositionObserver obs;
  obs.run_on = env_number("REST_RUN_ON", 10.0);
  const double trace = env_number("REST_TRACE", 0.0);  // > 0: a stderr line every `trace` s
  double next_trace = 0.0;
  std::unordered_map<std::int64_t, Eigen::Vector3d> caged_since;  // trace: first position of a caged mover
  double open_since = -1.0;  // trace: the window start of the previous check
  obs.check = [&](const RestCheck& ck, const DemSystem& sys) {
    if (trace > 0.0 && open_since >= 0.0 && ck.window_start != open_since)
      std::fprintf(stderr, "%s N=%zu t=%.2f window of %.2f s closed: %s (union %zu, floor %zu/%zu, caged %zu)\n", shape,
                   count, ck.time, ck.time - open_since, ck.why[0] ? ck.why : "restart", ck.left_out_union,
                   ck.floor_rattlers, ck.floor_rattlers_allowed, ck.moving_caged);
    open_since = ck.window_start;
    if (trace > 0.0 && ck.time >= next_trace) {
      next_trace = ck.time + trace;
      std::fprintf(stderr, "%s N=%zu seed=%llu t=%.2f KE=%.2e vmax=%.3f moving=%zu caged=%zu bedKE=%.2e drift=%.3g win=%.2f rat=%zu:",
                   shape, count, static_cast<unsigned long long>(seed), ck.time, ck.kinetic_ratio, ck.max_speed,
                   ck.moving, ck.moving_caged, ck.bed_kinetic_ratio, ck.drift_ratio, ck.window_start, ck.rattlers);
      std::fprintf(stderr, " union=%zu floor=%zu/%zu why=%s:", ck.left_out_union, ck.floor_rattlers,
                   ck.floor_rattlers_allowed, ck.why[0] ? ck.why : "quiet");
      const std::vector<ContactRecord> contacts = sys.contacts();
      // The 4 fastest moving grains, then any other moving grain with more than 2 contacts (caged).
      int shown = 0;
      for (const MovingGrain& m : moving_grains(sys, column, 0.01 * std::sqrt(9.81 * 1.0), 9.81, column.size())) {
        const bool caged = m.particle_contacts + m.wall_contacts > 2;
        if (shown++ >= 4 && !caged) continue;
        std::fprintf(stderr, " [id %lld h %.2f c %d+%d%s v %.3f w %.3f", static_cast<long long>(m.id), m.height,
                     m.particle_contacts, m.wall_contacts, m.on_floor ? "F" : "", m.speed, m.spin);
        if (caged) {
          // Displacement since it was first seen moving caged / r: in place (vibrating) or creeping.
          const auto first = caged_since.emplace(m.id, sys.centroid(std::size_t(m.id))).first->second;
          std::fprintf(stderr, " d %.4f", (sys.centroid(std::size_t(m.id)) - first).norm() /
                                               column.shapes[std::size_t(m.id)].max_semi_axis());
          // Where its contacts sit on the body: shape-frame point / r (half-dome: z = 0 is the
          // seam between dome and base, -0.4 the base pole), and the normal force.
          for (const ContactRecord& c : contacts) {
            if (c.id_a != m.id && c.id_b != m.id) continue;
            const std::size_t i = std::size_t(m.id);  // ids are 0..N-1 in make_assembly
            const Pose pose = sys.pose(i);
            const Eigen::Vector3d pb = pose.orientation.conjugate() * (c.point - pose.position);
            std::fprintf(stderr, " {%s z %.3f F %.3g}", c.wall >= 0 ? "W" : "P",
                         pb.z() / column.shapes[i].max_semi_axis(), c.normal_force);
          }
        }
        std::fprintf(stderr, "]");
      }
      std::fprintf(stderr, "\n");
    }
    if (std::isnan(t_all) && ck.all_quiet && prev_quiet) {
      t_all = quiet_since;
      at_all = structure(sys.packing(), sys.contacts());
    }
    if (ck.all_quiet && !prev_quiet) quiet_since = ck.time;
    prev_quiet = ck.all_quiet;
    if (ck.rest_reached) {
      at_rattlers = structure(sys.packing(), sys.contacts());
      max_rattlers_seen = ck.rattlers;
    }
  };
  RestOutcome outcome;
  DepositionResult r;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    r = run_deposition(scene, column, boundary, obs, outcome);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
  at_end = structure(r.packing, r.contacts);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  state.counters["t_all"] = t_all;
  state.counters["t_rattlers"] = r.settled ? outcome.rest_time : nan;
  state.counters["t_end"] = r.simulated_time;
  state.counters["phi_all"] = at_all.phi;
  state.counters["z_all"] = at_all.z;
  state.counters["phi_rattlers"] = at_rattlers.phi;
  state.counters["z_rattlers"] = at_rattlers.z;
  state.counters["phi_end"] = at_end.phi;
  state.counters["z_end"] = at_end.z;
  state.counters["rattlers"] = double(max_rattlers_seen);
  state.counters["moving_end"] = double(outcome.moving);
  state.counters["wall_s"] = wall;
  state.counters["cpu_s"] = cpu;
  // The moving grains at the end: height in the bed (0 floor, 1 top), contacts (particles + walls,
  // F = on the floor), speed (m/s) and spin (rad/s).
  std::ostringstream label;
  label << shape << " N=" << count << " seed=" << seed << " mu_r=" << mu_r << " reason=" << outcome.reason
        << " moving:";
  for (const MovingGrain& m : outcome.moving_grains)
    label << " [id " << m.id << " h " << std::round(m.height * 100) / 100 << " c " << m.particle_contacts << "+"
          << m.wall_contacts << (m.on_floor ? "F" : "") << " v " << m.speed << " w " << m.spin << "]";
  state.SetLabel(label.str());
}

void rest_args(benchmark::internal::Benchmark* b) {
  // REST_COUNTS / REST_SEEDS / REST_SHAPES narrow the grid, e.g. REST_COUNTS=200 REST_SEEDS=1,2,3.
  auto list = [](const char* name, const char* fallback) {
    std::vector<long> out;
    std::string v = std::getenv(name) ? std::getenv(name) : fallback;
    std::stringstream ss(v);
    for (std::string item; std::getline(ss, item, ',');) out.push_back(std::stol(item));
    return out;
  };
  for (long mu : list("REST_ROLLING", "0"))
    for (long n : list("REST_COUNTS", "200,1000"))
      for (long shape : list("REST_SHAPES", "0,1,2,3,4"))
        for (long seed : list("REST_SEEDS", "1,2,3")) b->Args({shape, n, seed, mu});
}

BENCHMARK(BM_Rest)->Apply(rest_args)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
