#pragma once
// Small assemblies for the packer tests, built here (not with make_assembly) so that the packer is
// tested on inputs whose sizes the test controls exactly.
#include "grainpack/geometry/packing.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <cmath>
#include <random>
#include <string>

namespace mc_test {

// Log-normal (ln r ~ N(0, sigma)) truncated to [0.2, 2.5] by rejection, Box-Muller on our own
// uniforms so the numbers do not depend on the standard library; sigma = 0 gives monodisperse r = 1.
inline grainpack::Packing assembly(const std::string& preset, std::size_t n, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  auto u = [&] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  grainpack::Packing p;
  for (std::size_t i = 0; i < n; ++i) {
    double r = 1.0;
    if (sigma > 0.0) {
      do {
        r = std::exp(sigma * std::sqrt(-2.0 * std::log(u())) * std::cos(6.283185307179586 * u()));
      } while (r < 0.2 || r > 2.5);
    }
    p.add(static_cast<std::int64_t>(i), preset, grainpack::make_preset_shape(preset, r), grainpack::Pose{});
  }
  return p;
}

}  // namespace mc_test
