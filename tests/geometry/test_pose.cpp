// Pose: world/body round trips, inverse, composition, and uniform_quaternion's uniformity on SO(3).
#include "grainpack/geometry/pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using grainpack::Pose;

namespace {

Pose random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return Pose(Eigen::Vector3d(u(rng) * 10 - 5, u(rng) * 10 - 5, u(rng) * 10 - 5),
              grainpack::uniform_quaternion(u(rng), u(rng), u(rng)));
}

// Moments of R e_z and of the quaternion components over n uniform draws.
struct Moments {
  Eigen::Vector3d mean_axis = Eigen::Vector3d::Zero();
  double mean_z2 = 0.0, mean_w2 = 0.0, mean_w4 = 0.0, max_norm_error = 0.0;
};

template <class Draw>
Moments moments(int n, Draw draw) {
  Moments m;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q = draw();
    m.max_norm_error = std::max(m.max_norm_error, std::abs(q.norm() - 1.0));
    const Eigen::Vector3d z = q * Eigen::Vector3d::UnitZ();
    m.mean_axis += z;
    m.mean_z2 += z.z() * z.z();
    m.mean_w2 += q.w() * q.w();
    m.mean_w4 += std::pow(q.w(), 4);
  }
  m.mean_axis /= n;
  m.mean_z2 /= n;
  m.mean_w2 /= n;
  m.mean_w4 /= n;
  return m;
}

}  // namespace

TEST(Pose, WorldBodyRoundTrips) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Pose p = random_pose(rng);
    const Eigen::Vector3d x(0.3 * i, -1.0, 2.5);
    EXPECT_LT((p.to_body(p.to_world(x)) - x).norm(), 1e-13 * (1.0 + x.norm()));
    EXPECT_LT((p.to_world(p.to_body(x)) - x).norm(), 1e-13 * (1.0 + x.norm()));
    // Directions ignore the translation and keep their length.
    const Eigen::Vector3d d(0.1, 0.7, -0.2);
    EXPECT_LT((p.direction_to_world(d) - (p.to_world(d) - p.to_world(Eigen::Vector3d::Zero()))).norm(), 1e-13);
    EXPECT_NEAR(p.direction_to_world(d).norm(), d.norm(), 1e-15);
    // Two quaternion rotations: a few ulps of |d| = 0.73 each.
    EXPECT_LT((p.direction_to_body(p.direction_to_world(d)) - d).norm(), 4e-15);
    // rotation() is the matrix of the quaternion: orthonormal, det +1.
    const Eigen::Matrix3d r = p.rotation();
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    EXPECT_LT((r * x + p.position - p.to_world(x)).norm(), 1e-13 * (1.0 + x.norm()));
  }
}

TEST(Pose, InverseAndComposition) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 1000; ++i) {
    const Pose a = random_pose(rng), b = random_pose(rng);
    const Eigen::Vector3d x(1.5, -0.25 * i, 0.125);
    EXPECT_LT(((a * b).to_world(x) - a.to_world(b.to_world(x))).norm(), 1e-12 * (1.0 + x.norm()));
    EXPECT_LT((a.inverse().to_world(x) - a.to_body(x)).norm(), 1e-12 * (1.0 + x.norm()));
    const Pose id = a * a.inverse();
    EXPECT_LT(id.position.norm(), 1e-13);
    EXPECT_NEAR(std::abs(id.orientation.w()), 1.0, 1e-15);
    EXPECT_NEAR((a * b).orientation.norm(), 1.0, 1e-15);
  }
}

TEST(Pose, UniformQuaternionIsUniformOnSO3) {
  // For rotations uniform on SO(3): R e_z is uniform on the sphere, so E[R e_z] = 0 and
  // E[(R e_z)_z^2] = 1/3; the quaternion is uniform on S^3, so E[w^2] = 1/4 and E[w^4] = 1/8.
  // n = 2e5 draws; standard errors: sqrt(1/3)/sqrt(n) = 1.3e-3 (axis components),
  // sqrt(4/45)/sqrt(n) = 6.7e-4 (z^2), sqrt(1/8 - 1/16)/sqrt(n) = 5.6e-4 (w^2),
  // sqrt(E w^8 - 1/64)/sqrt(n) with E w^8 = 1/24 + ... < 0.05: < 5e-4 (w^4). Tolerances are 5
  // standard errors (false-alarm probability ~6e-7 per check, and the seed is fixed anyway).
  const int n = 200000;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Moments m = moments(n, [&] { return grainpack::uniform_quaternion(u(rng), u(rng), u(rng)); });
  EXPECT_LT(m.max_norm_error, 4e-16);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.mean_axis[k], 0.0, 6.5e-3);
  EXPECT_NEAR(m.mean_z2, 1.0 / 3.0, 3.4e-3);
  EXPECT_NEAR(m.mean_w2, 0.25, 2.8e-3);
  EXPECT_NEAR(m.mean_w4, 0.125, 2.5e-3);
}

TEST(Pose, UniformEulerAnglesFailTheSameTest) {
  // Power check: paraEllip3d-style uniform Euler angles (ALGORITHMS §1.2 item 2) are not uniform on
  // SO(3); the same statistics must see it. ZXZ angles alpha, gamma in [0, 2pi), beta in [0, pi]
  // uniform give E[(R e_z)_z^2] = E[cos^2 beta] = 1/2, far from 1/3.
  const int n = 200000;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Moments m = moments(n, [&] {
    const double al = 2 * M_PI * u(rng), be = M_PI * u(rng), ga = 2 * M_PI * u(rng);
    return Eigen::Quaterniond(Eigen::AngleAxisd(al, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(be, Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(ga, Eigen::Vector3d::UnitZ()));
  });
  EXPECT_GT(std::abs(m.mean_z2 - 1.0 / 3.0), 0.1);
}
