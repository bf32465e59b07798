#include "reorder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace grainpack::detail {
namespace {

/// Spreads the low 21 bits of v so that two zero bits separate each (for a 3-D Morton key).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | (v << 32)) & 0x1f00000000ffffULL;
  v = (v | (v << 16)) & 0x1f0000ff0000ffULL;
  v = (v | (v << 8)) & 0x100f00f00f00f00fULL;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}

template <class T>
void apply(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
  if (v.empty()) return;
  std::vector<T> t;
  t.reserve(v.size());
  for (const std::uint32_t k : order) t.push_back(std::move(v[k]));
  v.swap(t);
}

}  // namespace

std::vector<std::uint32_t> morton_order(const std::vector<Eigen::Vector3d>& x, double cell) {
  const std::size_t n = x.size();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (const auto& p : x) lo = lo.cwiseMin(p);
  const double inv = 1.0 / cell;
  constexpr double kMaxCell = double((1u << 21) - 1);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int k = 0; k < 3; ++k) {
      // Non-finite or far-away coordinates land in the last cell (order only, never physics).
      const double c = (x[i][k] - lo[k]) * inv;
      const double cc = std::isfinite(c) ? std::clamp(c, 0.0, kMaxCell) : kMaxCell;
      key |= spread_bits(std::uint64_t(cc)) << k;
    }
    keyed[i] = {key, std::uint32_t(i)};
  }
  std::sort(keyed.begin(), keyed.end());  // ties by current index: deterministic
  std::vector<std::uint32_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = keyed[k].second;
  return order;
}

void permute_particles(DemState& s, const std::vector<std::uint32_t>& order, std::vector<std::uint32_t>& slot) {
  const std::size_t n = s.n;
  std::vector<std::uint32_t> new_of_old(n);
  for (std::size_t k = 0; k < n; ++k) new_of_old[order[k]] = std::uint32_t(k);
  for (auto& e : slot) e = new_of_old[e];

  apply(s.ids, order);
  apply(s.names, order);
  apply(s.shapes, order);
  apply(s.mass, order);
  apply(s.inv_mass, order);
  apply(s.radius, order);
  apply(s.radius_limit, order);
  apply(s.inertia, order);
  apply(s.c_body, order);
  apply(s.q_pb, order);
  apply(s.x, order);
  apply(s.v, order);
  apply(s.f, order);
  apply(s.q, order);
  apply(s.L, order);
  apply(s.w, order);
  apply(s.tq, order);
  apply(s.shape_pose, order);
  apply(s.x_at_build, order);

  if (s.walls > 0 && !s.wall_shear.empty()) {
    const std::size_t w = std::size_t(s.walls);
    std::vector<Eigen::Vector3d> t(s.wall_shear.size());
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t u = 0; u < w; ++u) t[k * w + u] = s.wall_shear[std::size_t(order[k]) * w + u];
    s.wall_shear.swap(t);
  }

  // Candidate pairs: renumber, orient from the lower to the higher slot, re-sort by (i, j).
  const std::size_t m = s.pi.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(m);
  std::vector<char> flipped(m, 0);
  for (std::size_t p = 0; p < m; ++p) {
    std::uint32_t a = new_of_old[s.pi[p]], b = new_of_old[s.pj[p]];
    if (a > b) {
      std::swap(a, b);
      flipped[p] = 1;
    }
    keyed[p] = {(std::uint64_t(a) << 32) | b, std::uint32_t(p)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> ni(m), nj(m);
  std::vector<Eigen::Vector3d> nshift(s.pshift.size()), nshear(s.shear.size()), nnormal(s.prev_normal.size());
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t p = keyed[k].second;
    ni[k] = std::uint32_t(keyed[k].first >> 32);
    nj[k] = std::uint32_t(keyed[k].first & 0xffffffffULL);
    const double sign = flipped[p] ? -1.0 : 1.0;
    if (!nshift.empty()) nshift[k] = sign * s.pshift[p];
    if (!nshear.empty()) nshear[k] = sign * s.shear[p];
    if (!nnormal.empty()) nnormal[k] = sign * s.prev_normal[p];
  }
  s.pi.swap(ni);
  s.pj.swap(nj);
  s.pshift.swap(nshift);
  s.shear.swap(nshear);
  s.prev_normal.swap(nnormal);
  s.candidates.clear();
  s.need_build = true;
}

}  // namespace grainpack::detail
