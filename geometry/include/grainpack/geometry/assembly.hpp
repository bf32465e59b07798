#pragma once
/// @file
/// Particle assemblies: the same particles for both generators (spec §2.3). An assembly is a
/// Packing whose poses are not yet meaningful (identity at the origin), written as packing.csv with
/// meta.json "method": "assembly", so that `pack mc` and `pack dem` read the very same particles.

#include "grainpack/geometry/packing.hpp"
#include "grainpack/geometry/poly_ellipsoid.hpp"
#include "grainpack/geometry/size_distribution.hpp"
#include "grainpack/geometry/svg_plot.hpp"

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
/// The sizes are the first N draws of std::mt19937_64(seed) through SizeDistribution::sample, in
/// id order, so a (spec, seed) pair names the same particles on every platform. Shapes are
/// scaled_shape(shape_ratios, r_i), poses identity at the origin, domain unbounded.
Packing make_assembly(const AssemblySpec& spec);
/// The spec as JSON (for meta.json) and back.
nlohmann::json assembly_spec_to_json(const AssemblySpec& spec);
/// Inverse of assembly_spec_to_json; unknown keys, wrong types and invalid values are
/// std::invalid_argument naming `where` and the key. Missing keys keep the AssemblySpec defaults.
AssemblySpec assembly_spec_from_json(const nlohmann::json& j, const std::string& where = "assembly");

/// SizeDistribution <-> JSON: {"kind": "truncated_lognormal", "r0": 1, "sigma": 0.25, "r_min": 0.2,
/// "r_max": 2.5} | {"kind": "constant", "radius": 1} | {"kind": "uniform", "r_min", "r_max"} |
/// {"kind": "discrete", "values": [...], "weights": [...] (optional)}. Lengths in metres.
nlohmann::json size_distribution_to_json(const SizeDistribution& d);
SizeDistribution size_distribution_from_json(const nlohmann::json& j, const std::string& where = "sizes");

/// meta.json content of an assembly: {"method": "assembly", "seed", "parameters": spec, "sizes":
/// summary of the drawn sizes (min, max, mean, analytic mean, solid volume)}.
nlohmann::json assembly_meta(const AssemblySpec& spec, const Packing& assembly);

/// The major semi-lengths r_i = max semi-axis of each particle (m), in particle order.
std::vector<double> major_semi_lengths(const Packing& packing);

/// Spec Fig. 3: histogram of the sampled r (as a probability density, `bins` equal bins over the
/// distribution's support) against the analytic pdf (continuous kinds), with N, seed and the
/// Kolmogorov-Smirnov statistic in the subtitle. Write it with .write("sizes.svg").
SvgPlot size_histogram_plot(const SizeDistribution& sizes, const std::vector<double>& radii, int bins = 40,
                            const std::string& title = "Particle size distribution (spec Fig. 3)",
                            const std::string& subtitle = {});

}  // namespace grainpack
