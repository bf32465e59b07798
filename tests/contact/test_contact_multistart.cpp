// The analytic solver's multi-start for deep overlaps past the rolling-ball certificate, where
// f(n) = h_A(n) + h_B(-n) has several local minima: the starts run in increasing order of f and a
// run is pruned once its quadratic model shows that it cannot beat the incumbent minimum (see
// newton() in geometry/src/contact_analytic.cpp). Judged by the brute-force oracle of
// contact_oracle.hpp (dense sampling + compass refinement), which shares no code with the solver.
#include "grainpack/geometry/contact.hpp"
#include "contact_oracle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace grainpack {
namespace {

struct DeepStats {
  int pairs = 0;
  int past_certificate = 0;
};

/// Random deep configurations of (a, b): B's centre uniform in direction at up to 0.6 of the summed
/// major semi-axes from A's (coincident-ish centres included), random orientations. Each answer is
/// compared with the oracle: |P - P_oracle| <= 1e-10 L, the depth goal (the oracle is
/// ~1e-14 L accurate here: its compass search stops at 1e-9 rad, and both answers are values of f,
/// so both bound the global minimum from above).
DeepStats check_against_oracle(const PolyEllipsoid& a, const PolyEllipsoid& b, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DeepStats stats;
  const double length = std::min(a.min_semi_axis(), b.min_semi_axis());
  for (int i = 0; i < count; ++i) {
    const Pose pa(Eigen::Vector3d(0.3, -0.2, 0.1), test::random_rotation(rng));
    const Pose pb(pa.position + 0.6 * u(rng) * (a.max_semi_axis() + b.max_semi_axis()) * test::random_direction(rng),
                  test::random_rotation(rng));
    const ContactResult r = contact_analytic(a, pa, b, pb);
    const std::string config = format_contact_configuration(a, pa, b, pb);
    EXPECT_EQ(r.status, ContactStatus::converged) << config;
    ++stats.pairs;
    if (r.penetration >= test::exact_depth_limit(a, b) / 0.9) ++stats.past_certificate;
    // 20 000 directions and 16 basins: the minima of a deep overlap are at least ~0.1 rad apart for
    // these shapes, far more than the lattice spacing (~0.025 rad).
    const auto o = test::brute_force_contact(a, pa, b, pb, 20000, 16);
    EXPECT_NEAR(r.penetration, o.penetration, 1e-10 * length) << config;
    // The witnesses still satisfy the common-normal condition at the reported minimum.
    EXPECT_LT((r.witness_a - r.witness_b - r.penetration * r.normal).norm(), 1e-8 * length) << config;
  }
  return stats;
}

TEST(ContactMultiStart, DeepOverlapsOfAspectRatio10AgreeWithTheOracle) {
  const PolyEllipsoid needle = PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1);
  const PolyEllipsoid disc = PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1);
  const PolyEllipsoid tapered(SemiAxes{1.0, 0.1, 0.1, 0.1, 0.1, 0.1});
  int past = 0;
  const std::vector<std::pair<const PolyEllipsoid*, const PolyEllipsoid*>> pairs = {
      {&needle, &needle}, {&needle, &disc}, {&disc, &disc}, {&tapered, &needle}, {&tapered, &disc}};
  std::uint64_t seed = 31;
  for (const auto& [a, b] : pairs) past += check_against_oracle(*a, *b, 24, seed++).past_certificate;
  // Most of these are past the certificate (rho = 0.01 for aspect 10): the multi-start decides.
  EXPECT_GT(past, 60);
}

TEST(ContactMultiStart, DeepOverlapsAtSizeRatio12Point5AgreeWithTheOracle) {
  // A 2.5 m body against 0.2 m bodies (size ratio 12.5) and the reverse order.
  const PolyEllipsoid big_prolate = make_preset_shape("prolate", 2.5);
  const PolyEllipsoid big_needle = scaled_shape(SemiAxes{1.0, 1.0, 0.1, 0.1, 0.1, 0.1}, 2.5);
  const PolyEllipsoid small_carrot = make_preset_shape("carrot", 0.2);
  const PolyEllipsoid small_disc = scaled_shape(SemiAxes{1.0, 1.0, 1.0, 1.0, 0.1, 0.1}, 0.2);
  int past = 0;
  std::uint64_t seed = 41;
  for (const PolyEllipsoid* a : {&big_prolate, &big_needle})
    for (const PolyEllipsoid* b : {&small_carrot, &small_disc}) {
      past += check_against_oracle(*a, *b, 12, seed++).past_certificate;
      past += check_against_oracle(*b, *a, 12, seed++).past_certificate;
    }
  EXPECT_GT(past, 10);
}

TEST(ContactMultiStart, SixAxisPolyEllipsoidsAgreeWithTheOracle) {
  const PolyEllipsoid a(SemiAxes{1.0, 0.3, 0.2, 0.15, 0.4, 0.1});
  const PolyEllipsoid b(SemiAxes{0.4, 0.7, 0.8, 0.45, 0.3, 0.5});
  const DeepStats s = check_against_oracle(a, b, 40, 51);
  EXPECT_GT(s.past_certificate, 5);
}

TEST(ContactMultiStart, SwappingAAndBGivesTheSameDeepMinimum) {
  // The multi-start of (B, A) runs other starts in another order; both must find the same global
  // minimum: the same P to round-off (f is the same function up to n -> -n) and the opposite normal
  // unless the minimum is degenerate (two minima of equal depth, tested by the P agreement only).
  const PolyEllipsoid needle = PolyEllipsoid::ellipsoid(1.0, 0.1, 0.1);
  const PolyEllipsoid disc = PolyEllipsoid::ellipsoid(1.0, 1.0, 0.1);
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Pose pa(Eigen::Vector3d::Zero(), test::random_rotation(rng));
    const Pose pb(0.6 * u(rng) * 2.0 * test::random_direction(rng), test::random_rotation(rng));
    const ContactResult ab = contact_analytic(needle, pa, disc, pb);
    const ContactResult ba = contact_analytic(disc, pb, needle, pa);
    const std::string config = format_contact_configuration(needle, pa, disc, pb);
    ASSERT_EQ(ab.status, ContactStatus::converged) << config;
    ASSERT_EQ(ba.status, ContactStatus::converged) << config;
    // 1e-12 L: both are converged minima of the same f to tolerance 1e-12 (the P error is the
    // square of that), so only the round-off of f (~1e-15 of the sizes) separates them.
    EXPECT_NEAR(ab.penetration, ba.penetration, 1e-12 * 0.1) << config;
  }
}

}  // namespace
}  // namespace grainpack
