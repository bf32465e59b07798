#include "grainpack/metrics/region.hpp"

#include "shape_extent.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace grainpack {

Region Region::box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
  Region r;
  r.kind = Kind::box;
  r.lower = lower;
  r.upper = upper;
  return r;
}

Region Region::cylinder(double axis_x, double axis_y, double radius, double z_lower, double z_upper) {
  Region r;
  r.kind = Kind::cylinder;
  r.axis_x = axis_x;
  r.axis_y = axis_y;
  r.radius = radius;
  r.lower = {axis_x - radius, axis_y - radius, z_lower};
  r.upper = {axis_x + radius, axis_y + radius, z_upper};
  return r;
}

double Region::volume() const {
  if (kind == Kind::box) return (upper - lower).prod();
  return M_PI * radius * radius * (upper.z() - lower.z());
}

bool Region::contains(const Eigen::Vector3d& x) const {
  if (x.z() < lower.z() || x.z() > upper.z()) return false;
  if (kind == Kind::box) return (x.array() >= lower.array()).all() && (x.array() <= upper.array()).all();
  const double dx = x.x() - axis_x, dy = x.y() - axis_y;
  return dx * dx + dy * dy <= radius * radius;
}

Region Region::eroded(double band) const {
  if (!(band >= 0.0)) throw std::invalid_argument("Region::eroded: band must be >= 0");
  Region r = *this;
  if (kind == Kind::box) {
    r.lower = lower.array() + band;
    r.upper = upper.array() - band;
  } else {
    r = cylinder(axis_x, axis_y, radius - band, lower.z() + band, upper.z() - band);
  }
  if (!((r.upper.array() > r.lower.array()).all()) || (r.kind == Kind::cylinder && !(r.radius > 0.0)))
    throw std::invalid_argument("region " + describe() + " eroded by " + std::to_string(band) + " m is empty");
  return r;
}

Region Region::bounding_box() const { return box(lower, upper); }

void Region::validate() const {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(lower[a]) || !std::isfinite(upper[a]))
      throw std::invalid_argument("region: bound on axis " + std::to_string(a) + " is not finite");
    if (!(upper[a] > lower[a]))
      throw std::invalid_argument("region: upper must exceed lower on axis " + std::to_string(a));
  }
  if (kind == Kind::cylinder && !(radius > 0.0)) throw std::invalid_argument("region: cylinder radius must be > 0");
}

std::string Region::describe() const {
  std::ostringstream s;
  s.precision(6);
  if (kind == Kind::box)
    s << "box [" << lower.x() << "," << lower.y() << "," << lower.z() << "]-[" << upper.x() << "," << upper.y()
      << "," << upper.z() << "]";
  else
    s << "cylinder axis (" << axis_x << "," << axis_y << ") radius " << radius << " z [" << lower.z() << ","
      << upper.z() << "]";
  return s.str();
}

double bed_top(const Packing& packing) {
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < packing.size(); ++i)
    top = std::max(top, detail::world_extent(packing.shapes[i], packing.poses[i]).second.z());
  return top;
}

namespace {
Region particles_bounding_box(const Packing& packing) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const auto [a, b] = detail::world_extent(packing.shapes[i], packing.poses[i]);
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(b);
  }
  return Region::box(lo, hi);
}
}  // namespace

Region domain_region(const Packing& packing) {
  const Domain& d = packing.domain;
  switch (d.kind) {
    case Domain::Kind::periodic_box:
      return Region::box(d.lower, d.upper);
    case Domain::Kind::box_container:
      return Region::box(d.lower, {d.upper.x(), d.upper.y(), packing.size() ? bed_top(packing) : d.upper.z()});
    case Domain::Kind::cylinder_container: {
      const double top = packing.size() ? bed_top(packing) : d.upper.z();
      return Region::cylinder(0.5 * (d.lower.x() + d.upper.x()), 0.5 * (d.lower.y() + d.upper.y()),
                              d.cylinder_radius, d.lower.z(), top);
    }
    case Domain::Kind::unbounded:
    default:
      if (packing.size() == 0) throw std::invalid_argument("domain_region: empty packing in an unbounded domain");
      return particles_bounding_box(packing);
  }
}

Region central_region(const Packing& packing, double wall_band) {
  if (!(wall_band >= 0.0)) throw std::invalid_argument("central_region: wall band must be >= 0");
  Region r = domain_region(packing);
  const Domain& d = packing.domain;
  if (d.kind == Domain::Kind::periodic_box) return r;
  if (r.kind == Region::Kind::cylinder) return r.eroded(wall_band);
  for (int a = 0; a < 3; ++a) {
    if (d.is_periodic(a)) continue;
    r.lower[a] += wall_band;
    r.upper[a] -= wall_band;
  }
  if (!((r.upper.array() > r.lower.array()).all()))
    throw std::invalid_argument("central region: a wall band of " + std::to_string(wall_band) +
                                " m leaves nothing of " + domain_region(packing).describe());
  return r;
}

}  // namespace grainpack
