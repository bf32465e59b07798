// The packer's tight bounding sphere (detail::enclosing_sphere, detail::farthest_surface_distance):
// closed forms for the presets, containment of sampled surface points, and a cross-check of the
// branch and bound against the shape's own closed-form-per-stratum radius about the centroid.
#include "grainpack/geometry/poly_ellipsoid.hpp"
#include "grainpack/packing/mc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace grainpack;

namespace {
// farthest_surface_distance's documented accuracy: at most 1e-4 a_max above the true value
// (tolerance 1e-4 a_max^2 on the squared distance, divided by 2 R >= a_max), never below.
constexpr double bb_tol = 1e-4;
}  // namespace

TEST(McBoundingSphere, ClosedFormsOfThePresets) {
  const double r = 1.7;
  // Sphere and ellipsoids: the sphere of the largest semi-axis about the centre.
  for (const char* name : {"sphere", "prolate", "oblate"}) {
    const auto s = detail::enclosing_sphere(make_preset_shape(name, r));
    EXPECT_LT(s.centre.norm(), 1e-15 * r) << name;
    EXPECT_NEAR(s.radius, r, 1e-12 * r) << name;
  }
  // Carrot (1, 0.4, 0.4, 0.4, 0.4, 0.4) r: |x - (0.3 r, 0, 0)|^2 on the long half is
  // 0.84 x^2 - 0.6 r x + 0.25 r^2 (convex in x), largest at the tip, 0.7 r; on the short half, a
  // sphere of 0.4 r, largest at x1 = -0.4 r, 0.7 r too. No sphere is smaller (the two tips are 1.4 r apart).
  const auto c = detail::enclosing_sphere(make_preset_shape("carrot", r));
  EXPECT_NEAR(c.centre.x(), 0.3 * r, 1e-15 * r);
  EXPECT_EQ(c.centre.y(), 0.0);
  EXPECT_EQ(c.centre.z(), 0.0);
  EXPECT_GE(c.radius, 0.7 * r);
  EXPECT_LE(c.radius, 0.7 * r + bb_tol * r);
  EXPECT_LT(c.radius, 0.91 * make_preset_shape("carrot", r).bounding_radius_about_centroid());  // 0.7 / 0.775
  // Half-dome (1, 1, 1, 1, 1, 0.4) r: the equator circle of radius r forces R >= r, and the
  // sphere of radius r about the geometric centre contains both halves.
  const auto h = detail::enclosing_sphere(make_preset_shape("half-dome", r));
  EXPECT_LT(h.centre.norm(), 1e-15 * r);
  EXPECT_GE(h.radius, r);
  EXPECT_LE(h.radius, r + bb_tol * r);
}

TEST(McBoundingSphere, AgreesWithTheCentroidRadiusAndContainsTheSurface) {
  // Random six-axis shapes: the branch and bound about the centroid against the shape's
  // independent closed form (exact to 1e-13), and surface points in random directions inside the
  // chosen sphere.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> axis(0.2, 1.0), unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    SemiAxes a;
    for (double& v : a) v = axis(rng);
    const PolyEllipsoid shape(a);
    const double a_max = shape.max_semi_axis();
    const double about_centroid = detail::farthest_surface_distance(shape, shape.centroid());
    EXPECT_GE(about_centroid, shape.bounding_radius_about_centroid() * (1.0 - 1e-12)) << trial;
    EXPECT_LE(about_centroid, shape.bounding_radius_about_centroid() + bb_tol * a_max) << trial;
    const auto s = detail::enclosing_sphere(shape);
    EXPECT_LE(s.radius, shape.bounding_radius_about_centroid()) << trial;
    for (int k = 0; k < 2000; ++k) {
      Eigen::Vector3d d(unit(rng), unit(rng), unit(rng));
      if (d.squaredNorm() < 1e-6) continue;
      const Eigen::Vector3d x = shape.radial_surface_point(d);
      EXPECT_LE((x - s.centre).norm(), s.radius * (1.0 + 1e-12)) << trial << " " << k;
    }
  }
}
