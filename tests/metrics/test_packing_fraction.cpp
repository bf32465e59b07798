// Packing fraction: partial volumes at planar cuts against closed forms, lattice fractions,
// conservation under cutting, and the phi(z) profile.
#include "grainpack/metrics/packing_fraction.hpp"

#include "lattices.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace grainpack;

namespace {
constexpr double kBig = 1e6;
Region below(double h) { return Region::box({-kBig, -kBig, -kBig}, {kBig, kBig, h}); }
Region above(double h) { return Region::box({-kBig, -kBig, h}, {kBig, kBig, kBig}); }
// A huge cylinder forces the 2-D cubature path (the single-plane closed form is only used for boxes).
Region cylinder_below(double h) { return Region::cylinder(0.0, 0.0, kBig, -kBig, h); }
// The same body as a general poly-ellipsoid (one semi-axis off by 1 ulp-ish), which takes the
// octant-by-octant slicing path instead of the closed form.
PolyEllipsoid as_poly(const PolyEllipsoid& s) {
  auto a = s.semi_axes();
  a[5] *= 1.0 + 4e-16;
  return PolyEllipsoid(a);
}
}  // namespace

TEST(PackingFraction, SphereCapClosedFormAtPlanarCut) {
  const double r = 0.7;
  const auto s = PolyEllipsoid::sphere(r);
  const Pose pose({0.1, -0.2, 0.3}, Eigen::Quaterniond::Identity());
  for (double frac : {0.05, 0.3, 0.5, 0.77, 0.99}) {
    const double h = pose.position.z() - r + 2 * r * frac;  // plane at cap height 2 r frac
    const double exact = sphere_cap_volume(r, 2 * r * frac);
    // Closed-form path (one box face): round-off only.
    EXPECT_NEAR(particle_volume_in_region(s, pose, below(h)), exact, 1e-13 * s.volume());
    // Slicing path (eight octants, each a ball piece cut by four planes): tolerance 1e-10 asked.
    double err = 0.0;
    const double q = particle_volume_in_region(as_poly(s), pose, below(h), {1e-10}, &err);
    EXPECT_NEAR(q, exact, 1e-10 * s.volume()) << "cap fraction " << frac;
    EXPECT_LE(err, 1e-10 * s.volume());
    // 2-D cubature path (cylinder regions): its kink along the cut makes it O(h^2); 1e-6 asked.
    const double c = particle_volume_in_region(s, pose, cylinder_below(h), {1e-6}, &err);
    EXPECT_NEAR(c, exact, 1e-6 * s.volume()) << "cap fraction " << frac;
  }
}

TEST(PackingFraction, RotatedEllipsoidCutMatchesAffineClosedForm) {
  const auto e = PolyEllipsoid::ellipsoid(1.0, 0.6, 0.4);
  const Pose pose({0.0, 0.0, 0.0}, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())));
  for (double h : {-0.5, -0.1, 0.0, 0.2, 0.6}) {
    const double closed = particle_volume_below(e, pose, h);  // closed form for ellipsoids
    const double q = particle_volume_in_region(as_poly(e), pose, below(h), {1e-10});
    EXPECT_NEAR(q, closed, 1e-10 * e.volume()) << "h = " << h;
    const double c = particle_volume_in_region(e, pose, cylinder_below(h), {1e-6});
    EXPECT_NEAR(c, closed, 1e-6 * e.volume()) << "h = " << h;
  }
  // Through the centre: exactly half (central symmetry).
  EXPECT_NEAR(particle_volume_below(e, pose, 0.0), 0.5 * e.volume(), 1e-14 * e.volume());
}

TEST(PackingFraction, PolyEllipsoidPiecesSumToTheWhole) {
  const PolyEllipsoid carrot({1.0, 0.4, 0.5, 0.45, 0.6, 0.35});
  const Pose pose({0.2, 0.1, -0.3}, Eigen::Quaterniond(Eigen::AngleAxisd(1.1, Eigen::Vector3d(-1, 0.5, 2).normalized())));
  for (double h : {-0.9, -0.4, 0.0, 0.3}) {
    const double lo = particle_volume_in_region(carrot, pose, below(h), {1e-10});
    const double hi = particle_volume_in_region(carrot, pose, above(h), {1e-10});
    // Two independent integrations of complementary pieces: conservation to the requested tolerance.
    EXPECT_NEAR(lo + hi, carrot.volume(), 2e-10 * carrot.volume()) << "h = " << h;
    // Boxes cutting along two axes at once (region edges): additivity of the two quarter pieces.
    const double y_hi = particle_volume_in_region(carrot, pose, Region::box({-kBig, h, -kBig}, {kBig, kBig, kBig}), {1e-10});
    const double q1 = particle_volume_in_region(carrot, pose, Region::box({-kBig, h, -kBig}, {kBig, kBig, 0.1}), {1e-10});
    const double q2 = particle_volume_in_region(carrot, pose, Region::box({-kBig, h, 0.1}, {kBig, kBig, kBig}), {1e-10});
    EXPECT_NEAR(q1 + q2, y_hi, 2e-10 * carrot.volume()) << "h = " << h;
  }
}

TEST(PackingFraction, SphereAtBoxCornerIsOneEighth) {
  const auto s = PolyEllipsoid::sphere(0.5);
  const Pose pose({1.0, 2.0, 3.0}, Eigen::Quaterniond::Identity());
  const Region box = Region::box({1.0, 2.0, 3.0}, {5.0, 6.0, 7.0});
  // Three faces cut the sphere: symmetry gives V/8 exactly; cubature tolerance 1e-10.
  EXPECT_NEAR(particle_volume_in_region(s, pose, box, {1e-10}), s.volume() / 8.0, 1e-9 * s.volume());
  // Centred on an edge: V/4.
  const Pose edge({1.0, 2.0, 4.0}, Eigen::Quaterniond::Identity());
  EXPECT_NEAR(particle_volume_in_region(s, edge, box, {1e-10}), s.volume() / 4.0, 1e-9 * s.volume());
}

TEST(PackingFraction, CubicLatticesInPeriodicBoxes) {
  using test::Lattice;
  const std::pair<Lattice, double> cases[] = {{Lattice::sc, M_PI / 6.0},
                                              {Lattice::bcc, M_PI * std::sqrt(3.0) / 8.0},
                                              {Lattice::fcc, M_PI * std::sqrt(2.0) / 6.0}};
  for (const auto& [l, phi] : cases) {
    const Packing p = test::lattice_packing(l, 3, 1.0, 0.0);  // centres on the faces: images needed
    const auto r = packing_fraction(p, Region::box(p.domain.lower, p.domain.upper));
    // Cut particles are spheres at single faces (closed form) or edges/corners (cubature 1e-9).
    EXPECT_NEAR(r.packing_fraction, phi, 1e-9) << int(l);
    // A sub-box of whole cells (not aligned with particles) has the same fraction.
    const auto sub = packing_fraction(p, Region::box({0.5, 0.5, 0.5}, {2.5, 2.5, 2.5}));
    EXPECT_NEAR(sub.packing_fraction, phi, 1e-9) << int(l);
  }
}

TEST(PackingFraction, CylinderRegionAndProfile) {
  const Packing p = test::lattice_packing(test::Lattice::sc, 4, 1.0, 0.5);
  // Slabs of one lattice constant hold pi/6 each; bins of a quarter lattice constant are
  // symmetric about the sphere centres: closed form by caps.
  const auto prof = packing_fraction_profile(p, Region::box(p.domain.lower, p.domain.upper), 16);
  ASSERT_EQ(prof.phi.size(), 16u);
  const double r = 0.5;
  const double slab_lo = sphere_cap_volume(r, 0.25);          // z in [0, 0.25] of a sphere centred at 0.5
  const double phi_outer = slab_lo / 0.25;                      // one sphere per unit area
  const double phi_inner = (4.0 / 3.0 * M_PI * r * r * r / 2 - slab_lo) / 0.25;
  for (int b = 0; b < 16; ++b) EXPECT_NEAR(prof.phi[b], (b % 4 == 0 || b % 4 == 3) ? phi_outer : phi_inner, 1e-12);
  double mean = 0.0;
  for (double v : prof.phi) mean += v / 16.0;
  EXPECT_NEAR(mean, M_PI / 6.0, 1e-12);
  // A cylinder region coaxial with one column of spheres, radius 0.5 (the sphere radius): each
  // sphere lies inside laterally; phi = (N_column V) / (pi r^2 H).
  const auto cyl = packing_fraction(p, Region::cylinder(0.5, 0.5, 0.5, 0.0, 4.0));
  EXPECT_NEAR(cyl.packing_fraction, 4 * (4.0 / 3.0 * M_PI * 0.125) / (M_PI * 0.25 * 4.0), 1e-9);
}
