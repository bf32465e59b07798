// grainpack analyze: every metric of a packing file into DIR/metrics.json (+ CSV tables, force
// chains as .vtp, voxel fields as .vdb).
#include "commands.hpp"

#include "grainpack/geometry/packing_io.hpp"
#include "grainpack/metrics/metrics.hpp"

#include <nlohmann/json.hpp>

#include <charconv>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace grainpack::cli {
namespace {

struct AnalyzeArgs {
  std::string packing;
  std::string output;
  std::string periodic;
  std::string region;
  std::string contacts;
  double gap_tolerance = 1e-3;
  double wall_band = -1.0;
  int points_per_particle = 400;
  bool no_voronoi = false;
  bool vdb = false;
  double voxel_size = 0.0;
  int profile_bins = 40;
  int rdf_bins = 250;
};

std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& option) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double v = 0.0;
    const char* b = item.data();
    const char* e = item.data() + item.size();
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
      throw UsageError(option + ": '" + item + "' is not a number (expected " + std::to_string(count) +
                       " comma-separated numbers)");
    out.push_back(v);
  }
  if (out.size() != count)
    throw UsageError(option + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(out.size()));
  return out;
}

void write_text(const std::filesystem::path& file, const std::string& text) { write_file_atomically(file, text); }

void run_analyze(const AnalyzeArgs& a) {
  if (!a.periodic.empty() && !a.region.empty())
    throw UsageError("--periodic and --region exclude each other (a periodic box is its own region)");
  if (!(a.gap_tolerance > 0.0) || a.gap_tolerance > 0.1)
    throw UsageError("--gap-tolerance must be in (0, 0.1], got " + std::to_string(a.gap_tolerance));
  if (a.points_per_particle < 4) throw UsageError("--points-per-particle must be >= 4");
  if (a.profile_bins < 1 || a.rdf_bins < 1) throw UsageError("--profile-bins and --rdf-bins must be >= 1");

  nlohmann::json meta;
  Packing packing = read_packing(a.packing, &meta);
  if (packing.size() == 0) throw std::runtime_error(a.packing + ": the packing has no particles");
  if (!a.periodic.empty()) {
    const auto l = parse_numbers(a.periodic, 3, "--periodic");
    for (double v : l)
      if (!(v > 0.0)) throw UsageError("--periodic: box lengths must be > 0");
    packing.domain = Domain::periodic({l[0], l[1], l[2]});
  }
  MetricsOptions opt;
  if (!a.region.empty()) {
    const auto r = parse_numbers(a.region, 6, "--region");
    Region reg = Region::box({r[0], r[1], r[2]}, {r[3], r[4], r[5]});
    try {
      reg.validate();
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--region: ") + e.what());
    }
    opt.region = reg;
  }
  opt.gap_tolerance = a.gap_tolerance;
  opt.wall_band = a.wall_band;
  opt.voronoi.points_per_particle = a.points_per_particle;
  opt.compute_voronoi = !a.no_voronoi;
  opt.profile_bins = a.profile_bins;
  opt.rdf.bins = a.rdf_bins;
  opt.rdf_normalised.bins = a.rdf_bins;
  opt.voxel.voxel_size = a.voxel_size;
  opt.compute_voxel_fraction = a.vdb;
  if (opt.compute_voronoi && packing.domain.kind == Domain::Kind::unbounded) {
    std::cerr << "grainpack analyze: note: unbounded domain (no meta.json, no --periodic): local packing fraction "
                 "skipped\n";
    opt.compute_voronoi = false;
  }

  std::vector<ContactForceRecord> forces;
  if (!a.contacts.empty()) forces = read_contact_forces_csv(a.contacts);

  const PackingMetrics m = compute_metrics(packing, opt, a.contacts.empty() ? nullptr : &forces);

  const std::filesystem::path dir(a.output);
  std::filesystem::create_directories(dir);
  nlohmann::json j = to_json(m, packing);
  j["input"] = {{"packing", a.packing}, {"domain", domain_to_json(packing.domain)}};
  if (!a.contacts.empty()) j["input"]["contacts"] = a.contacts;
  if (meta.is_object()) {
    for (const char* k : {"method", "seed"})
      if (meta.contains(k)) j["input"][k] = meta[k];
  }
  if (m.force_chains) {
    write_force_chains_vtp(dir / "force_chains.vtp", packing, *m.force_chains);
    j["force_chains"]["file"] = "force_chains.vtp";
  }
  if (a.vdb) {
    const std::vector<double>* phi = m.local_packing_fraction ? &m.local_packing_fraction->local_phi : nullptr;
    write_voxel_fields(dir / "fields.vdb", packing, opt.voxel, phi);
    j["voxel_fields_file"] = "fields.vdb";
  }
  write_text(dir / "metrics.json", j.dump(1) + "\n");

  // CSV tables for plotting without a JSON parser.
  std::ostringstream rdf;
  rdf.precision(10);
  rdf << "r,g,x_normalised,g_normalised\n";
  for (std::size_t b = 0; b < m.rdf.r.size(); ++b) {
    rdf << m.rdf.r[b] << "," << m.rdf.g[b];
    if (b < m.rdf_normalised.r.size()) rdf << "," << m.rdf_normalised.r[b] << "," << m.rdf_normalised.g[b];
    rdf << "\n";
  }
  write_text(dir / "rdf.csv", rdf.str());
  std::ostringstream prof;
  prof.precision(10);
  prof << "z,phi\n";
  for (std::size_t b = 0; b < m.profile.z.size(); ++b) prof << m.profile.z[b] << "," << m.profile.phi[b] << "\n";
  write_text(dir / "profile.csv", prof.str());
  std::ostringstream cz;
  cz.precision(10);
  cz << "tolerance,mean,mean_without_rattlers,rattlers\n";
  for (const auto& s : m.coordination_sweep)
    cz << s.tolerance << "," << s.mean << "," << s.mean_without_rattlers << "," << s.rattlers << "\n";
  write_text(dir / "coordination.csv", cz.str());
  std::ostringstream pp;
  pp.precision(10);
  pp << "id,in_region,contacts,rattler,local_phi,cell_volume\n";
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const bool in = m.region.contains(packing.world_centroid(i));
    pp << packing.ids[i] << "," << int(in) << "," << m.coordination.per_particle[i] << ","
       << int(m.coordination.is_rattler[i]) << ",";
    if (m.local_packing_fraction)
      pp << m.local_packing_fraction->local_phi[i] << "," << m.local_packing_fraction->cell_volume[i];
    else
      pp << ",";
    pp << "\n";
  }
  write_text(dir / "particles.csv", pp.str());

  std::cout << "analyzed " << packing.size() << " particles: phi = " << m.packing_fraction.packing_fraction
            << ", Z = " << m.coordination.mean << " (without rattlers " << m.coordination.mean_without_rattlers
            << "), anisotropy = " << m.contact_fabric.anisotropy;
  if (m.local_packing_fraction) std::cout << ", local phi = " << m.local_packing_fraction->mean << " +- " << m.local_packing_fraction->std;
  std::cout << "\nwrote " << (dir / "metrics.json").string() << "\n";
}

}  // namespace

void register_analyze_command(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* sub = app.add_subcommand("analyze", "Compute every metric of a packing file into DIR/metrics.json");
  sub->add_option("packing", args->packing, "packing.csv (or its directory; meta.json beside it gives the domain)")
      ->required();
  sub->add_option("--output,-o", args->output, "output directory")->required();
  sub->add_option("--periodic", args->periodic, "treat as a periodic box [0,Lx)x[0,Ly)x[0,Lz): Lx,Ly,Lz (m)");
  sub->add_option("--region", args->region, "measurement box x0,y0,z0,x1,y1,z1 (m); default: central region");
  sub->add_option("--contacts", args->contacts, "DEM contacts.csv (i,j,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz) for force chains");
  sub->add_option("--gap-tolerance", args->gap_tolerance, "contact tolerance gap/(R_i+R_j) of the headline Z")->capture_default_str();
  sub->add_option("--wall-band", args->wall_band, "band excluded next to walls and bed top, m (<0: 2 mean diameters)")->capture_default_str();
  sub->add_option("--points-per-particle", args->points_per_particle, "set-Voronoi surface points per particle")->capture_default_str();
  sub->add_flag("--no-voronoi", args->no_voronoi, "skip the Voronoi local packing fraction");
  sub->add_flag("--vdb", args->vdb, "write DIR/fields.vdb (occupancy, local phi) and the voxel packing fraction");
  sub->add_option("--voxel-size", args->voxel_size, "voxel edge for --vdb, m (0: smallest semi-axis / 8)")->capture_default_str();
  sub->add_option("--profile-bins", args->profile_bins, "slabs of the phi(z) profile")->capture_default_str();
  sub->add_option("--rdf-bins", args->rdf_bins, "bins of g(r)")->capture_default_str();
  sub->callback([args] { run_analyze(*args); });
}

}  // namespace grainpack::cli
