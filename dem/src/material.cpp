#include "grainpack/dem/material.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace grainpack {

namespace {
void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("material." + field + ": " + what);
}
}  // namespace

void Material::validate() const {
  require(std::isfinite(young) && young > 0.0, "young", "must be a positive number of Pa");
  require(std::isfinite(poisson) && poisson >= 0.0 && poisson < 0.5, "poisson", "must be in [0, 0.5)");
  require(std::isfinite(density) && density > 0.0, "density", "must be a positive number of kg/m^3");
  require(std::isfinite(restitution) && restitution > 0.0 && restitution <= 1.0, "restitution", "must be in (0, 1]");
  require(std::isfinite(friction) && friction >= 0.0, "friction", "must be >= 0");
  require(std::isfinite(wall_friction) && wall_friction >= 0.0, "wall_friction", "must be >= 0");
  require(std::isfinite(rolling_friction) && rolling_friction >= 0.0, "rolling_friction", "must be >= 0");
  require(std::isfinite(wall_rolling_friction) && wall_rolling_friction >= 0.0, "wall_rolling_friction",
          "must be >= 0");
}

double restitution_beta(double restitution) {
  const double l = std::log(restitution);
  return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

double damping_prefactor(double restitution) { return -2.0 * std::sqrt(5.0 / 6.0) * restitution_beta(restitution); }

double rayleigh_time(const Material& m, double radius) {
  return std::numbers::pi * radius * std::sqrt(m.density / m.shear_modulus()) / (0.1631 * m.poisson + 0.8766);
}

double hertz_contact_time(double effective_mass, double effective_radius, double effective_young, double speed) {
  return 2.87 * std::pow(effective_mass * effective_mass /
                             (effective_radius * effective_young * effective_young * speed),
                         0.2);
}

double hertz_equilibrium_overlap(double load, double effective_radius, double effective_young) {
  return std::pow(3.0 * load / (4.0 * effective_young * std::sqrt(effective_radius)), 2.0 / 3.0);
}

double young_for_overlap(double load, double effective_radius, double overlap, double poisson) {
  const double e_star = 3.0 * load / (4.0 * std::sqrt(effective_radius) * std::pow(overlap, 1.5));
  return e_star * 2.0 * (1.0 - poisson * poisson);
}

}  // namespace grainpack
