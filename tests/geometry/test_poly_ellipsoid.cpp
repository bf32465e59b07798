// PolyEllipsoid identities: mass properties against an independent numerical integration, the
// ellipsoid and sphere limits, support function, C^1 continuity across octant planes, curvature,
// bounding radius, degenerate input.
//
// The numerical integration uses only implicit(): the body is star-shaped about its geometric
// centre, so  int f dV = int_{S^2} int_0^{R(u)} f(rho u) rho^2 drho dOmega,  with the ray length R(u)
// found by bisection on implicit() along the ray. For polynomial f of degree k the radial integral
// is R^{3+k}/(3+k) times the angular monomial; the angular integral is done with Gauss-Legendre per
// octant of the sphere, where R(u) is smooth (analytic), so the quadrature converges exponentially.
#include "grainpack/geometry/poly_ellipsoid.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using grainpack::PolyEllipsoid;
using grainpack::SemiAxes;
using testing::HasSubstr;

namespace {

constexpr double pi = 3.14159265358979323846;

// Gauss-Legendre nodes/weights on [-1, 1] by Newton on P_n (Golub-Welsch not needed at n <= 64).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.resize(static_cast<std::size_t>(n));
  w.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    double z = std::cos(pi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[static_cast<std::size_t>(i)] = z;
    w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

// Ray length from the geometric centre along unit u, by bisection on implicit() only.
double ray_length(const PolyEllipsoid& s, const Eigen::Vector3d& u) {
  double lo = 0.0, hi = 2.0 * s.max_semi_axis();
  for (int it = 0; it < 200 && hi - lo > 1e-17 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (s.implicit(mid * u) <= 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct NumericalMoments {
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // int x dV
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // int x x^T dV, about the geometric centre
};

NumericalMoments integrate_numerically(const PolyEllipsoid& s, int n = 40) {
  std::vector<double> gx, gw;
  gauss_legendre(n, gx, gw);
  NumericalMoments m;
  for (int s1 : {1, -1})
    for (int s2 : {1, -1})
      for (int s3 : {1, -1})
        for (int i = 0; i < n; ++i) {
          // Polar angle from the s3 x3-axis in [0, pi/2], azimuth in the (s1, s2) quadrant.
          const double theta = 0.25 * pi * (gx[static_cast<std::size_t>(i)] + 1.0);
          for (int j = 0; j < n; ++j) {
            const double phi = 0.25 * pi * (gx[static_cast<std::size_t>(j)] + 1.0);
            const Eigen::Vector3d u(s1 * std::sin(theta) * std::cos(phi), s2 * std::sin(theta) * std::sin(phi),
                                    s3 * std::cos(theta));
            const double w = gw[static_cast<std::size_t>(i)] * gw[static_cast<std::size_t>(j)] * (0.25 * pi) *
                             (0.25 * pi) * std::sin(theta);
            const double r = ray_length(s, u);
            m.volume += w * r * r * r / 3.0;
            m.first += w * std::pow(r, 4) / 4.0 * u;
            m.second += w * std::pow(r, 5) / 5.0 * (u * u.transpose());
          }
        }
  return m;
}

// Inertia about the centroid from moments about the geometric centre (per unit density).
Eigen::Matrix3d inertia_about_centroid(const NumericalMoments& m) {
  const Eigen::Vector3d c = m.first / m.volume;
  const Eigen::Matrix3d s_cm = m.second - m.volume * c * c.transpose();
  return s_cm.trace() * Eigen::Matrix3d::Identity() - s_cm;
}

const SemiAxes generic = {1.0, 0.4, 0.6, 0.5, 0.7, 0.3};  // ALGORITHMS §2.2 test body

std::vector<SemiAxes> test_bodies() {
  std::vector<SemiAxes> bodies;
  for (const auto& p : grainpack::shape_presets()) bodies.push_back(p.ratios);
  bodies.push_back(generic);
  bodies.push_back({2.5, 0.25, 0.3, 1.7, 0.9, 0.45});  // aspect ratio 10, all six different
  return bodies;
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

std::string name_of(const SemiAxes& a) {
  std::string s;
  for (double v : a) s += std::to_string(v) + " ";
  return s;
}

}  // namespace

TEST(PolyEllipsoidMass, MatchesIndependentIntegration) {
  for (const SemiAxes& a : test_bodies()) {
    const PolyEllipsoid s(a);
    const NumericalMoments num = integrate_numerically(s);
    const auto& mp = s.mass_properties();
    const double r = s.max_semi_axis();
    // 40x40 Gauss points per octant on an analytic integrand: quadrature error ~1e-14; bisection
    // to 1e-17 relative. 1e-11 leaves margin for the 1e-16-relative ray lengths raised to the 5th power.
    EXPECT_NEAR(mp.volume, num.volume, 1e-11 * num.volume) << name_of(a);
    EXPECT_LT((mp.centroid - num.first / num.volume).norm(), 1e-11 * r) << name_of(a);
    const Eigen::Matrix3d inertia = inertia_about_centroid(num);
    EXPECT_LT((mp.inertia - inertia).norm(), 1e-11 * inertia.norm()) << name_of(a) << "\n" << mp.inertia << "\n" << inertia;
  }
}

TEST(PolyEllipsoidMass, GenericBodyHasProductsOfInertiaAndAvoidsTheParallelAxisBug) {
  const PolyEllipsoid s(generic);
  const auto& mp = s.mass_properties();
  // ALGORITHMS §2.2 / validation case 4 (V-calc, Monte Carlo): V = 0.8063, c = (0.225, 0.0375, 0.15),
  // I_xx = 0.0904 about the centroid, I_xy = 6.7e-4 in magnitude (nonzero products).
  EXPECT_NEAR(mp.volume, pi / 6.0 * 1.4 * 1.1 * 1.0, 1e-15);
  EXPECT_NEAR(mp.centroid.x(), 0.225, 1e-15);
  EXPECT_NEAR(mp.centroid.y(), 0.0375, 1e-15);
  EXPECT_NEAR(mp.centroid.z(), 0.15, 1e-15);
  EXPECT_NEAR(mp.inertia(0, 0), 0.0904, 5e-4);
  EXPECT_GT(std::abs(mp.inertia(0, 1)), 5e-4);
  EXPECT_GT(std::abs(mp.inertia(0, 2)), 1e-5);
  EXPECT_GT(std::abs(mp.inertia(1, 2)), 1e-5);
  // The Regueiro-group codes' I_geo + m c_x^2 (wrong sign and only c_x) gives 0.150: must differ.
  const NumericalMoments num = integrate_numerically(s);
  const double i_geo_xx = num.second(1, 1) + num.second(2, 2);
  const double buggy = i_geo_xx + num.volume * mp.centroid.x() * mp.centroid.x();
  EXPECT_NEAR(buggy, 0.1505, 5e-4);
  EXPECT_GT(buggy - mp.inertia(0, 0), 0.05);
  // The correct shift: I_cm,xx = I_geo,xx - m (c_y^2 + c_z^2).
  const Eigen::Vector3d c = mp.centroid;
  EXPECT_NEAR(mp.inertia(0, 0), i_geo_xx - num.volume * (c.y() * c.y() + c.z() * c.z()), 1e-12);
}

TEST(PolyEllipsoidMass, PrincipalFrameDiagonalisesTheInertia) {
  for (const SemiAxes& a : test_bodies()) {
    const PolyEllipsoid body(a);
    const auto& mp = body.mass_properties();
    const Eigen::Matrix3d r = mp.principal_rotation.toRotationMatrix();
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    const Eigen::Matrix3d d = r.transpose() * mp.inertia * r;
    const double scale = mp.inertia.norm();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(d(i, j), i == j ? mp.principal_moments[i] : 0.0, 1e-14 * scale) << name_of(a);
    // Triangle inequality of a rigid body's principal moments.
    const Eigen::Vector3d p = mp.principal_moments;
    EXPECT_LE(p[0], p[1] + p[2]);
    EXPECT_LE(p[1], p[0] + p[2]);
    EXPECT_LE(p[2], p[0] + p[1]);
  }
  // Shapes with at most one asymmetric axis have principal axes = body axes (identity rotation).
  for (const char* n : {"sphere", "prolate", "oblate", "carrot", "half-dome"})
    EXPECT_EQ(grainpack::make_preset_shape(n, 1.3).mass_properties().principal_rotation.coeffs(),
              Eigen::Quaterniond::Identity().coeffs())
        << n;
}

TEST(PolyEllipsoidLimits, EqualPlusMinusAxesGiveTheEllipsoid) {
  const double a = 1.7, b = 0.9, c = 0.35;
  const PolyEllipsoid e({a, a, b, b, c, c});
  EXPECT_EQ(e.kind(), grainpack::ShapeKind::ellipsoid);
  EXPECT_EQ(e, PolyEllipsoid::ellipsoid(a, b, c));
  const auto& mp = e.mass_properties();
  const double v = 4.0 / 3.0 * pi * a * b * c;
  // (pi/6)(2a)(2b)(2c) and (4/3) pi abc round differently: a few ulps.
  EXPECT_NEAR(mp.volume, v, 4e-16 * v);
  // Exact zeros: (3/8)(a - a) and the product moments (a^2 - a^2) vanish identically.
  EXPECT_EQ(mp.centroid, Eigen::Vector3d::Zero());
  EXPECT_EQ(mp.inertia(0, 1), 0.0);
  EXPECT_EQ(mp.inertia(0, 2), 0.0);
  EXPECT_EQ(mp.inertia(1, 2), 0.0);
  const double m = v;  // unit density
  EXPECT_NEAR(mp.inertia(0, 0), m / 5.0 * (b * b + c * c), 1e-15 * m);
  EXPECT_NEAR(mp.inertia(1, 1), m / 5.0 * (a * a + c * c), 1e-15 * m);
  EXPECT_NEAR(mp.inertia(2, 2), m / 5.0 * (a * a + b * b), 1e-15 * m);
  EXPECT_EQ(e.bounding_radius_about_centroid(), a);  // centroid = centre: exactly the max semi-axis
  // Implicit function of the ordinary ellipsoid, exactly the same arithmetic per octant.
  std::mt19937_64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d x = 2.0 * random_unit(rng);
    const double f = (x.x() / a) * (x.x() / a) + (x.y() / b) * (x.y() / b) + (x.z() / c) * (x.z() / c) - 1.0;
    EXPECT_NEAR(e.implicit(x), f, 1e-15 * std::abs(f + 1.0));
  }
}

TEST(PolyEllipsoidLimits, SixEqualAxesGiveTheSphere) {
  const double r = 0.37;
  const PolyEllipsoid s({r, r, r, r, r, r});
  EXPECT_EQ(s.kind(), grainpack::ShapeKind::sphere);
  EXPECT_EQ(s, PolyEllipsoid::sphere(r));
  const auto& mp = s.mass_properties();
  const double v = 4.0 / 3.0 * pi * r * r * r;
  EXPECT_NEAR(mp.volume, v, 4e-16 * v);
  EXPECT_EQ(mp.centroid, Eigen::Vector3d::Zero());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.inertia(k, k), 0.4 * v * r * r, 1e-15 * v * r * r);
  EXPECT_EQ(mp.inertia(0, 1), 0.0);
  EXPECT_EQ(s.equivalent_radius(), r);
  EXPECT_EQ(s.bounding_radius(), r);
  EXPECT_EQ(s.bounding_radius_about_centroid(), r);
  EXPECT_EQ(mp.principal_rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  std::mt19937_64 rng(4);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d d = random_unit(rng);
    EXPECT_LT((s.support(d) - r * d).norm(), 1e-16 * 4);
    EXPECT_NEAR(s.support_value(3.0 * d), 3.0 * r, 1e-15);
    const auto k = s.curvatures(r * d);
    EXPECT_NEAR(k.kappa_max, 1.0 / r, 1e-14 / r);
    EXPECT_NEAR(k.kappa_min, 1.0 / r, 1e-14 / r);
    EXPECT_NEAR(k.gaussian(), 1.0 / (r * r), 1e-13 / (r * r));
  }
}

TEST(PolyEllipsoidSupport, OnTheSurfaceAndMaximalOverDenseSamples) {
  std::mt19937_64 rng(5);
  for (const SemiAxes& a : test_bodies()) {
    const PolyEllipsoid s(a);
    // 2 * 10^4 surface points: random rays, plus points on the octant planes (the seams).
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 20000; ++i) {
      Eigen::Vector3d u = random_unit(rng);
      if (i % 5 == 0) u[i % 3] = 0.0;
      pts.push_back(s.radial_surface_point(u));
    }
    for (const auto& p : pts) ASSERT_LT(std::abs(s.implicit(p)), 1e-14) << name_of(a);
    double worst = -1.0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d d = random_unit(rng);
      const Eigen::Vector3d sp = s.support(d);
      EXPECT_LT(std::abs(s.implicit(sp)), 1e-12) << name_of(a);
      const double h = d.dot(sp);
      EXPECT_NEAR(s.support_value(d), h, 1e-15 * s.max_semi_axis());
      double best = -1e300;
      for (const auto& p : pts) best = std::max(best, d.dot(p));
      // No sample beyond the support plane (round-off allowance 1e-14 r). The samples also come
      // close to it: 2e4 rays are ~0.025 rad apart, i.e. up to ~0.06 r on the aspect-10 body, and a
      // gap d^2 kappa / 2 of at most ~1e-2 r.
      EXPECT_LE(best, h + 1e-14 * s.max_semi_axis()) << name_of(a);
      worst = std::max(worst, h - best);
    }
    EXPECT_LT(worst, 1e-2 * s.max_semi_axis()) << name_of(a);
    // The support point's outward normal is the direction itself.
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d d = random_unit(rng);
      EXPECT_LT((s.normal(s.support(d)) - d).norm(), 1e-12) << name_of(a);
    }
  }
}

TEST(PolyEllipsoidSeams, ImplicitGradientAndNormalAreC1AcrossOctantPlanes) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const SemiAxes& a : test_bodies()) {
    const PolyEllipsoid s(a);
    const double r = s.max_semi_axis();
    for (int axis = 0; axis < 3; ++axis) {
      for (int i = 0; i < 500; ++i) {
        // A surface point on the plane x_axis = 0, then 1e-12 r to either side.
        Eigen::Vector3d dir(u(rng), u(rng), u(rng));
        dir[axis] = 0.0;
        if (dir.norm() < 1e-3) continue;
        const Eigen::Vector3d p = s.radial_surface_point(dir);
        Eigen::Vector3d plus = p, minus = p;
        plus[axis] = 1e-12 * r;
        minus[axis] = -1e-12 * r;
        // F changes by O((1e-12)^2) across the seam; the gradient by O(1e-12 / a_min^2).
        EXPECT_NEAR(s.implicit(plus), s.implicit(minus), 1e-14) << name_of(a);
        const double gscale = 2.0 / (s.min_semi_axis() * s.min_semi_axis());
        EXPECT_LT((s.gradient(plus) - s.gradient(minus)).norm(), 1e-11 * gscale * r) << name_of(a);
        EXPECT_LT((s.normal(plus) - s.normal(minus)).norm(), 1e-10) << name_of(a);
        // Exactly on the seam the two one-sided formulas coincide (x_k = 0 kills the jump).
        Eigen::Vector3d on = p;
        on[axis] = -0.0;
        EXPECT_EQ(s.gradient(on)[axis], 0.0);
      }
    }
  }
}

TEST(PolyEllipsoidCurvature, EllipsoidPolesAndGaussianCurvature) {
  const double a = 2.0, b = 1.0, c = 0.5;  // ALGORITHMS validation case 6
  const PolyEllipsoid e = PolyEllipsoid::ellipsoid(a, b, c);
  // Pole (0, 0, c): principal radii a^2/c = 8 and b^2/c = 2, i.e. curvatures 1/8 and 1/2.
  const auto k = e.curvatures({0, 0, c});
  EXPECT_NEAR(k.kappa_max, c / (b * b), 1e-14);
  EXPECT_NEAR(k.kappa_min, c / (a * a), 1e-14);
  EXPECT_LT(std::abs(k.direction_max.dot(Eigen::Vector3d::UnitY())), 1.0 + 1e-14);
  EXPECT_NEAR(std::abs(k.direction_max.y()), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(k.direction_min.x()), 1.0, 1e-12);
  // Pole (a, 0, 0): radii b^2/a, c^2/a.
  const auto ka = e.curvatures({-a, 0, 0});
  EXPECT_NEAR(ka.kappa_max, a / (c * c), 1e-13);
  EXPECT_NEAR(ka.kappa_min, a / (b * b), 1e-13);
  // Random points: K = 1/(a^2 b^2 c^2 g^2), |H| = |x.x - a^2 - b^2 - c^2| / (2 a^2 b^2 c^2 g^{3/2}).
  std::mt19937_64 rng(7);
  for (const SemiAxes& ax : test_bodies()) {
    const PolyEllipsoid s(ax);
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d x = s.radial_surface_point(random_unit(rng));
      const Eigen::Vector3d o = s.octant_axes(x);
      const double g = std::pow(x.x(), 2) / std::pow(o.x(), 4) + std::pow(x.y(), 2) / std::pow(o.y(), 4) +
                       std::pow(x.z(), 2) / std::pow(o.z(), 4);
      const double abc2 = std::pow(o.x() * o.y() * o.z(), 2);
      const double gauss = 1.0 / (abc2 * g * g);
      const double mean = std::abs(x.squaredNorm() - o.squaredNorm()) / (2.0 * abc2 * std::pow(g, 1.5));
      const auto kk = s.curvatures(x);
      EXPECT_NEAR(kk.gaussian(), gauss, 1e-12 * gauss) << name_of(ax);
      EXPECT_NEAR(kk.mean(), mean, 1e-12 * mean) << name_of(ax);
      EXPECT_GE(kk.kappa_max, kk.kappa_min);
      // Principal directions: unit, tangent, orthogonal.
      const Eigen::Vector3d n = s.normal(x);
      EXPECT_NEAR(kk.direction_max.norm(), 1.0, 1e-14);
      EXPECT_LT(std::abs(kk.direction_max.dot(n)), 1e-13);
      EXPECT_LT(std::abs(kk.direction_min.dot(n)), 1e-13);
      EXPECT_LT(std::abs(kk.direction_max.dot(kk.direction_min)), 1e-13);
    }
  }
}

TEST(PolyEllipsoidBounds, BoundingRadiusAboutCentroidIsTightAndNeverTooSmall) {
  std::mt19937_64 rng(8);
  for (const SemiAxes& a : test_bodies()) {
    const PolyEllipsoid s(a);
    const Eigen::Vector3d c = s.centroid();
    double far = 0.0;
    for (int i = 0; i < 100000; ++i) {
      Eigen::Vector3d u = random_unit(rng);
      if (i % 4 == 0) u[i % 3] = 0.0;  // the seams, where the farthest point often lies
      if (i % 16 == 1) u = Eigen::Vector3d::Zero(), u[(i / 16) % 3] = (i / 48) % 2 ? 1.0 : -1.0;  // axis tips
      far = std::max(far, (s.radial_surface_point(u) - c).norm());
    }
    // Never smaller than any surface point's distance; the 4-ulp allowance is the round-off of
    // radial_surface_point itself (for the sphere both sides are |x| = r up to one ulp).
    EXPECT_GE(s.bounding_radius_about_centroid() * (1.0 + 8.9e-16), far) << name_of(a);
    // Tight: 10^5 samples at ~0.01 r spacing come within ~1e-4 r of the true maximum.
    EXPECT_LT(s.bounding_radius_about_centroid() - far, 1e-3 * s.max_semi_axis()) << name_of(a);
    EXPECT_LE(s.bounding_radius_about_centroid(), c.norm() + s.max_semi_axis());
  }
  // Carrot: the farthest point from the centroid (0.225 r, 0, 0) is the long tip, 0.775 r.
  EXPECT_NEAR(grainpack::make_preset_shape("carrot", 2.0).bounding_radius_about_centroid(), 2.0 * 0.775, 1e-11);
}

// Farthest surface point from the centroid by brute force, independent of the closed form: per
// octant a 96 x 96 grid of the octant's ellipsoid x = (alpha_k u_k) over the unit-sphere octant in
// (theta, phi), then a compass search from the best grid point in the direction p (u = p / |p|,
// p_k >= 0 in the octant's sense; steps +-h e_k, h halved down to 1e-14), which has no pole, so
// tips, seams and points beside them are reached. Every value is |x - c| of a true surface point:
// the result is a lower bound of the exact maximum.
double brute_force_farthest(const PolyEllipsoid& s) {
  const Eigen::Vector3d c = s.centroid();
  double best = 0.0;
  const double quarter = 0.5 * pi;
  for (int oct = 0; oct < 8; ++oct) {
    const Eigen::Vector3d sign((oct & 1) ? -1.0 : 1.0, (oct & 2) ? -1.0 : 1.0, (oct & 4) ? -1.0 : 1.0);
    const Eigen::Vector3d alpha(s.semi_axis(0, static_cast<int>(sign[0])), s.semi_axis(1, static_cast<int>(sign[1])),
                                s.semi_axis(2, static_cast<int>(sign[2])));
    auto f = [&](const Eigen::Vector3d& p) {
      return (alpha.cwiseProduct(sign.cwiseProduct(p.normalized())) - c).norm();
    };
    const int n = 96;
    Eigen::Vector3d bp = Eigen::Vector3d::UnitZ();
    double bf = -1.0;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double th = quarter * i / n, ph = quarter * j / n;
        const Eigen::Vector3d u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
        const double v = f(u);
        if (v > bf) bf = v, bp = u;
      }
    for (double h = 2.0 / n; h > 1e-14;) {
      bool moved = false;
      for (int k = 0; k < 3; ++k)
        for (double dir : {1.0, -1.0}) {
          Eigen::Vector3d p = bp;
          p[k] = std::max(0.0, p[k] + dir * h);
          if (p.squaredNorm() == 0.0) continue;
          const double v = f(p);
          if (v > bf) bf = v, bp = p.normalized(), moved = true;
        }
      if (!moved) h *= 0.5;
    }
    best = std::max(best, bf);
  }
  return best;
}

TEST(PolyEllipsoidBounds, BoundingRadiusMatchesADenseBruteForceMaximum) {
  std::vector<SemiAxes> bodies = test_bodies();
  bodies.push_back({1.0, 0.1, 0.1, 0.1, 0.1, 0.1});  // aspect ratio 10, one long tapered end
  bodies.push_back({0.1, 1.0, 0.1, 0.1, 1.0, 0.1});  // aspect ratio 10 on two axes
  std::mt19937_64 rng(31);
  auto u01 = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int k = 0; k < 60; ++k) {  // random six-axis shapes, aspect ratio up to 10
    SemiAxes a{};
    for (double& v : a) v = 0.1 + 0.9 * u01();
    if (k % 5 == 0) a[2 * (k % 3) + 1] = a[2 * (k % 3)];  // one symmetric axis: seams and tips count
    bodies.push_back(a);
  }
  std::vector<double> asymmetry(bodies.size(), 0.0);
  for (int k = 0; k < 12; ++k) {  // nearly symmetric axes, |a+ - a-| from 1e-13 to 1e-6 of the size
    SemiAxes a{};
    for (double& v : a) v = 0.1 + 0.9 * u01();
    const int axis = k % 3;
    const double d = std::pow(10.0, -13.0 + 7.0 * k / 11.0) * (k % 2 ? 1.0 : -1.0);
    a[2 * axis + 1] = a[2 * axis] * (1.0 + d);
    bodies.push_back(a);
    asymmetry.push_back(std::abs(a[2 * axis + 1] - a[2 * axis]));
  }
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const PolyEllipsoid s(bodies[i]);
    const double r = s.bounding_radius_about_centroid();
    const double far = brute_force_farthest(s);
    // Never below a surface point's distance (the 2-ulp allowance is the round-off of |x - c|).
    EXPECT_GE(r * (1.0 + 4.5e-16), far) << name_of(bodies[i]);
    // Tight: the documented round-up is 1e-13 relative and the brute force is measured within
    // 1e-13 of the maximum; nearly symmetric axes are evaluated for the symmetric body that
    // contains this one, documented to cost at most 1.75 |a+ - a-| (only below 2.7e-9 of the size).
    const double snapped = asymmetry[i] < 2.7e-9 * s.max_semi_axis() ? 1.75 * asymmetry[i] : 0.0;
    EXPECT_LE(r - far, 3e-13 * s.max_semi_axis() + snapped) << name_of(bodies[i]);
  }
}

TEST(PolyEllipsoidInput, DegenerateSemiAxesAreRejectedNamingTheAxis) {
  const char* names[6] = {"a1+", "a1-", "a2+", "a2-", "a3+", "a3-"};
  for (int k = 0; k < 6; ++k) {
    for (double bad : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
      SemiAxes a = {1, 1, 1, 1, 1, 1};
      a[k] = bad;
      try {
        PolyEllipsoid s(a);
        ADD_FAILURE() << "accepted " << bad << " for " << names[k];
      } catch (const std::invalid_argument& e) {
        EXPECT_THAT(e.what(), HasSubstr(std::string("semi-axis ") + names[k])) << e.what();
      }
    }
  }
  EXPECT_THROW((void)grainpack::scaled_shape({1, 1, 1, 1, 1, 1}, 0.0), std::invalid_argument);
  EXPECT_THROW((void)grainpack::make_preset_shape("sphere", std::nan("")), std::invalid_argument);
}

TEST(PolyEllipsoidInput, ParseShapeRatios) {
  EXPECT_EQ(grainpack::parse_shape_ratios("carrot"), (SemiAxes{1, 0.4, 0.4, 0.4, 0.4, 0.4}));
  EXPECT_EQ(grainpack::parse_shape_ratios("half_dome"), (SemiAxes{1, 1, 1, 1, 1, 0.4}));
  EXPECT_EQ(grainpack::parse_shape_ratios("2,1,1,1,1,0.5"), (SemiAxes{1, 0.5, 0.5, 0.5, 0.5, 0.25}));
  auto error = [](const std::string& t) {
    try {
      (void)grainpack::parse_shape_ratios(t);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(error("cube"), HasSubstr("unknown shape 'cube'"));
  EXPECT_THAT(error("1,2,3"), HasSubstr("expected six semi-axes"));
  EXPECT_THAT(error("1,1,1,1,1,1,1"), HasSubstr("got more"));
  EXPECT_THAT(error("1,1,1,1,1,x"), HasSubstr("semi-axis a3- 'x' is not a number"));
  EXPECT_THAT(error("1,1,1,1,1,"), HasSubstr("expected six semi-axes"));
  EXPECT_THAT(error("1,1,0,1,1,1"), HasSubstr("semi-axis a2+ must be a finite positive"));
  EXPECT_THAT(error("1,1,1,-1,1,1"), HasSubstr("semi-axis a2- must be a finite positive"));
  EXPECT_THAT(error("1,1,1,1,nan,1"), HasSubstr("a3+"));
}
