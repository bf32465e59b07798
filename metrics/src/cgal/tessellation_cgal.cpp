// CGAL tessellations for the Voronoi local packing fraction. The only CGAL translation unit of
// grainpack::metrics (≈1 min, 1.6 GB to compile): keep every CGAL instantiation here.
//
// Cell volumes from a triangulation: the Voronoi (power) cell of vertex v is bounded by one face
// per finite incident edge (v, w); that face is the polygon of the circumcentres (weighted
// circumcentres for a regular triangulation) of the cells around the edge. Its volume is the sum of
// the signed cones of these faces from an origin, each face oriented along w - v (outward), which
// is exact for any origin; we take the origin at v (or at the first point of a merged label) to
// keep the differences small.
#include "tessellation_cgal.hpp"

#include <Eigen/Geometry>

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_3_regular_triangulation_3.h>
#include <CGAL/Periodic_3_regular_triangulation_traits_3.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace grainpack::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Centre = std::array<double, 3>;

// --- non-periodic regular triangulation with ids on vertices and cached power centres ------------
using RtVb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
using RtCb = CGAL::Triangulation_cell_base_with_info_3<Centre, K, CGAL::Regular_triangulation_cell_base_3<K>>;
using RtTds = CGAL::Triangulation_data_structure_3<RtVb, RtCb>;
using Rt = CGAL::Regular_triangulation_3<K, RtTds>;

// --- Delaunay triangulation with labels on vertices and cached circumcentres ----------------------
using DtVb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
using DtCb = CGAL::Triangulation_cell_base_with_info_3<Centre, K, CGAL::Delaunay_triangulation_cell_base_3<K>>;
using DtTds = CGAL::Triangulation_data_structure_3<DtVb, DtCb>;
using Dt = CGAL::Delaunay_triangulation_3<K, DtTds>;

Eigen::Vector3d to_eigen(const Centre& c) { return {c[0], c[1], c[2]}; }
template <class P>
Eigen::Vector3d point_to_eigen(const P& p) {
  return {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
}

// Signed volume of the cone from `origin` over the face dual to edge (v, w): the polygon of the
// cached centres of the cells around the edge, oriented along w - v. Returns false if one of the
// cells is infinite (unbounded face).
template <class Tr>
bool dual_face_cone(const Tr& t, const typename Tr::Edge& e, const Eigen::Vector3d& vw, const Eigen::Vector3d& origin,
                    std::vector<Eigen::Vector3d>& polygon, double& cone) {
  polygon.clear();
  auto cc = t.incident_cells(e);
  const auto done = cc;
  do {
    if (t.is_infinite(cc)) return false;
    polygon.push_back(to_eigen(cc->info()) - origin);
  } while (++cc != done);
  cone = 0.0;
  if (polygon.size() < 3) return true;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double six_v = 0.0;
  for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
    const Eigen::Vector3d c = polygon[k].cross(polygon[k + 1]);
    six_v += polygon[0].dot(c);
    normal += (polygon[k] - polygon[0]).cross(polygon[k + 1] - polygon[0]);
  }
  cone = (normal.dot(vw) >= 0.0 ? six_v : -six_v) / 6.0;
  return true;
}

}  // namespace

CellVolumes power_cell_volumes(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& weights,
                               std::size_t n_primary) {
  if (points.size() != weights.size() || n_primary > points.size())
    throw std::invalid_argument("power_cell_volumes: points and weights differ in size");
  std::vector<std::pair<Rt::Weighted_point, std::uint32_t>> input;
  input.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k)
    input.emplace_back(Rt::Weighted_point(K::Point_3(points[k].x(), points[k].y(), points[k].z()), weights[k]),
                       static_cast<std::uint32_t>(k));
  Rt t(input.begin(), input.end());
  for (auto c = t.finite_cells_begin(); c != t.finite_cells_end(); ++c) {
    const auto p = t.dual(c);
    c->info() = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
  }
  CellVolumes out;
  out.volume.assign(n_primary, 0.0);
  std::size_t present = 0;
  std::vector<Rt::Edge> edges;
  std::vector<Eigen::Vector3d> polygon;
  for (auto vit = t.finite_vertices_begin(); vit != t.finite_vertices_end(); ++vit) {
    const Rt::Vertex_handle v = vit;
    const std::uint32_t id = v->info();
    if (id >= n_primary) continue;
    ++present;
    const Eigen::Vector3d o = point_to_eigen(v->point().point());
    edges.clear();
    t.finite_incident_edges(v, std::back_inserter(edges));
    double volume = 0.0;
    bool bounded = true;
    for (const auto& e : edges) {
      const auto a = e.first->vertex(e.second);
      const auto w = (a == v) ? e.first->vertex(e.third) : a;
      double cone = 0.0;
      if (!dual_face_cone(t, e, point_to_eigen(w->point().point()) - o, o, polygon, cone)) {
        bounded = false;
        break;
      }
      volume += cone;
    }
    if (!bounded) {
      ++out.unbounded;
      continue;
    }
    out.volume[id] = volume;
  }
  out.hidden = n_primary - present;
  return out;
}

CellVolumes periodic_power_cell_volumes(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<double>& weights, double box_length) {
  using Gt = CGAL::Periodic_3_regular_triangulation_traits_3<K>;
  using P3rt3 = CGAL::Periodic_3_regular_triangulation_3<Gt>;
  if (points.size() != weights.size())
    throw std::invalid_argument("periodic_power_cell_volumes: points and weights differ in size");
  if (!(box_length > 0.0) || !std::isfinite(box_length))
    throw std::invalid_argument("periodic_power_cell_volumes: box length must be positive");
  // CGAL's precondition (weight < L^2/64, point in the domain) is an assertion that Release builds
  // skip and then crash on: check it here and let the caller fall back.
  const double max_weight = box_length * box_length / 64.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!(weights[k] >= 0.0 && weights[k] < max_weight))
      throw std::invalid_argument("periodic_power_cell_volumes: weight " + std::to_string(weights[k]) +
                                  " outside [0, L^2/64) at point " + std::to_string(k));
    for (int a = 0; a < 3; ++a)
      if (!(points[k][a] >= 0.0 && points[k][a] < box_length))
        throw std::invalid_argument("periodic_power_cell_volumes: point " + std::to_string(k) +
                                    " outside [0, L)^3");
  }
  P3rt3 t(P3rt3::Iso_cuboid(0, 0, 0, box_length, box_length, box_length));
  std::vector<P3rt3::Weighted_point> wp;
  wp.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k)
    wp.emplace_back(P3rt3::Bare_point(points[k].x(), points[k].y(), points[k].z()), weights[k]);
  t.insert(wp.begin(), wp.end(), true);
  if (!t.is_1_cover()) t.convert_to_1_sheeted_covering();
  // Vertices are mapped back to input points by their exact coordinates (stored unchanged).
  auto key = [](double x, double y, double z) {
    std::uint64_t h = std::bit_cast<std::uint64_t>(x);
    h = h * 0x9E3779B97F4A7C15ULL ^ std::bit_cast<std::uint64_t>(y);
    h = h * 0x9E3779B97F4A7C15ULL ^ std::bit_cast<std::uint64_t>(z);
    return h;
  };
  std::unordered_multimap<std::uint64_t, std::uint32_t> index;
  index.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k)
    index.emplace(key(points[k].x(), points[k].y(), points[k].z()), static_cast<std::uint32_t>(k));
  CellVolumes out;
  out.volume.assign(points.size(), 0.0);
  std::size_t present = 0;
  for (auto v = t.unique_vertices_begin(); v != t.unique_vertices_end(); ++v) {
    const auto& p = v->point().point();
    const double x = CGAL::to_double(p.x()), y = CGAL::to_double(p.y()), z = CGAL::to_double(p.z());
    auto range = index.equal_range(key(x, y, z));
    for (auto it = range.first; it != range.second; ++it) {
      const auto& q = points[it->second];
      if (q.x() == x && q.y() == y && q.z() == z) {
        out.volume[it->second] = CGAL::to_double(t.dual_volume(v));
        ++present;
        break;
      }
    }
  }
  out.hidden = points.size() - present;
  return out;
}

CellVolumes merged_voronoi_cell_volumes(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<std::uint32_t>& labels, std::uint32_t n_labels) {
  if (points.size() != labels.size())
    throw std::invalid_argument("merged_voronoi_cell_volumes: points and labels differ in size");
  std::vector<std::pair<Dt::Point, std::uint32_t>> input;
  input.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k)
    input.emplace_back(Dt::Point(points[k].x(), points[k].y(), points[k].z()), labels[k]);
  Dt t(input.begin(), input.end());
  for (auto c = t.finite_cells_begin(); c != t.finite_cells_end(); ++c) {
    const auto p = t.dual(c);
    c->info() = {p.x(), p.y(), p.z()};
  }
  CellVolumes out;
  out.volume.assign(n_labels, 0.0);
  std::vector<Eigen::Vector3d> origin(n_labels, Eigen::Vector3d::Zero());
  std::vector<char> seen(n_labels, 0), unbounded(n_labels, 0);
  for (std::size_t k = 0; k < points.size(); ++k)
    if (labels[k] < n_labels && !seen[labels[k]]) {
      seen[labels[k]] = 1;
      origin[labels[k]] = points[k];
    }
  std::vector<Dt::Edge> edges;
  std::vector<Eigen::Vector3d> polygon;
  for (auto vit = t.finite_vertices_begin(); vit != t.finite_vertices_end(); ++vit) {
    const Dt::Vertex_handle v = vit;
    const std::uint32_t label = v->info();
    if (label >= n_labels || unbounded[label]) continue;
    const Eigen::Vector3d pv = point_to_eigen(v->point());
    edges.clear();
    t.finite_incident_edges(v, std::back_inserter(edges));
    for (const auto& e : edges) {
      const auto a = e.first->vertex(e.second);
      const auto w = (a == v) ? e.first->vertex(e.third) : a;
      if (w->info() == label) continue;  // interior face of the merged cell
      double cone = 0.0;
      if (!dual_face_cone(t, e, point_to_eigen(w->point()) - pv, origin[label], polygon, cone)) {
        unbounded[label] = 1;
        break;
      }
      out.volume[label] += cone;
    }
  }
  for (std::uint32_t l = 0; l < n_labels; ++l) {
    if (unbounded[l]) {
      out.volume[l] = 0.0;
      ++out.unbounded;
    }
    if (!seen[l]) ++out.hidden;
  }
  return out;
}

}  // namespace grainpack::detail
