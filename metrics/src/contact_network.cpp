#include "grainpack/metrics/contact_network.hpp"

#include "grainpack/geometry/neighbour_search.hpp"
#include "shape_extent.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace grainpack {
namespace {

struct WallPlane {
  int id;
  Plane plane;
};

/// The plane walls a particle can touch (the cylinder wall as its tangent plane at the point
/// nearest to the particle's centre, exact in the limit particle size / cylinder radius -> 0).
void walls_for(const Domain& d, const Eigen::Vector3d& centre, std::vector<WallPlane>& out) {
  out.clear();
  if (d.kind == Domain::Kind::box_container || d.kind == Domain::Kind::cylinder_container)
    out.push_back({0, Plane{Eigen::Vector3d::UnitZ(), d.lower.z()}});
  if (d.kind == Domain::Kind::box_container && !d.periodic_sides) {
    out.push_back({1, Plane{Eigen::Vector3d::UnitX(), d.lower.x()}});
    out.push_back({2, Plane{-Eigen::Vector3d::UnitX(), -d.upper.x()}});
    out.push_back({3, Plane{Eigen::Vector3d::UnitY(), d.lower.y()}});
    out.push_back({4, Plane{-Eigen::Vector3d::UnitY(), -d.upper.y()}});
  }
  if (d.kind == Domain::Kind::cylinder_container) {
    const Eigen::Vector3d axis(0.5 * (d.lower.x() + d.upper.x()), 0.5 * (d.lower.y() + d.upper.y()), 0.0);
    Eigen::Vector3d rho(centre.x() - axis.x(), centre.y() - axis.y(), 0.0);
    const double len = rho.norm();
    rho = len > 0.0 ? Eigen::Vector3d(rho / len) : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d wall_point = axis + d.cylinder_radius * rho;
    out.push_back({5, Plane{-rho, -rho.dot(wall_point)}});
  }
}

}  // namespace

std::vector<double> default_gap_tolerances() { return {1e-6, 1e-5, 1e-4, 1e-3, 1e-2}; }

ContactNetwork find_contacts(const Packing& packing, const ContactNetworkOptions& options) {
  if (!(options.max_relative_gap >= 0.0) || !std::isfinite(options.max_relative_gap))
    throw std::invalid_argument("find_contacts: max_relative_gap must be a finite number >= 0");
  const std::size_t n = packing.size();
  ContactNetwork net;
  net.particle_count = n;
  net.max_relative_gap = options.max_relative_gap;
  if (n == 0) return net;

  std::vector<Eigen::Vector3d> centres(n);
  std::vector<double> radii(n), req(n);
  double req_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    centres[i] = packing.poses[i].position;
    radii[i] = packing.shapes[i].bounding_radius();
    req[i] = packing.shapes[i].equivalent_radius();
    req_max = std::max(req_max, req[i]);
  }
  // Pairs with gap <= tol (R_i + R_j) <= 2 tol R_max have bounding spheres within 2 margin.
  const double margin = options.max_relative_gap * req_max * (1.0 + 1e-9) + 1e-12 * req_max;
  auto search = make_cell_hierarchy_search();
  search->build(centres, radii, packing.domain, margin);
  std::vector<CandidatePair> candidates;
  search->candidate_pairs(candidates);
  net.candidate_pairs = candidates.size();

  const std::ptrdiff_t nc = static_cast<std::ptrdiff_t>(candidates.size());
  std::vector<std::optional<ContactPair>> found(nc);
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  std::vector<ContactCounters> counters(threads);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t k = 0; k < nc; ++k) {
    int tid = 0;
#ifdef _OPENMP
    tid = omp_get_thread_num();
#endif
    const auto& c = candidates[k];
    const Pose pb(packing.poses[c.j].position + c.shift, packing.poses[c.j].orientation);
    const ContactResult r =
        contact_analytic(packing.shapes[c.i], packing.poses[c.i], packing.shapes[c.j], pb, options.contact, &counters[tid]);
    const double rel = -r.penetration / (req[c.i] + req[c.j]);
    if (rel <= options.max_relative_gap) {
      ContactPair p;
      p.i = c.i;
      p.j = c.j;
      p.relative_gap = rel;
      p.normal = r.normal;
      p.point = r.contact_point;
      p.shift = c.shift;
      found[k] = p;
    }
  }
  for (const auto& f : found)
    if (f) net.pairs.push_back(*f);
  std::sort(net.pairs.begin(), net.pairs.end(),
            [](const ContactPair& a, const ContactPair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  for (const auto& c : counters) {
    net.counters.queries += c.queries;
    net.counters.fallbacks += c.fallbacks;
    net.counters.not_converged += c.not_converged;
    net.counters.failures += c.failures;
    net.counters.iterations += c.iterations;
  }

  if (options.include_walls) {
    std::vector<WallPlane> walls;
    for (std::size_t i = 0; i < n; ++i) {
      walls_for(packing.domain, packing.poses[i].position, walls);
      const double reach = options.max_relative_gap * 2.0 * req[i];
      for (const auto& w : walls) {
        // Cheap rejection: the support point toward the wall is farther than the reach.
        const double h = packing.shapes[i].support_value(packing.poses[i].direction_to_body(-w.plane.normal));
        const double dist = w.plane.normal.dot(packing.poses[i].position) - w.plane.offset - h;
        if (dist > reach) continue;
        const ContactResult r = contact_plane(packing.shapes[i], packing.poses[i], w.plane, options.contact);
        const double rel = -r.penetration / (2.0 * req[i]);
        if (rel <= options.max_relative_gap)
          net.walls.push_back({static_cast<std::uint32_t>(i), w.id, rel, r.normal, r.contact_point});
      }
    }
  }
  return net;
}

CoordinationResult coordination_number(const ContactNetwork& network, double tolerance, int min_contacts,
                                       const std::vector<bool>* mask) {
  if (tolerance > network.max_relative_gap * (1.0 + 1e-12))
    throw std::invalid_argument("coordination_number: tolerance " + std::to_string(tolerance) +
                                " exceeds the network's max_relative_gap " + std::to_string(network.max_relative_gap));
  const std::size_t n = network.particle_count;
  if (mask && mask->size() != n) throw std::invalid_argument("coordination_number: mask size differs from the packing");
  CoordinationResult r;
  r.tolerance = tolerance;
  r.per_particle.assign(n, 0);
  std::vector<int> walls(n, 0);
  std::vector<std::vector<std::uint32_t>> adj(n);
  for (const auto& p : network.pairs) {
    if (p.relative_gap > tolerance) continue;
    ++r.per_particle[p.i];
    ++r.per_particle[p.j];
    adj[p.i].push_back(p.j);
    adj[p.j].push_back(p.i);
    ++r.contacts;
  }
  for (const auto& w : network.walls)
    if (w.relative_gap <= tolerance) ++walls[w.i];

  auto in_mask = [&](std::size_t i) { return !mask || (*mask)[i]; };
  std::size_t count = 0, sum = 0, wall_sum = 0;
  int zmax = 0;
  for (std::size_t i = 0; i < n; ++i) zmax = std::max(zmax, r.per_particle[i]);
  r.histogram.assign(static_cast<std::size_t>(zmax) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!in_mask(i)) continue;
    ++count;
    sum += r.per_particle[i];
    wall_sum += walls[i];
    ++r.histogram[r.per_particle[i]];
  }
  r.mean = count ? double(sum) / double(count) : 0.0;
  r.mean_wall_contacts = count ? double(wall_sum) / double(count) : 0.0;

  // Recursive rattler removal: a removed particle no longer supports its neighbours.
  std::vector<int> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = r.per_particle[i] + walls[i];
  r.is_rattler.assign(n, false);
  std::deque<std::uint32_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (z[i] < min_contacts) {
      r.is_rattler[i] = true;
      queue.push_back(static_cast<std::uint32_t>(i));
    }
  while (!queue.empty()) {
    const std::uint32_t i = queue.front();
    queue.pop_front();
    for (std::uint32_t j : adj[i]) {
      if (r.is_rattler[j]) continue;
      if (--z[j] < min_contacts) {
        r.is_rattler[j] = true;
        queue.push_back(j);
      }
    }
  }
  std::size_t kept = 0, kept_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!in_mask(i)) continue;
    if (r.is_rattler[i]) {
      ++r.rattlers;
      continue;
    }
    ++kept;
    for (std::uint32_t j : adj[i]) kept_sum += r.is_rattler[j] ? 0 : 1;
  }
  r.mean_without_rattlers = kept ? double(kept_sum) / double(kept) : 0.0;
  return r;
}

std::vector<CoordinationSweepPoint> coordination_vs_tolerance(const ContactNetwork& network,
                                                              const std::vector<double>& tolerances, int min_contacts,
                                                              const std::vector<bool>* mask) {
  std::vector<CoordinationSweepPoint> out;
  for (double t : tolerances) {
    if (t > network.max_relative_gap * (1.0 + 1e-12)) continue;
    const auto c = coordination_number(network, t, min_contacts, mask);
    out.push_back({t, c.mean, c.mean_without_rattlers, c.rattlers});
  }
  return out;
}

}  // namespace grainpack
