#include "grainpack/dem/scene.hpp"

#include "grainpack/geometry/assembly.hpp"
#include "grainpack/geometry/json_config.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace grainpack {

namespace {

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument(field + ": " + what);
}

constexpr double kInf = std::numeric_limits<double>::infinity();

const std::vector<std::string>& effect_names() {
  static const std::vector<std::string> names = {"gravity",  "normal_contact", "damping",
                                                 "friction", "rolling_resistance", "walls"};
  return names;
}

std::vector<std::string> effects_to_list(const DemEffects& e) {
  std::vector<std::string> out;
  if (e.gravity) out.push_back("gravity");
  if (e.normal_contact) out.push_back("normal_contact");
  if (e.damping) out.push_back("damping");
  if (e.friction) out.push_back("friction");
  if (e.rolling_resistance) out.push_back("rolling_resistance");
  if (e.walls) out.push_back("walls");
  return out;
}

}  // namespace

void DemScene::validate() const {
  material.validate();
  if (!assembly_file) assembly.validate();
  require(effects.normal_contact || !effects.friction, "effects",
          "'friction' needs 'normal_contact' (the Coulomb limit is mu F_n)");
  require(effects.normal_contact || !effects.damping, "effects", "'damping' needs 'normal_contact'");
  require(effects.normal_contact || !effects.rolling_resistance, "effects", "'rolling_resistance' needs 'normal_contact'");
  require(std::isfinite(gravity) && gravity >= 0.0, "gravity", "must be >= 0 m/s^2");
  require(threads >= 1 && threads <= 256, "threads", "must be in [1, 256]");
  require(container.width >= 0.0 && std::isfinite(container.width), "container.width", "must be >= 0 (0 = automatic)");
  require(container.radius >= 0.0 && std::isfinite(container.radius), "container.radius", "must be >= 0 (0 = automatic)");
  require(container.bed_height_diameters > 0.0, "container.bed_height_diameters", "must be > 0");
  require(!(container.periodic_sides && container.kind == DemContainer::Kind::cylinder), "container.periodic_sides",
          "only for a box container");
  require(placement.column_fraction > 0.0 && placement.column_fraction <= 0.5, "placement.column_fraction",
          "must be in (0, 0.5]");
  require(placement.gap >= 0.0 && placement.floor_gap >= 0.0, "placement.gap", "gaps must be >= 0");
  require(placement.max_tries >= 1, "placement.max_tries", "must be >= 1");
  require(rest.kinetic_ratio > 0.0, "rest.kinetic_ratio", "must be > 0");
  require(rest.speed_ratio > 0.0, "rest.speed_ratio", "must be > 0");
  require(rest.check_interval > 0.0, "rest.check_interval", "must be > 0 s");
  require(rest.max_time > 0.0, "rest.max_time", "must be > 0 s");
  require(rest.rattler_contacts >= 0, "rest.rattler_contacts", "must be >= 0");
  require(rest.rattler_fraction >= 0.0 && rest.rattler_fraction <= 0.1, "rest.rattler_fraction", "must be in [0, 0.1]");
  require(rest.window >= 0.0 && std::isfinite(rest.window), "rest.window", "must be >= 0 (units of sqrt(r/g))");
  require(rest.displacement_ratio > 0.0, "rest.displacement_ratio", "must be > 0");
  require(rest.floor_rattler_fraction >= 0.0 && rest.floor_rattler_fraction <= 0.5, "rest.floor_rattler_fraction",
          "must be in [0, 0.5]");
  require(accuracy.safety_factor > 0.0 && accuracy.safety_factor <= accuracy.max_safety_factor,
          "accuracy.safety_factor", "must be in (0, accuracy.max_safety_factor]");
  require(accuracy.max_safety_factor > 0.0 && accuracy.max_safety_factor <= 1.0, "accuracy.max_safety_factor",
          "must be in (0, 1]");
  require(!accuracy.time_step || (*accuracy.time_step > 0.0 && std::isfinite(*accuracy.time_step)),
          "accuracy.time_step", "must be > 0 s");
  require(accuracy.curvature_limit >= 1.0, "accuracy.curvature_limit", "must be >= 1");
  require(accuracy.skin > 0.0 && accuracy.skin <= 2.0, "accuracy.skin", "must be in (0, 2]");
  require(accuracy.contact_tolerance > 0.0 && accuracy.contact_tolerance < 1e-2, "accuracy.contact_tolerance",
          "must be in (0, 1e-2)");
  require(accuracy.energy_growth_tolerance > 0.0, "accuracy.energy_growth_tolerance", "must be > 0");
  require(output.frame_interval >= 0.0, "output.frame_interval", "must be >= 0 s");
  require(output.progress_interval >= 0.0, "output.progress_interval", "must be >= 0 s");
}

DemScene default_dem_scene() {
  DemScene s;
  s.name = "default";
  s.assembly.shape_name = "sphere";
  s.assembly.count = 200;
  s.assembly.seed = 1;
  // E = 1e9 Pa keeps the mean overlap of a settled bed of the spec's metre-sized grains below
  // 0.5 % of the mean diameter (docs/scenes-dem.md has the estimate and the measured value).
  s.material.young = 1.0e9;
  return s;
}

DemScene read_dem_scene(const std::filesystem::path& file) {
  const nlohmann::json doc = read_json_file(file);
  JsonReader r(doc, file.string());
  DemScene s;
  s.name = r.string("name", file.stem().string());
  if (r.has("assembly_file")) {
    std::filesystem::path p = r.string("assembly_file", "");
    if (p.is_relative()) p = file.parent_path() / p;
    s.assembly_file = p;
  }
  if (auto a = r.optional_object("assembly")) {
    const std::string shape = a->string("shape", "sphere");
    try {
      s.assembly.shape_ratios = parse_shape_ratios(shape);
    } catch (const std::exception& e) {
      throw ConfigError(a->where("shape") + ": " + e.what());
    }
    s.assembly.shape_name = shape.find(',') == std::string::npos ? shape_preset(shape).name : "custom";
    s.assembly.count = std::size_t(a->integer("count", 200, 1, 100000000));
    s.assembly.seed = std::uint64_t(a->integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
    if (const nlohmann::json* z = a->raw("sizes")) {
      // The same object as an assembly's "sizes" (docs/file-formats.md), read by the shared
      // parser, so one distribution can be pasted between scene files. DEM scenes written before
      // named the constant radius "constant"; that key is still read.
      nlohmann::json j = *z;
      if (j.is_object() && j.contains("constant")) {
        if (j.contains("radius"))
          throw ConfigError(a->where("sizes") + ": give 'radius' or its old name 'constant', not both");
        j["radius"] = j["constant"];
        j.erase("constant");
      }
      try {
        s.assembly.sizes = size_distribution_from_json(j, file.string() + ": key assembly.sizes");
      } catch (const std::invalid_argument& e) {
        throw ConfigError(e.what());
      }
    }
    a->finish();
  }
  if (r.has("effects")) {
    const auto list = r.strings("effects", {}, effect_names());
    DemEffects e{false, false, false, false, false, false};
    for (const auto& n : list) {
      if (n == "gravity") e.gravity = true;
      if (n == "normal_contact") e.normal_contact = true;
      if (n == "damping") e.damping = true;
      if (n == "friction") e.friction = true;
      if (n == "rolling_resistance") e.rolling_resistance = true;
      if (n == "walls") e.walls = true;
    }
    s.effects = e;
  }
  if (auto m = r.optional_object("material")) {
    Material& mt = s.material;
    mt.young = m->number("young", mt.young, 1.0, 1e13);
    mt.poisson = m->number("poisson", mt.poisson, 0.0, 0.4999);
    mt.density = m->number("density", mt.density, 1e-3, 1e6);
    mt.restitution = m->number("restitution", mt.restitution, 1e-6, 1.0);
    mt.friction = m->number("friction", mt.friction, 0.0, 100.0);
    mt.wall_friction = m->number("wall_friction", mt.friction, 0.0, 100.0);
    mt.rolling_friction = m->number("rolling_friction", mt.rolling_friction, 0.0, 10.0);
    mt.wall_rolling_friction = m->number("wall_rolling_friction", mt.rolling_friction, 0.0, 10.0);
    m->finish();
  }
  if (auto c = r.optional_object("container")) {
    s.container.kind = c->string("kind", "box", {"box", "cylinder"}) == "cylinder" ? DemContainer::Kind::cylinder
                                                                                    : DemContainer::Kind::box;
    s.container.width = c->number("width", 0.0, 0.0, 1e9);
    s.container.radius = c->number("radius", 0.0, 0.0, 1e9);
    s.container.bed_height_diameters = c->number("bed_height_diameters", 5.0, 0.1, 1e6);
    s.container.periodic_sides = c->boolean("periodic_sides", false);
    c->finish();
  }
  if (auto p = r.optional_object("placement")) {
    s.placement.column_fraction = p->number("column_fraction", s.placement.column_fraction, 1e-3, 0.5);
    s.placement.gap = p->number("gap", s.placement.gap, 0.0, 10.0);
    s.placement.floor_gap = p->number("floor_gap", s.placement.floor_gap, 0.0, 1e3);
    s.placement.max_tries = int(p->integer("max_tries", s.placement.max_tries, 1, 100000000));
    p->finish();
  }
  if (auto p = r.optional_object("rest")) {
    s.rest.kinetic_ratio = p->number("kinetic_ratio", s.rest.kinetic_ratio, 1e-15, 1.0);
    s.rest.speed_ratio = p->number("speed_ratio", s.rest.speed_ratio, 1e-12, 10.0);
    s.rest.check_interval = p->number("check_interval", s.rest.check_interval, 1e-9, 1e6);
    s.rest.max_time = p->number("max_time", s.rest.max_time, 1e-9, 1e7);
    s.rest.mode = p->string("mode", "rattlers", {"all", "rattlers"}) == "all" ? DemRestCriterion::Mode::all
                                                                           : DemRestCriterion::Mode::rattlers;
    s.rest.rattler_contacts = int(p->integer("rattler_contacts", s.rest.rattler_contacts, 0, 1000));
    s.rest.rattler_fraction = p->number("rattler_fraction", s.rest.rattler_fraction, 0.0, 0.1);
    s.rest.window = p->number("window", s.rest.window, 0.0, 1e6);
    s.rest.displacement_ratio = p->number("displacement_ratio", s.rest.displacement_ratio, 1e-12, 10.0);
    s.rest.floor_rattler_fraction = p->number("floor_rattler_fraction", s.rest.floor_rattler_fraction, 0.0, 0.5);
    p->finish();
  }
  if (auto p = r.optional_object("accuracy")) {
    DemAccuracy& a = s.accuracy;
    a.safety_factor = p->number("safety_factor", a.safety_factor, 1e-6, 1.0);
    a.max_safety_factor = p->number("max_safety_factor", a.max_safety_factor, 1e-6, 1.0);
    if (p->has("time_step")) a.time_step = p->number("time_step", 0.0, 1e-15, 1e3);
    a.curvature_limit = p->number("curvature_limit", a.curvature_limit, 1.0, 1e6);
    a.skin = p->number("skin", a.skin, 1e-6, 2.0);
    a.contact_tolerance = p->number("contact_tolerance", a.contact_tolerance, 1e-15, 1e-2);
    a.energy_growth_tolerance = p->number("energy_growth_tolerance", a.energy_growth_tolerance, 1e-12, 1e6);
    p->finish();
  }
  if (auto p = r.optional_object("output")) {
    s.output.frame_interval = p->number("frame_interval", 0.0, 0.0, kInf);
    s.output.progress_interval = p->number("progress_interval", 1.0, 0.0, kInf);
    p->finish();
  }
  s.gravity = r.number("gravity", s.gravity, 0.0, 1e4);
  s.threads = int(r.integer("threads", 1, 1, 256));
  r.finish();
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file.string() + ": " + e.what());
  }
  return s;
}

nlohmann::json dem_scene_to_json(const DemScene& s) {
  nlohmann::json j;
  j["name"] = s.name;
  if (s.assembly_file) {
    j["assembly_file"] = s.assembly_file->string();
  } else {
    nlohmann::json a;
    if (s.assembly.shape_name == "custom") {
      std::string r;
      for (std::size_t k = 0; k < 6; ++k) r += (k ? "," : "") + std::to_string(s.assembly.shape_ratios[k]);
      a["shape"] = r;
    } else {
      a["shape"] = s.assembly.shape_name;
    }
    a["count"] = s.assembly.count;
    a["seed"] = s.assembly.seed;
    a["sizes"] = size_distribution_to_json(s.assembly.sizes);  // the keys of its kind only
    j["assembly"] = a;
  }
  j["effects"] = effects_to_list(s.effects);
  const Material& m = s.material;
  j["material"] = {{"young", m.young},
                   {"poisson", m.poisson},
                   {"density", m.density},
                   {"restitution", m.restitution},
                   {"friction", m.friction},
                   {"wall_friction", m.wall_friction},
                   {"rolling_friction", m.rolling_friction},
                   {"wall_rolling_friction", m.wall_rolling_friction}};
  j["container"] = {{"kind", s.container.kind == DemContainer::Kind::cylinder ? "cylinder" : "box"},
                    {"width", s.container.width},
                    {"radius", s.container.radius},
                    {"bed_height_diameters", s.container.bed_height_diameters},
                    {"periodic_sides", s.container.periodic_sides}};
  j["placement"] = {{"column_fraction", s.placement.column_fraction},
                    {"gap", s.placement.gap},
                    {"floor_gap", s.placement.floor_gap},
                    {"max_tries", s.placement.max_tries}};
  j["rest"] = {{"kinetic_ratio", s.rest.kinetic_ratio},
               {"speed_ratio", s.rest.speed_ratio},
               {"check_interval", s.rest.check_interval},
               {"max_time", s.rest.max_time},
               {"mode", s.rest.mode == DemRestCriterion::Mode::all ? "all" : "rattlers"},
               {"rattler_contacts", s.rest.rattler_contacts},
               {"rattler_fraction", s.rest.rattler_fraction},
               {"window", s.rest.window},
               {"displacement_ratio", s.rest.displacement_ratio},
               {"floor_rattler_fraction", s.rest.floor_rattler_fraction}};
  j["accuracy"] = {{"safety_factor", s.accuracy.safety_factor},
                   {"max_safety_factor", s.accuracy.max_safety_factor},
                   {"curvature_limit", s.accuracy.curvature_limit},
                   {"skin", s.accuracy.skin},
                   {"contact_tolerance", s.accuracy.contact_tolerance},
                   {"energy_growth_tolerance", s.accuracy.energy_growth_tolerance}};
  if (s.accuracy.time_step) j["accuracy"]["time_step"] = *s.accuracy.time_step;
  j["output"] = {{"frame_interval", s.output.frame_interval}, {"progress_interval", s.output.progress_interval}};
  j["gravity"] = s.gravity;
  j["threads"] = s.threads;
  return j;
}

}  // namespace grainpack
