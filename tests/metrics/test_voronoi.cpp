// Voronoi local packing fraction: lattice cell volumes, power cells tiling the box, CGAL against
// voro++, walled containers, and set-Voronoi of spheres converging to the Voronoi cells.
#include "grainpack/metrics/voronoi.hpp"
#include "grainpack/metrics/packing_fraction.hpp"

#include "lattices.hpp"

#include <voro++/voro++.hh>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace grainpack;
using test::Lattice;

namespace {
void check_lattice_cells(bool periodic_triangulation, int n) {
  const std::pair<Lattice, int> cases[] = {{Lattice::sc, 1}, {Lattice::bcc, 2}, {Lattice::fcc, 4}};
  for (const auto& [l, atoms] : cases) {
    // Equal radii: weights 0, so the periodic triangulation's precondition holds.
    const Packing p = test::lattice_packing(l, n, 1.0, 0.1);
    VoronoiOptions o;
    o.allow_periodic_triangulation = periodic_triangulation;
    const LocalPackingFraction lp = local_packing_fraction(p, o);
    EXPECT_EQ(lp.method, periodic_triangulation ? "laguerre-periodic-cgal" : "laguerre-images-cgal");
    // Cospherical lattice points are degenerate for Delaunay: volumes still exact to round-off.
    for (double v : lp.cell_volume) EXPECT_NEAR(v, 1.0 / atoms, 1e-12) << int(l);
    const double phi = p.solid_volume() / double(n * n * n);
    EXPECT_NEAR(lp.mean, phi, 1e-12);
    EXPECT_NEAR(lp.global_phi, phi, 1e-12);
    EXPECT_NEAR(lp.std, 0.0, 1e-12);
  }
}
}  // namespace

// The periodic triangulation is used from 1000 points on and checked against voro++ below on
// random spheres; on small lattices (degenerate, 27-sheeted cover) it takes ~25 s, so lattices
// take the image path.
TEST(Voronoi, LatticeCellVolumesAreExact) { check_lattice_cells(false, 3); }

TEST(Voronoi, PowerCellsTileTheBoxAndAgreeWithVoroPlusPlus) {
  // Polydisperse RSA spheres, r in [0.2, 0.6], periodic cube L = 14 (>= 1000 for the periodic
  // triangulation; r_max^2 - r_min^2 = 0.32 < L^2/64 = 3.1).
  const double L = 14.0;
  const Packing p = test::rsa_spheres(1200, L, 0.2, 0.6, 3);
  ASSERT_EQ(p.size(), 1200u);
  for (bool periodic_triangulation : {true, false}) {
    VoronoiOptions o;
    o.allow_periodic_triangulation = periodic_triangulation;
    const LocalPackingFraction lp = local_packing_fraction(p, o);
    EXPECT_EQ(lp.method, periodic_triangulation ? "laguerre-periodic-cgal" : "laguerre-images-cgal");
    EXPECT_NEAR(lp.total_cell_volume, L * L * L, 1e-9 * L * L * L) << lp.method;
    // Harmonic identity: sum V_p / sum V_cell is the global packing fraction exactly.
    EXPECT_NEAR(lp.global_phi, p.solid_volume() / (L * L * L), 1e-12);
    EXPECT_EQ(lp.hidden, 0u);

    voro::container_poly con(0, L, 0, L, 0, L, 7, 7, 7, true, true, true, 8);
    for (std::size_t i = 0; i < p.size(); ++i)
      con.put(int(i), p.poses[i].position.x(), p.poses[i].position.y(), p.poses[i].position.z(),
              p.shapes[i].bounding_radius());
    std::vector<double> vv(p.size(), 0.0);
    voro::voronoicell c;
    voro::c_loop_all cl(con);
    if (cl.start()) do
        if (con.compute_cell(c, cl)) vv[cl.pid()] = c.volume();
      while (cl.inc());
    double max_rel = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) max_rel = std::max(max_rel, std::abs(lp.cell_volume[i] - vv[i]) / vv[i]);
    // Two independent exact-predicate/float constructions of the same planar cells.
    EXPECT_LT(max_rel, 1e-10) << lp.method;
  }
}

TEST(Voronoi, WalledContainerCellsTileTheBedAndMatchVoroPlusPlus) {
  // The RSA spheres of a periodic cube, re-interpreted as lying in a closed box with walls: the
  // cells are clipped by the walls, the floor and the bed top (mirror images).
  Packing p = test::rsa_spheres(300, 10.0, 0.4, 0.7, 5);
  Packing q;
  q.domain.kind = Domain::Kind::box_container;
  q.domain.lower = {-1, -1, -1};
  q.domain.upper = {11, 11, 20};
  for (std::size_t i = 0; i < p.size(); ++i) q.add(p.ids[i], "sphere", p.shapes[i], p.poses[i]);
  const double top = bed_top(q);
  const LocalPackingFraction lp = local_packing_fraction(q);
  const double vol = 12.0 * 12.0 * (top + 1.0);
  EXPECT_NEAR(lp.total_cell_volume, vol, 1e-9 * vol);
  EXPECT_NEAR(lp.tessellated_volume, vol, 1e-12 * vol);
  voro::container_poly con(-1, 11, -1, 11, -1, top, 6, 6, 6, false, false, false, 8);
  for (std::size_t i = 0; i < q.size(); ++i)
    con.put(int(i), q.poses[i].position.x(), q.poses[i].position.y(), q.poses[i].position.z(),
            q.shapes[i].bounding_radius());
  voro::voronoicell c;
  voro::c_loop_all cl(con);
  double max_rel = 0.0;
  if (cl.start()) do
      if (con.compute_cell(c, cl)) max_rel = std::max(max_rel, std::abs(lp.cell_volume[cl.pid()] - c.volume()) / c.volume());
    while (cl.inc());
  EXPECT_LT(max_rel, 1e-10);  // voro++ clips at its walls; we mirror: the same cells
}

TEST(Voronoi, SetVoronoiOfEqualSpheresApproachesTheVoronoiCells) {
  // Equal spheres: the set-Voronoi cell is the Voronoi (= Laguerre) cell. Jittered lattice, 27
  // spheres of radius 0.4 at spacing 1.
  const Packing p = test::jittered_particles(PolyEllipsoid::sphere(0.4), 3, 1.0, 0.15, 9);
  const LocalPackingFraction exact = local_packing_fraction(p);
  double prev = 1.0;
  for (int m : {50, 200, 800}) {
    VoronoiOptions o;
    o.method = VoronoiOptions::Method::set_voronoi;
    o.points_per_particle = m;
    const LocalPackingFraction sv = local_packing_fraction(p, o);
    EXPECT_NEAR(sv.total_cell_volume, 27.0, 1e-9 * 27.0);  // tiles the box at any resolution
    std::cout << "set-Voronoi " << m << " points: max rel. local-phi error " << [&] {
      double e = 0.0;
      for (std::size_t i = 0; i < p.size(); ++i) e = std::max(e, std::abs(sv.local_phi[i] - exact.local_phi[i]) / exact.local_phi[i]);
      return e;
    }() << "\n";
    double err = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      err = std::max(err, std::abs(sv.local_phi[i] - exact.local_phi[i]) / exact.local_phi[i]);
    EXPECT_LT(err, prev) << m;  // converges
    prev = err;
  }
  // Measured: max errors 2.9e-3, 2.8e-4, 3.2e-5 at 50, 200, 800 points (about m^-1.6); bound with
  // a 3x margin.
  EXPECT_LT(prev, 1e-4);
}

TEST(Voronoi, SetVoronoiOfEllipsoidsTilesAndHarmonicIdentity) {
  const Packing p = test::jittered_particles(PolyEllipsoid({0.45, 0.3, 0.3, 0.25, 0.25, 0.2}), 3, 1.0, 0.1, 4);
  VoronoiOptions o;
  o.points_per_particle = 200;
  const LocalPackingFraction sv = local_packing_fraction(p, o);
  EXPECT_EQ(sv.method, "set-voronoi-cgal");
  EXPECT_NEAR(sv.total_cell_volume, 27.0, 1e-9 * 27.0);
  EXPECT_NEAR(sv.global_phi, p.solid_volume() / 27.0, 1e-9);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GT(sv.local_phi[i], 0.0);
    EXPECT_LT(sv.local_phi[i], 1.0);
  }
}
