#pragma once
/// @file
/// Particle size distributions (of the major semi-length r, metres) and exact samplers.
/// The spec's distribution is the truncated log-normal of Eq. 8:
///   f(r) = 1 / (sqrt(2 pi) sigma r) exp(-(ln r - ln r0)^2 / (2 sigma^2)),  r in [r_min, r_max],
/// renormalised over the truncation interval; sigma is the standard deviation of ln r.
/// Sampling uses our own transforms of a std::mt19937_64 stream (std:: distributions are
/// implementation-defined), so a seed gives the same sizes on every platform.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace grainpack {

struct SizeDistribution {
  enum class Kind : unsigned char { truncated_lognormal, constant, uniform, discrete };
  Kind kind = Kind::truncated_lognormal;
  double r0 = 1.0;       ///< lognormal median exp(mu), m
  double sigma = 0.25;   ///< lognormal std-dev of ln r
  double r_min = 0.2;    ///< truncation / uniform lower bound, m
  double r_max = 2.5;    ///< truncation / uniform upper bound, m
  double constant = 1.0; ///< constant radius, m
  std::vector<double> values;   ///< discrete: radii, m
  std::vector<double> weights;  ///< discrete: relative weights (empty = equal)

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
  /// Probability density at r (1/m); 0 outside the support. Not defined for `discrete`.
  [[nodiscard]] double pdf(double r) const;
  /// Cumulative distribution at r.
  [[nodiscard]] double cdf(double r) const;
  /// One exact sample.
  double sample(std::mt19937_64& rng) const;
  /// Human-readable one-line description, e.g. "truncated log-normal r0=1 sigma=0.25 on [0.2, 2.5] m".
  [[nodiscard]] std::string describe() const;
  /// Mean radius E[r] (m), closed form for every kind.
  [[nodiscard]] double mean() const;
  /// Smallest and largest radius the distribution can produce (m).
  [[nodiscard]] double support_min() const;
  [[nodiscard]] double support_max() const;
};

/// One-sample Kolmogorov-Smirnov statistic D_n = sup_r |F_n(r) - cdf(r)| of `sample` against `d`
/// (two-sided; takes the sample by value because it sorts it). For continuous distributions,
/// sqrt(n) D_n > 1.6276 rejects at alpha = 0.01 (asymptotic Kolmogorov distribution).
double kolmogorov_smirnov_statistic(const SizeDistribution& d, std::vector<double> sample);
/// Asymptotic critical value of sqrt(n) D_n at alpha = 0.01.
inline constexpr double kolmogorov_critical_value_001 = 1.6276;

namespace detail {
/// Uniform number in the open interval (0, 1) from the top 53 bits of one generator word:
/// (k + 1/2) 2^-53. Platform-independent (unlike std::uniform_real_distribution).
double uniform_open01(std::mt19937_64& rng);
/// Standard normal CDF Phi(z) and its complement 1 - Phi(z), both via std::erfc (full relative
/// precision in their small tails).
double standard_normal_cdf(double z);
double standard_normal_ccdf(double z);
/// Phi^{-1}(p) for p in (0, 1): Acklam's rational approximation refined by Halley steps on
/// std::erfc; relative error ~1e-15 (tested). +-inf at p = 0, 1; NaN outside [0, 1].
double inverse_standard_normal_cdf(double p);
}  // namespace detail

}  // namespace grainpack
