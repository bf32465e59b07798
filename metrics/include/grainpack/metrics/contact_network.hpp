#pragma once
/// @file
/// The geometric contact network of a packing and the coordination number.
///
/// Two particles are in contact when their true signed distance (contact_analytic: closed form for
/// sphere pairs, the support-function solver otherwise) leaves a gap below a relative tolerance:
///     gap_ij / (R_i + R_j) <= tolerance,   gap = -penetration (negative when they overlap),
/// with R the volume-equivalent radius, so that the same tolerance means the same thing for 0.2 m
/// and 2.5 m particles and for every shape. Geometric (MC) packings are very sensitive to this
/// tolerance (ALGORITHMS §6.1): report Z for several values (coordination_vs_tolerance).
/// The network is computed once up to the largest tolerance of interest; every smaller tolerance is
/// a filter on the stored gaps.
///
/// Walls: particle-wall gaps (floor, box walls, cylinder wall through the tangent plane at the
/// nearest wall point) are stored separately with gap / (2 R_i). Z counts particle-particle
/// contacts only; rattler removal counts wall contacts as contacts (a sphere resting on the floor
/// and three neighbours is not a rattler).

#include "grainpack/geometry/contact.hpp"
#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace grainpack {

struct ContactPair {
  std::uint32_t i = 0;  ///< i < j
  std::uint32_t j = 0;
  double relative_gap = 0.0;                          ///< gap / (R_i + R_j); < 0 overlap
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< true contact normal, unit, from i to j
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< contact point (world; j's image side if periodic)
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();    ///< periodic image offset of j
};

struct WallContact {
  std::uint32_t i = 0;
  int wall = 0;  ///< 0 floor, 1..4 box walls -x,+x,-y,+y, 5 cylinder wall
  double relative_gap = 0.0;  ///< gap / (2 R_i)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< from the particle to the wall
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct ContactNetworkOptions {
  /// Largest relative gap kept (see file comment); smaller tolerances filter the stored pairs.
  double max_relative_gap = 1e-2;
  ContactOptions contact;  ///< narrow-phase settings (analytic by default)
  bool include_walls = true;
};

struct ContactNetwork {
  std::size_t particle_count = 0;
  double max_relative_gap = 0.0;
  std::vector<ContactPair> pairs;  ///< sorted by (i, j)
  std::vector<WallContact> walls;  ///< sorted by i
  ContactCounters counters;        ///< narrow-phase statistics (fallbacks, failures)
  std::size_t candidate_pairs = 0;
};

/// All pairs (and wall contacts) with relative gap <= options.max_relative_gap.
/// OpenMP-parallel over candidate pairs; the result is independent of the thread count.
ContactNetwork find_contacts(const Packing& packing, const ContactNetworkOptions& options = {});

struct CoordinationResult {
  double tolerance = 0.0;                ///< relative gap tolerance used
  double mean = 0.0;                     ///< 2 N_c / N over all particles
  std::vector<std::size_t> histogram;    ///< histogram[k] = particles with k contacts
  std::vector<int> per_particle;         ///< contacts per particle
  std::size_t contacts = 0;              ///< particle-particle contacts
  /// Rattlers: recursively remove particles with fewer than `min_contacts` contacts (particle +
  /// wall), recomputing the counts of their neighbours, until none is left (d + 1 = 4 in 3-D).
  std::size_t rattlers = 0;
  double mean_without_rattlers = 0.0;    ///< 2 N_c' / N' over the remaining particles
  std::vector<bool> is_rattler;
  double mean_wall_contacts = 0.0;       ///< wall contacts per particle
};

/// Coordination statistics at a relative gap tolerance (<= network.max_relative_gap).
/// `mask` (optional, size N): only particles with mask[i] enter the means and histogram (e.g. the
/// central region); all contacts still count for the rattler test.
CoordinationResult coordination_number(const ContactNetwork& network, double tolerance, int min_contacts = 4,
                                       const std::vector<bool>* mask = nullptr);

/// Z(tolerance) and Z without rattlers for each tolerance: (tolerance, mean, mean_without_rattlers).
struct CoordinationSweepPoint {
  double tolerance = 0.0;
  double mean = 0.0;
  double mean_without_rattlers = 0.0;
  std::size_t rattlers = 0;
};
std::vector<CoordinationSweepPoint> coordination_vs_tolerance(const ContactNetwork& network,
                                                              const std::vector<double>& tolerances,
                                                              int min_contacts = 4,
                                                              const std::vector<bool>* mask = nullptr);

/// The default tolerance sweep 1e-6, 1e-5, 1e-4, 1e-3, 1e-2.
std::vector<double> default_gap_tolerances();

}  // namespace grainpack
