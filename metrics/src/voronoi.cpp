#include "grainpack/metrics/voronoi.hpp"

#include "grainpack/metrics/region.hpp"
#include "shape_extent.hpp"
#include "tessellation_cgal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace grainpack {
namespace {

struct WallPlane {
  Eigen::Vector3d normal;  // into the domain
  double offset;
  bool cylinder = false;   // tangent-plane mirror of a cylinder wall (axis_xy, radius)
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

/// Planes across which points are mirrored, and the volume the cells must tile.
void boundary_of(const Packing& packing, std::vector<WallPlane>& walls, double& tessellated) {
  const Domain& d = packing.domain;
  walls.clear();
  if (d.kind == Domain::Kind::periodic_box) {
    tessellated = d.lengths().prod();
    return;
  }
  if (d.kind == Domain::Kind::unbounded)
    throw std::invalid_argument("local packing fraction: the domain is unbounded (no walls, not periodic), so the "
                                "outer cells are infinite; give a periodic box or a container in meta.json");
  const double top = bed_top(packing);
  walls.push_back({Eigen::Vector3d::UnitZ(), d.lower.z()});
  walls.push_back({-Eigen::Vector3d::UnitZ(), -top});
  if (d.kind == Domain::Kind::box_container) {
    if (!d.periodic_sides) {
      walls.push_back({Eigen::Vector3d::UnitX(), d.lower.x()});
      walls.push_back({-Eigen::Vector3d::UnitX(), -d.upper.x()});
      walls.push_back({Eigen::Vector3d::UnitY(), d.lower.y()});
      walls.push_back({-Eigen::Vector3d::UnitY(), -d.upper.y()});
    }
    tessellated = (d.upper.x() - d.lower.x()) * (d.upper.y() - d.lower.y()) * (top - d.lower.z());
  } else {
    WallPlane w{Eigen::Vector3d::Zero(), 0.0, true,
                Eigen::Vector2d(0.5 * (d.lower.x() + d.upper.x()), 0.5 * (d.lower.y() + d.upper.y())),
                d.cylinder_radius};
    walls.push_back(w);
    tessellated = M_PI * d.cylinder_radius * d.cylinder_radius * (top - d.lower.z());
  }
}

/// Appends periodic images (within `band` of a periodic face) and wall mirrors (within `band` of
/// a wall) of points [0, n0) to the arrays; images carry weight copies and the label `image_label`.
void add_images(const Domain& d, const std::vector<WallPlane>& walls, double band, std::vector<Eigen::Vector3d>& pts,
                std::vector<double>* weights, std::vector<std::uint32_t>* labels, std::uint32_t image_label) {
  const Eigen::Vector3d L = d.lengths();
  auto push = [&](const Eigen::Vector3d& x, std::size_t from) {
    pts.push_back(x);
    if (weights) weights->push_back((*weights)[from]);
    if (labels) labels->push_back(image_label);
  };
  for (int a = 0; a < 3; ++a) {
    if (!d.is_periodic(a)) continue;
    const std::size_t n = pts.size();  // images of images give the edge and corner copies
    for (std::size_t k = 0; k < n; ++k) {
      const double x = pts[k][a];
      if (x - d.lower[a] < band) {
        Eigen::Vector3d y = pts[k];
        y[a] += L[a];
        push(y, k);
      }
      if (d.upper[a] - x < band) {
        Eigen::Vector3d y = pts[k];
        y[a] -= L[a];
        push(y, k);
      }
    }
  }
  const std::size_t n = pts.size();
  for (const auto& w : walls)
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d& x = pts[k];
      if (w.cylinder) {
        Eigen::Vector2d rho(x.x() - w.axis.x(), x.y() - w.axis.y());
        const double r = rho.norm();
        if (w.radius - r >= band || r == 0.0) continue;
        const Eigen::Vector2d m = w.axis + rho / r * (2.0 * w.radius - r);
        push(Eigen::Vector3d(m.x(), m.y(), x.z()), k);
        continue;
      }
      const double dist = w.normal.dot(x) - w.offset;
      if (dist < band) push(x - 2.0 * dist * w.normal, k);
    }
}

void wrap_periodic(const Domain& d, Eigen::Vector3d& x) {
  for (int a = 0; a < 3; ++a)
    if (d.is_periodic(a)) {
      const double L = d.lengths()[a];
      x[a] -= L * std::floor((x[a] - d.lower[a]) / L);
      if (x[a] >= d.upper[a]) x[a] = d.lower[a];  // round-off at the upper face
    }
}

}  // namespace

std::vector<Eigen::Vector3d> surface_points(const PolyEllipsoid& shape, const Pose& pose, int n) {
  if (n < 4) throw std::invalid_argument("surface_points: need at least 4 points per particle");
  std::vector<Eigen::Vector3d> out;
  out.reserve(n);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n; ++k) {
    // Fibonacci lattice on the unit sphere, mapped octant-wise onto the poly-ellipsoid surface.
    const double z = 1.0 - (2.0 * k + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * k;
    const Eigen::Vector3d w(r * std::cos(phi), r * std::sin(phi), z);
    Eigen::Vector3d x;
    for (int a = 0; a < 3; ++a) x[a] = shape.semi_axis(a, w[a] < 0 ? -1 : 1) * w[a];
    // Points of a sphere are all cospherical, the degenerate case of the Delaunay in-sphere test
    // (exact arithmetic on every query, ~30x slower): pull each point inward by a deterministic
    // relative amount below 1e-6, which changes cell volumes by less than that.
    const double frac = std::fmod(0.6180339887498949 * (k + 1), 1.0);
    out.push_back(pose.to_world((1.0 - 1e-6 * frac) * x));
  }
  return out;
}

void summarise_local_packing_fraction(const Packing& packing, LocalPackingFraction& r, const std::vector<bool>* mask) {
  double sum = 0.0, vp = 0.0, vc = 0.0;
  std::size_t count = 0;
  auto used = [&](std::size_t i) { return (!mask || (*mask)[i]) && r.cell_volume[i] > 0.0; };
  for (std::size_t i = 0; i < packing.size(); ++i) {
    if (!used(i)) continue;
    sum += r.local_phi[i];
    vp += packing.shapes[i].volume();
    vc += r.cell_volume[i];
    ++count;
  }
  r.mean = count ? sum / double(count) : 0.0;
  double ss = 0.0;  // two-pass variance: no cancellation for nearly equal values
  for (std::size_t i = 0; i < packing.size(); ++i)
    if (used(i)) ss += (r.local_phi[i] - r.mean) * (r.local_phi[i] - r.mean);
  r.std = count > 1 ? std::sqrt(ss / double(count - 1)) : 0.0;
  r.global_phi = vc > 0.0 ? vp / vc : 0.0;
}

LocalPackingFraction local_packing_fraction(const Packing& packing, const VoronoiOptions& options,
                                            const std::vector<bool>* mask) {
  const std::size_t n = packing.size();
  if (n == 0) throw std::invalid_argument("local packing fraction: empty packing");
  if (mask && mask->size() != n) throw std::invalid_argument("local packing fraction: mask size differs from the packing");
  bool all_spheres = true;
  for (const auto& s : packing.shapes) all_spheres = all_spheres && s.kind() == ShapeKind::sphere;
  VoronoiOptions::Method method = options.method;
  if (method == VoronoiOptions::Method::automatic)
    method = all_spheres ? VoronoiOptions::Method::laguerre : VoronoiOptions::Method::set_voronoi;
  if (method == VoronoiOptions::Method::laguerre && !all_spheres)
    throw std::invalid_argument("local packing fraction: Laguerre cells need spheres; use the set-Voronoi method");

  const Domain& d = packing.domain;
  std::vector<WallPlane> walls;
  double tessellated = 0.0;
  boundary_of(packing, walls, tessellated);

  LocalPackingFraction out;
  out.tessellated_volume = tessellated;
  out.cell_volume.assign(n, 0.0);
  out.local_phi.assign(n, 0.0);

  double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0;
  for (const auto& s : packing.shapes) {
    rmin = std::min(rmin, s.bounding_radius());
    rmax = std::max(rmax, s.bounding_radius());
  }
  // Start with a band of two mean spacings plus a particle size; doubled until the cells tile.
  const double spacing = std::cbrt(tessellated / double(n));
  // Missing images can only enlarge cells, so a sum equal to the domain volume certifies the band.
  double band = spacing + rmax;
  const double max_len = d.kind == Domain::Kind::periodic_box ? d.lengths().maxCoeff()
                                                              : domain_region(packing).bounding_box().upper.maxCoeff() -
                                                                    domain_region(packing).bounding_box().lower.minCoeff();

  detail::CellVolumes cells;
  if (method == VoronoiOptions::Method::laguerre) {
    std::vector<Eigen::Vector3d> centres(n);
    std::vector<double> weights(n);
    for (std::size_t i = 0; i < n; ++i) {
      centres[i] = packing.poses[i].position;
      wrap_periodic(d, centres[i]);
      // A common shift of all weights leaves the power diagram unchanged; R^2 - R_min^2 keeps them
      // small for CGAL's periodic precondition.
      const double r = packing.shapes[i].bounding_radius();
      weights[i] = r * r - rmin * rmin;
    }
    const Eigen::Vector3d L = d.lengths();
    const bool cube = d.kind == Domain::Kind::periodic_box && std::abs(L.x() - L.y()) <= 1e-12 * L.x() &&
                      std::abs(L.x() - L.z()) <= 1e-12 * L.x();
    const double wmax = *std::max_element(weights.begin(), weights.end());
    bool done = false;
    // Below ~1000 points CGAL keeps a 27-sheeted cover and is slow (657 ms at N = 100, ECOSYSTEM
    // §4; 25 s for a 108-sphere lattice, whose cospherical points are degenerate): use images.
    if (cube && options.allow_periodic_triangulation && n >= 1000 &&
        wmax < L.x() * L.x() / 64.0 * (1.0 - 1e-9)) {
      std::vector<Eigen::Vector3d> local(n);
      for (std::size_t i = 0; i < n; ++i) {
        local[i] = centres[i] - d.lower;
        for (int a = 0; a < 3; ++a)
          if (!(local[i][a] < L.x())) local[i][a] = 0.0;
      }
      cells = detail::periodic_power_cell_volumes(local, weights, L.x());
      out.method = "laguerre-periodic-cgal";
      out.points = n;
      done = true;
    }
    while (!done) {
      std::vector<Eigen::Vector3d> pts = centres;
      std::vector<double> w = weights;
      add_images(d, walls, band, pts, &w, nullptr, 0);
      cells = detail::power_cell_volumes(pts, w, n);
      out.points = pts.size();
      double total = 0.0;
      for (double v : cells.volume) total += v;
      if (cells.unbounded == 0 && std::abs(total - tessellated) <= 1e-9 * tessellated) {
        out.method = "laguerre-images-cgal";
        done = true;
      } else if (band > max_len) {
        if (walls.size() && walls.back().cylinder && cells.unbounded == 0) {
          out.method = "laguerre-images-cgal (cylinder wall: tangent-plane mirrors, approximate at the wall)";
          done = true;
        } else {
          throw std::runtime_error("local packing fraction: the power cells do not tile the domain (sum " +
                                   std::to_string(total) + " vs " + std::to_string(tessellated) + " m^3, " +
                                   std::to_string(cells.unbounded) + " unbounded)");
        }
      } else {
        band *= 2.0;
      }
    }
  } else {
    const int m = options.points_per_particle;
    out.points_per_particle = m;
    std::vector<Eigen::Vector3d> base;
    std::vector<std::uint32_t> base_labels;
    base.reserve(n * m);
    base_labels.reserve(n * m);
    for (std::size_t i = 0; i < n; ++i) {
      for (auto x : surface_points(packing.shapes[i], packing.poses[i], m)) {
        wrap_periodic(d, x);
        base.push_back(x);
        base_labels.push_back(static_cast<std::uint32_t>(i));
      }
    }
    // Images: a band of two spacings suffices (cells are near the surface points).
    band = spacing + rmax;
    bool done = false;
    while (!done) {
      std::vector<Eigen::Vector3d> pts = base;
      std::vector<std::uint32_t> labels = base_labels;
      add_images(d, walls, band, pts, nullptr, &labels, static_cast<std::uint32_t>(n));
      cells = detail::merged_voronoi_cell_volumes(pts, labels, static_cast<std::uint32_t>(n));
      out.points = pts.size();
      double total = 0.0;
      for (double v : cells.volume) total += v;
      const bool cylinder = walls.size() && walls.back().cylinder;
      // Surface points are locally co-spherical, so the Delaunay tetrahedra are nearly degenerate
      // and their (inexact) circumcentres carry ~1e-8 relative round-off into the summed volume
      // (measured: 1.3e-8 for 200 carrots x 400 points). A band of images that is too narrow leaves
      // a deficit of order a whole cell (~1e-2), so 1e-6 still tells the two apart; it is far below
      // the set-Voronoi approximation error itself (docs/metrics.md).
      constexpr double set_voronoi_tiling_tolerance = 1e-6;
      if (cells.unbounded == 0 &&
          (std::abs(total - tessellated) <= set_voronoi_tiling_tolerance * tessellated || cylinder)) {
        out.method = cylinder ? "set-voronoi-cgal (cylinder wall: tangent-plane mirrors, approximate at the wall)"
                              : "set-voronoi-cgal";
        done = true;
      } else if (band > max_len) {
        throw std::runtime_error("local packing fraction: the set-Voronoi cells do not tile the domain (sum " +
                                 std::to_string(total) + " vs " + std::to_string(tessellated) + " m^3)");
      } else {
        band *= 2.0;
      }
    }
  }
  out.hidden = cells.hidden;
  for (std::size_t i = 0; i < n; ++i) {
    out.cell_volume[i] = cells.volume[i];
    out.total_cell_volume += cells.volume[i];
    out.local_phi[i] = cells.volume[i] > 0.0 ? packing.shapes[i].volume() / cells.volume[i] : 0.0;
  }
  summarise_local_packing_fraction(packing, out, mask);
  return out;
}

}  // namespace grainpack
