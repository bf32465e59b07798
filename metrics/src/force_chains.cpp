#include "grainpack/metrics/force_chains.hpp"

#include "grainpack/geometry/packing_io.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>

namespace grainpack {
namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (ch != '\r' && ch != ' ' && ch != '\t') {
      cur.push_back(ch);
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

std::vector<ContactForceRecord> read_contact_forces_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ContactForceFileError(file.string() + ": cannot open contact file");
  const std::vector<std::string> required{"i", "j", "px", "py", "pz", "nx", "ny", "nz", "fn", "ftx", "fty", "ftz"};
  // The same columns under the names `grainpack pack dem` writes (dem/contacts_io.hpp).
  const std::vector<std::string> dem_names{"id_a", "id_b", "x", "y", "z", "nx", "ny", "nz",
                                           "normal_force", "ft_x", "ft_y", "ft_z"};
  std::vector<int> col(required.size(), -1);
  std::string line;
  std::size_t line_no = 0;
  bool have_header = false;
  std::vector<ContactForceRecord> out;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto fields = split_csv(line);
    const std::string where = file.string() + ":" + std::to_string(line_no) + ": ";
    if (!have_header) {
      for (std::size_t k = 0; k < required.size(); ++k) {
        auto it = std::find(fields.begin(), fields.end(), required[k]);
        if (it == fields.end()) it = std::find(fields.begin(), fields.end(), dem_names[k]);
        if (it == fields.end())
          throw ContactForceFileError(where + "header lacks column '" + required[k] + "' (or '" + dem_names[k] + "')");
        col[k] = int(it - fields.begin());
      }
      have_header = true;
      continue;
    }
    double v[12];
    for (std::size_t k = 0; k < required.size(); ++k) {
      if (col[k] >= int(fields.size()))
        throw ContactForceFileError(where + "missing value for column '" + required[k] + "'");
      const std::string& f = fields[col[k]];
      const char* b = f.data();
      const char* e = f.data() + f.size();
      auto res = std::from_chars(b, e, v[k]);
      if (res.ec != std::errc() || res.ptr != e || !std::isfinite(v[k]))
        throw ContactForceFileError(where + "column '" + required[k] + "': '" + f + "' is not a finite number");
    }
    ContactForceRecord c;
    if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
      throw ContactForceFileError(where + "particle ids i, j must be integers");
    c.i = static_cast<std::int64_t>(v[0]);
    c.j = static_cast<std::int64_t>(v[1]);
    c.point = {v[2], v[3], v[4]};
    c.normal = {v[5], v[6], v[7]};
    const double len = c.normal.norm();
    // Written with >= 6 significant digits: a unit vector is unit to ~1e-5.
    if (std::abs(len - 1.0) > 1e-4)
      throw ContactForceFileError(where + "normal (nx,ny,nz) has length " + std::to_string(len) + ", expected 1");
    c.normal /= len;
    c.normal_force = v[8];
    c.tangential_force = {v[9], v[10], v[11]};
    out.push_back(c);
  }
  if (!have_header) throw ContactForceFileError(file.string() + ": no header line (i,j,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz)");
  return out;
}

ForceChains find_force_chains(const Packing& packing, const std::vector<ContactForceRecord>& contacts,
                              const ForceChainOptions& options) {
  if (!(options.alignment_angle > 0.0)) throw std::invalid_argument("force chains: alignment_angle must be > 0");
  const std::size_t n = packing.size();
  std::unordered_map<std::int64_t, std::uint32_t> index;
  index.reserve(n);
  for (std::size_t k = 0; k < n; ++k) index.emplace(packing.ids[k], static_cast<std::uint32_t>(k));

  ForceChains fc;
  fc.particle_stress.assign(n, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> centroid(n);
  for (std::size_t k = 0; k < n; ++k) centroid[k] = packing.world_centroid(k);
  // Love-Weber: sigma = (1/V) sum f (x) r, with f the force on the particle.
  struct Link {
    std::uint32_t a, b;
  };
  // Lever arms in periodic packings: the minimum image of contact point - centroid.
  auto lever = [&](const Eigen::Vector3d& point, std::uint32_t k) {
    Eigen::Vector3d r = point - centroid[k];
    for (int ax = 0; ax < 3; ++ax)
      if (packing.domain.is_periodic(ax)) {
        const double L = packing.domain.lengths()[ax];
        r[ax] -= L * std::round(r[ax] / L);
      }
    return r;
  };
  std::vector<Link> particle_contacts;
  for (const auto& c : contacts) {
    auto it = index.find(c.i);
    if (it == index.end()) {
      ++fc.unmatched_contacts;
      continue;
    }
    const std::uint32_t a = it->second;
    const Eigen::Vector3d f_on_j = c.normal_force * c.normal + c.tangential_force;
    fc.particle_stress[a] += (-f_on_j) * lever(c.point, a).transpose();
    if (c.j >= 0) {
      auto jt = index.find(c.j);
      if (jt == index.end()) {
        ++fc.unmatched_contacts;
        continue;
      }
      const std::uint32_t b = jt->second;
      fc.particle_stress[b] += f_on_j * lever(c.point, b).transpose();
      particle_contacts.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  fc.compressive_stress.assign(n, 0.0);
  fc.compressive_direction.assign(n, Eigen::Vector3d::UnitZ());
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Matrix3d s = fc.particle_stress[k] / packing.shapes[k].volume();
    s = 0.5 * (s + s.transpose());
    fc.particle_stress[k] = s;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s);
    // Tension positive: the most compressive principal stress is the smallest eigenvalue.
    fc.compressive_stress[k] = std::max(0.0, -es.eigenvalues()[0]);
    fc.compressive_direction[k] = es.eigenvectors().col(0);
    sum += fc.compressive_stress[k];
  }
  fc.mean_compressive_stress = n ? sum / double(n) : 0.0;
  fc.is_candidate.assign(n, false);
  for (std::size_t k = 0; k < n; ++k) fc.is_candidate[k] = fc.compressive_stress[k] > fc.mean_compressive_stress;

  // Links: both ends candidates, each one's compressive direction within alpha of the branch vector.
  std::sort(particle_contacts.begin(), particle_contacts.end(),
            [](const Link& x, const Link& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  particle_contacts.erase(std::unique(particle_contacts.begin(), particle_contacts.end(),
                                      [](const Link& x, const Link& y) { return x.a == y.a && x.b == y.b; }),
                          particle_contacts.end());
  const double cos_alpha = std::cos(options.alignment_angle);
  std::vector<std::vector<std::uint32_t>> adj(n);
  std::vector<Link> links;
  for (const auto& l : particle_contacts) {
    if (!fc.is_candidate[l.a] || !fc.is_candidate[l.b]) continue;
    Eigen::Vector3d branch = centroid[l.b] - centroid[l.a];
    // Periodic packings: the minimum image of the branch vector.
    for (int ax = 0; ax < 3; ++ax)
      if (packing.domain.is_periodic(ax)) {
        const double L = packing.domain.lengths()[ax];
        branch[ax] -= L * std::round(branch[ax] / L);
      }
    const double len = branch.norm();
    if (!(len > 0.0)) continue;
    branch /= len;
    if (std::abs(branch.dot(fc.compressive_direction[l.a])) < cos_alpha) continue;
    if (std::abs(branch.dot(fc.compressive_direction[l.b])) < cos_alpha) continue;
    adj[l.a].push_back(l.b);
    adj[l.b].push_back(l.a);
    links.push_back(l);
  }
  // Connected components of the link graph (iterative traversal, deterministic order).
  fc.chain_of.assign(n, -1);
  std::vector<int> comp(n, -1);
  std::vector<std::vector<std::uint32_t>> comps;
  std::vector<std::uint32_t> stack;
  for (std::size_t s = 0; s < n; ++s) {
    if (comp[s] >= 0 || adj[s].empty()) continue;
    const int id = int(comps.size());
    comps.emplace_back();
    stack.assign(1, static_cast<std::uint32_t>(s));
    comp[s] = id;
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      comps[id].push_back(v);
      for (std::uint32_t w : adj[v])
        if (comp[w] < 0) {
          comp[w] = id;
          stack.push_back(w);
        }
    }
  }
  std::vector<int> chain_id(comps.size(), -1);
  for (std::size_t c = 0; c < comps.size(); ++c) {
    if (comps[c].size() < options.min_particles) continue;
    chain_id[c] = int(fc.chains.size());
    std::sort(comps[c].begin(), comps[c].end());
    for (auto v : comps[c]) fc.chain_of[v] = chain_id[c];
    fc.chains.push_back(comps[c]);
  }
  fc.chain_links.resize(fc.chains.size());
  for (const auto& l : links) {
    const int c = chain_id[comp[l.a]];
    if (c >= 0) fc.chain_links[c].emplace_back(l.a, l.b);
  }
  for (const auto& ch : fc.chains) {
    fc.particles_in_chains += ch.size();
    fc.max_chain_length = std::max(fc.max_chain_length, ch.size());
  }
  fc.fraction_in_chains = n ? double(fc.particles_in_chains) / double(n) : 0.0;
  fc.mean_chain_length = fc.chains.empty() ? 0.0 : double(fc.particles_in_chains) / double(fc.chains.size());
  fc.length_histogram.assign(fc.max_chain_length + 1, 0);
  for (const auto& ch : fc.chains) ++fc.length_histogram[ch.size()];
  return fc;
}

void write_force_chains_vtp(const std::filesystem::path& file, const Packing& packing, const ForceChains& chains) {
  // Points: every chain particle once; lines: one per link.
  std::vector<std::uint32_t> particles;
  for (const auto& ch : chains.chains) particles.insert(particles.end(), ch.begin(), ch.end());
  std::unordered_map<std::uint32_t, std::size_t> slot;
  for (std::size_t k = 0; k < particles.size(); ++k) slot.emplace(particles[k], k);
  std::size_t n_lines = 0;
  for (const auto& l : chains.chain_links) n_lines += l.size();
  std::ostringstream s;
  s.precision(17);
  s << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "  <!-- grainpack force chains (Peters et al. 2005): one line per chain link -->\n"
    << "  <PolyData>\n"
    << "    <Piece NumberOfPoints=\"" << particles.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << n_lines
    << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (auto p : particles) {
    const Eigen::Vector3d c = packing.world_centroid(p);
    s << "          " << c.x() << " " << c.y() << " " << c.z() << "\n";
  }
  s << "        </DataArray>\n      </Points>\n      <PointData Scalars=\"compressive_stress\">\n"
    << "        <DataArray type=\"Float64\" Name=\"compressive_stress\" format=\"ascii\">\n";
  for (auto p : particles) s << "          " << chains.compressive_stress[p] << "\n";
  s << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"particle_id\" format=\"ascii\">\n";
  for (auto p : particles) s << "          " << packing.ids[p] << "\n";
  s << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"chain_id\" format=\"ascii\">\n";
  for (auto p : particles) s << "          " << chains.chain_of[p] << "\n";
  s << "        </DataArray>\n      </PointData>\n      <CellData Scalars=\"chain_id\">\n"
    << "        <DataArray type=\"Int32\" Name=\"chain_id\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < chains.chain_links.size(); ++c)
    for (std::size_t k = 0; k < chains.chain_links[c].size(); ++k) s << "          " << c << "\n";
  s << "        </DataArray>\n      </CellData>\n      <Lines>\n"
    << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& l : chains.chain_links)
    for (const auto& [a, b] : l) s << "          " << slot.at(a) << " " << slot.at(b) << "\n";
  s << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 1; k <= n_lines; ++k) s << "          " << 2 * k << "\n";
  s << "        </DataArray>\n      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  write_file_atomically(file, s.str());
}

}  // namespace grainpack
