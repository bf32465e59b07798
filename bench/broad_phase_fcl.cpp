// Broad phase: grainpack's cell hierarchy (make_cell_hierarchy_search) against FCL 0.7's
// DynamicAABBTreeCollisionManager on the same polydisperse sphere sets, in open and periodic boxes.
//
// Sets (make_set): N spheres with random centres (overlaps allowed: this is a pair-finding
// benchmark, not a packing) in a cube sized for a solid fraction of 0.4, radii from
//   lognormal    the spec's truncated log-normal, ln r ~ N(ln 1, 0.25) on [0.2, 2.5] m (§2.3),
//   loguniform   log-uniform on [0.2, 2.5] m: every size ratio up to 12.5 equally represented.
// Boxes: open (grainpack: Domain{}; FCL: as is) and periodic on all three axes. FCL has no
// periodic boundaries, so the periodic FCL side registers ghost copies: every image (26 shifts)
// of every sphere whose centre lies within 2 r_max of the box is added as one more object, and
// the callback keeps a pair when the object with the smaller original index is an original (each
// periodic pair (i, j, shift) is then counted exactly once; ghost-ghost pairs are dropped).
//
// Timed separately (Google Benchmark: wall "Time" and "CPU"), one thread on both sides unless the
// benchmark name says threads:2:
//   BM_GrainpackBuild   NeighbourSearch::build(centres, radii, domain, 0)
//   BM_GrainpackQuery   candidate_pairs() on a built structure
//   BM_FclBuild         (ghosts,) one CollisionObject per sphere with computeAABB(), registerObjects, setup
//   BM_FclQuery         manager.collide() with a callback that counts AABB pairs and keeps the
//                       pairs whose bounding spheres overlap (the same test grainpack applies)
//   BM_Check            one untimed pass: both pair sets, compared element by element (i, j, shift),
//                       and the heap held by each built structure (mallinfo2: bytes in use after
//                       build minus before, input arrays excluded)
//
// FCL pitfalls handled here (ECOSYSTEM §3): computeAABB() before registering; the callback returns
// false so that the traversal does not stop at the first pair; no object is queried against a
// manager that holds it.
#include "grainpack/geometry/neighbour_search.hpp"

#include <benchmark/benchmark.h>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

namespace {

enum Distribution : int { lognormal = 0, loguniform = 1 };
enum Box : int { open_box = 0, periodic_box = 1 };

struct SphereSet {
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  double side = 0.0;
  grainpack::Domain domain;  // open, or periodic [0, side)^3
};

SphereSet make_set(int n, int distribution, int box, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&rng] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  SphereSet s;
  s.radii.resize(static_cast<std::size_t>(n));
  double solid = 0.0;
  for (auto& r : s.radii) {
    if (distribution == lognormal) {
      do {  // Box-Muller, rejected outside the spec's truncation [0.2, 2.5]
        r = std::exp(0.25 * std::sqrt(-2.0 * std::log(u())) * std::cos(6.283185307179586 * u()));
      } while (r < 0.2 || r > 2.5);
    } else {
      r = 0.2 * std::pow(12.5, u());
    }
    solid += 4.0 / 3.0 * 3.141592653589793 * r * r * r;
  }
  s.side = std::cbrt(solid / 0.4);
  s.centres.resize(static_cast<std::size_t>(n));
  for (auto& c : s.centres) c = Eigen::Vector3d(s.side * u(), s.side * u(), s.side * u());
  if (box == periodic_box) s.domain = grainpack::Domain::periodic(Eigen::Vector3d::Constant(s.side));
  return s;
}

const SphereSet& cached_set(int n, int distribution, int box) {
  // One set per configuration, built on first use (benchmark set-up only, single-threaded).
  static std::vector<std::tuple<int, int, int, std::unique_ptr<SphereSet>>> sets;
  for (auto& [a, b, c, p] : sets)
    if (a == n && b == distribution && c == box) return *p;
  sets.emplace_back(n, distribution, box, std::make_unique<SphereSet>(make_set(n, distribution, box, 12)));
  return *std::get<3>(sets.back());
}

/// A pair with its periodic shift in whole box lengths (exact integers, so sets compare exactly).
struct Pair {
  std::uint32_t i, j;
  std::int8_t sx, sy, sz;
  friend bool operator<(const Pair& x, const Pair& y) {
    return std::tie(x.i, x.j, x.sx, x.sy, x.sz) < std::tie(y.i, y.j, y.sx, y.sy, y.sz);
  }
  friend bool operator==(const Pair& x, const Pair& y) {
    return std::tie(x.i, x.j, x.sx, x.sy, x.sz) == std::tie(y.i, y.j, y.sx, y.sy, y.sz);
  }
};

// ---- FCL ------------------------------------------------------------------------------------------

struct FclWorld {
  const SphereSet* set = nullptr;
  std::vector<std::uint32_t> original;   // per object: index of the sphere it copies
  std::vector<Eigen::Vector3i> image;    // per object: image shift in box lengths (0 for originals)
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;
  std::size_t ghosts = 0;
};

void fcl_build(const SphereSet& s, FclWorld& w) {
  w.set = &s;
  w.objects.clear();
  w.original.clear();
  w.image.clear();
  const std::size_t n = s.radii.size();
  auto add = [&](std::uint32_t i, const Eigen::Vector3i& img) {
    auto geom = std::make_shared<fcl::Sphered>(s.radii[i]);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = s.centres[i] + s.side * img.cast<double>();
    w.objects.push_back(std::make_unique<fcl::CollisionObjectd>(geom, tf));
    w.objects.back()->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(w.original.size())));
    w.objects.back()->computeAABB();
    w.original.push_back(i);
    w.image.push_back(img);
  };
  for (std::uint32_t i = 0; i < n; ++i) add(i, Eigen::Vector3i::Zero());
  w.ghosts = 0;
  if (s.domain.is_periodic(0)) {
    // Ghosts: images whose centre lies within 2 r_max of the box, so that every pair (original i,
    // image of j) with touching spheres has the image registered.
    const double reach = 2.0 * *std::max_element(s.radii.begin(), s.radii.end());
    for (std::uint32_t i = 0; i < n; ++i)
      for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
          for (int z = -1; z <= 1; ++z) {
            if (x == 0 && y == 0 && z == 0) continue;
            const Eigen::Vector3i img(x, y, z);
            const Eigen::Vector3d p = s.centres[i] + s.side * img.cast<double>();
            if ((p.array() > -reach).all() && (p.array() < s.side + reach).all()) {
              add(i, img);
              ++w.ghosts;
            }
          }
  }
  std::vector<fcl::CollisionObjectd*> raw;
  raw.reserve(w.objects.size());
  for (auto& o : w.objects) raw.push_back(o.get());
  w.manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
  w.manager->registerObjects(raw);
  w.manager->setup();
}

struct FclCollect {
  const FclWorld* world = nullptr;
  std::vector<Pair>* pairs = nullptr;  // null: count only
  std::size_t aabb_pairs = 0;
  std::size_t sphere_pairs = 0;
};

bool fcl_collect(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* d = static_cast<FclCollect*>(data);
  ++d->aabb_pairs;
  const FclWorld& w = *d->world;
  auto a = reinterpret_cast<std::uintptr_t>(o1->getUserData());
  auto b = reinterpret_cast<std::uintptr_t>(o2->getUserData());
  std::uint32_t i = w.original[a], j = w.original[b];
  if (i == j) return false;  // a sphere and its own image (cannot touch: box > 2 r_max)
  if (i > j) {
    std::swap(i, j);
    std::swap(a, b);
  }
  if (w.image[a] != Eigen::Vector3i::Zero()) return false;  // counted from the original of i
  const Eigen::Vector3d cb = w.objects[b]->getTranslation();
  const double rr = w.set->radii[i] + w.set->radii[j];
  if ((w.set->centres[i] - cb).squaredNorm() >= rr * rr) return false;
  ++d->sphere_pairs;
  if (d->pairs) {
    const Eigen::Vector3i& s = w.image[b];
    d->pairs->push_back({i, j, static_cast<std::int8_t>(s[0]), static_cast<std::int8_t>(s[1]),
                         static_cast<std::int8_t>(s[2])});
  }
  return false;  // keep traversing
}

// ---- grainpack ------------------------------------------------------------------------------------

std::vector<Pair> grainpack_pair_set(const SphereSet& s, const std::vector<grainpack::CandidatePair>& cp) {
  std::vector<Pair> out;
  out.reserve(cp.size());
  for (const auto& p : cp) {
    const Eigen::Vector3d k = p.shift / s.side;  // whole box lengths
    out.push_back({p.i, p.j, static_cast<std::int8_t>(std::lround(k[0])), static_cast<std::int8_t>(std::lround(k[1])),
                   static_cast<std::int8_t>(std::lround(k[2]))});
  }
  return out;
}

std::size_t heap_in_use() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

// ---- benchmarks: args (N, distribution, box[, threads]) -------------------------------------------

void BM_GrainpackBuild(benchmark::State& state) {
  const SphereSet& s = cached_set(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                  static_cast<int>(state.range(2)));
  auto search = grainpack::make_cell_hierarchy_search();
  search->set_threads(static_cast<int>(state.range(3)));
  for (auto _ : state) {
    search->build(s.centres, s.radii, s.domain, 0.0);
    benchmark::ClobberMemory();
  }
}

void BM_GrainpackQuery(benchmark::State& state) {
  const SphereSet& s = cached_set(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                  static_cast<int>(state.range(2)));
  auto search = grainpack::make_cell_hierarchy_search();
  search->set_threads(static_cast<int>(state.range(3)));
  search->build(s.centres, s.radii, s.domain, 0.0);
  std::vector<grainpack::CandidatePair> pairs;
  for (auto _ : state) {
    search->candidate_pairs(pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["pairs"] = static_cast<double>(pairs.size());
}

void BM_FclBuild(benchmark::State& state) {
  const SphereSet& s = cached_set(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                  static_cast<int>(state.range(2)));
  FclWorld w;
  for (auto _ : state) {
    fcl_build(s, w);
    benchmark::ClobberMemory();
  }
  state.counters["ghosts"] = static_cast<double>(w.ghosts);
}

void BM_FclQuery(benchmark::State& state) {
  const SphereSet& s = cached_set(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                  static_cast<int>(state.range(2)));
  FclWorld w;
  fcl_build(s, w);
  FclCollect c;
  for (auto _ : state) {
    c = FclCollect{&w, nullptr, 0, 0};
    w.manager->collide(&c, fcl_collect);
    benchmark::DoNotOptimize(c.sphere_pairs);
  }
  state.counters["pairs"] = static_cast<double>(c.sphere_pairs);
  state.counters["aabb_pairs"] = static_cast<double>(c.aabb_pairs);
}

void BM_Check(benchmark::State& state) {
  const SphereSet& s = cached_set(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                  static_cast<int>(state.range(2)));
  std::size_t gp_heap = 0, fcl_heap = 0, gp_n = 0, fcl_n = 0, aabb = 0, ghosts = 0;
  bool same = false;
  for (auto _ : state) {
    std::vector<Pair> gp, fc;
    {
      const std::size_t before = heap_in_use();
      auto search = grainpack::make_cell_hierarchy_search();
      search->set_threads(1);
      search->build(s.centres, s.radii, s.domain, 0.0);
      gp_heap = heap_in_use() - before;
      std::vector<grainpack::CandidatePair> cp;
      search->candidate_pairs(cp);
      gp = grainpack_pair_set(s, cp);
    }
    {
      const std::size_t before = heap_in_use();
      FclWorld w;
      fcl_build(s, w);
      fcl_heap = heap_in_use() - before;
      ghosts = w.ghosts;
      FclCollect c{&w, &fc, 0, 0};
      w.manager->collide(&c, fcl_collect);
      aabb = c.aabb_pairs;
    }
    std::sort(gp.begin(), gp.end());
    std::sort(fc.begin(), fc.end());
    gp_n = gp.size();
    fcl_n = fc.size();
    same = gp == fc;
  }
  state.counters["grainpack_pairs"] = static_cast<double>(gp_n);
  state.counters["fcl_pairs"] = static_cast<double>(fcl_n);
  state.counters["fcl_aabb_pairs"] = static_cast<double>(aabb);
  state.counters["fcl_ghosts"] = static_cast<double>(ghosts);
  state.counters["same_pairs"] = same ? 1.0 : 0.0;
  state.counters["grainpack_heap_bytes"] = static_cast<double>(gp_heap);
  state.counters["fcl_heap_bytes"] = static_cast<double>(fcl_heap);
  state.counters["box_side"] = s.side;
  if (!same) state.SkipWithError("FCL and grainpack pair sets differ");
}

void configs(benchmark::internal::Benchmark* b, bool threads) {
  for (int n : {1000, 10000, 100000})
    for (int dist : {lognormal, loguniform})
      for (int box : {open_box, periodic_box}) {
        if (threads) {
          b->Args({n, dist, box, 1});
          b->Args({n, dist, box, 2});
        } else {
          b->Args({n, dist, box});
        }
      }
}

BENCHMARK(BM_GrainpackBuild)->Apply([](auto* b) { configs(b, true); })->ArgNames({"n", "dist", "periodic", "omp"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GrainpackQuery)->Apply([](auto* b) { configs(b, true); })->ArgNames({"n", "dist", "periodic", "omp"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FclBuild)->Apply([](auto* b) { configs(b, false); })->ArgNames({"n", "dist", "periodic"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FclQuery)->Apply([](auto* b) { configs(b, false); })->ArgNames({"n", "dist", "periodic"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Check)->Apply([](auto* b) { configs(b, false); })->ArgNames({"n", "dist", "periodic"})->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
