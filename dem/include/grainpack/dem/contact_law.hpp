#pragma once
/// @file
/// The DEM contact law as a compile-time composition (MercuryDPM-style
/// `Species<Normal, Friction, Damping, Rolling>` with empty defaults): a part that a scene does
/// not ask for is an `enabled = false` type whose functions are never instantiated, so the
/// time loop pays nothing for it — no branches, no history storage, no rotation.
///
/// Physics (ALGORITHMS §4.1, the LIGGGHTS `hertz` + `tangential history` model):
///  * Hertz normal force (Hertz 1882):  a = sqrt(R* delta), k_n = (4/3) E* a, F_el = k_n delta.
///  * Restitution damping (Tsuji et al. 1992 calibration): gamma_n = c sqrt(2 E* a m*),
///    gamma_t = c sqrt(8 G* a m*), c = -2 sqrt(5/6) beta(e); F_n = F_el + gamma_n d(delta)/dt,
///    clipped at 0 (no attraction while the bodies separate).
///  * Mindlin (1949) tangential spring with history: xi += v_t dt, kept in the current tangent
///    plane (magnitude preserved), k_t = 8 G* a, F_t = -k_t xi - gamma_t v_t;
///    Coulomb: if k_t |xi| > mu F_n the spring is reset to xi = mu F_n / k_t along itself and
///    F_t = -mu F_n xi/|xi| (no damping while sliding).
///  * Rolling resistance (optional): a constant-magnitude torque -mu_r R* F_n w_rel/|w_rel|
///    (the "constant directional torque" model of Ai et al. 2011, type A), switched off below a
///    tiny relative spin so that it cannot chatter about zero.
///
/// Sign convention: n points from body A to body B; delta > 0 is the overlap; v_rel is the
/// velocity of B's contact point minus A's; the returned force and torque act on B (A gets minus
/// the force; its torque is assembled by the caller from the lever arms).

#include "grainpack/dem/material.hpp"

#include <Eigen/Core>

#include <cmath>

namespace grainpack {

/// Constants of one kind of contact (particle-particle or particle-wall), from the material.
struct ContactConstants {
  double effective_young = 0.0;  ///< E*, Pa
  double effective_shear = 0.0;  ///< G*, Pa
  double damping = 0.0;          ///< c = -2 sqrt(5/6) beta(e), dimensionless
  double friction = 0.0;         ///< mu
  double rolling_friction = 0.0; ///< mu_r
};

/// What the geometry and kinematics of one contact give the law.
struct ContactKinematics {
  Eigen::Vector3d normal;       ///< unit, from A to B
  double overlap = 0.0;         ///< delta > 0, m
  double effective_radius = 0.0;///< R*, m
  double effective_mass = 0.0;  ///< m*, kg
  Eigen::Vector3d v_rel;        ///< velocity of B's contact point minus A's, m/s
  Eigen::Vector3d w_rel = Eigen::Vector3d::Zero();  ///< w_B - w_A (only read by rolling resistance)
};

/// Per-thread energy bookkeeping of the contact law, J.
struct DissipationTally {
  double damping = 0.0;   ///< work of the viscous forces (>= 0)
  double friction = 0.0;  ///< work of Coulomb sliding (>= 0)
  double rolling = 0.0;   ///< work of the rolling-resistance torque (>= 0)
  double elastic_normal = 0.0;      ///< stored (2/5) k_n delta^2 (only filled on measuring steps)
  double elastic_tangential = 0.0;  ///< stored (1/2) k_t |xi|^2 (only filled on measuring steps)
  void add(const DissipationTally& o) {
    damping += o.damping;
    friction += o.friction;
    rolling += o.rolling;
    elastic_normal += o.elastic_normal;
    elastic_tangential += o.elastic_tangential;
  }
};

// --- normal parts ---------------------------------------------------------------------------------
/// Hertz normal spring: the only normal law; kept as a part so that others (linear, JKR) can join.
struct HertzNormal {
  static constexpr bool enabled = true;
};

// --- damping parts --------------------------------------------------------------------------------
struct NoDamping {
  static constexpr bool enabled = false;
};
/// Restitution-based viscous damping, normal and tangential (ALGORITHMS §4.1).
struct RestitutionDamping {
  static constexpr bool enabled = true;
};

// --- friction parts -------------------------------------------------------------------------------
struct NoFriction {
  static constexpr bool enabled = false;
};
/// Mindlin tangential spring with history and the Coulomb limit.
struct MindlinFriction {
  static constexpr bool enabled = true;
};

// --- rolling parts --------------------------------------------------------------------------------
struct NoRolling {
  static constexpr bool enabled = false;
};
/// Constant-torque rolling resistance (Ai et al. 2011, model A).
struct ConstantTorqueRolling {
  static constexpr bool enabled = true;
};

/// The composition. `needs_rotation` tells the integrator whether torques can arise on spheres.
template <class Normal = HertzNormal, class Friction = NoFriction, class Damping = NoDamping, class Rolling = NoRolling>
struct Species {
  using normal_type = Normal;
  using friction_type = Friction;
  using damping_type = Damping;
  using rolling_type = Rolling;
  static constexpr bool friction = Friction::enabled;
  static constexpr bool damping = Damping::enabled;
  static constexpr bool rolling = Rolling::enabled;
  static constexpr bool needs_rotation = friction || rolling;
};

/// Result of one contact: force and torque on B (world frame), and the normal force magnitude.
struct ContactLawForce {
  Eigen::Vector3d force;                               ///< on B, N
  Eigen::Vector3d rolling_torque = Eigen::Vector3d::Zero();  ///< on B (A gets minus), N m
  double normal_force = 0.0;  ///< F_n, N (negative only at the very end of a damped rebound)
  Eigen::Vector3d tangential_force = Eigen::Vector3d::Zero();  ///< on B, N
};

/// Evaluates the composed law for one contact. `shear` is the contact's tangential history xi
/// (m; read and updated; ignored without friction). `measure` adds the stored elastic energies.
template <class S, bool measure>
inline ContactLawForce evaluate_contact(const ContactKinematics& k, const ContactConstants& c, Eigen::Vector3d& shear,
                                     double dt, DissipationTally& tally) {
  ContactLawForce out;
  const double a = std::sqrt(k.effective_radius * k.overlap);  // contact radius, m
  const double kn = (4.0 / 3.0) * c.effective_young * a;
  const double f_el = kn * k.overlap;
  const double vn = k.v_rel.dot(k.normal);  // > 0 while separating
  double fn = f_el;
  if constexpr (S::damping) {
    const double gamma_n = c.damping * std::sqrt(2.0 * c.effective_young * a * k.effective_mass);
    // Not clipped at zero: the Tsuji/LIGGGHTS calibration of gamma_n against e assumes the
    // damping force acts to the end of the contact (clipping raises e = 0.5 to 0.55).
    fn = f_el - gamma_n * vn;
    tally.damping += gamma_n * vn * vn * dt;  // viscous work removed this step
  }
  out.normal_force = fn;
  out.force = fn * k.normal;
  if constexpr (measure) tally.elastic_normal += 0.4 * kn * k.overlap * k.overlap;

  if constexpr (S::friction) {
    const Eigen::Vector3d vt = k.v_rel - vn * k.normal;
    // Keep the history in the current tangent plane, magnitude preserved (the contact frame rotates).
    const double old_norm2 = shear.squaredNorm();
    shear -= shear.dot(k.normal) * k.normal;
    const double new_norm2 = shear.squaredNorm();
    if (new_norm2 > 0.0) shear *= std::sqrt(old_norm2 / new_norm2);
    shear += vt * dt;
    const double kt = 8.0 * c.effective_shear * a;
    Eigen::Vector3d ft = -kt * shear;
    const double ft_max = c.friction * std::abs(fn);
    const double ft_spring2 = ft.squaredNorm();
    if (ft_spring2 > ft_max * ft_max) {
      // Sliding: the spring yields to the Coulomb limit; the energy above it is dissipated.
      const double ft_spring = std::sqrt(ft_spring2);
      const double scale = ft_max / ft_spring;
      tally.friction += ft_max * (ft_spring - ft_max) / kt;  // Coulomb force x slip length
      shear *= scale;
      ft *= scale;
    } else if constexpr (S::damping) {
      const double gamma_t = c.damping * std::sqrt(8.0 * c.effective_shear * a * k.effective_mass);
      ft -= gamma_t * vt;
      tally.damping += gamma_t * vt.squaredNorm() * dt;
    }
    out.tangential_force = ft;
    out.force += ft;
    if constexpr (measure) tally.elastic_tangential += 0.5 * kt * shear.squaredNorm();
  }

  if constexpr (S::rolling) {
    const double w = k.w_rel.norm();
    // Below 1e-9 rad/s the direction is noise; a constant torque there would only chatter.
    if (w > 1e-9) {
      const double torque = c.rolling_friction * k.effective_radius * fn;
      out.rolling_torque = -(torque / w) * k.w_rel;
      tally.rolling += torque * w * dt;
    }
  }
  return out;
}

}  // namespace grainpack
