// Strict reading of Monte Carlo scene files (docs/scenes-mc.md).
#include "grainpack/packing/mc_scene.hpp"

#include "grainpack/geometry/json_config.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <stdexcept>

namespace grainpack {

McScene default_mc_scene() {
  McScene s;
  s.name = "mc-default";
  s.assembly.shape_name = "sphere";
  s.assembly.count = 500;
  s.assembly.seed = 1;
  return s;
}

namespace {

template <class E>
E pick(JsonReader& r, const std::string& key, E fallback, std::initializer_list<std::pair<const char*, E>> table) {
  std::vector<std::string> names;
  std::string fallback_name;
  for (const auto& [n, v] : table) {
    names.emplace_back(n);
    if (v == fallback) fallback_name = n;
  }
  const std::string got = r.string(key, fallback_name, names);
  for (const auto& [n, v] : table)
    if (got == n) return v;
  return fallback;
}

}  // namespace

McScene mc_scene_from_json(const nlohmann::json& j, const std::string& source,
                           const std::filesystem::path& base_directory) {
  if (!j.is_object()) throw ConfigError(source + ": a scene must be a JSON object");
  JsonReader r(j, source);
  McScene s = default_mc_scene();
  s.name = r.string("name", s.name);
  if (r.has("assembly") && r.has("assembly_file"))
    throw ConfigError(r.where("assembly_file") + ": give either 'assembly' or 'assembly_file', not both");
  if (r.has("assembly")) {
    const nlohmann::json* a = r.raw("assembly");
    try {
      s.assembly = assembly_spec_from_json(*a, source + ": key assembly");
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }
  if (r.has("assembly_file")) {
    std::filesystem::path p = r.string("assembly_file", "");
    if (p.is_relative() && !base_directory.empty()) p = base_directory / p;
    s.assembly_file = p;
  }
  if (auto m = r.optional_object("mc")) {
    McOptions& o = s.options;
    o.seed = static_cast<std::uint64_t>(m->integer("seed", static_cast<std::int64_t>(o.seed), 0, INT64_MAX));
    o.threads = static_cast<int>(m->integer("threads", o.threads, 0, 1024));
    o.phi0 = m->number("phi0", o.phi0, 0.05, 1.0);
    o.boundary = pick(*m, "boundary", o.boundary,
                      {{"periodic", McBoundary::periodic}, {"container", McBoundary::container}});
    o.tolerance = m->number("tolerance", o.tolerance, 1e-12, 0.5);
    o.max_sweeps = m->integer("max_sweeps", o.max_sweeps, 0, INT64_MAX);
    o.max_seconds = m->number("max_seconds", o.max_seconds, 0.0, 1e9);
    o.mass_split = pick(*m, "mass_split", o.mass_split,
                        {{"spec", McMassSplit::spec}, {"centre_of_mass", McMassSplit::centre_of_mass}});
    o.combine = pick(*m, "combine", o.combine, {{"sum", McCombine::sum}, {"average", McCombine::average}});
    o.rotation = pick(*m, "rotation", o.rotation,
                      {{"as_written", McRotation::as_written},
                       {"normalised", McRotation::normalised},
                       {"none", McRotation::none}});
    o.relaxation = m->number("relaxation", o.relaxation, 1e-6, 1.0);
    if (auto g = m->optional_object("growth")) {
      o.growth_rate = g->number("rate", o.growth_rate, 1e-6, 10.0);
      o.growth_window = static_cast<int>(g->integer("window", o.growth_window, 1, 100000));
      o.growth_stall_fraction = g->number("stall_fraction", o.growth_stall_fraction, 0.0, 1.0);
      g->finish();
    }
    o.verlet_margin = m->number("verlet_margin", o.verlet_margin, 1e-3, 2.0);
    o.contact_tolerance = m->number("contact_tolerance", o.contact_tolerance, 1e-15, 1e-3);
    o.warm_start = m->boolean("warm_start", o.warm_start);
    o.progress_interval = m->number("progress_interval", o.progress_interval, 0.0, 1e6);
    m->finish();
  }
  r.finish();
  if (!s.assembly_file) {
    try {
      s.assembly.validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(source + ": key 'assembly': " + e.what());
    }
  }
  return s;
}

McScene read_mc_scene(const std::filesystem::path& file) {
  const nlohmann::json j = read_json_file(file);
  return mc_scene_from_json(j, file.string(), file.parent_path());
}

nlohmann::json mc_options_to_json(const McOptions& o) {
  return {{"seed", o.seed},
          {"threads", o.threads},
          {"phi0", o.phi0},
          {"boundary", to_string(o.boundary)},
          {"tolerance", o.tolerance},
          {"max_sweeps", o.max_sweeps},
          {"max_seconds", o.max_seconds},
          {"mass_split", to_string(o.mass_split)},
          {"combine", to_string(o.combine)},
          {"rotation", to_string(o.rotation)},
          {"relaxation", o.relaxation},
          {"growth", {{"rate", o.growth_rate}, {"window", o.growth_window}, {"stall_fraction", o.growth_stall_fraction}}},
          {"verlet_margin", o.verlet_margin},
          {"contact_tolerance", o.contact_tolerance},
          {"warm_start", o.warm_start},
          {"progress_interval", o.progress_interval}};
}

nlohmann::json mc_scene_to_json(const McScene& s) {
  nlohmann::json j = {{"name", s.name}, {"mc", mc_options_to_json(s.options)}};
  if (s.assembly_file)
    j["assembly_file"] = s.assembly_file->string();
  else
    j["assembly"] = assembly_spec_to_json(s.assembly);
  return j;
}

Packing load_mc_assembly(const McScene& scene) {
  if (scene.assembly_file) return read_packing(*scene.assembly_file);
  return make_assembly(scene.assembly);
}

}  // namespace grainpack
