#pragma once
/// @file
/// Material of a DEM scene and the closed forms of Hertz contact mechanics that the contact law,
/// the time-step rule and the tests share. One material per scene (the spec's particles are all
/// of one kind); walls are made of the same material, as in the peer scene (../shared/peers/dem.md).
///
/// References: Hertz (1882) normal contact; Mindlin (1949) tangential stiffness; Tsuji, Tanaka &
/// Ishida (1992) and the LIGGGHTS `hertz` model (ALGORITHMS §4.1) for the restitution-based damping;
/// the Rayleigh-wave time step (ALGORITHMS §5).

#include <string>

namespace grainpack {

/// Material parameters, SI units.
struct Material {
  double young = 1.0e9;        ///< Young's modulus E, Pa
  double poisson = 0.3;        ///< Poisson ratio nu, in [0, 0.5)
  double density = 2650.0;     ///< kg/m^3
  double restitution = 0.5;    ///< normal coefficient of restitution e, in (0, 1]
  double friction = 0.5;       ///< Coulomb sliding friction mu, particle-particle
  double wall_friction = 0.5;  ///< Coulomb sliding friction mu, particle-wall
  double rolling_friction = 0.0;       ///< dimensionless rolling-resistance coefficient mu_r (torque mu_r R* F_n)
  double wall_rolling_friction = 0.0;  ///< same against walls

  /// Throws std::invalid_argument naming the field ("material.young: ...").
  void validate() const;

  /// Effective modulus of two bodies of this material: E* = E / (2 (1 - nu^2)), Pa.
  [[nodiscard]] double effective_young() const { return young / (2.0 * (1.0 - poisson * poisson)); }
  /// Effective shear modulus (LIGGGHTS form): G* = E / (4 (2 - nu)(1 + nu)), Pa.
  [[nodiscard]] double effective_shear() const { return young / (4.0 * (2.0 - poisson) * (1.0 + poisson)); }
  /// Shear modulus G = E / (2 (1 + nu)), Pa.
  [[nodiscard]] double shear_modulus() const { return young / (2.0 * (1.0 + poisson)); }
};

/// beta = ln e / sqrt(ln^2 e + pi^2) (<= 0; 0 for e = 1).
double restitution_beta(double restitution);

/// The damping prefactor c such that gamma = c sqrt(S m*) with S the Hertz tangent stiffness
/// (S_n = 2 E* a, S_t = 8 G* a): c = -2 sqrt(5/6) beta >= 0 (LIGGGHTS/Tsuji calibration).
double damping_prefactor(double restitution);

/// Rayleigh-wave time of a particle of radius r: T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766), s.
double rayleigh_time(const Material& material, double radius);

/// Duration of an elastic Hertz impact at normal speed v (closed form):
/// t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5), s.
double hertz_contact_time(double effective_mass, double effective_radius, double effective_young, double speed);

/// Static Hertz overlap under a normal load F: delta = (3 F / (4 E* sqrt(R*)))^(2/3), m.
double hertz_equilibrium_overlap(double load, double effective_radius, double effective_young);

/// The Young's modulus that keeps the static overlap of a Hertz contact carrying load F with
/// effective radius R* at delta (inverse of hertz_equilibrium_overlap for this Poisson ratio), Pa.
double young_for_overlap(double load, double effective_radius, double overlap, double poisson);

}  // namespace grainpack
