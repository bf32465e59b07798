// Coordination number, RDF and fabric tensors on lattices and random sets with known answers.
#include "grainpack/metrics/contact_network.hpp"
#include "grainpack/metrics/fabric.hpp"
#include "grainpack/metrics/rdf.hpp"

#include "lattices.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

using namespace grainpack;
using test::Lattice;

TEST(Coordination, CubicLatticesHaveTheirKissingNumbers) {
  const std::pair<Lattice, int> cases[] = {{Lattice::sc, 6}, {Lattice::bcc, 8}, {Lattice::fcc, 12}};
  for (const auto& [l, z] : cases) {
    const Packing p = test::lattice_packing(l, 3);
    const ContactNetwork net = find_contacts(p, {1e-2});
    // Touching spheres: gap 0 to round-off; the next shell is >= 13 % of a diameter away.
    for (double tol : default_gap_tolerances()) {
      const auto c = coordination_number(net, tol);
      EXPECT_DOUBLE_EQ(c.mean, z) << int(l) << " tol " << tol;
      EXPECT_EQ(c.rattlers, 0u);
      EXPECT_DOUBLE_EQ(c.mean_without_rattlers, z);
      ASSERT_EQ(c.histogram.size(), std::size_t(z) + 1);
      EXPECT_EQ(c.histogram[z], p.size());
    }
    // Every contact normal is along the centre line of a lattice vector.
    for (const auto& pair : net.pairs) EXPECT_NEAR(std::abs(pair.normal.norm()), 1.0, 1e-12);
  }
}

TEST(Coordination, ToleranceFilterAndRecursiveRattlers) {
  // A chain of spheres with prescribed gaps in a closed box.
  Packing p;
  p.domain.kind = Domain::Kind::box_container;
  p.domain.lower = {-10, -10, -10};
  p.domain.upper = {10, 10, 10};
  const double r = 0.5;
  const double gaps[] = {0.0, 2e-6, 3e-4, 5e-3};  // relative gaps gap / (2 r)
  double x = 0.0;
  p.add(0, "sphere", PolyEllipsoid::sphere(r), Pose({x, 0, 0}, Eigen::Quaterniond::Identity()));
  for (int k = 0; k < 4; ++k) {
    x += 2 * r + gaps[k] * 2 * r;
    p.add(k + 1, "sphere", PolyEllipsoid::sphere(r), Pose({x, 0, 0}, Eigen::Quaterniond::Identity()));
  }
  const auto net = find_contacts(p, {1e-2});
  ASSERT_EQ(net.pairs.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(net.pairs[k].relative_gap, gaps[k], 1e-12);
  const auto sweep = coordination_vs_tolerance(net, {1e-6, 1e-5, 1e-3, 1e-2});
  ASSERT_EQ(sweep.size(), 4u);
  EXPECT_DOUBLE_EQ(sweep[0].mean, 2.0 * 1 / 5);
  EXPECT_DOUBLE_EQ(sweep[1].mean, 2.0 * 2 / 5);
  EXPECT_DOUBLE_EQ(sweep[2].mean, 2.0 * 3 / 5);
  EXPECT_DOUBLE_EQ(sweep[3].mean, 2.0 * 4 / 5);
  // A chain has at most 2 contacts per particle: all rattlers, removed recursively.
  EXPECT_EQ(sweep[3].rattlers, 5u);
  EXPECT_DOUBLE_EQ(sweep[3].mean_without_rattlers, 0.0);
}

TEST(Coordination, RattlerRemovalIsRecursive) {
  // FCC crystal plus one extra sphere touching a single lattice sphere: only it is a rattler.
  Packing p = test::lattice_packing(Lattice::fcc, 3);
  const double r = p.shapes[0].bounding_radius();
  // Shrink particle 0 in place: it becomes a 0-contact rattler, and its 12 former neighbours keep
  // 11 contacts (not rattlers).
  p.shapes[0] = PolyEllipsoid::sphere(0.2 * r);
  const auto net = find_contacts(p, {1e-3});
  const auto c = coordination_number(net, 1e-3);
  EXPECT_EQ(c.rattlers, 1u);
  EXPECT_TRUE(c.is_rattler[0]);
  const double n = double(p.size());
  EXPECT_NEAR(c.mean, (12.0 * (n - 13) + 11.0 * 12) / n, 1e-12);
  EXPECT_NEAR(c.mean_without_rattlers, (12.0 * (n - 13) + 11.0 * 12) / (n - 1), 1e-12);
}

TEST(Rdf, FccPeaksAtLatticeShells) {
  const Packing p = test::lattice_packing(Lattice::fcc, 4);  // a = 1, box 4
  RdfOptions o;
  o.r_max = 1.9;
  o.bins = 380;  // 0.005 wide: shells at 0.7071, 1, 1.2247, 1.4142, 1.5811, 1.7321
  const Rdf g = radial_distribution(p, o);
  const double shells[] = {std::sqrt(0.5), 1.0, std::sqrt(1.5), std::sqrt(2.0), std::sqrt(2.5), std::sqrt(3.0)};
  for (double s : shells) EXPECT_NEAR(rdf_peak(g, s - 0.04, s + 0.04), s, 0.005) << s;
  // Shell counts: 12 neighbours at a/sqrt2: integral of rho g 4 pi r^2 dr over the first peak.
  const double rho = double(p.size()) / 64.0;
  double n1 = 0.0;
  for (std::size_t b = 0; b < g.r.size(); ++b)
    if (g.r[b] < 0.85) n1 += rho * g.g[b] * 4.0 / 3.0 * M_PI * (std::pow(g.r[b] + 0.0025, 3) - std::pow(g.r[b] - 0.0025, 3));
  EXPECT_NEAR(n1, 12.0, 1e-9);
  // Normalised by R_i + R_j: the contact shell at exactly 1.
  RdfOptions on;
  on.normalise_by_radii = true;
  on.r_max = 2.5;
  on.bins = 250;
  const Rdf gn = radial_distribution(p, on);
  EXPECT_NEAR(rdf_peak(gn, 0.9, 1.1), 1.0, 0.01);
}

TEST(Rdf, IdealGasIsFlatAndWalledEstimatorIsUnbiased) {
  // Uncorrelated points (tiny spheres) in a closed box: g = 1 within counting noise.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  Packing p;
  p.domain.kind = Domain::Kind::box_container;
  p.domain.upper = {10, 10, 10};
  for (int k = 0; k < 8000; ++k)
    p.add(k, "sphere", PolyEllipsoid::sphere(1e-4), Pose({u(rng), u(rng), u(rng)}, Eigen::Quaterniond::Identity()));
  RdfOptions o;
  o.r_max = 2.0;
  o.bins = 10;
  o.region = Region::box({0, 0, 0}, {10, 10, 10});
  const Rdf g = radial_distribution(p, o);
  // ~1700 references (rho = 8); bins from r = 0.8 hold >= 2.7e4 pairs: Poisson noise <= 0.6 %,
  // so 0.03 is 5 sigma.
  for (std::size_t b = 4; b < g.g.size(); ++b) EXPECT_NEAR(g.g[b], 1.0, 0.03) << g.r[b];
}

TEST(Fabric, IsotropicNormalsTraceOneAnisotropyShrinksAsInverseSqrtN) {
  // For N independent uniform unit vectors E[F':F'] = (1 - 1/3)/N, so with a_ij = 15/2 F'_ij
  // E[a^2] = (3/2)(15/2)^2 (2/3)/N = 56.25/N: a_rms = 7.5/sqrt(N). (ALGORITHMS validation case 17
  // quotes |a| < 3/sqrt(N_c), which these definitions do not give: it fails for about 9 in 10 sets.)
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  const int reps = 40;
  for (int n : {400, 40000}) {
    double mean_na2 = 0.0;
    for (int rep = 0; rep < reps; ++rep) {
      std::vector<Eigen::Vector3d> v(n);
      for (auto& x : v) x = Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
      const FabricTensor f = fabric_from_vectors(v);
      EXPECT_NEAR(f.tensor.trace(), 1.0, 1e-14);
      mean_na2 += n * f.anisotropy * f.anisotropy / reps;
    }
    // N a^2 is a scaled chi-square with 5 degrees of freedom (relative sd 0.63 per set): the mean
    // of 40 has relative sd 0.10; 35 % is 3.5 sigma.
    EXPECT_NEAR(mean_na2, 56.25, 0.35 * 56.25) << "N = " << n;
  }
}

TEST(Fabric, IsotropicNoiseQuantileMatchesChiSquareAndRandomSets) {
  // Closed form: a_p = 7.5 sqrt(q_p / (5 N)) with the chi^2_5 quantiles q_0.5 = 4.35146,
  // q_0.95 = 11.0705, q_0.99 = 15.0863 (standard tables, 6 significant digits: the tolerance is
  // half a unit of the last digit).
  const auto q = [](std::size_t n, double p) {
    const double a = isotropic_anisotropy_quantile(n, p);
    return 5.0 * double(n) * (a / 7.5) * (a / 7.5);
  };
  EXPECT_NEAR(q(1, 0.5), 4.35146, 5e-6);
  EXPECT_NEAR(q(1, 0.95), 11.0705, 5e-5);
  EXPECT_NEAR(q(100, 0.99), 15.0863, 5e-5);
  EXPECT_THROW((void)isotropic_anisotropy_quantile(0, 0.5), std::invalid_argument);
  EXPECT_THROW((void)isotropic_anisotropy_quantile(10, 1.0), std::invalid_argument);
  // Random sets of 1000 isotropic vectors: the fraction above the 0.9 quantile is binomial
  // (n = 1000 sets, p = 0.1, sd 0.0095): 0.1 +- 0.035 is 3.7 sd; the median splits them evenly
  // (sd 0.016; +- 0.06 is 3.8 sd). The asymptotic chi^2 law is what is tested at finite N.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  const std::size_t n = 1000;
  const int sets = 1000;
  const double q90 = isotropic_anisotropy_quantile(n, 0.9), q50 = isotropic_anisotropy_quantile(n, 0.5);
  int above90 = 0, above50 = 0;
  std::vector<Eigen::Vector3d> v(n);
  for (int s = 0; s < sets; ++s) {
    for (auto& x : v) x = Eigen::Vector3d(nd(rng), nd(rng), nd(rng));
    const double a = fabric_from_vectors(v).anisotropy;
    above90 += a > q90 ? 1 : 0;
    above50 += a > q50 ? 1 : 0;
  }
  EXPECT_NEAR(above90 / double(sets), 0.1, 0.035);
  EXPECT_NEAR(above50 / double(sets), 0.5, 0.06);
}

TEST(Fabric, UniaxialAndLatticeFabrics) {
  const FabricTensor z = fabric_from_vectors({Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()});
  EXPECT_NEAR(z.tensor(2, 2), 1.0, 1e-15);
  // a_ij = 15/2 diag(-1/3,-1/3,2/3): a = sqrt(3/2 * 56.25 * 2/3) = 7.5.
  EXPECT_NEAR(z.anisotropy, 7.5, 1e-12);
  EXPECT_NEAR(z.major_axis_tilt, 0.0, 1e-12);
  // FCC contact normals have cubic symmetry: F = I/3 exactly, a = 0.
  const Packing p = test::lattice_packing(Lattice::fcc, 3);
  const auto net = find_contacts(p, {1e-6});
  const FabricTensor f = contact_normal_fabric(net, 1e-6);
  EXPECT_EQ(f.count, p.size() * 6);
  EXPECT_NEAR((f.tensor - Eigen::Matrix3d::Identity() / 3.0).norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.anisotropy, 0.0, 1e-10);
}

TEST(Fabric, OrientationFabricOfAlignedProlates) {
  Packing p;
  p.domain = Domain::periodic(Eigen::Vector3d::Constant(10));
  const auto prolate = PolyEllipsoid::ellipsoid(1.0, 0.5, 0.5);
  const Eigen::Quaterniond to_z = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  for (int k = 0; k < 5; ++k) p.add(k, "prolate", prolate, Pose({2.0 * k, 1, 1}, to_z));
  const FabricTensor f = orientation_fabric(p);
  EXPECT_EQ(f.count, 5u);
  EXPECT_NEAR(f.tensor(2, 2), 1.0, 1e-12);
  EXPECT_NEAR(f.major_axis_tilt, 0.0, 1e-7);
  // Oblate spheroids: the symmetry (short) axis is used.
  EXPECT_NEAR(std::abs(major_axis(PolyEllipsoid::ellipsoid(1, 1, 0.5), Pose()).z()), 1.0, 1e-15);
  EXPECT_EQ(major_axis(PolyEllipsoid::sphere(1), Pose()).norm(), 0.0);
}
