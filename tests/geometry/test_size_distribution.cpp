// Size distributions (spec §2.3, Eq. 8): the inverse normal CDF, the truncated log-normal's pdf/cdf
// against numerical integration, a Kolmogorov-Smirnov test of the sampler (and its power), moments,
// determinism, and validation messages.
#include "grainpack/geometry/size_distribution.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using grainpack::SizeDistribution;
using testing::HasSubstr;
namespace gd = grainpack::detail;

namespace {

SizeDistribution spec_lognormal(double sigma = 0.25) {
  SizeDistribution d;  // defaults are the spec's: r0 = 1 m, sigma = 0.25, [0.2, 2.5] m
  d.sigma = sigma;
  return d;
}

// Composite Gauss-Legendre (5 points per panel) of f over [a, b]: exact for degree 9 per panel, so
// with 2000 panels over the smooth pdf its error is far below the tolerances used here.
template <class F>
double integrate(F f, double a, double b, int panels = 2000) {
  static constexpr double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                  0.9061798459386640};
  static constexpr double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                  0.2369268850561891, 0.2369268850561891};
  const double h = (b - a) / panels;
  double s = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = a + (p + 0.5) * h;
    for (int k = 0; k < 5; ++k) s += w[k] * f(mid + 0.5 * h * x[k]);
  }
  return 0.5 * h * s;
}

// Two-sided one-sample Kolmogorov-Smirnov statistic D_n = sup |F_n - F|.
double ks_statistic(std::vector<double> sample, const SizeDistribution& d) {
  std::sort(sample.begin(), sample.end());
  const double n = static_cast<double>(sample.size());
  double dmax = 0.0;
  for (std::size_t i = 0; i < sample.size(); ++i) {
    const double f = d.cdf(sample[i]);
    dmax = std::max({dmax, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return dmax;
}

std::vector<double> draw(const SizeDistribution& d, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> r(n);
  for (double& x : r) x = d.sample(rng);
  return r;
}

// Asymptotic critical value of sqrt(n) D_n at alpha = 0.01: K^{-1}(0.99) = 1.6276 (Kolmogorov
// distribution); exact enough for n = 20000 (finite-n correction ~ 0.12/sqrt(n) relative).
constexpr double ks_critical_001 = 1.6276;

}  // namespace

TEST(InverseNormal, InvertsTheCdfToRoundOff) {
  // Across 300 decades of the lower tail and the whole centre, Phi(Phi^{-1}(p)) = p to within what
  // binary64 allows: |Phi(z) - p| <= (2 z^2 + 8) eps p. Why z^2: d ln Phi / dz ~ |z| in the tail,
  // so one ulp of z (|z| eps) moves p by z^2 eps relative, and evaluating Phi rounds its argument
  // z / sqrt(2) by another |z| eps. In the centre (z ~ 0) this is 8 ulps of p; at p = 1e-300
  // (z = -37) it is 2750 ulps, which is still the exact quantile to one or two ulps of z.
  constexpr double eps = 2.220446049250313e-16;
  auto check = [&](double p) {
    const double z = gd::inverse_standard_normal_cdf(p);
    const bool lower = p <= 0.5;
    const double back = lower ? gd::standard_normal_cdf(z) : gd::standard_normal_ccdf(z);
    const double ref = lower ? p : 1.0 - p;
    EXPECT_LE(std::abs(back - ref), (2.0 * z * z + 8.0) * eps * ref) << "p = " << p << ", z = " << z;
  };
  for (double lp = -300.0; lp < -0.302; lp += 0.0137) check(std::pow(10.0, lp));
  for (double p = 0.001; p < 0.999; p += 0.000731) check(p);
}

TEST(InverseNormal, KnownQuantiles) {
  // Tabulated quantiles (to the digits given by standard tables, 16-17 significant).
  EXPECT_EQ(gd::inverse_standard_normal_cdf(0.5), 0.0);
  EXPECT_NEAR(gd::inverse_standard_normal_cdf(0.975), 1.959963984540054, 2e-15);
  EXPECT_NEAR(gd::inverse_standard_normal_cdf(0.025), -1.959963984540054, 2e-15);
  EXPECT_NEAR(gd::inverse_standard_normal_cdf(0.995), 2.5758293035489004, 4e-15);
  EXPECT_NEAR(gd::inverse_standard_normal_cdf(1e-10), -6.361340902404056, 1e-14);
  EXPECT_EQ(gd::inverse_standard_normal_cdf(0.0), -HUGE_VAL);
  EXPECT_TRUE(std::isnan(gd::inverse_standard_normal_cdf(1.5)));
}

TEST(UniformOpen01, StrictlyInsideAndPlatformFixed) {
  std::mt19937_64 rng(5489);  // the standard's default seed: its first output is specified
  // 10000th output of mt19937_64 default-seeded is 9981545732273789042 (C++ standard [rand.predef]).
  std::mt19937_64 check;
  check.discard(9999);
  EXPECT_EQ(check(), 9981545732273789042ull);
  double lo = 1.0, hi = 0.0, sum = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double u = gd::uniform_open01(rng);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  // Mean of 1e5 uniforms: sd = 1/sqrt(12e5) = 9.1e-4; 5 sd.
  EXPECT_NEAR(sum / 100000.0, 0.5, 4.6e-3);
}

TEST(TruncatedLognormal, PdfIntegratesToOneAndMatchesCdf) {
  const SizeDistribution d = spec_lognormal();
  d.validate();
  // Near-closed-form sanity: the pdf at r0 equals 1 / (sqrt(2 pi) sigma r0 mass) with mass =
  // Phi(ln 2.5 / 0.25) - Phi(ln 0.2 / 0.25).
  const double mass = gd::standard_normal_cdf(std::log(2.5) / 0.25) - gd::standard_normal_cdf(std::log(0.2) / 0.25);
  EXPECT_NEAR(d.pdf(1.0), 1.0 / (std::sqrt(2.0 * M_PI) * 0.25 * mass), 1e-15);
  // Truncation removes 1 - Phi(3.6652) = 1.2359e-4 above 2.5 m and Phi(-6.4378) = 6e-11 below 0.2 m.
  EXPECT_NEAR(mass, 1.0 - 1.2359e-4, 1e-8);
  // Gauss-Legendre integration of the pdf (quadrature error < 1e-13 here).
  EXPECT_NEAR(integrate([&](double r) { return d.pdf(r); }, 0.2, 2.5), 1.0, 1e-12);
  for (double r : {0.3, 0.7, 1.0, 1.3, 2.0, 2.4})
    EXPECT_NEAR(integrate([&](double x) { return d.pdf(x); }, 0.2, r), d.cdf(r), 1e-12) << "r = " << r;
  EXPECT_EQ(d.pdf(0.19), 0.0);
  EXPECT_EQ(d.pdf(2.51), 0.0);
  EXPECT_EQ(d.cdf(0.2), 0.0);
  EXPECT_EQ(d.cdf(2.5), 1.0);
}

TEST(TruncatedLognormal, MomentsMatchIntegration) {
  for (double sigma : {0.1, 0.25, 0.5, 1.0}) {  // 1.0: the truncation removes a lot (tests the mass)
    const SizeDistribution d = spec_lognormal(sigma);
    const double m1 = integrate([&](double r) { return r * d.pdf(r); }, 0.2, 2.5);
    EXPECT_NEAR(d.mean(), m1, 1e-12) << "sigma " << sigma;
  }
  // The untruncated log-normal's mean r0 e^{sigma^2/2} = 1.0317434 for sigma = 0.25; truncation
  // at 2.5 m removes the far tail and lowers it only slightly.
  const SizeDistribution d = spec_lognormal();
  EXPECT_LT(d.mean(), std::exp(0.25 * 0.25 / 2));
  EXPECT_NEAR(d.mean(), std::exp(0.25 * 0.25 / 2), 1e-3);
  // Sample moments, N = 20000: sd of the mean = sd(r)/sqrt(N) = 0.26/141 = 1.9e-3; 4 sd.
  const std::vector<double> s = draw(d, 20000, 11);
  double sum = 0.0, sum_ln = 0.0, sum_ln2 = 0.0;
  for (double r : s) {
    sum += r;
    sum_ln += std::log(r);
    sum_ln2 += std::log(r) * std::log(r);
  }
  EXPECT_NEAR(sum / 20000.0, d.mean(), 7.6e-3);
  // ln r ~ N(0, 0.25^2) nearly untruncated: mean within 4 sd = 4 * 0.25/141 = 7e-3; sd of the sample
  // sd ~ sigma/sqrt(2N) = 1.25e-3, 4 sd = 5e-3.
  const double mean_ln = sum_ln / 20000.0;
  EXPECT_NEAR(mean_ln, 0.0, 7e-3);
  EXPECT_NEAR(std::sqrt(sum_ln2 / 20000.0 - mean_ln * mean_ln), 0.25, 5e-3);
}

TEST(TruncatedLognormal, KolmogorovSmirnovAcceptsTheSampler) {
  const SizeDistribution d = spec_lognormal();
  const std::vector<double> s = draw(d, 20000, 2024);
  const double stat = std::sqrt(20000.0) * ks_statistic(s, d);
  EXPECT_LT(stat, ks_critical_001) << "sqrt(n) D_n = " << stat;
  EXPECT_GE(*std::min_element(s.begin(), s.end()), 0.2);
  EXPECT_LE(*std::max_element(s.begin(), s.end()), 2.5);
}

TEST(TruncatedLognormal, KolmogorovSmirnovHasPowerAgainstSigma030) {
  // A sample from sigma = 0.30 tested against the sigma = 0.25 cdf must be rejected: the cdfs
  // differ by up to Phi(1.09) - Phi(0.91) = 0.045 (near r = e^{+-0.27}), i.e. sqrt(n) D ~ 6.4 >> 1.63
  // at n = 20000 (measured 6.31 for this seed; the accepted sigma = 0.25 sample gives 0.58).
  const SizeDistribution wrong = spec_lognormal(0.30);
  const std::vector<double> s = draw(wrong, 20000, 2024);
  const double stat = std::sqrt(20000.0) * ks_statistic(s, spec_lognormal(0.25));
  EXPECT_GT(stat, ks_critical_001) << "sqrt(n) D_n = " << stat;
}

TEST(TruncatedLognormal, NarrowTruncationInTheTail) {
  // Both bounds far in the upper tail (z in [4, 5]): the sampler must still follow the pdf,
  // which needs the complementary-tail arithmetic (1 - Phi(4) = 3.2e-5 would lose digits).
  SizeDistribution d;
  d.sigma = 0.25;
  d.r_min = std::exp(4 * 0.25);
  d.r_max = std::exp(5 * 0.25);
  d.validate();
  EXPECT_NEAR(integrate([&](double r) { return d.pdf(r); }, d.r_min, d.r_max), 1.0, 1e-12);
  const std::vector<double> s = draw(d, 5000, 3);
  EXPECT_LT(std::sqrt(5000.0) * ks_statistic(s, d), ks_critical_001);
  EXPECT_NEAR(d.mean(), integrate([&](double r) { return r * d.pdf(r); }, d.r_min, d.r_max), 1e-12);
}

TEST(SizeDistributions, DeterministicForASeed) {
  const SizeDistribution d = spec_lognormal();
  const std::vector<double> a = draw(d, 1000, 77), b = draw(d, 1000, 77), c = draw(d, 1000, 78);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // Each draw consumes exactly one generator word (inverse transform, no rejection): draw k of a
  // stream equals the first draw after discarding k words.
  std::mt19937_64 rng(77);
  rng.discard(500);
  EXPECT_EQ(d.sample(rng), a[500]);
}

TEST(SizeDistributions, OtherKinds) {
  SizeDistribution c;
  c.kind = SizeDistribution::Kind::constant;
  c.constant = 0.7;
  c.validate();
  std::mt19937_64 rng(1);
  EXPECT_EQ(c.sample(rng), 0.7);
  EXPECT_EQ(c.cdf(0.69), 0.0);
  EXPECT_EQ(c.cdf(0.7), 1.0);
  EXPECT_EQ(c.mean(), 0.7);
  EXPECT_THROW((void)c.pdf(0.7), std::logic_error);

  SizeDistribution u;
  u.kind = SizeDistribution::Kind::uniform;
  u.r_min = 0.5;
  u.r_max = 1.5;
  u.validate();
  EXPECT_EQ(u.pdf(1.0), 1.0);
  EXPECT_EQ(u.cdf(0.75), 0.25);
  const std::vector<double> su = draw(u, 20000, 5);
  EXPECT_LT(std::sqrt(20000.0) * ks_statistic(su, u), ks_critical_001);

  SizeDistribution l;
  l.kind = SizeDistribution::Kind::discrete;
  l.values = {0.5, 1.0, 2.0};
  l.weights = {1, 2, 1};
  l.validate();
  EXPECT_DOUBLE_EQ(l.mean(), 0.25 * 0.5 + 0.5 * 1.0 + 0.25 * 2.0);
  EXPECT_DOUBLE_EQ(l.cdf(1.0), 0.75);
  const std::vector<double> sl = draw(l, 40000, 9);
  const double half = static_cast<double>(std::count(sl.begin(), sl.end(), 1.0)) / 40000.0;
  EXPECT_NEAR(half, 0.5, 0.0125);  // binomial sd = sqrt(0.25/40000) = 2.5e-3; 5 sd
  EXPECT_EQ(l.support_min(), 0.5);
  EXPECT_EQ(l.support_max(), 2.0);
}

TEST(SizeDistributions, ValidateNamesTheField) {
  auto error = [](const SizeDistribution& d) {
    try {
      d.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  SizeDistribution d;
  d.sigma = 0.0;
  EXPECT_THAT(error(d), HasSubstr("sigma must be a finite positive"));
  d = SizeDistribution{};
  d.r0 = std::nan("");
  EXPECT_THAT(error(d), HasSubstr("r0 must be"));
  d = SizeDistribution{};
  d.r_min = 3.0;
  EXPECT_THAT(error(d), HasSubstr("r_max must be greater than r_min"));
  d = SizeDistribution{};
  d.r_min = -1;
  EXPECT_THAT(error(d), HasSubstr("r_min must be a finite positive"));
  d = SizeDistribution{};
  d.r_min = 1e6;
  d.r_max = 2e6;  // z ~ 55: no probability in double precision
  EXPECT_THAT(error(d), HasSubstr("enclose no probability"));
  d = SizeDistribution{};
  d.kind = SizeDistribution::Kind::discrete;
  EXPECT_THAT(error(d), HasSubstr("values must list at least one radius"));
  d.values = {1.0, -2.0};
  EXPECT_THAT(error(d), HasSubstr("values[1] must be a finite positive radius"));
  d.values = {1.0, 2.0};
  d.weights = {1.0};
  EXPECT_THAT(error(d), HasSubstr("weights has 1 entries, values has 2"));
  d.weights = {0.0, 0.0};
  EXPECT_THAT(error(d), HasSubstr("weights must not all be zero"));
  d = SizeDistribution{};
  d.kind = SizeDistribution::Kind::constant;
  d.constant = 0.0;
  EXPECT_THAT(error(d), HasSubstr("constant must be a finite positive radius"));
}

TEST(SizeDistributions, Describe) {
  EXPECT_EQ(spec_lognormal().describe(), "truncated log-normal r0=1 sigma=0.25 on [0.2, 2.5] m");
}
