#pragma once
// Internal: the mutable state of a DemSystem (MuJoCo's mjData side) in flat arrays indexed by
// particle (and by candidate pair for the contact history). Only simulation.cpp and the stepper
// templates see it.

#include "grainpack/dem/simulation.hpp"
#include "grainpack/geometry/neighbour_search.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <vector>

namespace grainpack::detail {

struct DemState {
  DemScene scene;
  DemBoundary boundary;
  std::size_t n = 0;
  bool all_spheres = true;
  bool contacts_enabled = true;
  int threads = 1;
  /// Narrow phase of non-spherical pairs: reject separated pairs along the previous normal (or the
  /// centre line) before calling the solver (stepper.cpp, separated_along). Exact; off only to
  /// cross-check the rejection against the full solve (DemSystem::set_separation_prefilter).
  bool separation_prefilter = true;

  // --- constant per particle ------------------------------------------------------------------
  std::vector<std::int64_t> ids;
  std::vector<std::string> names;
  std::vector<PolyEllipsoid> shapes;
  std::vector<double> mass, inv_mass;
  std::vector<double> radius;               ///< bounding radius about the centroid (sphere radius)
  std::vector<double> radius_limit;         ///< curvature-radius clamp: curvature_limit * max semi-axis
  std::vector<Eigen::Vector3d> inertia;     ///< principal moments, kg m^2
  std::vector<Eigen::Vector3d> c_body;      ///< centroid in the shape frame
  std::vector<Eigen::Quaterniond> q_pb;     ///< principal -> shape frame

  // --- dynamic per particle -------------------------------------------------------------------
  std::vector<Eigen::Vector3d> x;   ///< centroid, world
  std::vector<Eigen::Vector3d> v;   ///< centroid velocity
  std::vector<Eigen::Vector3d> f;   ///< force
  std::vector<Eigen::Quaterniond> q;///< principal -> world
  std::vector<Eigen::Vector3d> L;   ///< angular momentum about the centroid, world
  std::vector<Eigen::Vector3d> w;   ///< angular velocity, world
  std::vector<Eigen::Vector3d> tq;  ///< torque about the centroid
  std::vector<Pose> shape_pose;     ///< shape-frame pose (kept current for non-spheres)

  // --- broad phase ----------------------------------------------------------------------------
  std::unique_ptr<NeighbourSearch> search;
  std::vector<CandidatePair> candidates;
  std::vector<Eigen::Vector3d> x_at_build;
  double margin = 0.0;
  bool periodic = false;
  bool need_build = true;

  // --- candidate pairs and their history (sorted by (i, j)) ----------------------------------
  std::vector<std::uint32_t> pi, pj;
  std::vector<Eigen::Vector3d> pshift;
  std::vector<Eigen::Vector3d> shear;        ///< tangential spring xi, m (zero when apart)
  std::vector<Eigen::Vector3d> prev_normal;  ///< warm start of the narrow phase (zero = none)

  // --- walls ----------------------------------------------------------------------------------
  int walls = 0;                               ///< planes (+1 if a cylinder)
  std::vector<Eigen::Vector3d> wall_shear;     ///< n * walls

  // --- per-thread scratch ---------------------------------------------------------------------
  std::vector<std::vector<Eigen::Vector3d>> tf, ttq;
  std::vector<DissipationTally> tally;
  std::vector<ContactCounters> counters;

  // --- globals of the run ---------------------------------------------------------------------
  Eigen::Vector3d g = Eigen::Vector3d(0, 0, -9.81);
  ContactConstants pp, pw;
  double dt = 0.0;
  double t_rayleigh = 0.0;
  double time = 0.0;
  std::uint64_t steps = 0;
  EnergyBudget budget;       ///< cumulative dissipation + last measured elastic energy
  double energy_scale = 0.0; ///< J, for the growth check
  ContactCounters total_counters;
  DemTimings timings;
};

/// One compiled composition of the contact law and geometry; chosen once per system.
class DemStepper {
 public:
  virtual ~DemStepper() = default;
  /// One full step; `measure` also fills the elastic energies of the tally.
  virtual void advance(DemState& s, bool measure) = 0;
  /// A force pass that changes no state: elastic energies into `tally`, records into `records`.
  virtual void inspect(DemState& s, DissipationTally& tally, std::vector<ContactRecord>* records) = 0;
  /// Forces and torques of the current state without advancing (dt = 0: history unchanged).
  virtual void prime(DemState& s) = 0;
  virtual std::string name() const = 0;
};

std::unique_ptr<DemStepper> make_dem_stepper(const DemEffects& effects, bool all_spheres);

}  // namespace grainpack::detail
