#pragma once
/// @file
/// The extended Monte Carlo packer (spec §2.1: He, Ekere & Cai 1999, extended with rotations for
/// ellipsoids and poly-ellipsoids). Collective rearrangement: particles start at an unphysically
/// high packing fraction Phi0 with overlaps; every sweep moves every overlapped particle by the
/// combination of its pairwise translation vectors t_ij (Eq. 3) and rotation vectors r_ij (Eq. 4);
/// the domain grows when the overlaps stop shrinking; the run ends when the mean relative overlap
/// falls below a tolerance. docs/mc.md documents each choice and measures the alternatives.
///
/// Conventions: Delta_ij = witness_j - witness_i (the spec's "overlap vector pointing from point i
/// to point j"; contact.hpp's witness_b - witness_a), which for an overlapping pair points from j
/// towards i, so moving i by +t_ij separates the pair. d_i = witness_i - centroid_i. Rotations are
/// about the centroid. Lengths in metres, masses per unit density (volumes, m^3).

#include "grainpack/geometry/contact.hpp"
#include "grainpack/geometry/packing.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace grainpack {

/// How Delta is split between the two particles of a pair.
enum class McMassSplit : unsigned char {
  spec,             ///< Eq. 3 as written: t_ij = m_i / (m_i + m_j) Delta (the heavier particle moves more)
  centre_of_mass,   ///< t_ij = m_j / (m_i + m_j) Delta: the pair's centre of mass stays put
};

/// How a particle's pairwise vectors are combined.
enum class McCombine : unsigned char {
  sum,      ///< Eqs. 5-6 as written: T_i = sum_j t_ij, R_i = sum_j r_ij
  average,  ///< Eq. 2 (He et al. 1999): T_i = (1/n_i) sum_j t_ij, same for the rotation
};

/// How r_ij = d_i x t_ij (units m^2) becomes a rotation.
enum class McRotation : unsigned char {
  as_written,  ///< the rotation vector theta_i = R_i read in SI units (1 m^2 -> 1 rad): not scale-free
  normalised,  ///< theta_ij = (d_i x t_ij) / |d_i|^2, the least-squares small rotation moving the
               ///< witness point by the tangential part of t_ij (scale-free)
  none,        ///< translations only
};

enum class McBoundary : unsigned char {
  periodic,   ///< periodic cube (the spec's choice, the bulk value)
  container,  ///< the DEM's box: floor and four side walls as hard constraints, open top
};

[[nodiscard]] const char* to_string(McMassSplit v);
[[nodiscard]] const char* to_string(McCombine v);
[[nodiscard]] const char* to_string(McRotation v);
[[nodiscard]] const char* to_string(McBoundary v);

/// Progress of a run, reported every McOptions::progress_interval seconds.
struct McProgress {
  std::int64_t sweep = 0;
  double mean_overlap = 0.0;  ///< mean relative overlap over overlapping pairs
  double max_overlap = 0.0;
  double phi = 0.0;            ///< current packing fraction
  std::int64_t growths = 0;    ///< domain growth steps so far
  double elapsed = 0.0;        ///< s since the start of run_mc
};

struct McOptions {
  std::uint64_t seed = 1;  ///< initial positions and orientations
  int threads = 0;         ///< OpenMP threads; 0 = the OpenMP default
  double phi0 = 0.86;      ///< initial packing fraction (Eq. 1), in (0, 1]
  McBoundary boundary = McBoundary::periodic;
  /// Stop when the mean relative overlap (over overlapping pairs) is below this.
  double tolerance = 1e-4;
  std::int64_t max_sweeps = 200000;  ///< sweep cap: the run ends unconverged with the partial state
  double max_seconds = 0.0;          ///< wall-time cap (0 = none), treated like the sweep cap
  McMassSplit mass_split = McMassSplit::spec;
  McCombine combine = McCombine::sum;
  McRotation rotation = McRotation::as_written;
  /// Under-relaxation factor omega in (0, 1]: T_i and theta_i are multiplied by it.
  double relaxation = 1.0;
  // --- domain growth (docs/mc.md "Domain growth") ------------------------------------------------
  /// When the sum of relative overlaps has dropped by less than `growth_stall_fraction` over the
  /// last `growth_window` sweeps, the domain and all centroids are scaled affinely by
  /// (1 + growth_rate * mean relative overlap). Smaller rates grow more gently and pack denser.
  double growth_rate = 0.05;
  int growth_window = 10;
  double growth_stall_fraction = 0.05;
  // --- numerics ------------------------------------------------------------------------------------
  /// Verlet margin of the broad phase, relative to the mean bounding radius: candidate pairs are
  /// rebuilt only when a centroid has moved farther than the margin since the last build.
  double verlet_margin = 0.3;
  /// Relative tolerance handed to the narrow phase (ContactOptions::relative_tolerance).
  double contact_tolerance = 1e-10;
  /// Warm-start the narrow phase from the previous sweep's normal of each pair.
  bool warm_start = true;
  // --- reporting -----------------------------------------------------------------------------------
  double progress_interval = 2.0;  ///< s between progress callbacks (<= 0: every sweep)
  std::function<void(const McProgress&)> progress;  ///< may be empty
};

struct McResult {
  bool converged = false;
  std::string stop_reason;  ///< "tolerance reached", "sweep cap (N) reached", "time cap (S s) reached"
  std::int64_t sweeps = 0;  ///< sweeps whose moves were applied
  std::int64_t growths = 0;
  std::int64_t rebuilds = 0;         ///< broad-phase rebuilds
  double initial_length = 0.0;       ///< L0 (Eq. 1), m
  double phi_initial = 0.0;
  double phi = 0.0;                  ///< final packing fraction (solid volume / domain volume)
  double mean_overlap = 0.0;         ///< final mean relative overlap over overlapping pairs
  double max_overlap = 0.0;          ///< final max relative overlap
  std::int64_t overlapping_pairs = 0;   ///< in the final state (particle-particle)
  std::int64_t wall_contacts = 0;       ///< overlapping particle-wall pairs in the final state
  double seconds_total = 0.0;
  double seconds_broad = 0.0;    ///< broad-phase builds
  double seconds_narrow = 0.0;   ///< contact queries and statistics
  double seconds_update = 0.0;   ///< combining and applying moves, growth
  ContactCounters contact_counters;  ///< summed over threads
  /// Pairs with a non-sphere, within their bounding spheres, that an exact separating-axis test
  /// rejected before the narrow phase (docs/mc.md "The algorithm as implemented", item 2), by
  /// test: the pair's last normal, the centre line; and the narrow-phase queries that found the
  /// pair apart (what the rejections missed). Summed over sweeps.
  std::int64_t rejected_previous_normal = 0;
  std::int64_t rejected_centre_line = 0;
  std::int64_t solver_separated = 0;
  /// Broad-phase candidate pairs (the Verlet list: bounding spheres within 2 margins) summed over
  /// the narrow phases; divided by sweeps and N, the candidates per particle.
  std::int64_t candidate_pairs = 0;
};

/// Relative overlap of a particle pair: P / (R_i + R_j), R the volume-equivalent radius; against a
/// wall: P / R_i (the pair with the particle's mirror image).
double relative_overlap(double penetration, double equivalent_radius_i, double equivalent_radius_j);

/// Eq. 1: L0 = (sum v_i / Phi0)^(1/3).
double initial_domain_length(const Packing& assembly, double phi0);

/// The initial state (spec §2.1): the assembly's particles at uniform random centroids in the cube
/// of side L0 and with uniform random orientations (uniform on SO(3)), domain periodic or the
/// container. Deterministic for the seed. Throws std::invalid_argument on an empty assembly or bad Phi0.
Packing make_mc_initial_state(const Packing& assembly, const McOptions& options);

/// Runs the packer in place on `packing` (typically from make_mc_initial_state): on return it
/// holds the final (or, unconverged, the partial) state, positions wrapped into a periodic box.
/// The domain must be a periodic_box or a box_container.
McResult run_mc(Packing& packing, const McOptions& options);

/// Convenience: make_mc_initial_state + run_mc.
McResult pack_mc(const Packing& assembly, const McOptions& options, Packing& out);

/// Packing fraction: solid volume / domain volume; for a container the height is the highest
/// particle point above the floor.
double packing_fraction(const Packing& packing);

namespace detail {
/// The particles of `packing` in the Morton (Z-curve) order of their centroids over the centroids'
/// bounding box (10 bits per axis); ties in packing order. run_mc processes particles in this
/// order for memory locality. Returns a permutation of 0..N-1.
std::vector<std::uint32_t> morton_order(const Packing& packing);

/// The exact separating-axis rejection run_mc tries before the narrow phase on a pair with a
/// non-sphere (the same code): along `previous_normal` (if not nullptr; unit), then along the
/// centre line. Returns 0 if neither separates the bodies, else 1 (previous normal) or 2 (centre
/// line); a non-zero verdict means the bodies are apart by more than 1e-13 of their size.
int separating_axis_test(const PolyEllipsoid& a, const Pose& pose_a, const PolyEllipsoid& b, const Pose& pose_b,
                         const Eigen::Vector3d* previous_normal);

/// An upper bound of max over the surface of |x - point| (body frame, m), at most ~1e-4 of the
/// largest semi-axis above the true value: branch and bound over each octant's patch with a
/// rigorous second-order bound (packing/src/bounding_sphere.cpp). About 0.01-10 ms per call.
double farthest_surface_distance(const PolyEllipsoid& shape, const Eigen::Vector3d& point);

/// A sphere that contains the body: centre in the body frame (about the geometric centre), m.
struct BoundingSphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// The smallest of the spheres about the centroid (PolyEllipsoid::bounding_radius_about_centroid)
/// and about a few candidate centres (per axis the geometric centre or the middle of the extent),
/// each with the radius farthest_surface_distance. Always contains the body; for a sphere or an
/// ellipsoid it is the sphere of radius max_semi_axis() about the centre; for the carrot the
/// minimal sphere (0.7 r about x1 = 0.3 r, instead of 0.775 r about the centroid). run_mc's broad
/// phase uses it for poly-ellipsoids.
BoundingSphere enclosing_sphere(const PolyEllipsoid& shape);
}  // namespace detail

}  // namespace grainpack
