// The extended Monte Carlo packer (spec §2.1; He, Ekere & Cai 1999 with rotations). See mc.hpp for
// the conventions and docs/mc.md for the choices and their measured effect.
//
// One sweep (Jacobi: every move is computed from the same state, then all are applied):
//  1. narrow phase over the broad phase's candidate pairs (parallel over pairs, each pair's
//     result in its own slot), and particle-wall contacts for the container;
//  2. statistics (mean/max relative overlap) with fixed-block sums, so they do not depend on the
//     thread count; stop if the mean is below the tolerance (the returned state is exactly the one
//     whose overlaps were measured);
//  3. per particle (parallel over particles), its pairs in a fixed order (CSR adjacency): the
//     translation T_i and the rotation theta_i, then the update of centroid and orientation;
//  4. the growth rule; the Verlet check that decides whether the candidate pairs are rebuilt.
// Every floating-point sum has a fixed order, so a run is bitwise reproducible for a seed whatever
// the thread count.
#include "grainpack/packing/mc.hpp"

#include "grainpack/geometry/neighbour_search.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace grainpack {

const char* to_string(McMassSplit v) { return v == McMassSplit::spec ? "spec" : "centre_of_mass"; }
const char* to_string(McCombine v) { return v == McCombine::sum ? "sum" : "average"; }
const char* to_string(McRotation v) {
  switch (v) {
    case McRotation::as_written: return "as_written";
    case McRotation::normalised: return "normalised";
    case McRotation::none: return "none";
  }
  return "unknown";
}
const char* to_string(McBoundary v) { return v == McBoundary::periodic ? "periodic" : "container"; }

double relative_overlap(double penetration, double equivalent_radius_i, double equivalent_radius_j) {
  return penetration / (equivalent_radius_i + equivalent_radius_j);
}

double initial_domain_length(const Packing& assembly, double phi0) {
  if (!(phi0 > 0.0 && phi0 <= 1.0)) throw std::invalid_argument("mc: phi0 must be in (0, 1]");
  return std::cbrt(assembly.solid_volume() / phi0);
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Uniform double in [0, 1) from the top 53 bits: the same numbers on every platform.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

int thread_count(int requested) {
#ifdef _OPENMP
  return requested > 0 ? requested : omp_get_max_threads();
#else
  (void)requested;
  return 1;
#endif
}

// Sum of values[0..n) in blocks of fixed size, block partials in parallel, then in order: the
// same bits whatever the thread count.
constexpr std::size_t block = 4096;

struct Stats {
  double sum = 0.0;
  double max = 0.0;
  std::int64_t count = 0;
};

Stats fixed_order_stats(const std::vector<double>& rel, std::size_t n, std::vector<Stats>& partial, int threads) {
  const std::size_t blocks = (n + block - 1) / block;
  partial.assign(blocks, Stats{});
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1 && blocks > 1)
  for (std::size_t b = 0; b < blocks; ++b) {
    Stats s;
    const std::size_t end = std::min(n, (b + 1) * block);
    for (std::size_t k = b * block; k < end; ++k) {
      const double v = rel[k];
      if (v > 0.0) {
        s.sum += v;
        s.max = std::max(s.max, v);
        ++s.count;
      }
    }
    partial[b] = s;
  }
  Stats total;
  for (const auto& s : partial) {
    total.sum += s.sum;
    total.max = std::max(total.max, s.max);
    total.count += s.count;
  }
  return total;
}

// The move data of an overlapping pair, written in the sweep that reads it (so never initialised).
struct PairSlot {
  Eigen::Vector3d delta;  // witness_j - witness_i
  Eigen::Vector3d d_i;    // witness_i - centroid_i
  Eigen::Vector3d d_j;    // witness_j - centroid_j (image)
};
// The warm start of a pair, carried over from one candidate list to the next.
struct PairNormal {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // from i to j
  bool has_normal = false;
};
// A pair's slot and normal are touched only when its bounding spheres overlap; whether it overlaps
// is a byte of its own (and pair_rel[k] > 0), its periodic image is in a compact array, and each
// adjacency entry holds the partner's index, so the per-pair work of a sweep over the whole Verlet
// list (~3x more pairs for the elongated presets than for spheres) touches a few bytes per pair.

struct WallSlot {
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  bool overlap = false;
};

Eigen::Quaterniond rotate(const Eigen::Quaterniond& q, const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (!(angle > 0.0)) return q;
  if (angle < 1e-8) {  // exp of a tiny rotation vector; the normalisation keeps |q| = 1
    const Eigen::Quaterniond dq(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z());
    return (dq * q).normalized();
  }
  return (Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / angle)) * q).normalized();
}

// A body for the separating-axis tests: world-from-body rotation, the six semi-axes in file order
// (a1+, a1-, a2+, a2-, a3+, a3-) and the centroid in the body frame (about the geometric centre).
struct SatBody {
  const Eigen::Matrix3d& rot;
  const SemiAxes& axes;
  const Eigen::Vector3d& cbody;
};

// Extent of a body beyond its centroid along the world unit direction u:
// max over the body of u . (x - c) = h(b) - b . cbody, b = R^T u, h the body-frame support value
// about the geometric centre, sqrt(sum_k (a_k b_k)^2) with a_k the semi-axis on the side of
// sign(b_k) (PolyEllipsoid::support_value, inline here: it is the hot part of the rejection).
inline double extent_along(const SatBody& body, const Eigen::Vector3d& u) {
  const Eigen::Vector3d b = body.rot.transpose() * u;
  const SemiAxes& a = body.axes;
  const Eigen::Vector3d ab(b.x() * (b.x() >= 0.0 ? a[0] : a[1]), b.y() * (b.y() >= 0.0 ? a[2] : a[3]),
                           b.z() * (b.z() >= 0.0 ? a[4] : a[5]));
  return ab.norm() - b.dot(body.cbody);
}

// Exact rejection for a pair with a non-sphere, whose bounding spheres overlap far more often than
// the bodies: a unit u separates A from B (dc = centroid_B - centroid_A) if the extent of A along
// u ends before that of B begins, u . dc > ext_A(u) + ext_B(-u). Tried in order:
//  1. `prev` (if given): the normal the solver returned for the pair in an earlier sweep. For a
//     pair that was apart then it is a separating direction; for a pair that overlapped it is the
//     direction along which the last move pushed the pair apart. Either way it changes little per
//     sweep, so it separates most pairs that are apart now, including the ones that just touch;
//  2. the centre line (separates pairs whose bounding spheres only just overlap).
// Returns 0 (no separating axis found: ask the solver), 1 or 2 (the test that separated). Both
// are separating-axis tests, so they never reject an overlapping pair; a gap must exceed `slack`
// (callers: 1e-13 of the pair's size, far above the ~1e-16 relative round-off of the difference).
inline int separation_verdict(const SatBody& a, const SatBody& b, const Eigen::Vector3d& dc, double slack,
                              const Eigen::Vector3d* prev) {
  if (prev && prev->dot(dc) - extent_along(a, *prev) - extent_along(b, -*prev) > slack) return 1;
  const double len = dc.norm();
  if (!(len > slack)) return 0;  // centroids (nearly) coincide: leave the pair to the solver
  const Eigen::Vector3d u = dc / len;
  return len - extent_along(a, u) - extent_along(b, -u) > slack ? 2 : 0;
}

}  // namespace

namespace detail {

std::vector<std::uint32_t> morton_order(const Packing& packing) {
  const std::size_t n = packing.size();
  std::vector<Eigen::Vector3d> x(n);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = packing.poses[i].to_world(packing.shapes[i].centroid());
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
  }
  // 10 bits per axis over the bounding box of the centroids (cells ~ L/1024, far below a particle
  // size for N <= 10^8): a 30-bit Morton key; ties keep the packing order.
  auto spread = [](std::uint64_t v) {  // bit b of v -> bit 3b
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x30000ffull;
    v = (v | (v << 8)) & 0x300f00full;
    v = (v | (v << 4)) & 0x30c30c3ull;
    v = (v | (v << 2)) & 0x9249249ull;
    return v;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      const double span = hi[k] - lo[k];
      const double u = span > 0.0 && std::isfinite(span) ? (x[i][k] - lo[k]) / span : 0.0;
      const auto cell = static_cast<std::uint64_t>(std::clamp(u * 1024.0, 0.0, 1023.0));
      code |= spread(cell) << k;
    }
    key[i] = {code, static_cast<std::uint32_t>(i)};
  }
  std::sort(key.begin(), key.end());
  std::vector<std::uint32_t> perm(n);
  for (std::size_t i = 0; i < n; ++i) perm[i] = key[i].second;
  return perm;
}


int separating_axis_test(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                         const Eigen::Vector3d* previous_normal) {
  const Eigen::Matrix3d ra = pose_a.orientation.normalized().toRotationMatrix();
  const Eigen::Matrix3d rb = pose_b.orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d dc = pose_b.to_world(b.centroid()) - pose_a.to_world(a.centroid());
  const double slack = 1e-13 * (a.bounding_radius_about_centroid() + b.bounding_radius_about_centroid());
  return separation_verdict(SatBody{ra, a.semi_axes(), a.centroid()}, SatBody{rb, b.semi_axes(), b.centroid()}, dc, slack,
                            previous_normal);
}
}  // namespace detail

double packing_fraction(const Packing& packing) {
  const Domain& d = packing.domain;
  const Eigen::Vector3d len = d.lengths();
  if (d.kind == Domain::Kind::box_container) {
    double top = d.lower.z();
    for (std::size_t i = 0; i < packing.size(); ++i) {
      const Eigen::Vector3d up_body = packing.poses[i].direction_to_body(Eigen::Vector3d::UnitZ());
      top = std::max(top, packing.poses[i].position.z() + packing.shapes[i].support_value(up_body));
    }
    const double h = top - d.lower.z();
    return h > 0.0 ? packing.solid_volume() / (len.x() * len.y() * h) : 0.0;
  }
  const double v = len.x() * len.y() * len.z();
  return v > 0.0 ? packing.solid_volume() / v : 0.0;
}

Packing make_mc_initial_state(const Packing& assembly, const McOptions& options) {
  if (assembly.size() == 0) throw std::invalid_argument("mc: the assembly has no particles");
  const double L0 = initial_domain_length(assembly, options.phi0);
  Packing out = assembly;
  out.domain = Domain{};
  out.domain.kind = options.boundary == McBoundary::periodic ? Domain::Kind::periodic_box : Domain::Kind::box_container;
  out.domain.lower = Eigen::Vector3d::Zero();
  out.domain.upper = Eigen::Vector3d::Constant(L0);
  std::mt19937_64 rng(options.seed);
  for (std::size_t i = 0; i < out.size(); ++i) {
    // Centroid uniform in the cube, then orientation uniform on SO(3) (Shoemake).
    Eigen::Vector3d c;
    for (int k = 0; k < 3; ++k) c[k] = L0 * uniform01(rng);
    const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
    const Eigen::Quaterniond q = uniform_quaternion(u1, u2, u3).normalized();
    out.poses[i] = Pose(c - q * out.shapes[i].centroid(), q);
  }
  return out;
}

McResult run_mc(Packing& packing, const McOptions& o) {
  const auto t_start = Clock::now();
  const std::size_t n = packing.size();
  if (n == 0) throw std::invalid_argument("mc: no particles");
  Domain& dom = packing.domain;
  const bool periodic = dom.kind == Domain::Kind::periodic_box;
  const bool container = dom.kind == Domain::Kind::box_container;
  if (!periodic && !container) throw std::invalid_argument("mc: the domain must be a periodic box or a box container");
  if (container && dom.periodic_sides)
    throw std::invalid_argument("mc: a container with periodic sides is not supported");
  if (!(o.tolerance > 0.0)) throw std::invalid_argument("mc: tolerance must be > 0");
  if (!(o.relaxation > 0.0 && o.relaxation <= 1.0)) throw std::invalid_argument("mc: relaxation must be in (0, 1]");
  if (!(o.growth_rate > 0.0)) throw std::invalid_argument("mc: growth_rate must be > 0");
  if (o.growth_window < 1) throw std::invalid_argument("mc: growth_window must be >= 1");
  if (!(o.verlet_margin > 0.0)) throw std::invalid_argument("mc: verlet_margin must be > 0");
  const int threads = thread_count(o.threads);

  McResult res;
  // --- particle state, flat arrays ------------------------------------------------------------------
  // Particles are processed in a spatial (Morton) order of their initial centroids, so that a
  // particle's neighbours are near it in memory: with the random initial order every pair touches
  // two random cache lines, which made a sweep ~1.5x (10k) to ~3x (100k) slower per particle than
  // at 1k. `perm[k]` is the packing index of internal particle k; the result is written back
  // through it. The order depends only on the initial state, so it changes nothing about
  // determinism (seed and thread count) and the moves are the same formulas.
  const std::vector<std::uint32_t> perm = detail::morton_order(packing);
  std::vector<PolyEllipsoid> shapes;
  shapes.reserve(n);
  for (std::size_t k = 0; k < n; ++k) shapes.push_back(packing.shapes[perm[k]]);
  std::vector<Eigen::Vector3d> cbody(n), c(n), move(n), theta(n);
  std::vector<Eigen::Quaterniond> q(n);
  std::vector<double> rb(n), req(n), mass(n);
  std::vector<unsigned char> sphere(n);
  double rb_mean = 0.0, rb_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose& pose = packing.poses[perm[i]];
    cbody[i] = shapes[i].centroid();
    q[i] = pose.orientation.normalized();
    c[i] = pose.position + q[i] * cbody[i];
    rb[i] = shapes[i].bounding_radius_about_centroid();
    req[i] = shapes[i].equivalent_radius();
    mass[i] = shapes[i].volume();
    sphere[i] = shapes[i].kind() == ShapeKind::sphere;
    rb_mean += rb[i];
    rb_max = std::max(rb_max, rb[i]);
  }
  rb_mean /= static_cast<double>(n);
  // Broad-phase spheres (detail::enclosing_sphere): for a poly-ellipsoid the smallest of a few
  // spheres that contain it, centred `boff` (body frame) from the centroid, radius `rs`; for spheres
  // and ellipsoids the sphere about the centroid (boff = 0, rs = rb, and the code below reduces to
  // the centroid's sphere bit for bit). The carrot's is 0.7 r instead of 0.775 r: 26 % fewer
  // candidate pairs and bounding-sphere overlaps. Computed once per shape up to scale (the cache's
  // key is the semi-axes over the largest); a shape within 1e-12 of a key, a'_k <= (1 + 1e-12) a_max' key_k,
  // lies in the key's body scaled by (1 + 1e-12) a_max', so the key's sphere scaled by a_max' with
  // its radius raised by 1e-12 (R + |o|) contains it.
  std::vector<Eigen::Vector3d> boff(n, Eigen::Vector3d::Zero()), sc(n), sref(n);
  std::vector<double> rs(rb);
  std::vector<unsigned char> has_off(n, 0);
  {
    std::vector<std::pair<SemiAxes, detail::BoundingSphere>> cache;
    for (std::size_t i = 0; i < n; ++i) {
      if (shapes[i].kind() != ShapeKind::poly_ellipsoid) continue;
      const double a_max = shapes[i].max_semi_axis();
      SemiAxes key = shapes[i].semi_axes();
      for (double& v : key) v /= a_max;
      const detail::BoundingSphere* unit = nullptr;
      for (const auto& [k, b] : cache) {
        bool same = true;
        for (int ax = 0; ax < 6 && same; ++ax) same = std::abs(key[ax] - k[ax]) <= 1e-12 * k[ax];
        if (same) {
          unit = &b;
          break;
        }
      }
      if (!unit) {
        cache.emplace_back(key, detail::enclosing_sphere(PolyEllipsoid(key)));
        unit = &cache.back().second;
      }
      const double r = a_max * (unit->radius * (1.0 + 1e-12) + 1e-12 * unit->centre.norm());
      if (r < rb[i]) {
        rs[i] = r;
        boff[i] = a_max * unit->centre - cbody[i];
        has_off[i] = 1;
      }
    }
  }
  auto sphere_centre = [&](std::size_t i) -> Eigen::Vector3d { return has_off[i] ? Eigen::Vector3d(c[i] + q[i] * boff[i]) : c[i]; };
  const double margin = o.verlet_margin * rb_mean;
  const double solid = packing.solid_volume();
  res.initial_length = dom.lengths().x();
  res.phi_initial = packing_fraction(packing);
  auto current_phi = [&]() {
    if (periodic) {
      const Eigen::Vector3d len = dom.lengths();
      return solid / (len.x() * len.y() * len.z());
    }
    for (std::size_t i = 0; i < n; ++i) packing.poses[perm[i]] = Pose(c[i] - q[i] * cbody[i], q[i]);
    return packing_fraction(packing);
  };
  if (periodic) {
    const double L = dom.lengths().minCoeff();
    if (!(2.0 * (rb_max + margin) < L)) {
      std::ostringstream msg;
      msg << "mc: the periodic box (" << L << " m) is smaller than twice the largest bounding radius (" << rb_max
          << " m) plus the Verlet margin; use more particles or a lower phi0";
      throw std::invalid_argument(msg.str());
    }
  }

  // Container walls: floor and four sides, normals into the domain.
  std::vector<Plane> walls;
  if (container) {
    walls.push_back({Eigen::Vector3d::UnitZ(), dom.lower.z()});
    walls.push_back({Eigen::Vector3d::UnitX(), dom.lower.x()});
    walls.push_back({-Eigen::Vector3d::UnitX(), -dom.upper.x()});
    walls.push_back({Eigen::Vector3d::UnitY(), dom.lower.y()});
    walls.push_back({-Eigen::Vector3d::UnitY(), -dom.upper.y()});
  }
  const std::size_t n_walls = walls.size();
  std::vector<WallSlot> wall_slots(n * n_walls);
  std::vector<double> wall_rel(n * n_walls, 0.0);

  // --- broad phase state ----------------------------------------------------------------------------
  auto search = make_cell_hierarchy_search();
  search->set_threads(threads);
  std::vector<CandidatePair> pairs, old_pairs;
  std::vector<PairSlot> slots;
  std::vector<PairNormal> normals, old_normals;
  std::vector<double> pair_rel;
  std::vector<unsigned char> overlaps;  // pair_rel[k] > 0, one byte per pair for the moves loop
  std::vector<std::array<std::int8_t, 4>> image;  // periodic image of j per pair, in box lengths
  std::vector<std::uint32_t> adj_start(n + 1, 0);
  std::vector<std::uint32_t> adj;  // pair index << 1 | side (0: particle is i, 1: particle is j)
  std::vector<std::uint32_t> adj_other;  // the partner of each adjacency entry
  std::vector<Stats> partial;
  bool need_rebuild = true;
  // One counter block per thread, each on its own cache line (they are bumped on every query).
  struct alignas(64) PaddedCounters {
    ContactCounters c;
    std::array<std::uint64_t, 2> rejected{};  // by the previous normal, the centre line
    std::uint64_t solver_separated = 0;       // solver queries that found the pair apart
  };
  std::vector<PaddedCounters> counters(static_cast<std::size_t>(threads));

  auto rebuild = [&]() {
    const auto t0 = Clock::now();
    if (periodic) {
      const Eigen::Vector3d len = dom.lengths();
      for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) c[i][k] -= len[k] * std::floor((c[i][k] - dom.lower[k]) / len[k]);
    }
    for (std::size_t i = 0; i < n; ++i) sc[i] = sphere_centre(i);
    search->build(sc, rs, dom, margin);
    old_pairs.swap(pairs);
    old_normals.swap(normals);
    search->candidate_pairs(pairs);
    slots.resize(pairs.size());
    normals.assign(pairs.size(), PairNormal{});
    pair_rel.assign(pairs.size(), 0.0);
    overlaps.assign(pairs.size(), 0);
    image.assign(pairs.size(), {0, 0, 0, 0});
    const Eigen::Vector3d len = dom.lengths();
    // Carry the warm-start normals over: both lists are sorted by (i, j).
    std::size_t a = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      auto& s = normals[k];
      for (int ax = 0; ax < 3; ++ax)
        image[k][static_cast<std::size_t>(ax)] =
            periodic ? static_cast<std::int8_t>(std::lround(pairs[k].shift[ax] / len[ax])) : std::int8_t{0};
      const auto key = std::make_pair(pairs[k].i, pairs[k].j);
      while (a < old_pairs.size() && std::make_pair(old_pairs[a].i, old_pairs[a].j) < key) ++a;
      if (a < old_pairs.size() && old_pairs[a].i == pairs[k].i && old_pairs[a].j == pairs[k].j && old_normals[a].has_normal) {
        s.normal = old_normals[a].normal;
        s.has_normal = true;
      }
    }
    // CSR adjacency in pair order: each particle's pairs are visited in a fixed order.
    std::fill(adj_start.begin(), adj_start.end(), 0);
    for (const auto& p : pairs) {
      ++adj_start[p.i + 1];
      ++adj_start[p.j + 1];
    }
    for (std::size_t i = 1; i <= n; ++i) adj_start[i] += adj_start[i - 1];
    adj.resize(2 * pairs.size());
    adj_other.resize(2 * pairs.size());
    std::vector<std::uint32_t> fill(adj_start.begin(), adj_start.end() - 1);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      adj_other[fill[pairs[k].i]] = pairs[k].j;
      adj[fill[pairs[k].i]++] = static_cast<std::uint32_t>(k << 1);
      adj_other[fill[pairs[k].j]] = pairs[k].i;
      adj[fill[pairs[k].j]++] = static_cast<std::uint32_t>((k << 1) | 1u);
    }
    sref = sc;
    ++res.rebuilds;
    need_rebuild = false;
    res.seconds_broad += seconds_since(t0);
  };

  // --- separating-axis rejection of non-sphere pairs -----------------------------------------------
  // Body-frame data: each particle's world-from-body rotation (refreshed at the start of every
  // sweep) and its six semi-axes in file order (a1+, a1-, a2+, a2-, a3+, a3-).
  bool any_nonsphere = false;
  std::vector<Eigen::Matrix3d> rot(n);
  std::vector<SemiAxes> axes6(n);
  for (std::size_t i = 0; i < n; ++i) {
    axes6[i] = shapes[i].semi_axes();
    any_nonsphere = any_nonsphere || !sphere[i];
  }
  auto separation_test = [&](std::size_t i, std::size_t j, const Eigen::Vector3d& cj, const Eigen::Vector3d* prev) {
    return separation_verdict(SatBody{rot[i], axes6[i], cbody[i]}, SatBody{rot[j], axes6[j], cbody[j]}, cj - c[i],
                              1e-13 * (rb[i] + rb[j]), prev);
  };

  ContactOptions copt;
  copt.method = ContactMethod::analytic;
  copt.relative_tolerance = o.contact_tolerance;

  std::vector<double> history;  // sum of relative overlaps per sweep since the last growth
  history.reserve(static_cast<std::size_t>(o.growth_window) + 1);
  auto last_progress = Clock::now();
  Stats pair_stats, wall_stats;

  for (std::int64_t sweep = 0;; ++sweep) {
    if (need_rebuild) rebuild();
    // --- 1. narrow phase ---------------------------------------------------------------------------
    const auto t_narrow = Clock::now();
    const Eigen::Vector3d len = dom.lengths();
    const std::size_t m = pairs.size();
    res.candidate_pairs += static_cast<std::int64_t>(m);
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
      int tid = 0;
#ifdef _OPENMP
      tid = omp_get_thread_num();
#endif
      ContactCounters& cnt = counters[static_cast<std::size_t>(tid)].c;
      ContactOptions local = copt;
      if (any_nonsphere) {
#pragma omp for schedule(static)
        for (std::size_t p = 0; p < n; ++p) rot[p] = q[p].toRotationMatrix();
      }
#pragma omp for schedule(dynamic, 512)
      for (std::size_t k = 0; k < m; ++k) {
        const std::uint32_t i = pairs[k].i, j = pairs[k].j;
        Eigen::Vector3d shift = Eigen::Vector3d::Zero();
        if (periodic)
          for (int ax = 0; ax < 3; ++ax) shift[ax] = image[k][static_cast<std::size_t>(ax)] * len[ax];
        const Eigen::Vector3d cj = c[j] + shift;
        pair_rel[k] = 0.0;
        overlaps[k] = 0;
        const double reach = rb[i] + rb[j];
        const double reach_s = rs[i] + rs[j];
        if ((sc[j] + shift - sc[i]).squaredNorm() >= reach_s * reach_s) continue;  // bounding spheres apart
        PairNormal& s = normals[k];
        if (sphere[i] && sphere[j]) {
          // Two spheres: the closed form of contact_analytic (normal along the centre line,
          // witness points on the surfaces), inline: it is most of a sphere sweep's narrow phase
          // and needs neither the poses nor the shapes (for a sphere rb is the radius).
          const Eigen::Vector3d dc = cj - c[i];
          const double dist = dc.norm();
          if (dist > 0.0) {  // coincident centres: contact_analytic's documented choice below
            ++cnt.queries;
            const Eigen::Vector3d nrm = dc / dist;
            s.normal = nrm;
            s.has_normal = true;
            const double pen = reach - dist;
            if (!(pen > 0.0)) continue;
            PairSlot& m_k = slots[k];
            m_k.d_i = rb[i] * nrm;                // witness_i - c_i
            m_k.d_j = -rb[j] * nrm;               // witness_j - c_j
            m_k.delta = dc + m_k.d_j - m_k.d_i;   // witness_j - witness_i = -pen * nrm
            pair_rel[k] = relative_overlap(pen, req[i], req[j]);
            overlaps[k] = pair_rel[k] > 0.0;
            continue;
          }
        }
        if (!(sphere[i] && sphere[j])) {
          // Cheap exact rejections (separating axes, separation_verdict above): the pair's last
          // normal, then the centre line. Only pairs that survive both reach the solver.
          const int verdict = separation_test(i, j, cj, s.has_normal ? &s.normal : nullptr);
          if (verdict > 0) {
            ++counters[static_cast<std::size_t>(tid)].rejected[static_cast<std::size_t>(verdict - 1)];
            continue;
          }
        }
        const Pose pi(c[i] - q[i] * cbody[i], q[i]);
        const Pose pj(cj - q[j] * cbody[j], q[j]);
        local.initial_normal = (o.warm_start && s.has_normal) ? &s.normal : nullptr;
        const ContactResult r = contact_analytic(shapes[i], pi, shapes[j], pj, local, &cnt);
        if (r.status != ContactStatus::failed) {
          s.normal = r.normal;
          s.has_normal = true;
        }
        if (!r.overlap || !(r.penetration > 0.0)) {
          ++counters[static_cast<std::size_t>(tid)].solver_separated;
          continue;
        }
        PairSlot& m_k = slots[k];
        m_k.delta = r.witness_b - r.witness_a;
        m_k.d_i = r.witness_a - c[i];
        m_k.d_j = r.witness_b - cj;
        pair_rel[k] = relative_overlap(r.penetration, req[i], req[j]);
        overlaps[k] = pair_rel[k] > 0.0;
      }
      if (container) {
#pragma omp for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
          const Pose pi(c[i] - q[i] * cbody[i], q[i]);
          for (std::size_t w = 0; w < n_walls; ++w) {
            WallSlot& s = wall_slots[i * n_walls + w];
            s.overlap = false;
            wall_rel[i * n_walls + w] = 0.0;
            if (walls[w].normal.dot(sc[i]) - walls[w].offset >= rs[i]) continue;
            const ContactResult r = contact_plane(shapes[i], pi, walls[w], local);
            if (!r.overlap || !(r.penetration > 0.0)) continue;
            s.overlap = true;
            s.delta = r.witness_b - r.witness_a;  // = P * wall normal: into the domain
            s.d = r.witness_a - c[i];
            wall_rel[i * n_walls + w] = r.penetration / req[i];
          }
        }
      }
    }
    // --- 2. statistics and the stop test -------------------------------------------------------------
    pair_stats = fixed_order_stats(pair_rel, m, partial, threads);
    wall_stats = container ? fixed_order_stats(wall_rel, wall_rel.size(), partial, threads) : Stats{};
    const std::int64_t count = pair_stats.count + wall_stats.count;
    const double sum = pair_stats.sum + wall_stats.sum;
    const double mean = count > 0 ? sum / static_cast<double>(count) : 0.0;
    const double maxv = std::max(pair_stats.max, wall_stats.max);
    res.seconds_narrow += seconds_since(t_narrow);
    res.mean_overlap = mean;
    res.max_overlap = maxv;
    res.overlapping_pairs = pair_stats.count;
    res.wall_contacts = wall_stats.count;

    const double elapsed = seconds_since(t_start);
    if (o.progress && (o.progress_interval <= 0.0 || seconds_since(last_progress) >= o.progress_interval)) {
      last_progress = Clock::now();
      o.progress(McProgress{sweep, mean, maxv, current_phi(), res.growths, elapsed});
    }
    if (mean < o.tolerance) {
      res.converged = true;
      res.stop_reason = "tolerance reached";
      break;
    }
    if (sweep >= o.max_sweeps) {
      res.stop_reason = "sweep cap (" + std::to_string(o.max_sweeps) + ") reached";
      break;
    }
    if (o.max_seconds > 0.0 && elapsed >= o.max_seconds) {
      std::ostringstream msg;
      msg << "time cap (" << o.max_seconds << " s) reached";
      res.stop_reason = msg.str();
      break;
    }

    // --- 3. moves (Jacobi) ---------------------------------------------------------------------------
    const auto t_update = Clock::now();
    double max_disp2 = 0.0;
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) reduction(max : max_disp2) if (threads > 1)
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
      Eigen::Vector3d r_sum = Eigen::Vector3d::Zero();
      int contacts = 0;
      const bool rotate_me = o.rotation != McRotation::none && !sphere[i];
      auto add = [&](const Eigen::Vector3d& t, const Eigen::Vector3d& d) {
        t_sum += t;
        ++contacts;
        if (!rotate_me) return;
        const Eigen::Vector3d r = d.cross(t);  // Eq. 4
        if (o.rotation == McRotation::as_written) {
          r_sum += r;
        } else {
          const double d2 = d.squaredNorm();
          if (d2 > 0.0) r_sum += r / d2;
        }
      };
      for (std::uint32_t e = adj_start[i]; e < adj_start[i + 1]; ++e) {
        const std::uint32_t k = adj[e] >> 1;
        if (!overlaps[k]) continue;  // the pair does not overlap (stats count it the same way)
        const PairSlot& s = slots[k];
        const bool as_i = (adj[e] & 1u) == 0;
        const std::uint32_t other = adj_other[e];
        const double mi = mass[i], mj = mass[other];
        // Eq. 3 as written gives particle i the fraction m_i / (m_i + m_j) of Delta_ij.
        const double f = o.mass_split == McMassSplit::spec ? mi / (mi + mj) : mj / (mi + mj);
        // Delta_ij from i's witness to j's: +delta when i is the pair's first particle, else -delta.
        if (as_i)
          add(f * s.delta, s.d_i);
        else
          add(-f * s.delta, s.d_j);
      }
      for (std::size_t w = 0; w < n_walls; ++w) {
        const WallSlot& s = wall_slots[i * n_walls + w];
        if (s.overlap) add(s.delta, s.d);  // an immovable wall: the particle takes all of Delta
      }
      if (contacts == 0) {
        move[i].setZero();
        theta[i].setZero();
      } else {
        const double scale = o.relaxation / (o.combine == McCombine::average ? contacts : 1);
        move[i] = scale * t_sum;
        theta[i] = scale * r_sum;
        c[i] += move[i];
        if (rotate_me) q[i] = rotate(q[i], theta[i]);
        sc[i] = sphere_centre(i);
      }
      max_disp2 = std::max(max_disp2, (sc[i] - sref[i]).squaredNorm());
    }
    ++res.sweeps;
    if (max_disp2 > margin * margin) need_rebuild = true;

    // --- 4. domain growth when the overlaps stall ------------------------------------------------------
    history.push_back(sum);
    if (static_cast<int>(history.size()) > o.growth_window) {
      const double before = history[history.size() - 1 - static_cast<std::size_t>(o.growth_window)];
      if (sum > (1.0 - o.growth_stall_fraction) * before) {
        const double s = 1.0 + o.growth_rate * mean;
        const Eigen::Vector3d lower = dom.lower;
        // The candidate list stays valid: the scaled reference spheres are only farther apart,
        // and a broad-phase centre moves by s (c - c_ref) plus (s - 1) at most |boff| <= rs from
        // its scaled reference, which the larger reach s (rs_i + rs_j) absorbs.
        for (std::size_t i = 0; i < n; ++i) {
          c[i] = lower + s * (c[i] - lower);
          sref[i] = lower + s * (sref[i] - lower);
          sc[i] = sphere_centre(i);
        }
        dom.upper = lower + s * (dom.upper - lower);
        if (container) {
          walls[2].offset = -dom.upper.x();
          walls[4].offset = -dom.upper.y();
        }
        ++res.growths;
        history.clear();
      } else {
        history.erase(history.begin());
      }
    }
    res.seconds_update += seconds_since(t_update);
  }

  // --- write the state back ------------------------------------------------------------------------
  const Eigen::Vector3d len = dom.lengths();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d p = c[i] - q[i] * cbody[i];
    if (periodic)
      for (int k = 0; k < 3; ++k) p[k] -= len[k] * std::floor((p[k] - dom.lower[k]) / len[k]);
    packing.poses[perm[i]] = Pose(p, q[i]);
  }
  res.phi = packing_fraction(packing);
  for (const auto& padded : counters) {
    const ContactCounters& cnt = padded.c;
    res.contact_counters.queries += cnt.queries;
    res.contact_counters.fallbacks += cnt.fallbacks;
    res.contact_counters.not_converged += cnt.not_converged;
    res.contact_counters.failures += cnt.failures;
    res.contact_counters.iterations += cnt.iterations;
    res.rejected_previous_normal += static_cast<std::int64_t>(padded.rejected[0]);
    res.rejected_centre_line += static_cast<std::int64_t>(padded.rejected[1]);
    res.solver_separated += static_cast<std::int64_t>(padded.solver_separated);
  }
  res.seconds_total = seconds_since(t_start);
  return res;
}

McResult pack_mc(const Packing& assembly, const McOptions& options, Packing& out) {
  out = make_mc_initial_state(assembly, options);
  return run_mc(out, options);
}

}  // namespace grainpack
