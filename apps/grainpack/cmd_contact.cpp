// grainpack contact: evaluate the narrow phase on listed pairs (or every broad-phase candidate
// pair) of a packing file and write one CSV row per pair. This is how a user checks a
// configuration by hand, and how another tool's packing is checked.
#include "cli_util.hpp"
#include "commands.hpp"

#include "grainpack/geometry/contact.hpp"
#include "grainpack/geometry/neighbour_search.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace grainpack::cli {
namespace {

struct ContactArgs {
  std::string packing;
  std::string pairs;
  bool all_candidates = false;
  std::string method = "analytic";
  std::string periodic;
  int mesh_vertices = 1024;
  std::string output;
};

ContactMethod parse_method(const std::string& m) {
  if (m == "analytic") return ContactMethod::analytic;
  if (m == "libccd" || m == "libccd-gjk-epa") return ContactMethod::libccd_gjk_epa;
  if (m == "libccd-mpr") return ContactMethod::libccd_mpr;
  if (m == "fcl" || m == "fcl-mesh") return ContactMethod::fcl_mesh;
  if (m == "fcl-ellipsoid") return ContactMethod::fcl_ellipsoid;
  throw UsageError("--method: unknown method '" + m + "': expected analytic, libccd, libccd-mpr, fcl or fcl-ellipsoid");
}

Eigen::Vector3d parse_lengths(const std::string& text) {
  std::istringstream in(text);
  std::string field;
  std::vector<double> v;
  while (std::getline(in, field, ',')) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != field.size() || !std::isfinite(x) || x <= 0.0)
      throw UsageError("--periodic: '" + field + "' is not a positive length (expected Lx,Ly,Lz in metres)");
    v.push_back(x);
  }
  if (v.size() != 3) throw UsageError("--periodic: expected three lengths Lx,Ly,Lz, got '" + text + "'");
  return {v[0], v[1], v[2]};
}

std::int64_t parse_id(const std::string& s, const std::string& pair) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size()) throw UsageError("--pairs: expected i:j with integer ids, got '" + pair + "'");
  return v;
}

/// Minimum-image shift of j relative to i on the periodic axes of the domain.
Eigen::Vector3d minimum_image(const Domain& d, const Eigen::Vector3d& ci, const Eigen::Vector3d& cj) {
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  const Eigen::Vector3d len = d.lengths();
  for (int k = 0; k < 3; ++k)
    if (d.is_periodic(k) && len[k] > 0.0) shift[k] = -len[k] * std::round((cj[k] - ci[k]) / len[k]);
  return shift;
}

std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(17) << v;
  return o.str();
}

void run_contact(const ContactArgs& a) {
  if (a.pairs.empty() == !a.all_candidates)
    throw UsageError("give exactly one of --pairs i:j[,i:j...] and --all-candidates");
  const ContactMethod method = parse_method(a.method);
  require_mesh_resolution(a.mesh_vertices, "--mesh-vertices");
  nlohmann::json meta;
  Packing p = read_packing(a.packing, &meta);
  if (!a.periodic.empty()) {
    const Eigen::Vector3d len = parse_lengths(a.periodic);
    Domain d = Domain::periodic(len);
    // Keep the lower corner of a periodic domain from meta.json, if any.
    if (p.domain.kind == Domain::Kind::periodic_box) d.lower = p.domain.lower, d.upper = p.domain.lower + len;
    p.domain = d;
  }
  std::unordered_map<std::int64_t, std::uint32_t> index;
  for (std::size_t k = 0; k < p.size(); ++k) index.emplace(p.ids[k], static_cast<std::uint32_t>(k));

  std::vector<CandidatePair> pairs;
  if (!a.pairs.empty()) {
    std::istringstream in(a.pairs);
    std::string item;
    while (std::getline(in, item, ',')) {
      const auto colon = item.find(':');
      if (colon == std::string::npos || item.find(':', colon + 1) != std::string::npos)
        throw UsageError("--pairs: expected i:j, got '" + item + "'");
      const std::int64_t i = parse_id(item.substr(0, colon), item), j = parse_id(item.substr(colon + 1), item);
      if (i == j) throw UsageError("--pairs: a particle cannot be paired with itself ('" + item + "')");
      const auto ii = index.find(i), jj = index.find(j);
      if (ii == index.end() || jj == index.end())
        throw UsageError("--pairs: unknown particle id " + std::to_string(ii == index.end() ? i : j) + " in '" + item +
                         "' (the packing has " + std::to_string(p.size()) + " particles)");
      CandidatePair c;
      c.i = ii->second;
      c.j = jj->second;
      c.shift = minimum_image(p.domain, p.poses[c.i].position, p.poses[c.j].position);
      pairs.push_back(c);
    }
    if (pairs.empty()) throw UsageError("--pairs: no pair given");
  } else {
    std::vector<Eigen::Vector3d> centres(p.size());
    std::vector<double> radii(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      centres[k] = p.poses[k].position;
      radii[k] = p.shapes[k].bounding_radius();
    }
    auto search = make_cell_hierarchy_search();
    search->build(centres, radii, p.domain, 0.0);
    search->candidate_pairs(pairs);
  }

  ContactEngine engine;
  ContactOptions opt;
  opt.method = method;
  opt.fcl_mesh_vertices = a.mesh_vertices;
  std::ostringstream csv;
  csv << "# grainpack contact, method " << to_string(method) << ", packing " << a.packing << "\n";
  csv << "# penetration > 0: overlap depth (m); < 0: minus the distance; normal from i to j; witness j and the"
         " shift are for the periodic image of j nearest to i\n";
  csv << "i,j,penetration,nx,ny,nz,wi_x,wi_y,wi_z,wj_x,wj_y,wj_z,status,overlap,shift_x,shift_y,shift_z,iterations,"
         "residual\n";
  std::size_t overlaps = 0, not_ok = 0;
  double deepest = -std::numeric_limits<double>::infinity();
  for (const auto& c : pairs) {
    const Pose pj(p.poses[c.j].position + c.shift, p.poses[c.j].orientation);
    ContactResult r;
    try {
      r = engine.query(p.shapes[c.i], p.poses[c.i], p.shapes[c.j], pj, opt);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--method ") + a.method + ": " + e.what() + " (pair " + std::to_string(p.ids[c.i]) +
                       ":" + std::to_string(p.ids[c.j]) + ")");
    }
    overlaps += r.overlap ? 1 : 0;
    not_ok += r.status == ContactStatus::converged ? 0 : 1;
    deepest = std::max(deepest, r.penetration);
    csv << p.ids[c.i] << ',' << p.ids[c.j] << ',' << num(r.penetration) << ',' << num(r.normal.x()) << ','
        << num(r.normal.y()) << ',' << num(r.normal.z()) << ',' << num(r.witness_a.x()) << ','
        << num(r.witness_a.y()) << ',' << num(r.witness_a.z()) << ',' << num(r.witness_b.x()) << ','
        << num(r.witness_b.y()) << ',' << num(r.witness_b.z()) << ',' << to_string(r.status) << ','
        << (r.overlap ? 1 : 0) << ',' << num(c.shift.x()) << ',' << num(c.shift.y()) << ',' << num(c.shift.z())
        << ',' << r.iterations << ',' << num(r.residual) << '\n';
  }
  write_file_atomically(a.output, csv.str());
  std::cout << "wrote " << a.output << ": " << pairs.size() << " pairs (" << to_string(method) << "), " << overlaps
            << " overlapping, deepest penetration " << (pairs.empty() ? 0.0 : deepest) << " m, " << not_ok
            << " not converged/fallback/failed\n";
}

}  // namespace

void register_contact_command(CLI::App& app) {
  auto args = std::make_shared<ContactArgs>();
  CLI::App* cmd = app.add_subcommand(
      "contact", "Evaluate contacts (penetration, normal, witness points) of listed or candidate pairs of a packing");
  cmd->add_option("packing", args->packing, "packing.csv, or the directory holding packing.csv and meta.json")
      ->required();
  cmd->add_option("--pairs", args->pairs, "comma-separated pairs of particle ids i:j (the packing's id column)");
  cmd->add_flag("--all-candidates", args->all_candidates,
                "every pair whose bounding spheres overlap (the broad phase), instead of --pairs");
  cmd->add_option("--method", args->method, "analytic, libccd (GJK+EPA), libccd-mpr, fcl (meshes) or fcl-ellipsoid")
      ->capture_default_str();
  cmd->add_option("--periodic", args->periodic,
                  "periodic box lengths Lx,Ly,Lz in metres (minimum image; overrides meta.json's domain)");
  cmd->add_option("--mesh-vertices", args->mesh_vertices, "mesh vertices per particle for --method fcl (>= 12)")
      ->capture_default_str();
  cmd->add_option("--output", args->output, "output CSV, one row per pair")->required();
  cmd->callback([args] { run_contact(*args); });
}

}  // namespace grainpack::cli
