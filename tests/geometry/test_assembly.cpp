// Assemblies (spec §2.3): count, ids, sizes within the truncation, shapes scaled by r, the same
// bytes for the same seed, JSON round trip and validation.
#include "grainpack/geometry/assembly.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace fs = std::filesystem;
using grainpack::AssemblySpec;
using grainpack::Packing;
using testing::HasSubstr;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("grainpack-assembly-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(p);
  return p;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(Assembly, CountIdsSizesAndShapes) {
  AssemblySpec spec;
  spec.shape_name = "carrot";
  spec.shape_ratios = grainpack::shape_preset("carrot").ratios;
  spec.count = 3000;
  spec.seed = 12345;
  const Packing a = grainpack::make_assembly(spec);
  ASSERT_EQ(a.size(), 3000u);
  ASSERT_EQ(a.ids.size(), 3000u);
  ASSERT_EQ(a.poses.size(), 3000u);
  EXPECT_EQ(a.domain.kind, grainpack::Domain::Kind::unbounded);
  double lo = 1e9, hi = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.ids[i], static_cast<std::int64_t>(i));
    EXPECT_EQ(a.shape_names[i], "carrot");
    const double r = a.shapes[i].max_semi_axis();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    // Shape = ratios scaled by r, exactly (same multiplication as scaled_shape).
    EXPECT_EQ(a.shapes[i].semi_axes(), grainpack::scaled_shape(spec.shape_ratios, r).semi_axes());
    EXPECT_EQ(a.poses[i].position, Eigen::Vector3d::Zero());
    EXPECT_EQ(a.poses[i].orientation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  }
  EXPECT_GE(lo, 0.2);
  EXPECT_LE(hi, 2.5);
  // 3000 log-normal draws with sigma 0.25 spread over roughly e^{+-3.4 sigma} = [0.43, 2.3].
  EXPECT_LT(lo, 0.6);
  EXPECT_GT(hi, 1.8);
  // The sizes are exactly the distribution's first N draws of mt19937_64(seed).
  std::mt19937_64 rng(12345);
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(a.shapes[i].max_semi_axis(), spec.sizes.sample(rng));
}

TEST(Assembly, SameSeedSameBytesDifferentSeedDifferentFile) {
  AssemblySpec spec;
  spec.count = 500;
  spec.seed = 7;
  const fs::path d1 = fresh_dir("a"), d2 = fresh_dir("b"), d3 = fresh_dir("c");
  for (const auto& [dir, seed] : {std::pair{d1, 7ull}, std::pair{d2, 7ull}, std::pair{d3, 8ull}}) {
    spec.seed = seed;
    const Packing a = grainpack::make_assembly(spec);
    grainpack::write_packing(dir, a, grainpack::assembly_meta(spec, a));
  }
  EXPECT_EQ(read_text(d1 / "packing.csv"), read_text(d2 / "packing.csv"));
  EXPECT_EQ(read_text(d1 / "meta.json"), read_text(d2 / "meta.json"));
  EXPECT_NE(read_text(d1 / "packing.csv"), read_text(d3 / "packing.csv"));
  // And the file reads back as the same particles.
  nlohmann::json meta;
  const Packing back = grainpack::read_packing(d1, &meta);
  spec.seed = 7;
  const Packing again = grainpack::make_assembly(spec);
  ASSERT_EQ(back.size(), again.size());
  for (std::size_t i = 0; i < back.size(); ++i) EXPECT_EQ(back.shapes[i].semi_axes(), again.shapes[i].semi_axes());
  EXPECT_EQ(meta["method"], "assembly");
  EXPECT_EQ(meta["seed"], 7);
  EXPECT_EQ(grainpack::assembly_spec_from_json(meta["parameters"]).count, 500u);
  EXPECT_NEAR(meta["sizes"]["solid_volume"].get<double>(), again.solid_volume(), 1e-12 * again.solid_volume());
  for (const auto& d : {d1, d2, d3}) fs::remove_all(d);
}

TEST(Assembly, SpecJsonRoundTrip) {
  AssemblySpec spec;
  spec.shape_name = "custom";
  spec.shape_ratios = {1, 0.4, 0.6, 0.5, 0.7, 0.3};
  spec.count = 42;
  spec.seed = 18446744073709551615ull;  // full 64-bit range survives JSON
  spec.sizes.kind = grainpack::SizeDistribution::Kind::discrete;
  spec.sizes.values = {0.3, 0.1 + 0.2};
  spec.sizes.weights = {2, 1};
  const AssemblySpec back =
      grainpack::assembly_spec_from_json(nlohmann::json::parse(grainpack::assembly_spec_to_json(spec).dump()));
  EXPECT_EQ(back.shape_name, spec.shape_name);
  EXPECT_EQ(back.shape_ratios, spec.shape_ratios);
  EXPECT_EQ(back.count, spec.count);
  EXPECT_EQ(back.seed, spec.seed);
  EXPECT_EQ(back.sizes.kind, spec.sizes.kind);
  EXPECT_EQ(back.sizes.values, spec.sizes.values);
  EXPECT_EQ(back.sizes.weights, spec.sizes.weights);
  // Shape by preset name only: ratios filled in.
  const AssemblySpec p = grainpack::assembly_spec_from_json({{"shape", "half_dome"}, {"count", 3}});
  EXPECT_EQ(p.shape_ratios, grainpack::shape_preset("half-dome").ratios);
}

TEST(Assembly, ValidationNamesTheField) {
  auto error = [](const nlohmann::json& j) {
    try {
      (void)grainpack::assembly_spec_from_json(j, "scene.assembly");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(error({{"shap", "sphere"}}), HasSubstr("scene.assembly.shap: unknown key"));
  EXPECT_THAT(error({{"shape", "cube"}}), HasSubstr("scene.assembly.shape: unknown shape 'cube'"));
  EXPECT_THAT(error({{"count", 0}}), HasSubstr("scene.assembly.count: expected a positive integer"));
  EXPECT_THAT(error({{"count", -5}}), HasSubstr("scene.assembly.count: expected a positive integer"));
  EXPECT_THAT(error({{"seed", "x"}}), HasSubstr("scene.assembly.seed: expected a non-negative integer"));
  EXPECT_THAT(error({{"shape", "custom"}, {"shape_ratios", {1, 1, 1}}}),
              HasSubstr("scene.assembly.shape_ratios: expected six numbers"));
  EXPECT_THAT(error({{"shape", "custom"}, {"shape_ratios", {2, 1, 1, 1, 1, 1}}}),
              HasSubstr("the largest semi-axis ratio must be 1"));
  EXPECT_THAT(error({{"shape", "custom"}, {"shape_ratios", {1, 0, 1, 1, 1, 1}}}),
              HasSubstr("shape_ratios a1- must be a finite positive fraction"));
  EXPECT_THAT(error({{"sizes", {{"kind", "gamma"}}}}), HasSubstr("scene.assembly.sizes.kind: expected one of"));
  EXPECT_THAT(error({{"sizes", {{"sigma", -1}}}}), HasSubstr("scene.assembly.sizes: size distribution: sigma must be"));
  EXPECT_THAT(error({{"sizes", {{"kind", "constant"}, {"r0", 1}}}}), HasSubstr("scene.assembly.sizes.r0: unknown key"));
  EXPECT_THAT(error({{"sizes", {{"kind", "discrete"}, {"values", {1, "a"}}}}}),
              HasSubstr("scene.assembly.sizes.values[1]: expected a number"));
}

TEST(SvgPlot, TicksAreNiceAndCoverTheRange) {
  using grainpack::AxisScale;
  using grainpack::SvgPlot;
  EXPECT_EQ(SvgPlot::ticks(0.0, 1.0, AxisScale::linear, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  const auto t = SvgPlot::ticks(0.2, 2.5, AxisScale::linear, 6);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.front(), 0.2);
  EXPECT_LE(t.back(), 2.5);
  EXPECT_EQ(SvgPlot::ticks(1e-6, 1.0, AxisScale::log, 10),
            (std::vector<double>{1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1}));
  // Fewer than three decades: 2 and 5 in between; three or more: decades only.
  EXPECT_EQ(SvgPlot::ticks(1.0, 10.0, AxisScale::log), (std::vector<double>{1, 2, 5, 10}));
  EXPECT_EQ(SvgPlot::ticks(1.0, 100.0, AxisScale::log), (std::vector<double>{1, 10, 100}));
  EXPECT_TRUE(SvgPlot::ticks(-1.0, 10.0, AxisScale::log).empty());
}

TEST(SvgPlot, SizeHistogramFigure) {
  AssemblySpec spec;
  spec.count = 5000;
  const Packing a = grainpack::make_assembly(spec);
  const std::vector<double> r = grainpack::major_semi_lengths(a);
  const std::string svg = grainpack::size_histogram_plot(spec.sizes, r, 30).render();
  EXPECT_THAT(svg, HasSubstr("<svg xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_THAT(svg, HasSubstr("analytic pdf: truncated log-normal r0=1 sigma=0.25 on [0.2, 2.5] m"));
  EXPECT_THAT(svg, HasSubstr("Kolmogorov-Smirnov"));
  // 30 bars + 1 legend swatch.
  std::size_t rects = 0;
  for (std::size_t pos = 0; (pos = svg.find("<rect x=", pos)) != std::string::npos; ++pos) ++rects;
  EXPECT_GE(rects, 31u);
  // The histogram's density integrates to 1 (sum of bar areas), independent of the drawing.
  double lo = 0.2, hi = 2.5, width = (hi - lo) / 30, area = 0.0;
  std::vector<int> counts(30, 0);
  for (double x : r) counts[std::min<std::size_t>(static_cast<std::size_t>((x - lo) / width), 29)]++;
  for (int c : counts) area += c / (5000.0 * width) * width;
  EXPECT_NEAR(area, 1.0, 1e-12);
  // Special characters are escaped.
  grainpack::SvgPlot p("a < b & c");
  p.line("x\"y", {1, 2}, {3, 4});
  const std::string s = p.render();
  EXPECT_THAT(s, HasSubstr("a &lt; b &amp; c"));
  EXPECT_THAT(s, HasSubstr("x&quot;y"));
  EXPECT_THROW(p.line("bad", {1, 2}, {3}), std::invalid_argument);
  // Log axes skip non-positive points instead of producing NaN coordinates.
  grainpack::SvgPlot q;
  q.y_axis("err", grainpack::AxisScale::log).line("e", {1, 2, 3}, {1e-3, 0.0, 1e-5});
  EXPECT_THAT(q.render(), testing::Not(HasSubstr("nan")));
}
