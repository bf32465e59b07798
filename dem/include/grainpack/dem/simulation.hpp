#pragma once
/// @file
/// The DEM time integrator (spec §2.2: m u'' = F, I theta'' = M by central differences).
///
///  * Translation of the centroid: velocity Verlet (kick dt/2, drift dt, forces, kick dt/2).
///  * Rotation: unit quaternion of the *principal* frame and the world angular momentum L;
///    free rotation by the symplectic NO_SQUISH splitting of Miller et al. (2002)
///    (body-axis rotations 3,2,1,2,3 with half, half, full, half, half steps), so the gyroscopic
///    term of the Euler equations is integrated exactly per sub-rotation, |L| is conserved to
///    round-off and |q| = 1 is restored every step. Spheres (isotropic inertia) take the exact
///    shortcut w = L / I.
///  * Contacts from the cell-hierarchy broad phase with a Verlet skin; sphere pairs and sphere
///    walls in closed form; non-spherical pairs through contact_analytic (warm-started from the
///    previous normal) with R* from the mean curvature at the witness points.
///
/// The body frame of a shape is its geometric centre; poses reported here are shape-frame poses
/// (as in packing.csv), the integrator works on centroids internally.

#include "grainpack/dem/contact_law.hpp"
#include "grainpack/dem/scene.hpp"
#include "grainpack/geometry/contact.hpp"
#include "grainpack/geometry/packing.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace grainpack {

/// The run's mechanical energy exceeded its initial value without input: the step is unstable.
struct EnergyGrowthError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A vertical cylinder wall (particles inside): axis through (centre_x, centre_y).
struct CylinderWall {
  double centre_x = 0.0;
  double centre_y = 0.0;
  double radius = 1.0;
};

/// What bounds the particles: plane walls (normal into the domain), an optional cylinder, and the
/// domain (its periodic axes are honoured).
struct DemBoundary {
  std::vector<Plane> planes;
  std::optional<CylinderWall> cylinder;
  Domain domain;
};

/// Energy budget, J. potential is m g h relative to z = 0 (h of the centroid).
struct EnergyBudget {
  double kinetic_translational = 0.0;
  double kinetic_rotational = 0.0;
  double potential = 0.0;
  double elastic = 0.0;             ///< stored in contact springs (normal + tangential)
  double dissipated_damping = 0.0;  ///< cumulative
  double dissipated_friction = 0.0; ///< cumulative
  double dissipated_rolling = 0.0;  ///< cumulative
  double initial_total = 0.0;       ///< mechanical energy at time 0
  /// (mechanical + dissipated) - initial: the integration error of the budget.
  [[nodiscard]] double mechanical() const { return kinetic_translational + kinetic_rotational + potential + elastic; }
  [[nodiscard]] double dissipated() const { return dissipated_damping + dissipated_friction + dissipated_rolling; }
  [[nodiscard]] double balance_error() const { return mechanical() + dissipated() - initial_total; }
};

/// One active contact (for contacts.csv, force chains, fabric). Wall contacts have
/// `wall` >= 0 (index into DemBoundary::planes, planes.size() for the cylinder) and id_b = -1 - wall.
struct ContactRecord {
  std::int64_t id_a = 0;
  std::int64_t id_b = 0;
  int wall = -1;
  Eigen::Vector3d point;   ///< contact point, m
  Eigen::Vector3d normal;  ///< from a to b (for walls: from the particle into the wall)
  double overlap = 0.0;    ///< m
  double normal_force = 0.0;       ///< N (>= 0)
  Eigen::Vector3d tangential_force;///< on b, N
};

/// Wall-clock seconds spent per phase.
struct DemTimings {
  double neighbour = 0.0;
  double forces = 0.0;
  double integrate = 0.0;
  double total = 0.0;
  std::uint64_t neighbour_builds = 0;
};

namespace detail {
struct DemState;
class DemStepper;
}  // namespace detail

/// A running DEM system: the particles of a Packing (shape-frame poses), their velocities and the
/// contact history. Not copyable; one system per run.
class DemSystem {
 public:
  /// The initial packing gives shapes and poses; velocities start at zero. The time step is
  /// scene.accuracy.time_step or safety_factor * T_R(smallest particle); an explicit step above
  /// max_safety_factor * T_R throws std::invalid_argument quoting the estimate.
  DemSystem(const Packing& initial, const DemScene& scene, const DemBoundary& boundary);
  ~DemSystem();
  DemSystem(const DemSystem&) = delete;
  DemSystem& operator=(const DemSystem&) = delete;

  /// Advances n steps. Throws EnergyGrowthError or std::runtime_error (non-finite state).
  void step(std::uint64_t n = 1);

  [[nodiscard]] double time() const;
  [[nodiscard]] double time_step() const;
  /// Rayleigh time of the smallest particle (radius = its smallest semi-axis), s.
  [[nodiscard]] double rayleigh_time() const;
  [[nodiscard]] std::uint64_t steps() const;
  [[nodiscard]] std::size_t size() const;

  /// Changes gravity (m/s^2, world). This and the two setters below count as energy input.
  void set_gravity(const Eigen::Vector3d& g);
  /// Velocity of particle i's centroid, m/s.
  void set_velocity(std::size_t i, const Eigen::Vector3d& v);
  /// Angular velocity of particle i (world frame), rad/s.
  void set_angular_velocity(std::size_t i, const Eigen::Vector3d& w);

  [[nodiscard]] Pose pose(std::size_t i) const;  ///< shape frame
  [[nodiscard]] Eigen::Vector3d centroid(std::size_t i) const;
  [[nodiscard]] Eigen::Vector3d velocity(std::size_t i) const;
  [[nodiscard]] Eigen::Vector3d angular_velocity(std::size_t i) const;
  [[nodiscard]] Eigen::Vector3d angular_momentum(std::size_t i) const;  ///< about the centroid, world
  [[nodiscard]] Eigen::Quaterniond principal_orientation(std::size_t i) const;  ///< principal -> world
  [[nodiscard]] double mass(std::size_t i) const;
  [[nodiscard]] Eigen::Vector3d force(std::size_t i) const;  ///< total force of the last step, N

  /// Full energy budget at the current state (measures the elastic energy with one force pass
  /// that does not advance the state).
  [[nodiscard]] EnergyBudget energy();
  /// Particles whose centroid speed exceeds `speed`.
  [[nodiscard]] std::size_t moving_count(double speed) const;
  [[nodiscard]] double max_speed() const;
  /// Mean KE_i / (m_i |g| r_i) (r_i bounding radius).
  [[nodiscard]] double mean_kinetic_ratio() const;

  /// Active contacts of the current state (particle-particle, then particle-wall).
  [[nodiscard]] std::vector<ContactRecord> contacts() const;
  /// Number of stored tangential histories that are non-zero (for the history tests).
  [[nodiscard]] std::size_t active_histories() const;
  /// The tangential spring of the pair (i, j) or of particle i against wall w, if stored.
  [[nodiscard]] std::optional<Eigen::Vector3d> pair_history(std::size_t i, std::size_t j) const;
  [[nodiscard]] std::optional<Eigen::Vector3d> wall_history(std::size_t i, int wall) const;

  /// The current configuration as a Packing (shape-frame poses; domain from the boundary).
  [[nodiscard]] Packing packing() const;
  [[nodiscard]] const DemTimings& timings() const;
  [[nodiscard]] const ContactCounters& contact_counters() const;
  /// "spheres/frictionless" etc.: which compiled composition runs (for meta.json and benchmarks).
  [[nodiscard]] std::string composition() const;

  /// Non-spherical pairs whose bounding spheres overlap are first tested for separation along
  /// their previous contact normal (or, for a new pair, the line between the centres): a
  /// separating plane proves P < 0 exactly, and the narrow-phase solver is skipped (on by
  /// default). Switching it off runs the solver for every such pair; the forces are the same to
  /// the solver tolerance (tests/dem/test_perf_paths.cpp). For cross-checks and benchmarks.
  void set_separation_prefilter(bool on);

 private:
  void external_change(const std::function<void()>& change);
  /// Re-sorts the particle arrays spatially (Morton order) when due (see dem/src/reorder.hpp).
  void maybe_reorder(bool force);
  std::unique_ptr<detail::DemState> state_;
  std::unique_ptr<detail::DemStepper> stepper_;
  /// Index of the packing's particle i in the (spatially re-sorted) internal arrays. Every public
  /// accessor takes the packing's index and maps it through this table.
  std::vector<std::uint32_t> slot_;
  std::uint64_t builds_at_reorder_ = 0;
  double order_cell_ = 1.0;  ///< Morton cell, m (one mean diameter)
};

/// Progress of a deposition, for the stderr line.
struct DemProgress {
  double time = 0.0;
  std::uint64_t steps = 0;
  double steps_per_second = 0.0;
  double kinetic_energy = 0.0;
  std::size_t moving = 0;
  std::size_t particles = 0;
};

struct DepositionResult {
  Packing packing;  ///< settled state (shape-frame poses)
  std::vector<ContactRecord> contacts;
  EnergyBudget energy;
  DemTimings timings;
  ContactCounters contact_counters;
  std::string composition;
  double time_step = 0.0;
  double rayleigh_time = 0.0;
  std::uint64_t steps = 0;
  double simulated_time = 0.0;
  bool settled = false;
  double rest_time = 0.0;  ///< simulated time when the rest criterion first held (if settled)
  double mean_kinetic_ratio = 0.0;
  double max_speed = 0.0;
  double placement_height = 0.0;  ///< top of the initial column, m
  double mean_overlap_ratio = 0.0;  ///< mean over particle-particle contacts of delta / (2 r_mean)
  double max_overlap_ratio = 0.0;
  DemBoundary boundary;
};

/// The boundary of a scene's container for particles of the given assembly (width/radius chosen
/// from the assembly when the scene says 0).
DemBoundary make_dem_boundary(const DemScene& scene, const Packing& assembly);

/// Places the assembly's particles without overlaps above the floor (DemPlacement): returns the
/// packing with poses set. Deterministic for the seed. Throws if the container is too narrow.
Packing place_in_column(const Packing& assembly, const DemScene& scene, const DemBoundary& boundary,
                        std::uint64_t seed);

/// The whole deposition: assembly (scene.assembly or scene.assembly_file), placement, drop until
/// at rest (DemRestCriterion), settled state and contacts.
DepositionResult run_deposition(const DemScene& scene,
                                const std::function<void(const DemProgress&)>& progress = {},
                                const std::function<void(const DemSystem&, int frame)>& frame = {});

/// The same from a given initial packing (poses set, at rest) and boundary.
DepositionResult run_deposition(const DemScene& scene, const Packing& initial, const DemBoundary& boundary,
                                const std::function<void(const DemProgress&)>& progress = {},
                                const std::function<void(const DemSystem&, int frame)>& frame = {});

}  // namespace grainpack
