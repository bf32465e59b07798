#pragma once
/// @file
/// Force chains after Peters, Muthuswamy, Wibowo & Tordesillas (2005), Phys. Rev. E 72, 041307
/// (ALGORITHMS §6.4):
///  1. particle stress (Love-Weber) sigma^p = (1/V_p) sum_c sym(f^c (x) r^c), f^c the force on p at
///     contact c, r^c from p's centroid to the contact point; tension positive, so compression is
///     negative and the most compressive principal stress is the smallest eigenvalue;
///  2. chain candidates: particles whose most compressive principal stress magnitude exceeds the
///     mean of that magnitude over all particles;
///  3. two candidates in contact are linked when the most compressive principal direction of each
///     makes an angle below alpha with the branch vector joining their centroids (quasi-linear);
///  4. chains are the connected sets of linked candidates with at least three particles (they may
///     branch in 3-D).
///
/// Contact forces come from the DEM's contacts.csv: header with at least
///   i,j,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz
/// i, j are particle ids (j < 0: a wall), p the contact point, n the unit normal from i to j, fn
/// the normal force magnitude (>= 0 for compression) and ft the tangential force on j. The force
/// exerted by i on j is f = fn n + ft; particle i receives -f. Extra columns are ignored.

#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace grainpack {

/// One row of contacts.csv (named ...Record: grainpack::ContactForce is the DEM contact law's result).
struct ContactForceRecord {
  std::int64_t i = 0;  ///< particle id (Packing::ids)
  std::int64_t j = 0;  ///< particle id, or < 0 for a wall
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, from i to j
  double normal_force = 0.0;                            ///< N, >= 0 compressive
  Eigen::Vector3d tangential_force = Eigen::Vector3d::Zero();  ///< N, on j
};

struct ContactForceFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads contacts.csv ('#' comment lines allowed). Throws ContactForceFileError
/// "file:line: what" for a missing column, a bad number or a non-unit normal.
std::vector<ContactForceRecord> read_contact_forces_csv(const std::filesystem::path& file);

struct ForceChainOptions {
  double alignment_angle = 0.7853981633974483;  ///< alpha, rad (45 degrees, ALGORITHMS §6.4)
  std::size_t min_particles = 3;
};

struct ForceChains {
  std::vector<Eigen::Matrix3d> particle_stress;  ///< per particle index, Pa
  std::vector<double> compressive_stress;        ///< |most compressive principal stress|, Pa (0 if tensile)
  std::vector<Eigen::Vector3d> compressive_direction;  ///< unit
  double mean_compressive_stress = 0.0;
  std::vector<bool> is_candidate;
  /// Chains: particle indices (ascending) and links (pairs of particle indices) per chain.
  std::vector<std::vector<std::uint32_t>> chains;
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> chain_links;
  std::vector<int> chain_of;  ///< per particle, chain index or -1
  std::size_t particles_in_chains = 0;
  double fraction_in_chains = 0.0;
  double mean_chain_length = 0.0;  ///< particles per chain
  std::size_t max_chain_length = 0;
  std::vector<std::size_t> length_histogram;  ///< [k] = chains with k particles
  std::size_t unmatched_contacts = 0;  ///< contacts naming ids not in the packing (ignored)
};

/// Throws std::invalid_argument for a non-positive angle.
ForceChains find_force_chains(const Packing& packing, const std::vector<ContactForceRecord>& contacts,
                              const ForceChainOptions& options = {});

/// Writes the chains as VTK XML PolyData (.vtp): points at the chain particles' centroids, one
/// two-point line per link, cell data chain_id, point data compressive_stress and chain_id.
void write_force_chains_vtp(const std::filesystem::path& file, const Packing& packing, const ForceChains& chains);

}  // namespace grainpack
