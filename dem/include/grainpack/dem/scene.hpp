#pragma once
/// @file
/// The immutable description of a DEM deposition (MuJoCo's mjModel side): which effects are
/// simulated, the material, the container, the time step rule, the rest criterion and the initial
/// placement. Read from a strict JSON scene file (docs/scenes-dem.md) or built in code.

#include "grainpack/dem/material.hpp"
#include "grainpack/geometry/assembly.hpp"
#include "grainpack/geometry/packing.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace grainpack {

/// The physics a scene asks for. What is off is not computed at all (see contact_law.hpp).
struct DemEffects {
  bool gravity = true;
  bool normal_contact = true;  ///< Hertz; required (a scene without contacts is a free fall)
  bool damping = true;         ///< restitution-based viscous damping
  bool friction = true;        ///< Mindlin tangential spring + Coulomb (needs rotation)
  bool rolling_resistance = false;
  bool walls = true;           ///< the container's floor and side walls
};

/// The container. Box: x, y in [lower, upper] (side walls unless periodic_sides), floor at
/// lower.z, open top. Cylinder: axis vertical through the centre of lower/upper in x, y.
struct DemContainer {
  enum class Kind : unsigned char { box, cylinder };
  Kind kind = Kind::box;
  /// Inner width of the box in x and y (m); 0 = choose from the assembly so that a bed at
  /// packing fraction 0.6 is `bed_height_diameters` mean major diameters tall.
  double width = 0.0;
  double radius = 0.0;  ///< cylinder radius, m; 0 = from the assembly as for `width`
  double bed_height_diameters = 5.0;
  bool periodic_sides = false;  ///< box only: periodic in x and y instead of side walls
};

/// Initial placement: random sequential addition of the particles' bounding spheres about their
/// centroids in a column above the floor (largest first, random orientations, all at rest).
struct DemPlacement {
  double column_fraction = 0.35;  ///< solid fraction of bounding spheres in the column
  double gap = 0.01;              ///< minimum surface gap, fraction of the mean bounding radius
  double floor_gap = 0.05;        ///< gap under the lowest particle, fraction of the mean bounding radius
  int max_tries = 4000;           ///< attempts per particle before the column grows by 2 %
};

/// When the deposition is over (docs/scenes-dem.md, "The rest criterion"). Checked every
/// check_interval of simulated time once the column's free-fall time sqrt(2 z_top / g) has
/// passed, with r_i the bounding radius about the centroid, KE_i translational + rotational and
/// the "speed" of a grain s_i = sqrt(2 KE_i / m_i) (so that a grain spinning in place counts):
///
///  * mode `all` (the criterion of sessions 1-2): at two consecutive checks
///      mean_i KE_i / (m_i g r_i) < kinetic_ratio  and  max_i |v_i| < speed_ratio sqrt(g r_mean);
///  * mode `rattlers` (default): the same two bounds over the bed without its free rattlers, held
///    over a window of `window` x sqrt(r_mean / g), during which no grain outside the rattlers
///    moved more than `displacement_ratio` x r_i. Rattlers are the grains that at some check of
///    the window move (s_i >= speed_ratio sqrt(g r_mean)) while touching at most
///    `rattler_contacts` bodies (particles + walls), or have drifted beyond that bound; at most
///    max(1, floor(rattler_fraction N)) may be left out (none below 20 grains; more restart the
///    window). A moving grain with more contacts is the bed itself and keeps the run going.
///
/// The run stops anyway at max_time of simulated time (then meta.json says settled = false and
/// the reason "max_time").
struct DemRestCriterion {
  enum class Mode : unsigned char { all, rattlers };
  double kinetic_ratio = 1e-5;
  double speed_ratio = 0.01;
  double check_interval = 0.05;  ///< simulated s between checks
  double max_time = 30.0;        ///< s
  Mode mode = Mode::rattlers;
  int rattler_contacts = 2;          ///< most contacts a free rattler may have
  double rattler_fraction = 0.02;    ///< most rattlers left out, fraction of N (at least 1)
  double window = 5.0;               ///< quiet window, units of sqrt(r_mean / g) (mode rattlers)
  double displacement_ratio = 0.01;  ///< largest drift of a bed grain over the window / r_i
  /// Floor rattlers (left-out grains that touch the floor and at most rattler_contacts bodies in
  /// all: flat grains rocking on the floor) may instead be up to this fraction of the grains
  /// touching the floor, the other rattlers still within rattler_fraction of N. 0 = no such class.
  double floor_rattler_fraction = 0.25;
};

/// Accuracy knobs of the DEM in one place (STYLE 9).
struct DemAccuracy {
  /// dt = safety_factor * T_R(smallest particle) unless `time_step` is given.
  double safety_factor = 0.2;
  /// Largest accepted dt / T_R: an explicit step above this is refused. Beyond ~0.5 T_R a
  /// Hertz stack under gravity is no longer resolved (see the safety-factor table in docs/dem.md).
  double max_safety_factor = 0.5;
  std::optional<double> time_step;  ///< explicit dt, s
  /// Curvature radii used for R* are clamped to curvature_limit * (the body's max semi-axis):
  /// near a flat region (oblate pole, half-dome base) the radius grows without bound.
  double curvature_limit = 2.0;
  /// Neighbour-list skin as a fraction of the mean bounding radius (rebuild when a particle moved
  /// half of it).
  double skin = 0.2;
  /// Narrow-phase relative tolerance for non-spherical pairs (contact.hpp).
  double contact_tolerance = 1e-10;
  /// Stop with EnergyGrowthError when mechanical energy exceeds its initial value by this
  /// fraction of the energy scale (initial kinetic + potential energy above the floor).
  double energy_growth_tolerance = 0.01;
};

/// Output options.
struct DemOutput {
  double frame_interval = 0.0;  ///< simulated s between .vtp frames; 0 = no frames
  double progress_interval = 1.0;  ///< wall-clock s between progress lines on stderr; 0 = quiet
};

struct DemScene {
  std::string name = "default";
  AssemblySpec assembly;                         ///< particles (ignored when assembly_file is set)
  std::optional<std::filesystem::path> assembly_file;  ///< packing.csv of `grainpack assemble`
  DemEffects effects;
  Material material;
  DemContainer container;
  DemPlacement placement;
  DemRestCriterion rest;
  DemAccuracy accuracy;
  DemOutput output;
  double gravity = 9.81;  ///< m/s^2, along -z
  int threads = 1;

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The built-in default scene: 200 log-normal spheres (spec §2.3 sizes), E = 1e9 Pa
/// (mean overlap < 0.5 % of the diameter, docs/scenes-dem.md), mu = 0.5, e = 0.5.
DemScene default_dem_scene();

/// Reads a scene file (strict: unknown keys are errors naming the key path). Relative
/// assembly_file paths are resolved against the scene file's directory.
DemScene read_dem_scene(const std::filesystem::path& file);

/// The scene as JSON (written into meta.json; read_dem_scene accepts it back).
nlohmann::json dem_scene_to_json(const DemScene& scene);

}  // namespace grainpack
