// Free rigid-body rotation (NO_SQUISH splitting): conservation laws and the intermediate-axis
// (Dzhanibekov) instability of an asymmetric body, ALGORITHMS §5 and validation row 11.

#include "dem_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace grainpack {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

TEST(DemRigidBody, TorqueFreeAsymmetricBodyConservesEnergyAndMomentumAndFlips) {
  DemScene s = test::bare_scene(false, false, false, false);
  s.accuracy.time_step = 1e-3;  // w dt = 2e-3
  // A general poly-ellipsoid: centroid off the geometric centre and principal axes that are not
  // the body axes (non-zero products of inertia, ALGORITHMS §2.2).
  const PolyEllipsoid shape({1.0, 0.4, 0.6, 0.5, 0.7, 0.3});
  const MassProperties& mp = shape.mass_properties();
  ASSERT_LT(mp.principal_moments[0], mp.principal_moments[1]);
  ASSERT_LT(mp.principal_moments[1], mp.principal_moments[2]);
  const Quaterniond q0 = Quaterniond(Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()));
  DemSystem sys(test::one_body(shape, Pose(Vector3d(5, 5, 5), q0)), s, DemBoundary{});
  // Spin about the intermediate principal axis with a small perturbation.
  const Quaterniond qp = sys.principal_orientation(0);
  // Growth rate of the instability: w sqrt((I2-I1)(I3-I2)/(I1 I3)) = 0.29 /s here, so the
  // 1e-2 perturbation grows to a flip in ~16 s.
  const Vector3d w_body(1e-2, 2.0, 1e-2);
  sys.set_angular_velocity(0, qp * w_body);
  const Vector3d L0 = sys.angular_momentum(0);
  const double E0 = sys.energy().kinetic_rotational;
  const Vector3d c0 = sys.centroid(0);
  double max_dE = 0.0, max_dL = 0.0, max_dq = 0.0;
  bool flipped = false;
  for (int k = 0; k < 30000; ++k) {
    sys.step();
    const Vector3d L = sys.angular_momentum(0);
    max_dL = std::max(max_dL, (L - L0).norm() / L0.norm());
    max_dq = std::max(max_dq, std::abs(sys.principal_orientation(0).norm() - 1.0));
    const Vector3d wb = sys.principal_orientation(0).conjugate() * sys.angular_velocity(0);
    if (wb.y() < -1.0) flipped = true;
    if (k % 100 == 0) max_dE = std::max(max_dE, std::abs(sys.energy().kinetic_rotational - E0) / E0);
  }
  // NO_SQUISH conserves the world angular momentum exactly per sub-rotation: round-off only.
  EXPECT_LT(max_dL, 1e-12);
  // Energy: bounded O(dt^2) oscillation of a symplectic splitting, (w dt)^2 = 4e-6.
  EXPECT_LT(max_dE, 1e-5);
  EXPECT_LT(max_dq, 1e-14);
  EXPECT_TRUE(flipped) << "rotation about the intermediate axis must be unstable";
  // The centroid does not move (no force), and the shape-frame pose orbits about it.
  EXPECT_LT((sys.centroid(0) - c0).norm(), 1e-12);
  EXPECT_NEAR((sys.pose(0).position - sys.centroid(0)).norm(), mp.centroid.norm(), 1e-12);
}

TEST(DemRigidBody, RotationAboutMajorAndMinorAxesIsStable) {
  DemScene s = test::bare_scene(false, false, false, false);
  s.accuracy.time_step = 2e-3;
  const PolyEllipsoid shape = PolyEllipsoid::ellipsoid(1.0, 0.7, 0.4);
  for (int axis : {0, 2}) {
    DemSystem sys(test::one_body(shape, Pose(Vector3d::Zero(), Quaterniond::Identity())), s, DemBoundary{});
    Vector3d wb = Vector3d::Constant(1e-3);
    wb[axis] = 1.0;
    sys.set_angular_velocity(0, sys.principal_orientation(0) * wb);
    double min_component = 1.0;
    for (int k = 0; k < 10000; ++k) {
      sys.step();
      const Vector3d w = sys.principal_orientation(0).conjugate() * sys.angular_velocity(0);
      min_component = std::min(min_component, w[axis]);
    }
    EXPECT_GT(min_component, 0.99) << "axis " << axis;
  }
}

}  // namespace
}  // namespace grainpack
