#pragma once
/// @file
/// Fabric tensors (Satake 1982; Oda 1982) and the Rothenburg-Bathurst-type anisotropy.
///   F_ij = <n_i n_j> (tr F = 1),  F'_ij = F_ij - delta_ij / 3,
///   E(n) = (1/4 pi)(1 + a_ij n_i n_j) with a_ij = (15/2) F'_ij,  a = sqrt((3/2) a_ij a_ij).
/// For an isotropic set of N unit vectors a is O(1/sqrt N) (finite-sample noise, ALGORITHMS §6.3).
/// Contact-normal fabric uses the true contact normals of the narrow phase (not centre-to-centre
/// lines, which differ for non-spheres). The orientation fabric Phi_ij = <u_i u_j> uses each
/// particle's major axis u (the body axis of largest extent a_k^+ + a_k^-; when two axes tie for
/// the largest, as for oblate spheroids and half-domes, the unique shortest axis, i.e. the symmetry
/// axis), undefined for spheres.

#include "grainpack/geometry/packing.hpp"
#include "grainpack/metrics/contact_network.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace grainpack {

struct FabricTensor {
  Eigen::Matrix3d tensor = Eigen::Matrix3d::Zero();    ///< F (or Phi)
  Eigen::Matrix3d deviator = Eigen::Matrix3d::Zero();  ///< F - I/3
  double anisotropy = 0.0;                             ///< a = sqrt(3/2 a_ij a_ij), a_ij = 15/2 F'_ij
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();   ///< ascending
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  ///< columns, matching eigenvalues
  /// Angle (rad) between the major eigenvector and the vertical z axis, in [0, pi/2].
  double major_axis_tilt = 0.0;
  std::size_t count = 0;  ///< vectors averaged
};

/// Fabric of a set of (not necessarily unit: each is normalised; zero vectors skipped) vectors.
FabricTensor fabric_from_vectors(const std::vector<Eigen::Vector3d>& vectors);

/// Contact-normal fabric of the particle-particle contacts with relative gap <= tolerance.
/// `mask` (optional): only contacts with at least one end in the mask.
FabricTensor contact_normal_fabric(const ContactNetwork& network, double tolerance,
                                   const std::vector<bool>* mask = nullptr);

/// Orientation fabric of the major axes; spheres (no major axis) are skipped; count = 0 for a
/// packing of spheres (tensor then I/3 by convention, anisotropy 0).
FabricTensor orientation_fabric(const Packing& packing, const std::vector<bool>* mask = nullptr);

/// Finite-sample noise of the anisotropy scalar a of an isotropic set: the p-quantile of a for
/// `count` independent uniform unit vectors (or axes). The deviator F' lives in the 5-dimensional
/// space of traceless symmetric matrices, on which the isotropic covariance is a multiple of the
/// identity, so N a^2 / 56.25 -> chi^2_5 / 5 as N grows (E[N a^2] = 56.25 exactly for every N):
///     a_p = 7.5 sqrt(q_p / (5 N)),  q_p the p-quantile of chi^2_5,
/// e.g. a_0.5 = 6.91/sqrt(N), a_0.99 = 13.03/sqrt(N); the mean of a is 7.14/sqrt(N). This is the
/// bound to hold an isotropic packing's a against, with N the number of contacts (N_c) for the
/// contact fabric and of particles for the orientation fabric (docs/metrics.md measures how well
/// MC packings follow it). Preconditions: count >= 1, 0 < p < 1 (else std::invalid_argument).
double isotropic_anisotropy_quantile(std::size_t count, double p);

/// The world-frame major axis of a posed shape (unit), or zero for a sphere.
Eigen::Vector3d major_axis(const PolyEllipsoid& shape, const Pose& pose);

}  // namespace grainpack
