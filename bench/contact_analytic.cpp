// Analytic contact solver: cold and warm-started cost per query per shape pair, depth error against
// the exact constructions, and a 10^6-pair hard-regime run counting NaNs and wrong signs (issue 3).
// Run through scripts/bench-contact-analytic.sh, which writes docs/contact-analytic.md.
#include "grainpack/geometry/contact.hpp"

#include "../tests/support/contact_oracle.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace grainpack;

/// This thread's CPU time in seconds: unlike the wall clock it does not count the time other jobs
/// on the shared cores take from us (the per-call overhead is ~50 ns, small against the calls timed).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Pair {
  std::string name;
  PolyEllipsoid a, b;
};

const std::vector<Pair>& pairs() {
  static const std::vector<Pair> list = [] {
    std::vector<Pair> p;
    for (const char* n : {"sphere", "prolate", "oblate", "carrot", "half-dome"})
      p.push_back({std::string(n) + "-" + n, make_preset_shape(n, 1.0), make_preset_shape(n, 1.0)});
    p.push_back({"sphere-prolate", make_preset_shape("sphere", 1.0), make_preset_shape("prolate", 1.0)});
    p.push_back({"prolate-oblate", make_preset_shape("prolate", 1.0), make_preset_shape("oblate", 1.0)});
    p.push_back({"carrot-half-dome", make_preset_shape("carrot", 1.0), make_preset_shape("half-dome", 1.0)});
    p.push_back({"six-axis-six-axis", PolyEllipsoid(SemiAxes{0.9, 0.3, 0.5, 0.25, 0.6, 0.35}),
                 PolyEllipsoid(SemiAxes{0.4, 0.7, 0.8, 0.45, 0.3, 0.5})});
    p.push_back({"prolate2.5-carrot0.2", make_preset_shape("prolate", 2.5), make_preset_shape("carrot", 0.2)});
    p.push_back({"needle-disc (aspect 10)", PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1),
                 PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1)});
    return p;
  }();
  return list;
}

/// A fixed set of known-answer configurations per pair: separations and overlaps up to the exact
/// limit (P = delta exactly), plus the normal one DEM step earlier (B moved by 1e-4 of the smaller
/// size and turned by 1e-4 rad) as the warm start.
struct Config {
  Pose pa, pb;
  double delta;
  Eigen::Vector3d previous_normal;
};

constexpr int configs_per_pair = 1024;

const std::vector<Config>& configs(int pair_index) {
  static std::vector<std::vector<Config>> cache(pairs().size());
  auto& list = cache[static_cast<std::size_t>(pair_index)];
  if (!list.empty()) return list;
  const Pair& p = pairs()[static_cast<std::size_t>(pair_index)];
  std::mt19937_64 rng(1000 + pair_index);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double length = std::min(p.a.min_semi_axis(), p.b.min_semi_axis());
  const double limit = std::min(test::exact_depth_limit(p.a, p.b), 0.5 * length);
  for (int i = 0; i < configs_per_pair; ++i) {
    Config c;
    c.pa = Pose(Eigen::Vector3d(u(rng), u(rng), u(rng)), test::random_rotation(rng));
    c.delta = -0.2 * length + (0.2 * length + limit) * u(rng);
    const auto e = test::make_exact_contact(p.a, c.pa, p.b, test::random_rotation(rng), test::random_direction(rng), c.delta);
    c.pb = e.pose_b;
    Pose before = c.pb;
    before.position -= 1e-4 * length * test::random_direction(rng);
    before.orientation = (Eigen::Quaterniond(Eigen::AngleAxisd(1e-4, test::random_direction(rng))) * before.orientation).normalized();
    c.previous_normal = contact_analytic(p.a, c.pa, p.b, before).normal;
    list.push_back(c);
  }
  return list;
}

/// Per-query cost, median and 99th percentile over the configurations, each timed over 16 repeats
/// (the clock's ~20 ns overhead amortised), in microseconds.
void per_query_times(benchmark::State& state, const Pair& p, const std::vector<Config>& list, bool warm) {
  std::vector<double> us;
  us.reserve(list.size());
  for (const Config& c : list) {
    ContactOptions opt;
    if (warm) opt.initial_normal = &c.previous_normal;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 16; ++k) benchmark::DoNotOptimize(contact_analytic(p.a, c.pa, p.b, c.pb, opt));
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / 16.0);
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[us.size() * 99 / 100];
}

void BM_Query(benchmark::State& state, int pair_index, bool warm) {
  const Pair& p = pairs()[static_cast<std::size_t>(pair_index)];
  const auto& list = configs(pair_index);
  const double length = std::min(p.a.min_semi_axis(), p.b.min_semi_axis());
  std::size_t i = 0;
  for (auto _ : state) {
    const Config& c = list[i];
    ContactOptions opt;
    if (warm) opt.initial_normal = &c.previous_normal;
    benchmark::DoNotOptimize(contact_analytic(p.a, c.pa, p.b, c.pb, opt));
    if (++i == list.size()) i = 0;
  }
  // Accuracy and iteration statistics over the whole set (outside the timed loop).
  double max_err = 0.0, iterations = 0.0;
  std::vector<double> errs;
  ContactCounters counters;
  for (const Config& c : list) {
    ContactOptions opt;
    if (warm) opt.initial_normal = &c.previous_normal;
    const ContactResult r = contact_analytic(p.a, c.pa, p.b, c.pb, opt, &counters);
    const double err = std::abs(r.penetration - c.delta) / length;
    errs.push_back(err);
    max_err = std::max(max_err, err);
    iterations += r.iterations;
  }
  std::sort(errs.begin(), errs.end());
  state.counters["depth_err_max"] = max_err;
  state.counters["depth_err_median"] = errs[errs.size() / 2];
  state.counters["iterations"] = iterations / static_cast<double>(list.size());
  state.counters["not_converged"] = static_cast<double>(counters.not_converged + counters.failures);
  state.counters["fallbacks"] = static_cast<double>(counters.fallbacks);
  per_query_times(state, p, list, warm);
  state.SetLabel(p.name + (warm ? " warm" : " cold"));
  state.SetItemsProcessed(state.iterations());
}

/// 10^6 random pairs across the hard regimes. Truth for the sign: delta <= 0 is exactly a
/// separation of -delta (exact construction); delta > 0 with s_B(-n) strictly inside A is an
/// overlap whatever the depth. Counts NaNs, wrong signs, failures, and depth errors > 1e-10 of the
/// smaller size where the construction is exact.
void BM_HardRegime(benchmark::State& state) {
  const int total = static_cast<int>(state.range(0));
  std::vector<PolyEllipsoid> shapes;
  for (const char* n : {"sphere", "prolate", "oblate", "carrot", "half-dome"}) shapes.push_back(make_preset_shape(n, 1.0));
  shapes.push_back(PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1));
  shapes.push_back(PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1));
  shapes.push_back(PolyEllipsoid(SemiAxes{1.0, 0.1, 0.1, 0.1, 0.1, 0.1}));
  std::vector<PolyEllipsoid> big = shapes, small = shapes;
  for (const auto& s : shapes) big.push_back(scaled_shape(s.semi_axes(), 2.5));
  for (const auto& s : shapes) small.push_back(scaled_shape(s.semi_axes(), 0.2));
  double nans = 0, wrong_sign = 0, failed = 0, not_converged = 0, fallbacks = 0, depth_bad = 0, exact_cases = 0;
  double worst = 0.0;
  double seconds = 0.0;
  // Pairs are generated in batches and the solver calls of a batch timed together with this
  // thread's CPU clock (one clock read per batch: the clock is a system call here).
  struct Item {
    const PolyEllipsoid* a;
    const PolyEllipsoid* b;
    Pose pa, pb;
    double delta, far;
    Eigen::Vector3d witness_b;
  };
  constexpr int batch = 4096;
  std::vector<Item> items(batch);
  std::vector<ContactResult> results(batch);
  for (auto _ : state) {
    std::mt19937_64 rng(424242);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int done = 0; done < total; done += batch) {
      const int count = std::min(batch, total - done);
      for (int i = 0; i < count; ++i) {
        Item& it = items[static_cast<std::size_t>(i)];
        // Size ratio up to 12.5: A is 2.5 m in 20 % of the pairs, B is 0.2 m in 20 %.
        const std::size_t ia = static_cast<std::size_t>(u(rng) * shapes.size()) + (u(rng) < 0.2 ? shapes.size() : 0);
        const std::size_t ib = static_cast<std::size_t>(u(rng) * shapes.size()) + (u(rng) < 0.2 ? shapes.size() : 0);
        it.a = &big[ia];
        it.b = &small[ib];
        const double length = std::min(it.a->min_semi_axis(), it.b->min_semi_axis());
        it.far = (u(rng) < 0.1) ? 1e6 : 1.0;  // 10 % near 1e6 m
        it.pa = Pose(it.far * test::random_direction(rng), test::random_rotation(rng));
        const double regime = u(rng);
        if (regime < 0.5) {  // grazing, both signs, 1e-12 .. 1e-6 of the size
          it.delta = (u(rng) < 0.5 ? -1.0 : 1.0) * length * std::pow(10.0, -12.0 + 6.0 * u(rng));
        } else if (regime < 0.8) {  // ordinary separations and overlaps
          it.delta = length * (-0.5 + 0.7 * u(rng));
        } else {  // deep: up to 50 % of the smaller size
          it.delta = length * (0.2 + 0.3 * u(rng));
        }
        const auto e = test::make_exact_contact(*it.a, it.pa, *it.b, test::random_rotation(rng),
                                                test::random_direction(rng), it.delta);
        it.pb = e.pose_b;
        it.witness_b = e.witness_b;
      }
      const double t0 = thread_cpu_seconds();
      for (int i = 0; i < count; ++i) {
        const Item& it = items[static_cast<std::size_t>(i)];
        results[static_cast<std::size_t>(i)] = contact_analytic(*it.a, it.pa, *it.b, it.pb);
      }
      seconds += thread_cpu_seconds() - t0;
      for (int i = 0; i < count; ++i) {
        const Item& it = items[static_cast<std::size_t>(i)];
        const ContactResult& r = results[static_cast<std::size_t>(i)];
        const double length = std::min(it.a->min_semi_axis(), it.b->min_semi_axis());
        const bool finite = std::isfinite(r.penetration) && r.normal.allFinite() && r.witness_a.allFinite() &&
                            r.witness_b.allFinite();
        if (!finite) ++nans;
        if (r.status == ContactStatus::failed) ++failed;
        if (r.status == ContactStatus::not_converged) ++not_converged;
        if (r.status == ContactStatus::fallback_used) ++fallbacks;
        // The exact construction's rounding: positions near 1e6 m carry ulp(1e6) ~ 1.2e-10 m, so
        // the sign is decidable only for |delta| above a few ulps of the coordinates.
        const double resolvable = 16.0 * std::numeric_limits<double>::epsilon() * (it.far + 3.0);
        if (std::abs(it.delta) > resolvable) {
          const bool inside = it.a->implicit(it.pa.to_body(it.witness_b)) < 0.0;
          if (it.delta < 0.0 && r.overlap) ++wrong_sign;
          if (it.delta > 0.0 && inside && !r.overlap) ++wrong_sign;
        }
        if (it.delta <= test::exact_depth_limit(*it.a, *it.b) && it.far == 1.0) {
          ++exact_cases;
          const double err = std::abs(r.penetration - it.delta) / length;
          worst = std::max(worst, err);
          if (err > 1e-10) ++depth_bad;
        }
      }
    }
  }
  state.counters["pairs"] = total;
  state.counters["nans"] = nans;
  state.counters["wrong_sign"] = wrong_sign;
  state.counters["failed"] = failed;
  state.counters["not_converged"] = not_converged;
  state.counters["fallbacks"] = fallbacks;
  state.counters["exact_cases"] = exact_cases;
  state.counters["depth_err_gt_1e-10"] = depth_bad;
  state.counters["depth_err_max"] = worst;
  state.counters["mean_cpu_us"] = 1e6 * seconds / total;
}

/// Deep overlaps past the rolling-ball certificate, where f has several local minima and the
/// solver's multi-start decides: random centres within 0.6 of the summed major semi-axes, judged by
/// the brute-force oracle (40 000 directions + compass refinement from 24 basins).
void BM_DeepOracle(benchmark::State& state) {
  const int total = static_cast<int>(state.range(0));
  const std::vector<PolyEllipsoid> shapes = {
      make_preset_shape("prolate", 1.0), make_preset_shape("oblate", 1.0), make_preset_shape("carrot", 1.0),
      make_preset_shape("half-dome", 1.0), PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1),
      PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1), PolyEllipsoid(SemiAxes{1.0, 0.1, 0.1, 0.1, 0.1, 0.1}),
      PolyEllipsoid(SemiAxes{1.0, 0.3, 0.2, 0.15, 0.4, 0.1})};
  double mismatches = 0, worst = 0, uncertified = 0, seconds = 0, iterations = 0;
  for (auto _ : state) {
    std::mt19937_64 rng(777);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < total; ++i) {
      const PolyEllipsoid& a = shapes[static_cast<std::size_t>(i) % shapes.size()];
      const PolyEllipsoid& b = shapes[(static_cast<std::size_t>(i) / shapes.size()) % shapes.size()];
      const double length = std::min(a.min_semi_axis(), b.min_semi_axis());
      const Pose pa(Eigen::Vector3d::Zero(), test::random_rotation(rng));
      const Pose pb(0.6 * u(rng) * (a.max_semi_axis() + b.max_semi_axis()) * test::random_direction(rng),
                    test::random_rotation(rng));
      // 32 repeats per clock read pair keep the clock's system-call cost below ~3 %.
      ContactResult r;
      const double t0 = thread_cpu_seconds();
      for (int k = 0; k < 32; ++k) {
        r = contact_analytic(a, pa, b, pb);
        benchmark::DoNotOptimize(r);
      }
      seconds += (thread_cpu_seconds() - t0) / 32.0;
      iterations += r.iterations;
      if (r.penetration >= test::exact_depth_limit(a, b) / 0.9) ++uncertified;
      const auto o = test::brute_force_contact(a, pa, b, pb, 40000, 24);
      const double err = std::abs(r.penetration - o.penetration) / length;
      worst = std::max(worst, err);
      if (err > 1e-10) ++mismatches;
    }
  }
  state.counters["pairs"] = total;
  state.counters["past_certificate"] = uncertified;
  state.counters["mismatches_gt_1e-10"] = mismatches;
  state.counters["err_max"] = worst;
  state.counters["iterations"] = iterations / total;
  state.counters["mean_cpu_us"] = 1e6 * seconds / total;
}

void register_all() {
  for (std::size_t i = 0; i < pairs().size(); ++i) {
    for (const bool warm : {false, true}) {
      const std::string name = std::string(warm ? "BM_Warm/" : "BM_Cold/") + pairs()[i].name;
      benchmark::RegisterBenchmark(name.c_str(), [i, warm](benchmark::State& s) { BM_Query(s, static_cast<int>(i), warm); })
          ->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::RegisterBenchmark("BM_DeepOracle", BM_DeepOracle)->Arg(400)->Iterations(1)->Unit(benchmark::kSecond);
  benchmark::RegisterBenchmark("BM_HardRegime", BM_HardRegime)->Arg(1000000)->Iterations(1)->Unit(benchmark::kSecond);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
