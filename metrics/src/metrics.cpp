#include "grainpack/metrics/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace grainpack {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

nlohmann::json matrix_json(const Eigen::Matrix3d& m) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) j.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return j;
}

nlohmann::json fabric_json(const FabricTensor& f) {
  nlohmann::json j;
  j["tensor"] = matrix_json(f.tensor);
  j["deviator"] = matrix_json(f.deviator);
  j["anisotropy"] = f.anisotropy;
  j["eigenvalues"] = {f.eigenvalues[0], f.eigenvalues[1], f.eigenvalues[2]};
  const Eigen::Vector3d major = f.eigenvectors.col(2);
  j["major_eigenvector"] = {major[0], major[1], major[2]};
  j["major_axis_tilt_deg"] = f.major_axis_tilt * 180.0 / M_PI;
  j["count"] = f.count;
  return j;
}

nlohmann::json pf_json(const PackingFractionResult& p) {
  return {{"value", p.packing_fraction},       {"solid_volume", p.solid_volume},
          {"region_volume", p.region_volume},  {"particles_inside", p.particles_inside},
          {"particles_cut", p.particles_cut},  {"error_bound", p.error_bound}};
}

}  // namespace

nlohmann::json region_to_json(const Region& r) {
  nlohmann::json j;
  j["kind"] = r.kind == Region::Kind::box ? "box" : "cylinder";
  j["lower"] = {r.lower.x(), r.lower.y(), r.lower.z()};
  j["upper"] = {r.upper.x(), r.upper.y(), r.upper.z()};
  if (r.kind == Region::Kind::cylinder) {
    j["axis"] = {r.axis_x, r.axis_y};
    j["radius"] = r.radius;
  }
  j["volume"] = r.volume();
  return j;
}

PackingMetrics compute_metrics(const Packing& packing, const MetricsOptions& options,
                               const std::vector<ContactForceRecord>* forces) {
  const std::size_t n = packing.size();
  if (n == 0) throw std::invalid_argument("compute_metrics: empty packing");
  PackingMetrics m;
  m.particles = n;
  m.min_contacts_rattler = options.min_contacts_rattler;
  double mean_d = 0.0;
  for (const auto& s : packing.shapes) mean_d += 2.0 * s.equivalent_radius() / double(n);

  // --- region -------------------------------------------------------------------------------
  m.mean_diameter = mean_d;
  // Centroids wrapped into the periodic box on periodic axes: a poly-ellipsoid's position (its
  // geometric centre) is kept in the box, but its centroid can lie just outside, and such a
  // particle must still count as inside the periodic box.
  std::vector<Eigen::Vector3d> centroid(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d x = packing.world_centroid(i);
    const Domain& d = packing.domain;
    for (int a = 0; a < 3; ++a)
      if (d.is_periodic(a)) {
        const double L = d.upper[a] - d.lower[a];
        x[a] -= L * std::floor((x[a] - d.lower[a]) / L);
      }
    centroid[i] = x;
  }
  const auto count_in = [&](const Region& r) {
    std::size_t c = 0;
    for (std::size_t i = 0; i < n; ++i) c += r.contains(centroid[i]);
    return c;
  };
  if (options.region) {
    m.region = *options.region;
    m.region.validate();
  } else if (options.wall_band >= 0.0) {
    m.wall_band = options.wall_band;
    m.region = central_region(packing, m.wall_band);
  } else {
    const bool walls = packing.domain.kind == Domain::Kind::box_container ||
                       packing.domain.kind == Domain::Kind::cylinder_container;
    const double band0 = walls ? 2.0 * mean_d : 0.0;
    const std::size_t wanted = std::min(options.min_region_particles, n);
    // Widest band in steps of band0 / 8 that leaves a region holding `wanted` centroids; the band
    // 0 (the whole bed) always qualifies, since every centroid lies inside its own bed.
    constexpr int steps = 8;
    for (int k = steps; k >= 0; --k) {
      const double band = band0 * k / steps;
      Region r;
      try {
        r = central_region(packing, band);
      } catch (const std::invalid_argument&) {
        continue;  // the band leaves nothing: narrower
      }
      const std::size_t c = count_in(r);
      if (k == steps) m.particles_in_default_region = c;
      if (c >= wanted || k == 0) {
        m.wall_band = band;
        m.region = r;
        break;
      }
    }
    if (walls && m.wall_band < band0) {
      char note[400];
      std::snprintf(note, sizeof note,
                    "the default wall band of 2 mean diameters leaves %zu particles in the central region "
                    "(fewer than %zu); band narrowed to %.3g mean diameters (%zu particles): the region includes "
                    "wall- and surface-ordered layers, whose lower packing fraction biases phi low",
                    m.particles_in_default_region, wanted, m.wall_band / mean_d, count_in(m.region));
      m.notes.emplace_back(note);
    }
  }
  std::vector<bool> mask(n);
  for (std::size_t i = 0; i < n; ++i) {
    mask[i] = m.region.contains(centroid[i]);
    m.particles_in_region += mask[i];
  }
  if (m.particles_in_region == 0) {
    m.notes.push_back("no centroid in the measurement region: statistics over all particles");
    mask.assign(n, true);
    m.particles_in_region = n;
  }

  // --- packing fraction -----------------------------------------------------------------------
  auto t0 = Clock::now();
  m.packing_fraction = packing_fraction(packing, m.region, options.packing_fraction);
  const Region whole = domain_region(packing);
  m.packing_fraction_domain = packing_fraction(packing, whole, options.packing_fraction);
  m.profile = packing_fraction_profile(packing, whole, options.profile_bins, options.packing_fraction);
  m.seconds["packing_fraction"] = since(t0);

  // --- contacts and coordination --------------------------------------------------------------
  t0 = Clock::now();
  ContactNetworkOptions copt;
  copt.contact = options.contact;
  copt.max_relative_gap = options.gap_tolerance;
  for (double t : options.gap_tolerances) copt.max_relative_gap = std::max(copt.max_relative_gap, t);
  m.contacts = find_contacts(packing, copt);
  m.coordination = coordination_number(m.contacts, options.gap_tolerance, options.min_contacts_rattler, &mask);
  m.coordination_sweep =
      coordination_vs_tolerance(m.contacts, options.gap_tolerances, options.min_contacts_rattler, &mask);
  m.seconds["contacts"] = since(t0);

  // --- RDF ------------------------------------------------------------------------------------
  t0 = Clock::now();
  RdfOptions ro = options.rdf, rn = options.rdf_normalised;
  rn.normalise_by_radii = true;
  if (!ro.region) ro.region = whole;
  if (!rn.region) rn.region = whole;
  // Thin beds (a few diameters deep) hold no particle whose whole shell of the default range lies
  // inside the bed. Each g(r) then falls back to shorter ranges on its own: the plain one to 2 and
  // 1.5 mean diameters, the normalised one (whose cut-off is x_max times the largest pair sum) to 2,
  // 1.5 and finally the widest range that fits the bed, if that still holds the contact peak at 1.
  double thickness = std::numeric_limits<double>::infinity();
  {
    const Region box = whole.bounding_box();
    for (int a = 0; a < 3; ++a)
      if (!packing.domain.is_periodic(a)) thickness = std::min(thickness, box.upper[a] - box.lower[a]);
  }
  double r_big = 0.0;
  for (const auto& s : packing.shapes) r_big = std::max(r_big, s.equivalent_radius());
  const auto with_fallback = [&](RdfOptions o, std::vector<double> ranges, const char* name) -> Rdf {
    ranges.insert(ranges.begin(), o.r_max);
    std::string first_error;
    for (std::size_t k = 0; k < ranges.size(); ++k) {
      o.r_max = ranges[k];
      try {
        Rdf r = radial_distribution(packing, o);
        if (k > 0)
          m.notes.push_back(std::string(name) + ": " + first_error + "; computed with r_max = " +
                            std::to_string(r.r_max) + (o.normalise_by_radii ? " (units of R_i + R_j)" : " m"));
        return r;
      } catch (const std::invalid_argument& e) {
        if (first_error.empty()) first_error = e.what();
      }
    }
    m.notes.push_back(std::string(name) + ": " + first_error + "; not computed (the packing is too thin)");
    return Rdf{};
  };
  std::vector<double> normalised_ranges = {2.0, 1.5};
  const double x_fit = 0.95 * thickness / (4.0 * std::max(r_big, 1e-300));  // 2 cut-offs across the bed
  if (std::isfinite(x_fit) && x_fit >= 1.05 && x_fit < 1.5) normalised_ranges.push_back(x_fit);
  m.rdf = with_fallback(ro, {2.0 * mean_d, 1.5 * mean_d}, "g(r)");
  m.rdf_normalised = with_fallback(rn, normalised_ranges, "g(r / (R_i + R_j))");
  m.seconds["rdf"] = since(t0);

  // --- fabric ---------------------------------------------------------------------------------
  t0 = Clock::now();
  m.contact_fabric = contact_normal_fabric(m.contacts, options.gap_tolerance, &mask);
  m.orientation_fabric = orientation_fabric(packing, &mask);
  m.seconds["fabric"] = since(t0);

  // --- Voronoi local packing fraction ---------------------------------------------------------
  if (options.compute_voronoi && packing.domain.kind != Domain::Kind::unbounded) {
    t0 = Clock::now();
    m.local_packing_fraction = local_packing_fraction(packing, options.voronoi, &mask);
    m.local_phi_histogram.assign(std::max(1, options.local_phi_bins), 0.0);
    const int nb = int(m.local_phi_histogram.size());
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!mask[i] || !(m.local_packing_fraction->cell_volume[i] > 0.0)) continue;
      const double phi = m.local_packing_fraction->local_phi[i];
      ++m.local_phi_histogram[std::clamp(int(phi * nb), 0, nb - 1)];
      ++count;
    }
    for (auto& h : m.local_phi_histogram) h = count ? h * nb / double(count) : 0.0;
    m.seconds["local_packing_fraction"] = since(t0);
  } else if (options.compute_voronoi) {
    m.notes.push_back("local packing fraction skipped: unbounded domain (no walls, not periodic)");
  }

  if (options.compute_voxel_fraction) {
    t0 = Clock::now();
    m.voxel_packing_fraction = voxel_packing_fraction(packing, m.region, options.voxel);
    m.seconds["voxel_packing_fraction"] = since(t0);
  }

  if (forces) {
    t0 = Clock::now();
    m.force_chains = find_force_chains(packing, *forces, options.force_chains);
    m.seconds["force_chains"] = since(t0);
  }
  return m;
}

nlohmann::json to_json(const PackingMetrics& m, const Packing& packing) {
  nlohmann::json j;
  j["particles"] = m.particles;
  j["region"] = region_to_json(m.region);
  j["wall_band"] = m.wall_band;
  j["mean_diameter"] = m.mean_diameter;
  j["wall_band_diameters"] = m.mean_diameter > 0.0 ? m.wall_band / m.mean_diameter : 0.0;
  j["particles_in_region"] = m.particles_in_region;
  j["particles_in_default_region"] = m.particles_in_default_region;
  j["notes"] = m.notes;

  j["packing_fraction"] = m.packing_fraction.packing_fraction;
  j["packing_fraction_detail"] = {{"region", pf_json(m.packing_fraction)}, {"domain", pf_json(m.packing_fraction_domain)}};
  j["packing_fraction_profile"] = {{"z", m.profile.z}, {"phi", m.profile.phi}, {"bin_height", m.profile.bin_height}};

  nlohmann::json cn;
  cn["tolerance"] = m.coordination.tolerance;
  cn["tolerance_definition"] = "gap / (R_i + R_j), R volume-equivalent radius";
  cn["mean"] = m.coordination.mean;
  cn["histogram"] = m.coordination.histogram;
  cn["mean_without_rattlers"] = m.coordination.mean_without_rattlers;
  cn["rattlers"] = m.coordination.rattlers;
  cn["rattler_rule"] = "recursive removal of particles with < " + std::to_string(m.min_contacts_rattler) + " contacts (walls count)";
  cn["mean_wall_contacts"] = m.coordination.mean_wall_contacts;
  nlohmann::json sweep = nlohmann::json::array();
  for (const auto& s : m.coordination_sweep)
    sweep.push_back({{"tolerance", s.tolerance}, {"mean", s.mean}, {"mean_without_rattlers", s.mean_without_rattlers},
                     {"rattlers", s.rattlers}});
  cn["vs_tolerance"] = sweep;
  cn["narrow_phase"] = {{"candidate_pairs", m.contacts.candidate_pairs},
                        {"queries", m.contacts.counters.queries},
                        {"fallbacks", m.contacts.counters.fallbacks},
                        {"not_converged", m.contacts.counters.not_converged},
                        {"failures", m.contacts.counters.failures}};
  j["coordination_number"] = cn;

  j["rdf"] = {{"r", m.rdf.r}, {"g", m.rdf.g}, {"r_max", m.rdf.r_max}, {"reference_particles", m.rdf.reference_particles},
              {"number_density", m.rdf.number_density}, {"units", "m"}};
  j["rdf_normalised"] = {{"x", m.rdf_normalised.r}, {"g", m.rdf_normalised.g}, {"x_max", m.rdf_normalised.r_max},
                         {"units", "r / (R_i + R_j)"}};

  nlohmann::json fab;
  fab["contact_normal"] = matrix_json(m.contact_fabric.tensor);
  fab["orientation"] = matrix_json(m.orientation_fabric.tensor);
  fab["anisotropy"] = m.contact_fabric.anisotropy;
  fab["orientation_anisotropy"] = m.orientation_fabric.anisotropy;
  // The 99 % quantile of a for as many independent isotropic vectors (fabric.hpp): an isotropic
  // packing's a should stay below it (docs/metrics.md "Fabric noise").
  if (m.contact_fabric.count > 0)
    fab["anisotropy_noise_p99"] = isotropic_anisotropy_quantile(m.contact_fabric.count, 0.99);
  if (m.orientation_fabric.count > 0)
    fab["orientation_anisotropy_noise_p99"] = isotropic_anisotropy_quantile(m.orientation_fabric.count, 0.99);
  fab["contact_normal_detail"] = fabric_json(m.contact_fabric);
  fab["orientation_detail"] = fabric_json(m.orientation_fabric);
  j["fabric"] = fab;

  if (m.local_packing_fraction) {
    const auto& l = *m.local_packing_fraction;
    nlohmann::json lj;
    lj["mean"] = l.mean;
    lj["std"] = l.std;
    lj["global"] = l.global_phi;
    lj["per_particle"] = l.local_phi;
    lj["cell_volume"] = l.cell_volume;
    lj["histogram"] = {{"bins", m.local_phi_histogram.size()}, {"density", m.local_phi_histogram}};
    lj["method"] = l.method;
    lj["points_per_particle"] = l.points_per_particle;
    lj["points"] = l.points;
    lj["hidden"] = l.hidden;
    lj["total_cell_volume"] = l.total_cell_volume;
    lj["tessellated_volume"] = l.tessellated_volume;
    j["local_packing_fraction"] = lj;
  } else {
    j["local_packing_fraction"] = nullptr;
  }
  if (m.voxel_packing_fraction)
    j["voxel_packing_fraction"] = {{"value", m.voxel_packing_fraction->packing_fraction},
                                   {"voxel_size", m.voxel_packing_fraction->voxel_size},
                                   {"active_voxels", m.voxel_packing_fraction->active_voxels}};
  if (m.force_chains) {
    const auto& f = *m.force_chains;
    j["force_chains"] = {{"count", f.chains.size()},
                         {"particles_in_chains", f.particles_in_chains},
                         {"fraction_in_chains", f.fraction_in_chains},
                         {"mean_length", f.mean_chain_length},
                         {"max_length", f.max_chain_length},
                         {"length_histogram", f.length_histogram},
                         {"mean_compressive_stress", f.mean_compressive_stress},
                         {"unmatched_contacts", f.unmatched_contacts}};
  }
  j["seconds"] = m.seconds;
  (void)packing;
  return j;
}

}  // namespace grainpack
