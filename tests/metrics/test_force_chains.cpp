// Force chains (Peters et al. 2005): a loaded straight column is one chain; the contacts.csv reader
// reports bad input with file:line; the .vtp export has one line per link.
#include "grainpack/metrics/force_chains.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace grainpack;

namespace {

/// A vertical column of `n` unit spheres (ids 0..n-1) pressed by force F between floor and lid,
/// plus `side` lightly loaded spheres beside it, touching the column sideways with force f.
struct Column {
  Packing packing;
  std::vector<ContactForceRecord> contacts;
};

Column make_column(int n, double F, int side, double f) {
  Column c;
  const double r = 0.5;
  c.packing.domain.kind = Domain::Kind::box_container;
  c.packing.domain.lower = {-5, -5, 0};
  c.packing.domain.upper = {5, 5, 20};
  for (int k = 0; k < n; ++k)
    c.packing.add(k, "sphere", PolyEllipsoid::sphere(r), Pose({0, 0, r + 2 * r * k}, Eigen::Quaterniond::Identity()));
  auto add = [&](std::int64_t i, std::int64_t j, Eigen::Vector3d p, Eigen::Vector3d nrm, double fn) {
    ContactForceRecord cf;
    cf.i = i;
    cf.j = j;
    cf.point = p;
    cf.normal = nrm.normalized();
    cf.normal_force = fn;
    c.contacts.push_back(cf);
  };
  add(0, -1, {0, 0, 0}, -Eigen::Vector3d::UnitZ(), F);  // floor (wall j < 0), normal from particle to wall
  for (int k = 0; k + 1 < n; ++k) add(k, k + 1, {0, 0, 2 * r * (k + 1)}, Eigen::Vector3d::UnitZ(), F);
  add(n - 1, -2, {0, 0, 2 * r * n}, Eigen::Vector3d::UnitZ(), F);  // lid
  for (int s = 0; s < side; ++s) {
    const int k = s % n;
    const Eigen::Vector3d centre(2 * r, 0.0, r + 2 * r * k);
    const std::int64_t id = n + s;
    c.packing.add(id, "sphere", PolyEllipsoid::sphere(r), Pose(centre + Eigen::Vector3d(0, 2.5 * r * (s / n), 0),
                                                               Eigen::Quaterniond::Identity()));
    add(k, id, {r, 0.0, r + 2 * r * k}, Eigen::Vector3d::UnitX(), f);
  }
  return c;
}

}  // namespace

TEST(ForceChains, StraightLoadedColumnIsOneChain) {
  const Column c = make_column(6, 10.0, 6, 0.1);
  const ForceChains fc = find_force_chains(c.packing, c.contacts);
  ASSERT_EQ(fc.chains.size(), 1u);
  EXPECT_EQ(fc.chains[0].size(), 6u);
  for (std::uint32_t k = 0; k < 6; ++k) EXPECT_EQ(fc.chains[0][k], k);
  EXPECT_EQ(fc.chain_links[0].size(), 5u);
  EXPECT_DOUBLE_EQ(fc.fraction_in_chains, 6.0 / 12.0);
  EXPECT_EQ(fc.max_chain_length, 6u);
  // Love-Weber stress of a column sphere: two opposite forces F at lever r along z:
  // sigma_zz = -2 F r / V (compression negative); the side contact adds a small xx part.
  const double V = 4.0 / 3.0 * M_PI * 0.125;
  EXPECT_NEAR(fc.particle_stress[2](2, 2), -2.0 * 10.0 * 0.5 / V, 1e-12);
  EXPECT_NEAR(fc.compressive_stress[2], 2.0 * 10.0 * 0.5 / V, 1e-12);
  EXPECT_NEAR(std::abs(fc.compressive_direction[2].z()), 1.0, 1e-12);
  EXPECT_EQ(fc.unmatched_contacts, 0u);
}

TEST(ForceChains, ShortOrBentChainsAreRejected) {
  // Two loaded spheres only: fewer than three particles, no chain.
  const Column c = make_column(2, 10.0, 4, 0.1);
  EXPECT_TRUE(find_force_chains(c.packing, c.contacts).chains.empty());
  // A column whose middle sphere is pushed sideways by a large force: the link angle exceeds
  // alpha when alpha is small.
  Column bent = make_column(5, 10.0, 5, 0.1);
  ForceChainOptions narrow;
  narrow.alignment_angle = 1e-3;
  bent.contacts.push_back({2, 5, {0.5, 0, 2.5}, Eigen::Vector3d::UnitX(), 30.0, Eigen::Vector3d::Zero()});
  const ForceChains fc = find_force_chains(bent.packing, bent.contacts, narrow);
  for (const auto& ch : fc.chains)
    for (auto v : ch) EXPECT_NE(v, 2u);
}

TEST(ForceChains, CsvReaderAndVtpWriter) {
  const auto dir = std::filesystem::temp_directory_path() / "grainpack_metrics_fc";
  std::filesystem::create_directories(dir);
  const auto good = dir / "contacts.csv";
  {
    std::ofstream f(good);
    f << "# contacts from a DEM run\n";
    f << "i,j,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz,overlap\n";
    f << "0,1,0,0,1,0,0,1,10,0,0,0,1e-4\n";
    f << "1,-1,0,0,2,0,0,1,10,0.5,0,0,1e-4\n";
  }
  const auto contacts = read_contact_forces_csv(good);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_EQ(contacts[1].j, -1);
  EXPECT_DOUBLE_EQ(contacts[1].tangential_force.x(), 0.5);

  auto expect_error = [&](const std::string& body, const std::string& fragment) {
    const auto bad = dir / "bad.csv";
    std::ofstream(bad) << body;
    try {
      read_contact_forces_csv(bad);
      ADD_FAILURE() << "no error for " << fragment;
    } catch (const ContactForceFileError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("i,j,px,py,pz,nx,ny,fn,ftx,fty,ftz\n", "lacks column 'nz'");
  expect_error("i,j,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz\n0,1,0,0,x,0,0,1,1,0,0,0\n", "bad.csv:2: column 'pz'");
  expect_error("i,j,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz\n0,1,0,0,0,0,0,2,1,0,0,0\n", "has length 2");
  expect_error("i,j,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz\n0,1,0,0,0\n", "missing value");

  const Column c = make_column(4, 5.0, 4, 0.1);
  const ForceChains fc = find_force_chains(c.packing, c.contacts);
  const auto vtp = dir / "chains.vtp";
  write_force_chains_vtp(vtp, c.packing, fc);
  std::ifstream in(vtp);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("NumberOfPoints=\"4\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfLines=\"3\""), std::string::npos);
  std::filesystem::remove_all(dir);
}
