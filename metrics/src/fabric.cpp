#include "grainpack/metrics/fabric.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace grainpack {

namespace {
FabricTensor finish(const Eigen::Matrix3d& sum, std::size_t count) {
  FabricTensor f;
  f.count = count;
  f.tensor = count ? Eigen::Matrix3d(sum / double(count)) : Eigen::Matrix3d(Eigen::Matrix3d::Identity() / 3.0);
  f.deviator = f.tensor - Eigen::Matrix3d::Identity() / 3.0;
  const Eigen::Matrix3d a = 7.5 * f.deviator;
  f.anisotropy = std::sqrt(1.5 * a.cwiseProduct(a).sum());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(f.tensor);
  f.eigenvalues = es.eigenvalues();
  f.eigenvectors = es.eigenvectors();
  f.major_axis_tilt = std::acos(std::min(1.0, std::abs(f.eigenvectors.col(2).z())));
  return f;
}
}  // namespace

FabricTensor fabric_from_vectors(const std::vector<Eigen::Vector3d>& vectors) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  std::size_t count = 0;
  for (const auto& v : vectors) {
    const double len = v.norm();
    if (!(len > 0.0)) continue;
    const Eigen::Vector3d u = v / len;
    sum += u * u.transpose();
    ++count;
  }
  return finish(sum, count);
}

FabricTensor contact_normal_fabric(const ContactNetwork& network, double tolerance, const std::vector<bool>* mask) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  std::size_t count = 0;
  for (const auto& p : network.pairs) {
    if (p.relative_gap > tolerance) continue;
    if (mask && !(*mask)[p.i] && !(*mask)[p.j]) continue;
    const Eigen::Vector3d u = p.normal.normalized();
    sum += u * u.transpose();
    ++count;
  }
  return finish(sum, count);
}

Eigen::Vector3d major_axis(const PolyEllipsoid& shape, const Pose& pose) {
  const auto& a = shape.semi_axes();
  const double e[3] = {a[0] + a[1], a[2] + a[3], a[4] + a[5]};
  int k = 0;
  for (int m = 1; m < 3; ++m)
    if (e[m] > e[k]) k = m;
  auto tied = [&](int p, int q) { return std::abs(e[p] - e[q]) <= 1e-12 * std::max(e[p], e[q]); };
  bool unique = true;
  for (int m = 0; m < 3; ++m)
    if (m != k && tied(m, k)) unique = false;
  if (unique) return pose.direction_to_world(Eigen::Vector3d::Unit(k));
  // Largest extent tied (oblate spheroid, half-dome): the unique shortest axis is the symmetry axis.
  int s = 0;
  for (int m = 1; m < 3; ++m)
    if (e[m] < e[s]) s = m;
  for (int m = 0; m < 3; ++m)
    if (m != s && tied(m, s)) return Eigen::Vector3d::Zero();  // sphere
  return pose.direction_to_world(Eigen::Vector3d::Unit(s));
}

FabricTensor orientation_fabric(const Packing& packing, const std::vector<bool>* mask) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  std::size_t count = 0;
  for (std::size_t i = 0; i < packing.size(); ++i) {
    if (mask && !(*mask)[i]) continue;
    const Eigen::Vector3d u = major_axis(packing.shapes[i], packing.poses[i]);
    if (u.squaredNorm() == 0.0) continue;
    sum += u * u.transpose();
    ++count;
  }
  return finish(sum, count);
}

}  // namespace grainpack
