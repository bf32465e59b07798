// Broad phase: FCL 0.7's DynamicAABBTreeCollisionManager (self-collide, AABB pairs filtered to
// overlapping bounding spheres in the callback) against grainpack's make_cell_hierarchy_search on
// the same polydisperse sphere sets: N = 10^4 and 10^5, radii log-uniform over a ratio of 12.5,
// random centres in an open cube sized for a solid fraction of 0.4 (overlaps allowed: this is a
// pair-finding benchmark, not a packing). Both sides return the same pair set; each benchmark
// checks the count against the other method once and fails loudly if they differ.
//
// Pitfalls of FCL handled here (ECOSYSTEM §3): computeAABB() before registering; the callback
// returns false so that the traversal does not stop at the first pair; no object is queried
// against a manager that holds it (which would report it paired with itself).
#include "grainpack/geometry/neighbour_search.hpp"

#include <benchmark/benchmark.h>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace {

struct SphereSet {
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
};

SphereSet make_set(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  SphereSet s;
  s.radii.resize(n);
  double solid = 0.0;
  const double r_min = 0.02, ratio = 12.5;
  for (auto& r : s.radii) {
    r = r_min * std::pow(ratio, u());
    solid += 4.0 / 3.0 * 3.141592653589793 * r * r * r;
  }
  const double side = std::cbrt(solid / 0.4);
  s.centres.resize(n);
  for (auto& c : s.centres) c = Eigen::Vector3d(side * u(), side * u(), side * u());
  return s;
}

struct FclPairs {
  const SphereSet* set = nullptr;
  std::size_t aabb_pairs = 0;
  std::size_t sphere_pairs = 0;
};

bool collect(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* d = static_cast<FclPairs*>(data);
  ++d->aabb_pairs;
  const auto i = reinterpret_cast<std::uintptr_t>(o1->getUserData());
  const auto j = reinterpret_cast<std::uintptr_t>(o2->getUserData());
  const double rr = d->set->radii[i] + d->set->radii[j];
  if ((d->set->centres[i] - d->set->centres[j]).squaredNorm() < rr * rr) ++d->sphere_pairs;
  return false;  // keep traversing
}

std::size_t fcl_pairs(const SphereSet& s, std::vector<std::unique_ptr<fcl::CollisionObjectd>>& objects,
                      FclPairs& out) {
  objects.clear();
  std::vector<fcl::CollisionObjectd*> raw;
  raw.reserve(s.radii.size());
  for (std::size_t i = 0; i < s.radii.size(); ++i) {
    auto geom = std::make_shared<fcl::Sphered>(s.radii[i]);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = s.centres[i];
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(geom, tf));
    objects.back()->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(i)));
    objects.back()->computeAABB();
    raw.push_back(objects.back().get());
  }
  fcl::DynamicAABBTreeCollisionManagerd manager;
  manager.registerObjects(raw);
  manager.setup();
  out = FclPairs{&s, 0, 0};
  manager.collide(&out, collect);
  return out.sphere_pairs;
}

std::size_t grainpack_pairs(const SphereSet& s, grainpack::NeighbourSearch& search,
                            std::vector<grainpack::CandidatePair>& pairs) {
  search.build(s.centres, s.radii, grainpack::Domain{}, 0.0);
  search.candidate_pairs(pairs);
  return pairs.size();
}

void BM_FclDynamicAabbTree(benchmark::State& state) {
  const SphereSet s = make_set(static_cast<int>(state.range(0)), 12);
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  FclPairs p;
  std::size_t n = 0;
  for (auto _ : state) {
    n = fcl_pairs(s, objects, p);
    benchmark::DoNotOptimize(n);
  }
  auto search = grainpack::make_cell_hierarchy_search();
  std::vector<grainpack::CandidatePair> pairs;
  if (grainpack_pairs(s, *search, pairs) != n) state.SkipWithError("FCL and grainpack pair counts differ");
  state.counters["pairs"] = static_cast<double>(n);
  state.counters["aabb_pairs"] = static_cast<double>(p.aabb_pairs);
}

void BM_GrainpackCellHierarchy(benchmark::State& state) {
  const SphereSet s = make_set(static_cast<int>(state.range(0)), 12);
  auto search = grainpack::make_cell_hierarchy_search();
  std::vector<grainpack::CandidatePair> pairs;
  std::size_t n = 0;
  for (auto _ : state) {
    n = grainpack_pairs(s, *search, pairs);
    benchmark::DoNotOptimize(n);
  }
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  FclPairs p;
  if (fcl_pairs(s, objects, p) != n) state.SkipWithError("FCL and grainpack pair counts differ");
  state.counters["pairs"] = static_cast<double>(n);
}

BENCHMARK(BM_FclDynamicAabbTree)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GrainpackCellHierarchy)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
