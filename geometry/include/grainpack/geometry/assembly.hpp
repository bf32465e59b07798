#pragma once
/// @file
/// Particle assemblies: the same particles for both generators (spec §2.3). An assembly is a
/// Packing whose poses are not yet meaningful (identity at the origin), written as packing.csv with
/// meta.json "method": "assembly", so that `pack mc` and `pack dem` read the very same particles.

#include "grainpack/geometry/packing.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"
#include "grainpack/geometry/size_distribution.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace grainpack {

struct AssemblySpec {
  std::string shape_name = "sphere";    ///< preset name, or "custom" when ratios were given
  SemiAxes shape_ratios = {1, 1, 1, 1, 1, 1};  ///< fractions of the major semi-length (max 1)
  std::size_t count = 1000;
  SizeDistribution sizes;               ///< of the major semi-length r
  std::uint64_t seed = 1;
  void validate() const;                ///< throws std::invalid_argument naming the field
};

/// N particles, major semi-length r_i drawn from spec.sizes with spec.seed; ids 0..N-1.
Packing make_assembly(const AssemblySpec& spec);
/// The spec as JSON (for meta.json) and back.
nlohmann::json assembly_spec_to_json(const AssemblySpec& spec);

}  // namespace grainpack
