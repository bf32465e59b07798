// Cost of constructing a PolyEllipsoid (validation, classification, closed-form mass properties and
// the bounding radius about the centroid), which every reader and assembler of packing files pays
// once per particle:
//   BM_ConstructSixAxis      random six-axis poly-ellipsoids (semi-axes U(0.1, 1)), 1024 distinct
//   BM_ConstructPreset/k     the five presets (sphere, prolate, oblate, carrot, half-dome)
//   BM_ConstructAspect10     (1, 0.1, 0.1, 0.1, 0.1, 0.1) and (0.1, 1, 0.1, 0.1, 1, 0.1) alternately
//   BM_LegacyBoundingRadius  the previous method alone, for reference: the fixed-point iteration
//                            d <- s(d) - c from the 26 cube directions (a local method: it can stop
//                            at a local maximum, 1e-6 low on some six-axis shapes)
// Read the CPU column on a shared machine (wall time includes waiting for the CPU).
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

namespace {

std::vector<grainpack::SemiAxes> six_axis_set() {
  std::mt19937_64 rng(2026);
  std::vector<grainpack::SemiAxes> out(1024);
  for (auto& a : out)
    for (double& v : a) v = 0.1 + 0.9 * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return out;
}

void BM_ConstructSixAxis(benchmark::State& state) {
  const auto set = six_axis_set();
  std::size_t i = 0;
  for (auto _ : state) {
    grainpack::PolyEllipsoid p(set[i++ & 1023]);
    benchmark::DoNotOptimize(p);
  }
}

void BM_ConstructPreset(benchmark::State& state) {
  const grainpack::SemiAxes a = grainpack::shape_presets()[static_cast<std::size_t>(state.range(0))].ratios;
  for (auto _ : state) {
    grainpack::PolyEllipsoid p(a);
    benchmark::DoNotOptimize(p);
  }
  state.SetLabel(grainpack::shape_presets()[static_cast<std::size_t>(state.range(0))].name);
}

void BM_ConstructAspect10(benchmark::State& state) {
  const grainpack::SemiAxes a{1, 0.1, 0.1, 0.1, 0.1, 0.1}, b{0.1, 1, 0.1, 0.1, 1, 0.1};
  std::size_t i = 0;
  for (auto _ : state) {
    grainpack::PolyEllipsoid p((i++ & 1) ? a : b);
    benchmark::DoNotOptimize(p);
  }
}

// The previous implementation of bounding_radius_about_centroid (kept here only as the reference
// of the "before" figure).
double legacy_bounding_radius(const grainpack::PolyEllipsoid& s) {
  const Eigen::Vector3d& c = s.centroid();
  double best = 0.0;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        Eigen::Vector3d d(i, j, k);
        double r = 0.0;
        for (int it = 0; it < 200; ++it) {
          const Eigen::Vector3d x = s.support(d);
          const double r_new = (x - c).norm();
          d = x - c;
          if (r_new <= r * (1.0 + 1e-15)) {
            r = std::max(r, r_new);
            break;
          }
          r = r_new;
        }
        best = std::max(best, r);
      }
  return std::min(best * (1.0 + 1e-12), c.norm() + s.max_semi_axis());
}

void BM_LegacyBoundingRadius(benchmark::State& state) {
  const auto set = six_axis_set();
  std::vector<grainpack::PolyEllipsoid> shapes;
  for (const auto& a : set) shapes.emplace_back(a);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(legacy_bounding_radius(shapes[i++ & 1023]));
}

}  // namespace

BENCHMARK(BM_ConstructSixAxis);
BENCHMARK(BM_ConstructPreset)->DenseRange(0, 4);
BENCHMARK(BM_ConstructAspect10);
BENCHMARK(BM_LegacyBoundingRadius);

BENCHMARK_MAIN();
