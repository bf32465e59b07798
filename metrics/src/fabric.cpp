#include "grainpack/metrics/fabric.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

/// CDF of chi^2 with 5 degrees of freedom (closed form for odd degrees):
/// P(5/2, x/2) = erf(sqrt(x/2)) - sqrt(2x/pi) exp(-x/2) (1 + x/3).
double chi_square_5_cdf(double x) {
  if (x <= 0.0) return 0.0;
  return std::erf(std::sqrt(0.5 * x)) - std::sqrt(2.0 * x / M_PI) * std::exp(-0.5 * x) * (1.0 + x / 3.0);
}
}  // namespace

double isotropic_anisotropy_quantile(std::size_t count, double p) {
  if (count < 1) throw std::invalid_argument("isotropic_anisotropy_quantile: count must be >= 1");
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("isotropic_anisotropy_quantile: p must be in (0, 1)");
  // Bisection on the monotone CDF: chi^2_5 exceeds 200 with probability ~1e-40.
  double lo = 0.0, hi = 200.0;
  for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_5_cdf(mid) < p ? lo : hi) = mid;
  }
  return 7.5 * std::sqrt(0.5 * (lo + hi) / (5.0 * double(count)));
}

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
