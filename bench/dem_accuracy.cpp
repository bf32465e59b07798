// What accuracy costs in the DEM (issue 5): the time-step safety factor f (dt = f T_R) and, for
// non-spherical pairs, the narrow-phase tolerance, against
//   * the restitution error of a head-on two-body impact (set e = 0.5),
//   * the energy error of the same impact with e = 1 (|E_end - E_0| / E_0),
//   * the budget closure of an oblique frictional impact (|balance error| / dissipated),
//   * settled phi and Z of a small deposition in a central slab (phi by point sampling of the
//     exact shapes, Z from the DEM's own contact list), whether it settled, wall and CPU time.
// scripts/bench-dem-accuracy.sh runs it and writes docs/dem-accuracy.md.

#include "grainpack/dem/simulation.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <limits>
#include <map>
#include <random>
#include <string>

namespace grainpack {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

DemScene two_body_scene(double e, double f, double tolerance, bool friction) {
  DemScene s;
  s.effects = DemEffects{false, true, true, friction, false, false};
  s.material.young = 1e7;
  s.material.restitution = e;
  s.material.friction = 0.3;
  s.accuracy.safety_factor = f;
  s.accuracy.max_safety_factor = std::max(0.5, f);
  s.accuracy.contact_tolerance = tolerance;
  s.output.progress_interval = 0.0;
  return s;
}

/// Head-on impact of two copies of `shape` along x at 2 m/s relative speed; for a non-sphere the
/// bodies meet with their long axes along x (pole to pole, so the contact is central and e is
/// the coefficient of the normal law). Returns the measured e and the energy error.
void head_on(const PolyEllipsoid& shape, double e, double f, double tolerance, double& e_out, double& energy_err) {
  DemScene s = two_body_scene(e, f, tolerance, false);
  const double a = shape.max_semi_axis();
  Packing p;
  p.add(0, "a", shape, Pose(Vector3d(0, 0, 0), Quaterniond::Identity()));
  p.add(1, "b", shape, Pose(Vector3d(2 * a + 1e-3, 0, 0), Quaterniond::Identity()));
  DemSystem sys(p, s, DemBoundary{});
  sys.set_velocity(0, Vector3d(1, 0, 0));
  sys.set_velocity(1, Vector3d(-1, 0, 0));
  const double e0 = sys.energy().mechanical();
  bool touched = false;
  for (int k = 0; k < 2000000; ++k) {
    sys.step();
    const bool apart = sys.contacts().empty();
    if (!apart) touched = true;
    if (touched && apart) break;
  }
  e_out = (sys.velocity(1).x() - sys.velocity(0).x()) / 2.0;
  energy_err = std::abs(sys.energy().mechanical() - e0) / e0;
}

/// Oblique frictional impact (offset centres, spin): |balance error| / dissipated after 1 s.
double oblique_closure(const PolyEllipsoid& shape, double f, double tolerance) {
  DemScene s = two_body_scene(0.5, f, tolerance, true);
  const double a = shape.max_semi_axis();
  Packing p;
  p.add(0, "a", shape, Pose(Vector3d(0, 0, 0), Quaterniond::Identity()));
  p.add(1, "b", shape,
        Pose(Vector3d(2 * a + 1e-3, 0.8 * shape.min_semi_axis(), 0), Quaterniond(Eigen::AngleAxisd(0.4, Vector3d(0, 0, 1)))));
  DemSystem sys(p, s, DemBoundary{});
  sys.set_velocity(1, Vector3d(-2.0, 0.0, 0.3));
  sys.set_angular_velocity(1, Vector3d(0.0, 0.0, 1.0));
  sys.step(std::uint64_t(1.0 / sys.time_step()));
  const EnergyBudget b = sys.energy();
  return std::abs(b.balance_error()) / std::max(b.dissipated(), std::numeric_limits<double>::min());
}

struct BedFigures {
  double phi = std::nan(""), z = std::nan(""), wall = 0.0, cpu = 0.0;
  bool settled = false, stable = true;
};

/// Solid fraction of the slab z in [lo, hi] of a periodic box [0, w]^2 by sampling `samples`
/// points (fixed seed) against the exact implicit surfaces; statistical error
/// sqrt(phi (1 - phi) / samples) = 1.1e-3 for 2e5 points.
double slab_fraction(const Packing& p, double w, double lo, double hi, int samples) {
  std::mt19937_64 rng(12345);
  auto u = [&] { return double(rng() >> 11) * 0x1.0p-53; };
  int inside = 0;
  for (int k = 0; k < samples; ++k) {
    const Vector3d x(u() * w, u() * w, lo + u() * (hi - lo));
    for (std::size_t i = 0; i < p.size(); ++i) {
      Vector3d d = x - p.poses[i].position;
      d.x() -= w * std::round(d.x() / w);
      d.y() -= w * std::round(d.y() / w);
      const double r = p.shapes[i].max_semi_axis();
      if (d.squaredNorm() > r * r) continue;
      if (p.shapes[i].implicit(p.poses[i].orientation.conjugate() * d) <= 0.0) {
        ++inside;
        break;
      }
    }
  }
  return double(inside) / samples;
}

/// A small periodic deposition of `count` grains of `shape` (major semi-axis 5 mm, E = 1e7 Pa,
/// box `width` wide). Central slab: 2 major diameters above the floor to 1 below the highest
/// centre; Z = DEM particle-particle contacts of the particles centred in the slab.
BedFigures small_bed(const std::string& shape, std::size_t count, double f, double tolerance, double width) {
  DemScene s;
  s.assembly.shape_name = shape;
  s.assembly.shape_ratios = shape_preset(shape).ratios;
  s.assembly.count = count;
  s.assembly.sizes.kind = SizeDistribution::Kind::constant;
  s.assembly.sizes.constant = 0.005;
  s.assembly.seed = 7;
  s.material.young = 1e7;
  s.container.periodic_sides = true;
  s.container.width = width;
  s.placement.column_fraction = 0.3;
  s.rest.max_time = 2.0;
  s.accuracy.safety_factor = f;
  s.accuracy.max_safety_factor = std::max(0.5, f);
  s.accuracy.contact_tolerance = tolerance;
  s.output.progress_interval = 0.0;
  BedFigures out;
  const double c0 = cpu_seconds();
  try {
    const DepositionResult r = run_deposition(s);
    out.wall = r.timings.total;
    out.settled = r.settled;
    double top = 0.0;
    for (const auto& q : r.packing.poses) top = std::max(top, q.position.z());
    const double d = 0.01, lo = 2.0 * d, hi = top - d;
    if (hi > lo) {
      out.phi = slab_fraction(r.packing, width, lo, hi, 200000);
      std::map<std::int64_t, double> zc;
      std::size_t in_slab = 0, ends = 0;
      for (std::size_t i = 0; i < r.packing.size(); ++i) {
        const double z = r.packing.poses[i].position.z();
        zc[r.packing.ids[i]] = z;
        in_slab += (z > lo && z < hi);
      }
      for (const auto& c : r.contacts) {
        if (c.wall >= 0) continue;
        ends += (zc[c.id_a] > lo && zc[c.id_a] < hi) + (zc[c.id_b] > lo && zc[c.id_b] < hi);
      }
      out.z = in_slab ? double(ends) / double(in_slab) : std::nan("");
    }
  } catch (const std::exception&) {
    out.stable = false;
  }
  out.cpu = cpu_seconds() - c0;
  return out;
}

void report(benchmark::State& state, const BedFigures& bed, double e_set, double e_meas, double energy_err,
            double closure) {
  state.SetIterationTime(std::max(bed.wall, 1e-9));
  state.counters["restitution_error"] = std::abs(e_meas - e_set) / e_set;
  state.counters["energy_error"] = energy_err;
  state.counters["budget_closure"] = closure;
  state.counters["phi"] = bed.phi;
  state.counters["Z"] = bed.z;
  state.counters["settled"] = bed.settled;
  state.counters["stable"] = bed.stable;
  state.counters["wall_s"] = bed.wall;
  state.counters["cpu_s"] = bed.cpu;
}

/// Spheres, f = range / 100.
void BM_SafetyFactor(benchmark::State& state) {
  const double f = double(state.range(0)) / 100.0;
  const PolyEllipsoid sphere = PolyEllipsoid::sphere(1.0);
  for (auto _ : state) {
    double e_meas = 0, dummy = 0, energy_err = 0;
    head_on(sphere, 0.5, f, 1e-10, e_meas, dummy);
    double e1 = 0;
    head_on(sphere, 1.0, f, 1e-10, e1, energy_err);
    const double closure = oblique_closure(sphere, f, 1e-10);
    const BedFigures bed = small_bed("sphere", 150, f, 1e-10, 0.05);
    report(state, bed, 0.5, e_meas, energy_err, closure);
  }
}
BENCHMARK(BM_SafetyFactor)->Arg(5)->Arg(10)->Arg(20)->Arg(30)->Arg(50)->UseManualTime()->Iterations(1)->Unit(
    benchmark::kSecond);

/// Ellipsoids (1, 0.7, 0.5) for the impacts and the oblate preset for the bed, f = 0.2,
/// tolerance = 10^-range.
void BM_ContactTolerance(benchmark::State& state) {
  const double tol = std::pow(10.0, -double(state.range(0)));
  const PolyEllipsoid ell = PolyEllipsoid::ellipsoid(1.0, 0.7, 0.5);
  for (auto _ : state) {
    double e_meas = 0, dummy = 0, energy_err = 0;
    head_on(ell, 0.5, 0.2, tol, e_meas, dummy);
    double e1 = 0;
    head_on(ell, 1.0, 0.2, tol, e1, energy_err);
    const double closure = oblique_closure(ell, 0.2, tol);
    const BedFigures bed = small_bed("oblate", 80, 0.2, tol, 0.03);
    report(state, bed, 0.5, e_meas, energy_err, closure);
  }
}
BENCHMARK(BM_ContactTolerance)->Arg(4)->Arg(6)->Arg(8)->Arg(10)->Arg(12)->UseManualTime()->Iterations(1)->Unit(
    benchmark::kSecond);

}  // namespace
}  // namespace grainpack

BENCHMARK_MAIN();
