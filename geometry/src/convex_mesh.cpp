// Convex triangle meshes of a poly-ellipsoid (Peters et al. 2009): surface points on the analytic
// surface, hull by CGAL in the isolated TU (cgal/convex_hull_cgal.cpp).

#include "grainpack/geometry/convex_mesh.hpp"

#include "cgal/convex_hull_cgal.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

namespace grainpack {
namespace {

constexpr double pi = 3.141592653589793238462643383279502884;
constexpr int min_vertices = 12;

/// Points per seam great circle: a multiple of 4 (so the four axis points on each circle are
/// members) whose spacing 2 pi / m matches the mean spacing sqrt(4 pi / N) of N points spread
/// evenly over the sphere, i.e. m ~ sqrt(pi N). The 3 circles share the 6 axis points, so they
/// hold 3m - 6 points; capped so that at least half of the vertices stay off the seams.
int seam_points_per_circle(int count) {
  int quarter = static_cast<int>(std::lround(std::sqrt(pi * count) / 4.0));
  quarter = std::max(quarter, 1);
  while (quarter > 1 && 12 * quarter - 6 > count / 2) --quarter;
  return 4 * quarter;
}

/// Unit vectors on the three seams (u_k = 0 exactly for the seam's axis k; axis points exact).
std::vector<Eigen::Vector3d> seam_directions(int per_circle) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(3 * per_circle));
  const int quarter = per_circle / 4;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3;  // the circle in the plane u_k = 0 is spanned by axes i, j
    const int j = (k + 2) % 3;
    for (int s = 0; s < per_circle; ++s) {
      double c = 0.0;
      double sn = 0.0;
      if (s % quarter == 0) {
        // exact axis points, so the three circles share them bit for bit
        constexpr double cq[4] = {1.0, 0.0, -1.0, 0.0};
        constexpr double sq[4] = {0.0, 1.0, 0.0, -1.0};
        c = cq[s / quarter];
        sn = sq[s / quarter];
        // each axis point lies on two circles: keep it on the first one that meets it
        // (circle k meets axes i and j; axis i was already emitted by circle k' with (k'+2)%3 == i
        // or (k'+1)%3 == i for k' < k)
        const int axis = (c != 0.0) ? i : j;
        bool seen = false;
        for (int kp = 0; kp < k; ++kp) {
          if ((kp + 1) % 3 == axis || (kp + 2) % 3 == axis) seen = true;
        }
        if (seen) continue;
      } else {
        const double theta = 2.0 * pi * s / per_circle;
        c = std::cos(theta);
        sn = std::sin(theta);
      }
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u[i] = c;
      u[j] = sn;
      out.push_back(u);
    }
  }
  return out;
}

/// Distance (sine of the angle) of a unit vector to the nearest seam plane.
double seam_distance(const Eigen::Vector3d& u) { return u.cwiseAbs().minCoeff(); }

/// `wanted` unit vectors from a Fibonacci spiral, none within `band` (sine of the angle) of a
/// seam plane. The spiral size grows until enough points survive the band; the surplus closest
/// to the seams is dropped, so the result is deterministic and exactly `wanted` long.
std::vector<Eigen::Vector3d> off_seam_fibonacci(int wanted, double band) {
  std::vector<Eigen::Vector3d> out;
  if (wanted <= 0) return out;
  const double golden_angle = pi * (3.0 - std::sqrt(5.0));
  // For uniform points u_k is uniform on [-1, 1] (Archimedes), so roughly (1 - band)^3 survive.
  double survive = std::pow(1.0 - band, 3);
  int total = static_cast<int>(std::ceil(wanted / survive)) + 1;
  for (int attempt = 0; attempt < 64; ++attempt) {
    out.clear();
    std::vector<double> dist;
    for (int n = 0; n < total; ++n) {
      const double z = 1.0 - (2.0 * n + 1.0) / total;
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double phi = golden_angle * n;
      const Eigen::Vector3d u(r * std::cos(phi), r * std::sin(phi), z);
      const double d = seam_distance(u);
      if (d >= band) {
        out.push_back(u);
        dist.push_back(d);
      }
    }
    const int got = static_cast<int>(out.size());
    if (got >= wanted) {
      if (got > wanted) {
        std::vector<int> order(static_cast<std::size_t>(got));
        std::iota(order.begin(), order.end(), 0);
        // keep the `wanted` points farthest from the seams; ties broken by spiral index
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist[a] > dist[b]; });
        order.resize(static_cast<std::size_t>(wanted));
        std::sort(order.begin(), order.end());
        std::vector<Eigen::Vector3d> kept;
        kept.reserve(order.size());
        for (const int idx : order) kept.push_back(out[static_cast<std::size_t>(idx)]);
        out = std::move(kept);
      }
      return out;
    }
    survive = std::max(0.05, static_cast<double>(got) / total);
    total += static_cast<int>(std::ceil((wanted - got) / survive)) + 1;
  }
  throw std::logic_error("mesh_surface_points: Fibonacci set did not converge (bug)");
}

}  // namespace

double ConvexMesh::volume() const {
  if (vertices.empty()) return 0.0;
  // Tetrahedra fanned from a reference point near the body: the mean vertex keeps the terms
  // small, so round-off is relative to the body size and not to its distance from the origin.
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const auto& v : vertices) ref += v;
  ref /= static_cast<double>(vertices.size());
  double six_v = 0.0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[static_cast<std::size_t>(t[0])] - ref;
    const Eigen::Vector3d b = vertices[static_cast<std::size_t>(t[1])] - ref;
    const Eigen::Vector3d c = vertices[static_cast<std::size_t>(t[2])] - ref;
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

Eigen::Vector3d ConvexMesh::centroid() const {
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const auto& v : vertices) ref += v;
  ref /= static_cast<double>(vertices.size());
  double six_v = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[static_cast<std::size_t>(t[0])] - ref;
    const Eigen::Vector3d b = vertices[static_cast<std::size_t>(t[1])] - ref;
    const Eigen::Vector3d c = vertices[static_cast<std::size_t>(t[2])] - ref;
    const double w = a.dot(b.cross(c));
    six_v += w;
    moment += w * (a + b + c) / 4.0;  // tetra (ref, a, b, c) has its centroid at (a + b + c) / 4
  }
  return ref + moment / six_v;
}

std::vector<Eigen::Vector3d> mesh_surface_points(const PolyEllipsoid& shape, int count) {
  if (count < min_vertices) {
    throw std::invalid_argument("mesh resolution: " + std::to_string(count) + " vertices requested, need at least " +
                                std::to_string(min_vertices));
  }
  const int per_circle = seam_points_per_circle(count);
  std::vector<Eigen::Vector3d> dirs = seam_directions(per_circle);
  // Half the seam spacing keeps off-seam points from crowding the seam points into slivers;
  // capped at 0.25 because no unit vector has all |u_k| above 1/sqrt(3) and coarse meshes still
  // need points in every octant.
  const double band = std::min(0.25, std::sin(0.5 * 2.0 * pi / per_circle));
  const std::vector<Eigen::Vector3d> fib = off_seam_fibonacci(count - static_cast<int>(dirs.size()), band);
  dirs.insert(dirs.end(), fib.begin(), fib.end());

  std::vector<Eigen::Vector3d> points;
  points.reserve(dirs.size());
  for (const Eigen::Vector3d& u : dirs) {
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) x[k] = shape.semi_axis(k, u[k] < 0.0 ? -1 : 1) * u[k];
    points.push_back(x);
  }
  return points;
}

ConvexMesh make_convex_mesh(const PolyEllipsoid& shape, const MeshOptions& options) {
  const std::vector<Eigen::Vector3d> points = mesh_surface_points(shape, options.vertices);
  std::vector<Eigen::Vector3d> hull_vertices;
  std::vector<std::array<int, 3>> hull_triangles;
  detail::cgal_convex_hull(points, hull_vertices, hull_triangles);
  // Every point of a strictly convex surface is extreme, so the hull keeps all of them; a loss
  // would mean points off the surface or duplicated, i.e. a bug above.
  if (hull_vertices.size() != points.size()) {
    throw std::logic_error("make_convex_mesh: hull kept " + std::to_string(hull_vertices.size()) + " of " +
                           std::to_string(points.size()) + " surface points (bug)");
  }
  // The hull's vertex and face order depends on CGAL's internal (address-dependent) containers;
  // renumber the vertices in input order and sort the triangles so the mesh is a pure function of
  // (shape, options).
  const auto lex = [&](int a, int b) {
    const Eigen::Vector3d& p = points[static_cast<std::size_t>(a)];
    const Eigen::Vector3d& q = points[static_cast<std::size_t>(b)];
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
  };
  std::vector<int> sorted(points.size());
  std::iota(sorted.begin(), sorted.end(), 0);
  std::sort(sorted.begin(), sorted.end(), lex);
  std::vector<int> to_input(hull_vertices.size());
  for (std::size_t h = 0; h < hull_vertices.size(); ++h) {
    const Eigen::Vector3d& v = hull_vertices[h];
    const auto it = std::lower_bound(sorted.begin(), sorted.end(), -1, [&](int a, int /*unused*/) {
      const Eigen::Vector3d& p = points[static_cast<std::size_t>(a)];
      return std::lexicographical_compare(p.data(), p.data() + 3, v.data(), v.data() + 3);
    });
    if (it == sorted.end() || points[static_cast<std::size_t>(*it)] != v) {
      throw std::logic_error("make_convex_mesh: hull vertex not among the input points (bug)");
    }
    to_input[h] = *it;
  }
  ConvexMesh mesh;
  mesh.vertices = points;
  mesh.triangles.reserve(hull_triangles.size());
  for (const auto& t : hull_triangles) {
    std::array<int, 3> u{to_input[static_cast<std::size_t>(t[0])], to_input[static_cast<std::size_t>(t[1])],
                         to_input[static_cast<std::size_t>(t[2])]};
    // cyclic rotation keeps the orientation; smallest index first makes the order canonical
    const auto first = std::min_element(u.begin(), u.end());
    std::rotate(u.begin(), first, u.end());
    mesh.triangles.push_back(u);
  }
  std::sort(mesh.triangles.begin(), mesh.triangles.end());
  if (options.rescale_to_volume) {
    const double s = std::cbrt(shape.volume() / mesh.volume());
    const Eigen::Vector3d c = shape.centroid();
    for (auto& v : mesh.vertices) v = c + s * (v - c);
  }
  if (options.check_convexity && !is_strongly_convex(mesh)) {
    std::ostringstream axes;
    axes.precision(17);
    for (const double x : shape.semi_axes()) axes << (axes.tellp() > 0 ? "," : "") << x;
    throw std::runtime_error("make_convex_mesh: CGAL is_strongly_convex_3 rejected the mesh of semi-axes (" + axes.str() +
                             ") at " + std::to_string(options.vertices) + " vertices");
  }
  return mesh;
}

}  // namespace grainpack
