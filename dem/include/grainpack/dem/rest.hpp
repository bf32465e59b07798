#pragma once
/// @file
/// Why a deposition ended: the rest criterion's measurements at every check and its verdict
/// (DemRestCriterion in scene.hpp; docs/scenes-dem.md, "The rest criterion"). The outcome goes
/// into meta.json through rest_outcome_to_json.

#include "grainpack/dem/simulation.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace grainpack {

/// A grain still moving when the run ended (for the diagnosis in meta.json).
struct MovingGrain {
  std::int64_t id = 0;
  double height = 0.0;           ///< centroid z above the floor / bed top (max centroid z), 0..1
  double speed = 0.0;            ///< |v| of the centroid, m/s
  double spin = 0.0;             ///< |omega|, rad/s
  double kinetic_ratio = 0.0;    ///< KE / (m g r), translational + rotational
  int particle_contacts = 0;     ///< touching particles
  int wall_contacts = 0;         ///< touching walls (floor = wall 0)
  bool on_floor = false;         ///< one of its wall contacts is the floor
};

/// The measurements of one rest check (every check_interval after the free-fall time).
struct RestCheck {
  double time = 0.0;               ///< s
  double kinetic_ratio = 0.0;      ///< mean KE_i / (m_i g r_i), all grains
  double max_speed = 0.0;          ///< max |v_i|, all grains, m/s
  std::size_t moving = 0;          ///< grains with s_i >= v_rest (s_i = sqrt(2 KE_i / m_i))
  std::size_t moving_caged = 0;    ///< of those, with more than rattler_contacts contacts
  double bed_kinetic_ratio = 0.0;  ///< mean KE ratio without the window's rattlers
  double bed_max_speed = 0.0;      ///< max s_i without the window's rattlers, m/s
  double drift_ratio = 0.0;        ///< max |x_i - x_i(window start)| / r_i over bed grains
  std::size_t rattlers = 0;        ///< rattlers left out in the current window
  double window_start = -1.0;      ///< s; -1 when no quiet window is open
  bool all_quiet = false;          ///< mode `all` holds at this check (single-check part)
  bool bed_quiet = false;          ///< mode `rattlers` holds at this check (window may be short)
  bool rest_reached = false;       ///< the scene's criterion held for the first time at this check
  /// Mode rattlers: grains left out over the window if it went on (union with this check's).
  std::size_t left_out_union = 0;
  std::size_t floor_rattlers = 0;          ///< of those, floor rattlers (DemRestCriterion)
  std::size_t floor_rattlers_allowed = 0;  ///< floor(floor_rattler_fraction x grains on the floor)
  /// Mode rattlers: which condition closed (or kept closed) the window at this check: "" (quiet),
  /// "too_many" (more grains left out than allowed, even if the window restarted here),
  /// "caged" (a moving grain touches more than rattler_contacts bodies), "bed_kinetic" or
  /// "bed_speed" (the bed's bounds), "empty" (no grain left in the bed). For traces.
  const char* why = "";
};

/// How the deposition ended.
struct RestOutcome {
  /// "rest" (mode all: every grain quiet), "rest_with_rattlers" (mode rattlers; `rattlers` may
  /// be 0, then every grain was quiet over the window) or "max_time" (the cap).
  std::string reason = "max_time";
  std::string mode;                  ///< "all" or "rattlers"
  double rest_time = 0.0;            ///< s, start of the quiet window (if at rest)
  double end_time = 0.0;             ///< s, simulated time at the end
  double window = 0.0;               ///< s, the quiet window used
  double speed_threshold = 0.0;      ///< v_rest, m/s
  std::size_t rattlers_allowed = 0;
  std::size_t rattlers = 0;          ///< grains left out as rattlers (window at the end)
  std::size_t floor_rattlers = 0;    ///< of those, floor rattlers (DemRestCriterion::floor_rattler_fraction)
  std::size_t floor_rattlers_allowed = 0;  ///< their bound at that check
  std::size_t moving = 0;            ///< grains with s_i >= v_rest at the end
  double bed_kinetic_ratio = 0.0;    ///< at the end, without the rattlers
  double drift_ratio = 0.0;          ///< over the last window
  std::size_t checks = 0;
  std::vector<MovingGrain> moving_grains;  ///< the moving grains at the end (fastest first, <= 20)
};

nlohmann::json rest_outcome_to_json(const RestOutcome& outcome);

/// Callbacks of a deposition; all optional.
struct DepositionObserver {
  /// Called once before the first step: initial velocities for tests and special scenes (the
  /// deposition protocol itself starts at rest). Counts as energy input (DemSystem setters).
  std::function<void(DemSystem&)> prepare;
  std::function<void(const DemProgress&)> progress;
  std::function<void(const DemSystem&, int frame)> frame;
  /// Every rest check (after the free-fall time), with the system: benchmarks and diagnosis.
  std::function<void(const RestCheck&, const DemSystem&)> check;
  /// Keep stepping this many simulated seconds after the rest criterion held (its time is still
  /// the one reported; max_time still caps the run): for measuring what the bed does after "rest".
  double run_on = 0.0;
};

/// run_deposition (simulation.hpp) with the full outcome of the rest criterion.
DepositionResult run_deposition(const DemScene& scene, const Packing& initial, const DemBoundary& boundary,
                                const DepositionObserver& observer, RestOutcome& outcome);

/// The same from the scene's assembly (scene.assembly or scene.assembly_file) placed by
/// place_in_column with scene.assembly.seed, as run_deposition(scene, progress, frame).
DepositionResult run_deposition(const DemScene& scene, const DepositionObserver& observer, RestOutcome& outcome);

/// The moving grains of the current state (s_i = sqrt(2 KE_i / m_i) >= speed, m/s), fastest
/// first, at most `limit`; `initial` gives the shapes and ids, `gravity` (m/s^2) the KE scale.
std::vector<MovingGrain> moving_grains(const DemSystem& sys, const Packing& initial, double speed, double gravity,
                                       std::size_t limit = 20);

}  // namespace grainpack
