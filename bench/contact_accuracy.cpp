// What accuracy costs in time, per contact method: each method's accuracy knob is swept over a
// fixed set of pairs per shape preset, and the depth and normal errors against the exact
// Minkowski construction (contact_validation.hpp) are reported with the median time per query.
//
//   analytic        relative_tolerance        1e-4 ... 1e-12 (cold start)
//   libccd_gjk_epa  libccd_relative_tolerance 1e-4 ... 1e-14
//   libccd_mpr      libccd_relative_tolerance 1e-4 ... 1e-12
//   fcl_mesh        mesh vertices 64 ... 16384 at distance tolerance 1e-6; tolerance 1e-2 ... 1e-6 at 1024
//   fcl_ellipsoid   fcl_relative_tolerance    1e-2 ... 1e-6 (ellipsoid presets)
//
// Every method gets the same request: ContactOptions::compute_curvatures stays false for all of
// them (the analytic solver, libccd and FCL alike return penetration, normal, witness points and
// contact point only), so the times compare like with like.
//
// The pairs: for each preset A (major semi-length 1) and B (the same preset, 0.8), 160 exact
// cases from make_validation_cases (seed 2026), regimes shallow, moderate, deep (below the
// rolling-ball bound), separated and seam; grazing pairs are left out because a mesh cannot
// resolve them and near-coincident centres have no exact answer.
//
// Each sweep point is measured once up front (per-query wall time with steady_clock, the least
// disturbed of 3 passes, then the median over the pairs; also the mean thread CPU time per query
// over the 3 passes, which other jobs on the shared cores do not inflate; errors vs exact) and then
// registered as a Google Benchmark whose loop runs the whole
// pair set (throughput). With --csv=FILE the up-front table is written as CSV (scripts/
// accuracy-vs-time.sh turns it into docs/accuracy-vs-time.md); with --svg=FILE the plot.
#include "grainpack/geometry/contact_validation.hpp"
#include "grainpack/geometry/svg_plot.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <ctime>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace grainpack;

struct SweepPoint {
  std::string preset;
  std::string method;  // display name
  std::string knob;    // "tol" or "vertices"
  double value = 0.0;
  ContactOptions options;
  // Results of the up-front pass.
  double depth_median = 0, depth_p99 = 0, depth_max = 0, normal_median = 0, normal_p99 = 0, median_us = 0;
  double median_raw_us = 0;  // before the clock-read overhead is subtracted
  double cpu_us = 0;  // mean thread CPU time per query (includes the two steady_clock reads, ~0.04 us)
  std::size_t failures = 0;
};

std::vector<ContactCase> pair_set(const std::string& preset) {
  const PolyEllipsoid a = make_preset_shape(preset, 1.0);
  const PolyEllipsoid b = make_preset_shape(preset, 0.8);
  std::vector<ContactCase> out;
  for (const auto& c : make_validation_cases(a, b, 400, 2026)) {
    if (!c.exact) continue;
    if (c.regime == ContactRegime::grazing_overlap || c.regime == ContactRegime::grazing_separated) continue;
    out.push_back(c);
    if (out.size() == 160) break;
  }
  return out;
}

double angle(const Eigen::Vector3d& u, const Eigen::Vector3d& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); }

/// Cost of the two steady_clock reads that bracket every timed query (us): the median of 10^5
/// empty intervals. It is the same for every method, so it is subtracted from every per-query
/// median; on this machine it is ~0.025 us, ~7 % of an analytic query and noise for the others.
double clock_overhead_us() {
  std::vector<double> t(100000);
  for (double& x : t) {
    const auto t0 = std::chrono::steady_clock::now();
    x = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }
  std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

/// This thread's CPU time in seconds (one read per pass: the clock is a system call here).
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void measure(SweepPoint& p, const std::vector<ContactCase>& cases, ContactEngine& engine, double clock_us) {
  // Warm the FCL geometry cache (mesh construction is not a query).
  engine.query(cases.front().a, cases.front().pose_a, cases.front().b, cases.front().pose_b, p.options);
  std::vector<double> depth, normal, us(cases.size(), 1e300);
  double cpu_seconds = 0.0;
  for (int pass = 0; pass < 3; ++pass) {
    const double cpu0 = thread_cpu_seconds();
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const auto& c = cases[i];
      const auto t0 = std::chrono::steady_clock::now();
      const ContactResult r = engine.query(c.a, c.pose_a, c.b, c.pose_b, p.options);
      const double t = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      us[i] = std::min(us[i], t);  // per query: the least disturbed of 3 passes (shared machine)
      if (pass == 0) {
        const double l = std::min(c.a.min_semi_axis(), c.b.min_semi_axis());
        depth.push_back(std::abs(r.penetration - c.penetration) / l);
        normal.push_back(angle(r.normal, c.normal));
        p.failures += r.status == ContactStatus::failed ? 1 : 0;
      }
    }
    cpu_seconds += thread_cpu_seconds() - cpu0;
  }
  p.cpu_us = 1e6 * cpu_seconds / (3.0 * static_cast<double>(cases.size()));
  const ErrorSummary d = summarise_errors(depth), n = summarise_errors(normal), t = summarise_errors(us);
  p.depth_median = d.median;
  p.depth_p99 = d.p99;
  p.depth_max = d.max;
  p.normal_median = n.median;
  p.normal_p99 = n.p99;
  p.median_raw_us = t.median;
  p.median_us = std::max(t.median - clock_us, 0.0);
}

std::vector<SweepPoint> make_sweep() {
  std::vector<SweepPoint> pts;
  const char* presets[] = {"sphere", "prolate", "oblate", "carrot", "half-dome"};
  for (const char* preset : presets) {
    const bool ellipsoid = std::string(preset) == "sphere" || std::string(preset) == "prolate" ||
                           std::string(preset) == "oblate";
    auto add = [&](const std::string& name, const std::string& knob, double value, ContactOptions o) {
      SweepPoint p;
      p.preset = preset;
      p.method = name;
      p.knob = knob;
      p.value = value;
      p.options = o;
      pts.push_back(p);
    };
    for (double tol : {1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) {
      ContactOptions o;
      o.method = ContactMethod::analytic;
      o.relative_tolerance = tol;
      add("analytic", "tol", tol, o);
    }
    for (double tol : {1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14}) {
      ContactOptions o;
      o.method = ContactMethod::libccd_gjk_epa;
      o.libccd_relative_tolerance = tol;
      add("libccd_gjk_epa", "tol", tol, o);
    }
    for (double tol : {1e-4, 1e-8, 1e-12}) {
      ContactOptions o;
      o.method = ContactMethod::libccd_mpr;
      o.libccd_relative_tolerance = tol;
      add("libccd_mpr", "tol", tol, o);
    }
    for (int v : {64, 256, 1024, 4096, 16384}) {
      ContactOptions o;
      o.method = ContactMethod::fcl_mesh;
      o.fcl_mesh_vertices = v;
      o.fcl_relative_tolerance = 1e-6;
      add("fcl_mesh", "vertices", v, o);
    }
    for (double tol : {1e-2, 1e-4}) {
      ContactOptions o;
      o.method = ContactMethod::fcl_mesh;
      o.fcl_mesh_vertices = 1024;
      o.fcl_relative_tolerance = tol;
      add("fcl_mesh_1024", "tol", tol, o);
    }
    if (ellipsoid) {
      for (double tol : {1e-2, 1e-4, 1e-6}) {
        ContactOptions o;
        o.method = ContactMethod::fcl_ellipsoid;
        o.fcl_relative_tolerance = tol;
        add("fcl_ellipsoid", "tol", tol, o);
      }
    }
  }
  return pts;
}

std::string knob_text(const SweepPoint& p) {
  std::ostringstream o;
  if (p.knob == "vertices")
    o << static_cast<int>(p.value) << " vertices";
  else
    o << "tol " << std::setprecision(1) << std::scientific << p.value;
  return o.str();
}

void write_csv(const std::string& file, const std::vector<SweepPoint>& pts) {
  std::ofstream out(file);
  out << "preset,method,knob,value,depth_median,depth_p99,depth_max,normal_median,normal_p99,median_us,cpu_us,"
         "failures,median_raw_us,clock_us\n";
  out << std::setprecision(6);
  for (const auto& p : pts)
    out << p.preset << ',' << p.method << ',' << p.knob << ',' << p.value << ',' << p.depth_median << ','
        << p.depth_p99 << ',' << p.depth_max << ',' << p.normal_median << ',' << p.normal_p99 << ',' << p.median_us
        << ',' << p.cpu_us << ',' << p.failures << ',' << p.median_raw_us << ',' << (p.median_raw_us - p.median_us)
        << '\n';
}

void write_svg(const std::string& file, const std::vector<SweepPoint>& pts, const std::string& subtitle) {
  // One panel per figure is what SvgPlot draws: the prolate preset, all methods (the other
  // presets are in the table).
  SvgPlot plot("Contact depth error vs time per query (prolate pairs, exact reference)", 820, 520);
  plot.x_axis("median time per query (us)", AxisScale::log).y_axis("median depth error / L", AxisScale::log);
  plot.subtitle(subtitle);
  plot.legend("top-right");
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> series;
  std::vector<std::string> order;
  for (const auto& p : pts) {
    if (p.preset != "prolate") continue;
    if (!series.count(p.method)) order.push_back(p.method);
    auto& s = series[p.method];
    // Errors at round-off are plotted at 1e-16 so that they stay on the log axis.
    s.first.push_back(std::max(p.median_us, 1e-3));
    s.second.push_back(std::max(p.depth_median, 1e-16));
  }
  for (const auto& name : order) {
    SeriesStyle st;
    st.markers = true;
    plot.line(name, series[name].first, series[name].second, st);
  }
  plot.hline(1e-3, "1e-3");
  plot.write(file);
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv, svg, subtitle;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--csv=", 0) == 0)
      csv = a.substr(6);
    else if (a.rfind("--svg=", 0) == 0)
      svg = a.substr(6);
    else if (a.rfind("--subtitle=", 0) == 0)
      subtitle = a.substr(11);
    else
      rest.push_back(argv[i]);
  }
  static std::vector<SweepPoint> points = make_sweep();
  static std::map<std::string, std::vector<ContactCase>> cases;
  ContactEngine engine;
  const double clock_us = clock_overhead_us();
  std::fprintf(stderr, "clock-read overhead per timed query: %.4f us (subtracted from the medians)\n", clock_us);
  for (auto& p : points) {
    if (!cases.count(p.preset)) cases[p.preset] = pair_set(p.preset);
    measure(p, cases[p.preset], engine, clock_us);
    std::fprintf(stderr, "%-10s %-15s %-16s depth med %.2e p99 %.2e  normal med %.2e  %.3f us (cpu %.3f)\n",
                 p.preset.c_str(), p.method.c_str(), knob_text(p).c_str(), p.depth_median, p.depth_p99, p.normal_median,
                 p.median_us, p.cpu_us);
  }
  if (!csv.empty()) write_csv(csv, points);
  if (!svg.empty()) write_svg(svg, points, subtitle);

  for (auto& p : points) {
    benchmark::RegisterBenchmark(("contact/" + p.preset + "/" + p.method + "/" + knob_text(p)).c_str(),
                                 [&p](benchmark::State& state) {
                                   const auto& cs = cases[p.preset];
                                   ContactEngine local;
                                   local.query(cs.front().a, cs.front().pose_a, cs.front().b, cs.front().pose_b,
                                               p.options);
                                   for (auto _ : state)
                                     for (const auto& c : cs)
                                       benchmark::DoNotOptimize(local.query(c.a, c.pose_a, c.b, c.pose_b, p.options));
                                   state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(cs.size()));
                                   state.counters["depth_err_median"] = p.depth_median;
                                   state.counters["normal_err_median"] = p.normal_median;
                                   state.counters["median_us"] = p.median_us;
                                 })
        ->Unit(benchmark::kMicrosecond);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
