// The MC-vs-DEM study: configuration and the runs. The report is in study_report.cpp.
#include "study.hpp"

#include "grainpack/dem/contacts_io.hpp"
#include "grainpack/dem/rest.hpp"
#include "grainpack/dem/simulation.hpp"
#include "grainpack/geometry/assembly.hpp"
#include "grainpack/geometry/json_config.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>

namespace grainpack::study {
namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
// Process CPU time (all threads) since c0, s: on a shared machine wall time alone overstates cost.
double cpu_seconds_since(std::clock_t c0) { return double(std::clock() - c0) / CLOCKS_PER_SEC; }

std::string hyphens_to_underscores(std::string v) {
  std::replace(v.begin(), v.end(), '-', '_');
  return v;
}
// The names are those of to_string (packing/mc.hpp), after hyphens_to_underscores.
McMassSplit parse_mass_split(const std::string& s) {
  return s == "centre_of_mass" ? McMassSplit::centre_of_mass : McMassSplit::spec;
}
McCombine parse_combine(const std::string& s) { return s == "average" ? McCombine::average : McCombine::sum; }
McRotation parse_rotation(const std::string& s) {
  if (s == "normalised") return McRotation::normalised;
  if (s == "none") return McRotation::none;
  return McRotation::as_written;
}

// "sphere" or a preset alias -> the preset; six numbers -> ratios.
AssemblySpec assembly_spec(const StudyConfig& config, const std::string& shape) {
  AssemblySpec spec;
  spec.shape_ratios = parse_shape_ratios(shape);
  spec.shape_name = shape.find(',') == std::string::npos ? shape_preset(shape).name : "custom";
  spec.count = config.count;
  spec.sizes = config.sizes;
  spec.seed = config.seed;
  return spec;
}

std::vector<ContactForceRecord> contact_forces(const std::vector<ContactRecord>& records) {
  std::vector<ContactForceRecord> forces;
  forces.reserve(records.size());
  for (const auto& c : records) {
    ContactForceRecord f;
    f.i = c.id_a;
    f.j = c.id_b;
    f.point = c.point;
    f.normal = c.normal;
    f.normal_force = c.normal_force;
    f.tangential_force = c.tangential_force;
    forces.push_back(f);
  }
  return forces;
}


// Rattler rule per generator. MC packings are frictionless: a grain needs d + 1 = 4 contacts to be
// held (isostatic counting, ALGORITHMS §6.1). DEM beds are frictional: grains rest stably on 2-3
// contacts inside their friction cones (18 % of the central region of a 2000-sphere bed have 3),
// and the recursive d + 1 rule peels the whole bed away (its contact network has no 4-core), which
// would report Z without rattlers = 0. For DEM the rule is < 2 contacts (walls count): a grain with
// one contact or none transmits no force between neighbours.
constexpr int frictional_min_contacts = 2;

void compute_run_metrics(GeneratorRun& run, const StudyConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  MetricsOptions options = config.metrics;
  if (run.generator == "dem")
    options.min_contacts_rattler = std::min(options.min_contacts_rattler, frictional_min_contacts);
  run.metrics = compute_metrics(run.packing, options, run.forces.empty() ? nullptr : &run.forces);
  run.metrics_json = to_json(run.metrics, run.packing);
  run.metrics_seconds = seconds_since(t0);
}

/// Metrics of both generators' packings of one shape, written next to them, and the progress line.
void analyse_shape(ShapeStudy& s, const StudyConfig& config, const fs::path& dir) {
  compute_run_metrics(s.mc, config);
  compute_run_metrics(s.dem, config);
  write_file_atomically(dir / "mc" / "metrics.json", s.mc.metrics_json.dump(1) + "\n");
  write_file_atomically(dir / "dem" / "metrics.json", s.dem.metrics_json.dump(1) + "\n");
  std::fprintf(stderr, "[study] %s metrics: phi mc %.4f dem %.4f, Z mc %.2f dem %.2f (%.1f + %.1f s)\n",
               s.shape.c_str(), s.mc.metrics.packing_fraction.packing_fraction,
               s.dem.metrics.packing_fraction.packing_fraction, s.mc.metrics.coordination.mean,
               s.dem.metrics.coordination.mean, s.mc.metrics_seconds, s.dem.metrics_seconds);
}

}  // namespace

McOptions default_study_mc() {
  McOptions mc;
  mc.mass_split = McMassSplit::centre_of_mass;
  mc.rotation = McRotation::normalised;
  return mc;
}

StudyConfig read_study_config(const fs::path& file) {
  const nlohmann::json doc = read_json_file(file);
  JsonReader scene(doc, file.string());
  StudyConfig c;
  c.source = file.string();
  c.shapes = scene.strings("shapes", c.shapes);
  if (c.shapes.empty()) throw ConfigError(scene.where("shapes") + ": expected at least one shape");
  for (const auto& s : c.shapes) {
    try {
      (void)parse_shape_ratios(s);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(scene.where("shapes") + ": " + e.what());
    }
  }
  c.count = static_cast<std::size_t>(scene.integer("count", static_cast<std::int64_t>(c.count), 2, 10'000'000));
  c.seed = static_cast<std::uint64_t>(scene.integer("seed", 1, 0, INT64_MAX));
  c.threads = static_cast<int>(scene.integer("threads", 0, 0, 1024));
  if (const nlohmann::json* sizes = scene.raw("sizes")) {
    // The same object as an assembly's "sizes" (docs/file-formats.md, shared parser), so one
    // distribution can be pasted between scene files. Study files written before that used the
    // key "distribution" for "kind"; it is still read.
    nlohmann::json j = *sizes;
    if (j.is_object() && j.contains("distribution")) {
      if (j.contains("kind"))
        throw ConfigError(scene.where("sizes") + ": give 'kind' or its old name 'distribution', not both");
      j["kind"] = j["distribution"];
      j.erase("distribution");
    }
    try {
      c.sizes = size_distribution_from_json(j, file.string() + ": key sizes");
      c.sizes.validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }
  if (auto mc = scene.optional_object("mc")) {
    c.mc.phi0 = mc->number("phi0", c.mc.phi0, 0.01, 1.0);
    c.mc.tolerance = mc->number("tolerance", c.mc.tolerance, 1e-12, 0.5);
    c.mc.max_sweeps = mc->integer("max_sweeps", c.mc.max_sweeps, 1, INT64_MAX);
    c.mc.max_seconds = mc->number("max_seconds", c.mc.max_seconds, 0.0, 1e9);
    c.mc.growth_rate = mc->number("growth_rate", c.mc.growth_rate, 1e-6, 10.0);
    c.mc.boundary = mc->string("boundary", "periodic", {"periodic", "container"}) == "container" ? McBoundary::container
                                                                                               : McBoundary::periodic;
    // The spellings of `pack mc` scenes and metrics.json (underscores); the hyphenated ones of
    // older study files are accepted too.
    c.mc.mass_split = parse_mass_split(hyphens_to_underscores(mc->string(
        "mass_split", to_string(c.mc.mass_split), {"spec", "centre_of_mass", "centre-of-mass"})));
    c.mc.combine = parse_combine(mc->string("combine", "sum", {"sum", "average"}));
    c.mc.rotation = parse_rotation(hyphens_to_underscores(mc->string(
        "rotation", to_string(c.mc.rotation), {"as_written", "as-written", "normalised", "none"})));
    mc->finish();
  }
  if (auto dem = scene.optional_object("dem")) {
    if (dem->has("scene")) {
      fs::path p = dem->string("scene", "");
      if (p.is_relative()) p = file.parent_path() / p;
      c.dem_scene_file = p;
    }
    if (dem->has("max_time")) c.dem_max_time = dem->number("max_time", 30.0, 1e-6, 1e7);
    dem->finish();
  }
  if (auto m = scene.optional_object("metrics")) {
    c.metrics.gap_tolerance = m->number("gap_tolerance", c.metrics.gap_tolerance, 1e-9, 0.5);
    c.metrics.wall_band = m->number("wall_band", c.metrics.wall_band, -1.0, 1e9);
    c.metrics.compute_voronoi = m->boolean("voronoi", c.metrics.compute_voronoi);
    c.metrics.voronoi.points_per_particle = static_cast<int>(
        m->integer("points_per_particle", c.metrics.voronoi.points_per_particle, 20, 100000));
    m->finish();
  }
  if (auto r = scene.optional_object("report")) {
    c.render = r->boolean("render", c.render);
    c.image_width = static_cast<int>(r->integer("image_width", c.image_width, 16, 8192));
    c.image_height = static_cast<int>(r->integer("image_height", c.image_height, 16, 8192));
    r->finish();
  }
  scene.finish();
  return c;
}

nlohmann::json study_config_to_json(const StudyConfig& c) {
  nlohmann::json j;
  j["source"] = c.source;
  j["shapes"] = c.shapes;
  j["count"] = c.count;
  j["seed"] = c.seed;
  j["threads"] = c.threads;
  // The assembly's own JSON of the distribution (kind and its parameters), plus a readable line.
  j["sizes"] = size_distribution_to_json(c.sizes);
  j["sizes"]["description"] = c.sizes.describe();
  j["mc"] = {{"phi0", c.mc.phi0},
             {"tolerance", c.mc.tolerance},
             {"max_sweeps", c.mc.max_sweeps},
             {"max_seconds", c.mc.max_seconds},
             {"growth_rate", c.mc.growth_rate},
             {"boundary", to_string(c.mc.boundary)},
             {"mass_split", to_string(c.mc.mass_split)},
             {"combine", to_string(c.mc.combine)},
             {"rotation", to_string(c.mc.rotation)}};
  j["dem"] = {{"scene", c.dem_scene_file ? c.dem_scene_file->string() : std::string("built-in default")}};
  if (c.dem_max_time) j["dem"]["max_time"] = *c.dem_max_time;
  j["metrics"] = {{"gap_tolerance", c.metrics.gap_tolerance},
                  {"wall_band", c.metrics.wall_band},
                  {"voronoi", c.metrics.compute_voronoi},
                  {"points_per_particle", c.metrics.voronoi.points_per_particle}};
  return j;
}

std::vector<ShapeStudy> reanalyze_study(const StudyConfig& requested, const fs::path& output) {
  const auto t_start = std::chrono::steady_clock::now();
  // The generators' settings are those the packings were made with (the earlier metrics.json),
  // so the report describes them correctly; the metrics settings are the requested ones.
  StudyConfig config = requested;
  if (fs::exists(output / "metrics.json")) {
    const nlohmann::json old = read_json_file(output / "metrics.json");
    const nlohmann::json mc = old.value("config", nlohmann::json::object()).value("mc", nlohmann::json::object());
    const auto name = [&](const char* key) { return hyphens_to_underscores(mc.value(key, std::string())); };
    if (mc.contains("mass_split")) config.mc.mass_split = parse_mass_split(name("mass_split"));
    if (mc.contains("rotation")) config.mc.rotation = parse_rotation(name("rotation"));
    if (mc.contains("combine")) config.mc.combine = parse_combine(name("combine"));
    config.mc.phi0 = mc.value("phi0", config.mc.phi0);
    config.mc.tolerance = mc.value("tolerance", config.mc.tolerance);
    if (mc.contains("boundary"))
      config.mc.boundary = name("boundary") == "container" ? McBoundary::container : McBoundary::periodic;
    const nlohmann::json dem = old.value("config", nlohmann::json::object()).value("dem", nlohmann::json::object());
    if (dem.contains("max_time")) config.dem_max_time = dem["max_time"].get<double>();
  }
  std::vector<ShapeStudy> results;
  double generator_seconds = 0.0;
  for (std::size_t k = 0; k < config.shapes.size(); ++k) {
    ShapeStudy s;
    const AssemblySpec spec = assembly_spec(config, config.shapes[k]);
    s.shape = spec.shape_name == "custom" ? "custom" + std::to_string(k + 1) : spec.shape_name;
    const fs::path dir = output / s.shape;
    for (const char* stage : {"assembly", "mc", "dem"})
      if (!fs::exists(dir / stage / "packing.csv"))
        throw std::runtime_error((dir / stage / "packing.csv").string() +
                                 ": missing (reanalysis needs the packings of an earlier study in this directory)");
    std::fprintf(stderr, "[study] %s (%zu/%zu): re-analysing %s\n", s.shape.c_str(), k + 1, config.shapes.size(),
                 dir.string().c_str());
    s.assembly = read_packing(dir / "assembly");
    for (GeneratorRun* run : {&s.mc, &s.dem}) {
      run->generator = run == &s.mc ? "mc" : "dem";
      nlohmann::json meta;
      run->packing = read_packing(dir / run->generator, &meta);
      run->run = meta.value("result", nlohmann::json::object());
      run->run["reanalysed"] = true;
      run->seconds = run->run.value("seconds", 0.0);
      generator_seconds += run->seconds;
    }
    if (fs::exists(dir / "dem" / "contacts.csv")) s.dem.forces = read_contact_forces_csv(dir / "dem" / "contacts.csv");
    analyse_shape(s, config, dir);
    results.push_back(std::move(s));
  }
  // The total is what the run would have taken: the recorded generator times plus today's metrics.
  write_report(config, results, output, generator_seconds + seconds_since(t_start));
  return results;
}

std::vector<ShapeStudy> run_study(const StudyConfig& config, const fs::path& output) {
  const auto t_start = std::chrono::steady_clock::now();
  fs::create_directories(output);
  std::vector<ShapeStudy> results;
  const DemScene base_scene = config.dem_scene_file ? read_dem_scene(*config.dem_scene_file) : default_dem_scene();

  for (std::size_t k = 0; k < config.shapes.size(); ++k) {
    ShapeStudy s;
    const AssemblySpec spec = assembly_spec(config, config.shapes[k]);
    s.shape = spec.shape_name == "custom" ? "custom" + std::to_string(k + 1) : spec.shape_name;
    const fs::path dir = output / s.shape;
    std::fprintf(stderr, "[study] %s (%zu/%zu): %zu particles, %s\n", s.shape.c_str(), k + 1, config.shapes.size(),
                 config.count, config.sizes.describe().c_str());

    // One assembly, read by both generators: the spec's "same particles" requirement.
    s.assembly = make_assembly(spec);
    nlohmann::json assembly_meta = {{"method", "assembly"}, {"assembly", assembly_spec_to_json(spec)}};
    write_packing(dir / "assembly", s.assembly, assembly_meta);

    // --- extended Monte Carlo ---------------------------------------------------------------
    McOptions mc = config.mc;
    mc.seed = config.seed;
    mc.threads = config.threads;
    mc.progress = [&](const McProgress& p) {
      std::fprintf(stderr, "[study] %s mc: sweep %lld, mean overlap %.3g, max %.3g, phi %.4f, %.1f s\n",
                   s.shape.c_str(), static_cast<long long>(p.sweep), p.mean_overlap, p.max_overlap, p.phi, p.elapsed);
    };
    s.mc.generator = "mc";
    auto t0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    const McResult mr = pack_mc(s.assembly, mc, s.mc.packing);
    s.mc.seconds = seconds_since(t0);
    const double mc_cpu = cpu_seconds_since(c0);
    s.mc.run = {{"converged", mr.converged},      {"stop_reason", mr.stop_reason},
                {"sweeps", mr.sweeps},            {"growths", mr.growths},
                {"phi", mr.phi},                  {"mean_relative_overlap", mr.mean_overlap},
                {"max_relative_overlap", mr.max_overlap}, {"seconds", s.mc.seconds},
                {"cpu_seconds", mc_cpu}};
    if (!mr.converged)
      std::fprintf(stderr, "[study] %s mc: WARNING not converged (%s); the partial state is analysed\n",
                   s.shape.c_str(), mr.stop_reason.c_str());
    write_packing(dir / "mc", s.mc.packing, {{"method", "mc"}, {"study", true}, {"result", s.mc.run}});
    std::fprintf(stderr, "[study] %s mc: %s after %lld sweeps, phi %.4f, %.2f s\n", s.shape.c_str(),
                 mr.stop_reason.c_str(), static_cast<long long>(mr.sweeps), mr.phi, s.mc.seconds);

    // --- DEM gravitational deposition ---------------------------------------------------------
    DemScene scene = base_scene;
    scene.assembly = spec;
    scene.assembly_file.reset();
    scene.threads = config.threads > 0 ? config.threads : scene.threads;
    scene.output.progress_interval = 0.0;
    if (config.dem_max_time) scene.rest.max_time = *config.dem_max_time;
    const DemBoundary boundary = make_dem_boundary(scene, s.assembly);
    const Packing column = place_in_column(s.assembly, scene, boundary, config.seed);
    s.dem.generator = "dem";
    t0 = std::chrono::steady_clock::now();
    c0 = std::clock();
    auto last = t0;
    DepositionObserver observer;
    observer.progress = [&](const DemProgress& p) {
      if (seconds_since(last) < 5.0) return;
      last = std::chrono::steady_clock::now();
      std::fprintf(stderr, "[study] %s dem: t = %.2f s, %.3g steps/s, KE %.3g J, %zu/%zu moving\n", s.shape.c_str(),
                   p.time, p.steps_per_second, p.kinetic_energy, p.moving, p.particles);
    };
    RestOutcome rest;
    const DepositionResult dr = run_deposition(scene, column, boundary, observer, rest);
    s.dem.seconds = seconds_since(t0);
    const double dem_cpu = cpu_seconds_since(c0);
    s.dem.packing = dr.packing;
    s.dem.forces = contact_forces(dr.contacts);
    s.dem.run = {{"settled", dr.settled},
                 {"rest_time", dr.rest_time},
                 {"simulated_time", dr.simulated_time},
                 {"steps", dr.steps},
                 {"time_step", dr.time_step},
                 {"composition", dr.composition},
                 {"mean_overlap_ratio", dr.mean_overlap_ratio},
                 {"max_overlap_ratio", dr.max_overlap_ratio},
                 {"energy_dissipated", dr.energy.dissipated()},
                 {"energy_balance_error", dr.energy.balance_error()},
                 {"seconds", s.dem.seconds},
                 {"cpu_seconds", dem_cpu},
                 {"rest", rest_outcome_to_json(rest)}};
    if (!dr.settled)
      std::fprintf(stderr, "[study] %s dem: WARNING not at rest after %.1f s simulated; the last state is analysed\n",
                   s.shape.c_str(), dr.simulated_time);
    write_packing(dir / "dem", s.dem.packing,
                  {{"method", "dem"}, {"study", true}, {"scene", dem_scene_to_json(scene)}, {"result", s.dem.run}});
    write_file_atomically(dir / "dem" / "contacts.csv", format_contacts_csv(dr.contacts));
    std::fprintf(stderr, "[study] %s dem: %s after %.2f s simulated (%llu steps), %.2f s\n", s.shape.c_str(),
                 dr.settled ? "at rest" : "not at rest", dr.simulated_time,
                 static_cast<unsigned long long>(dr.steps), s.dem.seconds);

    // --- metrics --------------------------------------------------------------------------------
    analyse_shape(s, config, dir);
    results.push_back(std::move(s));
  }
  write_report(config, results, output, seconds_since(t_start));
  return results;
}

}  // namespace grainpack::study
