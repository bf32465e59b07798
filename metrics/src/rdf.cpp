#include "grainpack/metrics/rdf.hpp"

#include "grainpack/geometry/neighbour_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace grainpack {

Rdf radial_distribution(const Packing& packing, const RdfOptions& options) {
  if (options.bins < 1) throw std::invalid_argument("rdf: bins must be >= 1");
  if (!(options.r_max >= 0.0)) throw std::invalid_argument("rdf: r_max must be >= 0");
  const std::size_t n = packing.size();
  if (n < 2) throw std::invalid_argument("rdf: needs at least two particles");
  const Domain& dom = packing.domain;
  const bool periodic = dom.kind == Domain::Kind::periodic_box;

  std::vector<Eigen::Vector3d> c(n);
  std::vector<double> R(n);
  double mean_d = 0.0, r_big = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    c[i] = packing.world_centroid(i);
    R[i] = packing.shapes[i].equivalent_radius();
    mean_d += 2.0 * R[i];
    r_big = std::max(r_big, R[i]);
  }
  mean_d /= double(n);
  // Wrap centroids into the periodic box so that the broad phase sees canonical positions.
  if (periodic || dom.periodic_sides) {
    const Eigen::Vector3d L = dom.lengths();
    for (auto& x : c)
      for (int a = 0; a < 3; ++a)
        if (dom.is_periodic(a)) x[a] = dom.lower[a] + (x[a] - dom.lower[a]) - L[a] * std::floor((x[a] - dom.lower[a]) / L[a]);
  }

  Rdf out;
  out.normalised = options.normalise_by_radii;
  // Default range: 3 mean diameters (first peaks at 1, sqrt3 and 2 d, third ~2.6-3 d); the pair
  // count grows as r_max^3 (5 diameters cost 25 s for 1e5 spheres on the reference machine).
  double x_max = options.r_max > 0.0 ? options.r_max : (out.normalised ? 3.0 : 3.0 * mean_d);
  // Distance cut-off in metres.
  double cut = out.normalised ? x_max * 2.0 * r_big : x_max;
  double half_l = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
    if (dom.is_periodic(a)) half_l = std::min(half_l, 0.5 * dom.lengths()[a]);
  if (cut > half_l * (1.0 - 1e-9)) {
    // Minimum image: limit the range to half the shortest periodic length.
    const double f = half_l * (1.0 - 1e-9) / cut;
    cut *= f;
    x_max *= f;
  }
  out.r_max = x_max;

  // Reference particles: all (periodic box) or centroids in the region eroded by the cut-off.
  std::vector<char> ref(n, 1);
  double volume = 0.0;
  std::size_t n_in = n;
  if (!periodic) {
    const Region region = options.region ? *options.region : domain_region(packing);
    Region inner = region;
    if (region.kind == Region::Kind::box) {
      for (int a = 0; a < 3; ++a) {
        if (dom.is_periodic(a)) continue;
        inner.lower[a] += cut;
        inner.upper[a] -= cut;
      }
      if (!((inner.upper.array() > inner.lower.array()).all()))
        throw std::invalid_argument("rdf: the region " + region.describe() + " is thinner than 2 r_max = " +
                                    std::to_string(2 * cut) + " m: lower r_max");
    } else {
      inner = region.eroded(cut);
    }
    n_in = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ref[i] = inner.contains(c[i]) ? 1 : 0;
      n_in += ref[i];
    }
    volume = inner.volume();
    if (n_in == 0) throw std::invalid_argument("rdf: no centroid lies in the eroded region " + inner.describe());
  } else {
    volume = dom.lengths().prod();
  }
  out.reference_particles = n_in;
  out.number_density = double(n_in) / volume;

  auto search = make_cell_hierarchy_search();
  std::vector<double> half(n, 0.5 * cut);
  search->build(c, half, dom, 0.0);
  std::vector<CandidatePair> pairs;
  search->candidate_pairs(pairs);

  const int nb = options.bins;
  const double dx = x_max / nb;
  std::vector<double> hist(nb, 0.0);
  for (const auto& p : pairs) {
    const double r = (c[p.j] + p.shift - c[p.i]).norm();
    const double x = out.normalised ? r / (R[p.i] + R[p.j]) : r;
    if (x >= x_max) continue;
    const int b = std::min(nb - 1, int(x / dx));
    hist[b] += double(ref[p.i]) + double(ref[p.j]);  // each reference end counts the other
  }
  // Ideal-gas count per reference particle and bin: rho V_shell (times <(R_i+R_j)^3> if normalised).
  double scale = 1.0;
  if (out.normalised) {
    // <(a+b)^3> over reference a and all b, from the moments of R.
    double ra[4] = {1, 0, 0, 0}, rb[4] = {1, 0, 0, 0};
    for (int k = 1; k < 4; ++k) {
      double sa = 0.0, sb = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double p = std::pow(R[i], k);
        sb += p;
        if (ref[i]) sa += p;
      }
      ra[k] = sa / double(n_in);
      rb[k] = sb / double(n);
    }
    scale = ra[3] + 3 * ra[2] * rb[1] + 3 * ra[1] * rb[2] + rb[3];
  }
  out.r.resize(nb);
  out.g.resize(nb);
  const double rho_all = periodic ? double(n) / volume : out.number_density;
  for (int b = 0; b < nb; ++b) {
    const double x0 = b * dx, x1 = (b + 1) * dx;
    out.r[b] = 0.5 * (x0 + x1);
    const double shell = 4.0 * M_PI / 3.0 * (x1 * x1 * x1 - x0 * x0 * x0) * scale;
    out.g[b] = hist[b] / (double(n_in) * rho_all * shell);
  }
  return out;
}

double rdf_peak(const Rdf& rdf, double r_lo, double r_hi) {
  double best = -1.0, at = std::nan("");
  for (std::size_t b = 0; b < rdf.r.size(); ++b)
    if (rdf.r[b] >= r_lo && rdf.r[b] <= r_hi && rdf.g[b] > best) {
      best = rdf.g[b];
      at = rdf.r[b];
    }
  return at;
}

}  // namespace grainpack
