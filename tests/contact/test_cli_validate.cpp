// `grainpack validate-contacts` per regime, end to end: the built binary (GRAINPACK_CLI) on the
// flat-faced presets (oblate vs half-dome) and on a size ratio of 12.5, JSON and table. The JSON
// keeps the keys of the all-cases report and adds "by_regime"; its per-regime numbers must add up
// to the all-cases ones and meet the bounds of the methods' measured accuracy; --regime restricts
// the poses; bad regime names are usage errors.
#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <set>
#include <string>

namespace {

const grainpack::test::ScratchDirectory scratch_directory("grainpack_test_cli_validate");

grainpack::test::CliRun run(const std::string& args) { return grainpack::test::run_cli(args, scratch_directory.path()); }

const nlohmann::json* find_row(const nlohmann::json& rows, const std::string& method, const std::string& reference) {
  for (const auto& r : rows)
    if (r.at("method") == method && r.at("reference") == reference) return &r;
  return nullptr;
}

TEST(CliValidateContactsRegimes, JsonBreaksEveryMethodDownByRegime) {
  // 9 regimes x 20 cases; meshes at 256 vertices keep the run short (FCL is not bounded here).
  const auto r = run("validate-contacts --shape oblate --shape half-dome --size 1 --size 0.8 --pairs 180 --seed 5 "
                     "--mesh-vertices 256 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // The all-cases keys are still there.
  for (const char* key : {"shape_a", "shape_b", "pairs", "seed", "exact_cases", "regime_cases", "methods",
                          "worst_configurations", "options"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_TRUE(j.contains("by_regime"));
  const auto& by = j.at("by_regime");
  std::set<std::string> names;
  int cases = 0, exact = 0;
  for (const auto& g : by) {
    const std::string name = g.at("regime");
    names.insert(name);
    EXPECT_EQ(g.at("cases"), 20) << name;
    EXPECT_EQ(j.at("regime_cases").at(name), g.at("cases")) << name;
    cases += g.at("cases").get<int>();
    exact += g.at("exact_cases").get<int>();
    for (const auto& m : g.at("methods")) EXPECT_EQ(m.at("nan_results"), 0) << name << " " << m.at("method");

    // The analytic solver against the exact construction, per regime: the goal is 1e-10 relative
    // depth; measured max 2.1e-15 L on these shapes (flat_on_flat included: both faces have radii
    // of curvature 2 and 2.5, so the support-function minimum is well conditioned).
    if (const auto* an = find_row(g.at("methods"), "analytic", "exact")) {
      EXPECT_LE(an->at("depth_rel").at("max").get<double>(), 1e-10) << name;
      EXPECT_LE(an->at("normal_rad").at("max").get<double>(), 1e-8) << name;  // measured <= 5.2e-13 rad
      EXPECT_EQ(an->at("failures"), 0) << name;
      EXPECT_EQ(an->at("sign_errors"), 0) << name;
    } else {
      EXPECT_EQ(name, "near_coincident");  // the only regime without exact answers
    }
    // libccd GJK+EPA vs analytic: EPA's resolution is sqrt(tol) = 1e-5 L at the default 1e-10;
    // measured max 2.0e-5 L per regime here. Sign errors are counted beyond 1e-6 L only.
    if (name != "near_coincident") {
      const auto* epa = find_row(g.at("methods"), "libccd_gjk_epa", "analytic");
      ASSERT_NE(epa, nullptr) << name;
      EXPECT_LE(epa->at("depth_rel").at("max").get<double>(), 2e-4) << name;
      EXPECT_EQ(epa->at("sign_errors"), 0) << name;
      EXPECT_EQ(epa->at("queries"), 20) << name;
    }
  }
  EXPECT_EQ(names.size(), 9u);
  EXPECT_TRUE(names.count("flat_on_flat"));
  EXPECT_EQ(cases, 180);
  EXPECT_EQ(exact, j.at("exact_cases").get<int>());

  // Per-regime queries add up to the all-cases row of each method and reference.
  for (const auto& all : j.at("methods")) {
    std::size_t sum = 0;
    for (const auto& g : by)
      if (const auto* row = find_row(g.at("methods"), all.at("method"), all.at("reference")))
        sum += row->at("queries").get<std::size_t>();
    EXPECT_EQ(sum, all.at("queries").get<std::size_t>()) << all.at("method") << " vs " << all.at("reference");
  }
}

TEST(CliValidateContactsRegimes, RegimeOptionRestrictsThePosesAndTheTableShowsThem) {
  // Size ratio 12.5 (sphere 1 vs prolate 0.08), two regimes only.
  const auto r = run("validate-contacts --shape sphere --shape prolate --size 1 --size 0.08 --pairs 40 --seed 2 "
                     "--regime flat-on-flat --regime grazing_overlap --mesh-vertices 256");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("per regime (cases/exact): grazing_overlap 20/20 flat_on_flat 20/20"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("flat_on_flat       analytic       exact"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("deep "), std::string::npos) << r.out;

  const auto j = nlohmann::json::parse(run("validate-contacts --shape sphere --shape prolate --size 1 --size 0.08 "
                                           "--pairs 40 --seed 2 --regime flat_on_flat --regime grazing_overlap "
                                           "--mesh-vertices 256 --json")
                                           .out);
  ASSERT_EQ(j.at("by_regime").size(), 2u);
  EXPECT_EQ(j.at("options").at("regimes"), nlohmann::json({"flat_on_flat", "grazing_overlap"}));
  // Grazing overlaps (P = 1e-12 ... 1e-6 L): the analytic sign and depth against the exact answer,
  // measured max 8.5e-15 L at size ratio 12.5; bounded at the 1e-10 goal.
  for (const auto& g : j.at("by_regime")) {
    const auto* an = find_row(g.at("methods"), "analytic", "exact");
    ASSERT_NE(an, nullptr);
    EXPECT_LE(an->at("depth_rel").at("max").get<double>(), 1e-10) << g.at("regime");
    EXPECT_EQ(an->at("sign_errors"), 0) << g.at("regime");
  }

  const auto bad = run("validate-contacts --shape sphere --pairs 8 --regime sideways");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--regime: unknown regime 'sideways'"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}

}  // namespace
