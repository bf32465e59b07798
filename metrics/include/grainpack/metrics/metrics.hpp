#pragma once
/// @file
/// Every metric of a packing in one call, into one struct and one JSON document (the `analyze`
/// command and the MC-vs-DEM study both use this).
///
/// Statistics (coordination, fabric, local packing fraction) are taken over the particles whose
/// centroid lies in the measurement region: the central region of the domain (a wall band removed
/// next to walls and the bed top, see central_region) unless a region is given. Contacts, cells and
/// stresses are computed with every particle, so particles at the edge of the region have their
/// full neighbourhood.

#include "grainpack/geometry/packing.hpp"
#include "grainpack/metrics/contact_network.hpp"
#include "grainpack/metrics/fabric.hpp"
#include "grainpack/metrics/force_chains.hpp"
#include "grainpack/metrics/packing_fraction.hpp"
#include "grainpack/metrics/rdf.hpp"
#include "grainpack/metrics/region.hpp"
#include "grainpack/metrics/voronoi.hpp"
#include "grainpack/metrics/voxel_fields.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace grainpack {

struct MetricsOptions {
  /// Measurement region; default central_region(packing, wall_band).
  std::optional<Region> region;
  /// Width of the band removed next to walls and the bed top, m. < 0 picks 2 mean volume-equivalent
  /// diameters, narrowed (with a note) when that leaves fewer than min_region_particles centroids.
  double wall_band = -1.0;
  /// With the default wall band only: the smallest number of centroids the measurement region must
  /// hold (capped at the particle count). A small bed (200 grains in a container) keeps only ~10
  /// particles 2 diameters away from every wall and the bed top, too few for a mean Z, a fabric or
  /// a local-phi distribution; the band is then narrowed in steps of 1/8 of the default down to 0
  /// (the whole bed) until the region holds this many, and a note states the wall effect.
  std::size_t min_region_particles = 50;
  /// Relative gap tolerance of the headline coordination number and the contact fabric.
  double gap_tolerance = 1e-3;
  std::vector<double> gap_tolerances = default_gap_tolerances();
  int min_contacts_rattler = 4;
  int profile_bins = 40;
  RdfOptions rdf;                 ///< plain g(r)
  RdfOptions rdf_normalised{0.0, 250, true, std::nullopt};  ///< g(r / (R_i + R_j))
  PackingFractionOptions packing_fraction;
  bool compute_voronoi = true;
  VoronoiOptions voronoi;
  int local_phi_bins = 50;        ///< histogram of local phi over [0, 1]
  bool compute_voxel_fraction = false;
  VoxelOptions voxel;
  ForceChainOptions force_chains;
  ContactOptions contact;
};

struct PackingMetrics {
  std::size_t particles = 0;
  Region region;
  double wall_band = 0.0;            ///< band used, m
  double mean_diameter = 0.0;        ///< mean volume-equivalent diameter, m
  std::size_t particles_in_region = 0;
  /// Centroids the default band (2 mean diameters) would have kept; equals particles_in_region
  /// unless the band was narrowed or a region was given (then 0).
  std::size_t particles_in_default_region = 0;
  std::vector<std::string> notes;  ///< decisions taken (fallbacks), for the report
  int min_contacts_rattler = 4;

  PackingFractionResult packing_fraction;         ///< of the measurement region
  PackingFractionResult packing_fraction_domain;  ///< of domain_region()
  PackingFractionProfile profile;                 ///< phi(z) of the domain region

  ContactNetwork contacts;
  CoordinationResult coordination;  ///< at gap_tolerance, over the region
  std::vector<CoordinationSweepPoint> coordination_sweep;

  Rdf rdf;
  Rdf rdf_normalised;

  FabricTensor contact_fabric;
  FabricTensor orientation_fabric;

  std::optional<LocalPackingFraction> local_packing_fraction;
  std::vector<double> local_phi_histogram;  ///< probability density over [0, 1]

  std::optional<VoxelPackingFraction> voxel_packing_fraction;
  std::optional<ForceChains> force_chains;

  std::map<std::string, double> seconds;  ///< wall time per metric
};

/// Computes every metric. `forces` (optional) are the DEM contact forces for the force chains.
PackingMetrics compute_metrics(const Packing& packing, const MetricsOptions& options = {},
                               const std::vector<ContactForceRecord>* forces = nullptr);

/// The JSON form (keys documented in docs/metrics.md): packing_fraction, coordination_number
/// {mean, histogram, ...}, rdf {r, g}, fabric {contact_normal, orientation, anisotropy, ...},
/// local_packing_fraction {mean, std, per_particle, ...}, and more.
nlohmann::json to_json(const PackingMetrics& metrics, const Packing& packing);

nlohmann::json region_to_json(const Region& region);

}  // namespace grainpack
