#pragma once
// Small internal helpers shared by the metrics sources.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace grainpack::detail {

/// Exact world axis-aligned extent (lower, upper) of a posed shape, from the support function.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> world_extent(const PolyEllipsoid& shape, const Pose& pose) {
  const Eigen::Matrix3d rt = pose.rotation().transpose();
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d d = rt.col(a);  // world axis a in the body frame
    hi[a] = pose.position[a] + shape.support_value(d);
    lo[a] = pose.position[a] - shape.support_value(-d);
  }
  return {lo, hi};
}

/// Periodic image shifts of a domain: all combinations of {-L, 0, +L} on its periodic axes
/// (the zero shift first).
inline std::vector<Eigen::Vector3d> periodic_shifts(const Domain& domain) {
  std::vector<Eigen::Vector3d> out{Eigen::Vector3d::Zero()};
  const Eigen::Vector3d len = domain.lengths();
  for (int a = 0; a < 3; ++a) {
    if (!domain.is_periodic(a)) continue;
    const std::size_t n = out.size();
    for (std::size_t k = 0; k < n; ++k)
      for (int s : {-1, 1}) {
        Eigen::Vector3d v = out[k];
        v[a] += s * len[a];
        out.push_back(v);
      }
  }
  return out;
}

}  // namespace grainpack::detail
