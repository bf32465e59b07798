// Particle size distributions (spec §2.3, Eq. 8) and their exact samplers.
//
// The truncated log-normal is sampled by inverse transform: ln r = ln r0 + sigma z with z a standard
// normal truncated to [z_min, z_max]; z = Phi^{-1}(Phi(z_min) + u (Phi(z_max) - Phi(z_min))) with u
// uniform. No rejection, so every draw consumes exactly one 64-bit word of the generator and a seed
// fixes the sizes on every platform (our own uniform conversion, no std:: distributions).
#include "grainpack/geometry/size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace grainpack {
namespace detail {

namespace {
constexpr double sqrt_half = 0.70710678118654752440084436210484903928;
constexpr double sqrt_two_pi = 2.5066282746310005024157652848110452530;
}  // namespace

double uniform_open01(std::mt19937_64& rng) {
  // The top 53 bits, centred in their cell: (k + 0.5) / 2^53, k in [0, 2^53). Never 0 or 1, so
  // log(u) and Phi^{-1}(u) are always finite; every value is exact in binary64.
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

double standard_normal_cdf(double z) { return 0.5 * std::erfc(-z * sqrt_half); }

double standard_normal_ccdf(double z) { return 0.5 * std::erfc(z * sqrt_half); }

double inverse_standard_normal_cdf(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    if (p == 0.0) return -HUGE_VAL;
    if (p == 1.0) return HUGE_VAL;
    return std::nan("");
  }
  // Work in the lower half, where p carries full relative precision; the upper half follows by
  // symmetry, z(p) = -z(1 - p). (Callers that know 1 - p more accurately than p should pass it
  // directly and negate; the sampler does.)
  if (p > 0.5) return -inverse_standard_normal_cdf(1.0 - p);

  // Starting value: P. J. Acklam's rational approximations (relative error < 1.2e-9), a central
  // one for p >= 0.02425 and a tail one in sqrt(-2 ln p) below.
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((-7.784894002430293e-03 * q - 3.223964580411365e-01) * q - 2.400758277161838e+00) * q -
           2.549732539343734e+00) * q + 4.374664141464968e+00) * q + 2.938163982698783e+00) /
        ((((7.784695709041462e-03 * q + 3.224671290700398e-01) * q + 2.445134137142996e+00) * q +
          3.754408661907416e+00) * q + 1.0);
  } else {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((-3.969683028665376e+01 * r + 2.209460984245205e+02) * r - 2.759285104469687e+02) * r +
           1.383577518672690e+02) * r - 3.066479806614716e+01) * r + 2.506628277459239e+00) * q /
        (((((-5.447609879822406e+01 * r + 1.615858368580409e+02) * r - 1.556989798598866e+02) * r +
           6.680131188771972e+01) * r - 1.328068155288572e+01) * r + 1.0);
  }
  // Halley refinement on Phi(x) - p = 0 with Phi from std::erfc (accurate to a few ulps in the
  // lower tail). Halley is cubically convergent: 1e-9 -> round-off in one step; the second step
  // is a guard for the region near p = 0.5 where the rational approximation is least accurate.
  for (int it = 0; it < 2; ++it) {
    const double e = standard_normal_cdf(x) - p;
    const double u = e * sqrt_two_pi * std::exp(0.5 * x * x);
    x -= u / (1.0 + 0.5 * x * u);
  }
  return x;
}

}  // namespace detail

namespace {

using Kind = SizeDistribution::Kind;

[[noreturn]] void bad(const std::string& field, const std::string& what, double value) {
  std::ostringstream msg;
  msg.precision(17);
  msg << "size distribution: " << field << " " << what << ", got " << value;
  throw std::invalid_argument(msg.str());
}

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

// Standardised truncation bounds and the probability mass between them, computed from whichever
// tail keeps full precision (both bounds in one tail: difference of that tail's probabilities).
struct LognormalTruncation {
  double z_min, z_max;
  double cdf_lo, cdf_hi;    // Phi(z_min), Phi(z_max)
  double ccdf_lo, ccdf_hi;  // 1 - Phi(z_min), 1 - Phi(z_max)
  double mass;
};

LognormalTruncation truncation(const SizeDistribution& d) {
  LognormalTruncation t{};
  t.z_min = (std::log(d.r_min) - std::log(d.r0)) / d.sigma;
  t.z_max = (std::log(d.r_max) - std::log(d.r0)) / d.sigma;
  t.cdf_lo = detail::standard_normal_cdf(t.z_min);
  t.cdf_hi = detail::standard_normal_cdf(t.z_max);
  t.ccdf_lo = detail::standard_normal_ccdf(t.z_min);
  t.ccdf_hi = detail::standard_normal_ccdf(t.z_max);
  if (t.z_max <= 0.0)
    t.mass = t.cdf_hi - t.cdf_lo;
  else if (t.z_min >= 0.0)
    t.mass = t.ccdf_lo - t.ccdf_hi;
  else
    t.mass = 1.0 - t.cdf_lo - t.ccdf_hi;
  return t;
}

std::vector<double> normalised_weights(const SizeDistribution& d) {
  std::vector<double> w = d.weights.empty() ? std::vector<double>(d.values.size(), 1.0) : d.weights;
  const double total = std::accumulate(w.begin(), w.end(), 0.0);
  for (double& x : w) x /= total;
  return w;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

void SizeDistribution::validate() const {
  switch (kind) {
    case Kind::truncated_lognormal:
      if (!positive_finite(r0)) bad("r0", "must be a finite positive radius (m)", r0);
      if (!positive_finite(sigma)) bad("sigma", "must be a finite positive standard deviation of ln r", sigma);
      if (!positive_finite(r_min)) bad("r_min", "must be a finite positive radius (m)", r_min);
      if (!positive_finite(r_max)) bad("r_max", "must be a finite positive radius (m)", r_max);
      if (!(r_max > r_min)) bad("r_max", "must be greater than r_min = " + number(r_min), r_max);
      if (!(truncation(*this).mass > 0.0))
        bad("r_min", "and r_max enclose no probability of the log-normal (bounds too far in a tail); r_min", r_min);
      return;
    case Kind::uniform:
      if (!positive_finite(r_min)) bad("r_min", "must be a finite positive radius (m)", r_min);
      if (!positive_finite(r_max)) bad("r_max", "must be a finite positive radius (m)", r_max);
      if (!(r_max > r_min)) bad("r_max", "must be greater than r_min = " + number(r_min), r_max);
      return;
    case Kind::constant:
      if (!positive_finite(constant)) bad("constant", "must be a finite positive radius (m)", constant);
      return;
    case Kind::discrete: {
      if (values.empty()) throw std::invalid_argument("size distribution: values must list at least one radius");
      for (std::size_t i = 0; i < values.size(); ++i)
        if (!positive_finite(values[i]))
          bad("values[" + std::to_string(i) + "]", "must be a finite positive radius (m)", values[i]);
      if (!weights.empty()) {
        if (weights.size() != values.size())
          throw std::invalid_argument("size distribution: weights has " + std::to_string(weights.size()) +
                                      " entries, values has " + std::to_string(values.size()));
        double total = 0.0;
        for (std::size_t i = 0; i < weights.size(); ++i) {
          if (!std::isfinite(weights[i]) || weights[i] < 0.0)
            bad("weights[" + std::to_string(i) + "]", "must be a finite non-negative weight", weights[i]);
          total += weights[i];
        }
        if (!(total > 0.0)) bad("weights", "must not all be zero; sum", total);
      }
      return;
    }
  }
  throw std::invalid_argument("size distribution: unknown kind");
}

double SizeDistribution::pdf(double r) const {
  switch (kind) {
    case Kind::truncated_lognormal: {
      if (!(r >= r_min && r <= r_max)) return 0.0;
      const LognormalTruncation t = truncation(*this);
      const double z = (std::log(r) - std::log(r0)) / sigma;
      return std::exp(-0.5 * z * z) / (2.5066282746310005024 * sigma * r * t.mass);
    }
    case Kind::uniform:
      return (r >= r_min && r <= r_max) ? 1.0 / (r_max - r_min) : 0.0;
    case Kind::constant:
    case Kind::discrete:
      throw std::logic_error("size distribution: pdf is not defined for a " +
                             std::string(kind == Kind::constant ? "constant" : "discrete") +
                             " distribution (it has point masses); use cdf");
  }
  return 0.0;
}

double SizeDistribution::cdf(double r) const {
  switch (kind) {
    case Kind::truncated_lognormal: {
      if (!(r > r_min)) return 0.0;
      if (!(r < r_max)) return 1.0;
      const LognormalTruncation t = truncation(*this);
      const double z = (std::log(r) - std::log(r0)) / sigma;
      // Difference in the tail that keeps precision (see truncation()).
      const double c = z <= 0.0 ? (detail::standard_normal_cdf(z) - t.cdf_lo) / t.mass
                                : 1.0 - (detail::standard_normal_ccdf(z) - t.ccdf_hi) / t.mass;
      return std::clamp(c, 0.0, 1.0);
    }
    case Kind::uniform:
      if (!(r > r_min)) return 0.0;
      if (!(r < r_max)) return 1.0;
      return (r - r_min) / (r_max - r_min);
    case Kind::constant:
      return r >= constant ? 1.0 : 0.0;
    case Kind::discrete: {
      const std::vector<double> w = normalised_weights(*this);
      double c = 0.0;
      for (std::size_t i = 0; i < values.size(); ++i)
        if (values[i] <= r) c += w[i];
      return std::min(c, 1.0);
    }
  }
  return 0.0;
}

double SizeDistribution::sample(std::mt19937_64& rng) const {
  switch (kind) {
    case Kind::truncated_lognormal: {
      const LognormalTruncation t = truncation(*this);
      const double u = detail::uniform_open01(rng);
      // p = Phi(z_min) + u * mass, evaluated in the tail where it is small so that the inverse
      // keeps full relative precision: lower half from the lower bound, upper half from the upper.
      const double p = t.cdf_lo + u * t.mass;
      double z;
      if (p <= 0.5) {
        z = detail::inverse_standard_normal_cdf(p);
      } else {
        const double q = t.ccdf_hi + (1.0 - u) * t.mass;  // = 1 - p
        z = -detail::inverse_standard_normal_cdf(q);
      }
      // Round-off can put r a few ulps outside the closed interval; clamp (probability ~1e-16).
      return std::clamp(r0 * std::exp(sigma * z), r_min, r_max);
    }
    case Kind::uniform:
      return r_min + detail::uniform_open01(rng) * (r_max - r_min);
    case Kind::constant:
      return constant;
    case Kind::discrete: {
      const std::vector<double> w = normalised_weights(*this);
      const double u = detail::uniform_open01(rng);
      double c = 0.0;
      for (std::size_t i = 0; i + 1 < values.size(); ++i) {
        c += w[i];
        if (u < c) return values[i];
      }
      return values.back();
    }
  }
  return 0.0;
}

std::string SizeDistribution::describe() const {
  std::ostringstream s;
  switch (kind) {
    case Kind::truncated_lognormal:
      s << "truncated log-normal r0=" << number(r0) << " sigma=" << number(sigma) << " on [" << number(r_min)
        << ", " << number(r_max) << "] m";
      break;
    case Kind::uniform:
      s << "uniform on [" << number(r_min) << ", " << number(r_max) << "] m";
      break;
    case Kind::constant:
      s << "constant r=" << number(constant) << " m";
      break;
    case Kind::discrete: {
      s << "discrete {";
      const std::size_t shown = std::min<std::size_t>(values.size(), 8);
      for (std::size_t i = 0; i < shown; ++i) {
        if (i) s << ", ";
        s << number(values[i]);
        if (!weights.empty()) s << " (w " << number(weights[i]) << ")";
      }
      if (values.size() > shown) s << ", ... " << values.size() << " values";
      s << "} m";
      break;
    }
  }
  return s.str();
}

double SizeDistribution::mean() const {
  switch (kind) {
    case Kind::truncated_lognormal: {
      // E[r] = r0 e^{sigma^2/2} [Phi(z_max - sigma) - Phi(z_min - sigma)] / mass (shifted normal).
      const LognormalTruncation t = truncation(*this);
      const double a = t.z_min - sigma, b = t.z_max - sigma;
      const double shifted = b <= 0.0   ? detail::standard_normal_cdf(b) - detail::standard_normal_cdf(a)
                             : a >= 0.0 ? detail::standard_normal_ccdf(a) - detail::standard_normal_ccdf(b)
                                        : 1.0 - detail::standard_normal_cdf(a) - detail::standard_normal_ccdf(b);
      return r0 * std::exp(0.5 * sigma * sigma) * shifted / t.mass;
    }
    case Kind::uniform:
      return 0.5 * (r_min + r_max);
    case Kind::constant:
      return constant;
    case Kind::discrete: {
      const std::vector<double> w = normalised_weights(*this);
      double m = 0.0;
      for (std::size_t i = 0; i < values.size(); ++i) m += w[i] * values[i];
      return m;
    }
  }
  return 0.0;
}

double SizeDistribution::support_min() const {
  switch (kind) {
    case Kind::truncated_lognormal:
    case Kind::uniform: return r_min;
    case Kind::constant: return constant;
    case Kind::discrete: return *std::min_element(values.begin(), values.end());
  }
  return 0.0;
}

double SizeDistribution::support_max() const {
  switch (kind) {
    case Kind::truncated_lognormal:
    case Kind::uniform: return r_max;
    case Kind::constant: return constant;
    case Kind::discrete: return *std::max_element(values.begin(), values.end());
  }
  return 0.0;
}

double kolmogorov_smirnov_statistic(const SizeDistribution& d, std::vector<double> sample) {
  if (sample.empty()) throw std::invalid_argument("kolmogorov_smirnov_statistic: empty sample");
  std::sort(sample.begin(), sample.end());
  const double n = static_cast<double>(sample.size());
  double dmax = 0.0;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const double f = d.cdf(sample[i]);
    dmax = std::max({dmax, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return dmax;
}

}  // namespace grainpack
