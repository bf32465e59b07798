// `grainpack assemble` end to end through the installed binary (GRAINPACK_CLI): outputs, the
// histogram, determinism of the files, and exit code 2 with one line for bad input.
#include "cli_runner.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>

namespace fs = std::filesystem;
using grainpack::test::read_text;
using testing::HasSubstr;

namespace {

/// One scratch tree per test process, removed at exit.
const fs::path& scratch_root() {
  static const grainpack::test::ScratchDirectory root("grainpack-cli-assemble");
  return root.path();
}

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

CliRun run(const std::string& args) {
  const grainpack::test::CliRun r = grainpack::test::run_cli(args, scratch_root() / "cli");
  return {r.exit_code, r.out + r.err};
}

fs::path scratch(const std::string& name) {
  const fs::path p = scratch_root() / name;
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST(CliAssemble, WritesPackingMetaAndHistogram) {
  const fs::path dir = scratch("carrot");
  const fs::path svg = dir.parent_path() / "carrot-sizes.svg";
  const CliRun r = run("assemble --shape carrot --count 2000 --seed 42 --output " + dir.string() + " --histogram " +
                    svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2000 carrot particles"));
  EXPECT_THAT(r.output, HasSubstr("accepted at alpha = 0.01"));
  nlohmann::json meta;
  const grainpack::Packing p = grainpack::read_packing(dir, &meta);
  ASSERT_EQ(p.size(), 2000u);
  EXPECT_EQ(meta["method"], "assembly");
  EXPECT_EQ(meta["seed"], 42);
  EXPECT_EQ(meta["parameters"]["shape"], "carrot");
  EXPECT_EQ(meta["parameters"]["sizes"]["kind"], "truncated_lognormal");
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.shapes[i].max_semi_axis(), 0.2);
    EXPECT_LE(p.shapes[i].max_semi_axis(), 2.5);
  }
  const std::string s = read_text(svg);
  EXPECT_THAT(s, HasSubstr("<svg"));
  EXPECT_THAT(s, HasSubstr("</svg>"));
  EXPECT_THAT(s, HasSubstr("analytic pdf"));
  // Same arguments, same bytes.
  const fs::path again = scratch("carrot-again");
  ASSERT_EQ(run("assemble --shape carrot --count 2000 --seed 42 --output " + again.string()).exit_code, 0);
  EXPECT_EQ(read_text(dir / "packing.csv"), read_text(again / "packing.csv"));
}

TEST(CliAssemble, OtherDistributionsAndCustomShape) {
  const fs::path dir = scratch("list");
  CliRun r = run("assemble --shape 1,0.4,0.6,0.5,0.7,0.3 --count 30 --seed 1 --distribution list --values 0.5,1,2 "
              "--weights 1,1,2 --output " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const grainpack::Packing p = grainpack::read_packing(dir);
  EXPECT_EQ(p.shape_names[0], "custom");
  EXPECT_EQ(p.shapes[0].semi_axes()[1] / p.shapes[0].semi_axes()[0], 0.4);
  const fs::path c = scratch("constant");
  r = run("assemble --shape sphere --count 5 --seed 1 --distribution constant --radius 0.5 --output " + c.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(grainpack::read_packing(c).shapes[4].semi_axes()[0], 0.5);
}

TEST(CliAssemble, BadInputExitsWithCode2AndOneLine) {
  const fs::path dir = scratch("bad");
  const std::string out = " --output " + dir.string();
  const std::pair<std::string, std::string> cases[] = {
      {"assemble --shape cube --count 10 --seed 1" + out, "unknown shape 'cube'"},
      {"assemble --shape sphere --count 0 --seed 1" + out, "--count"},
      {"assemble --shape sphere --count -3 --seed 1" + out, "--count"},
      {"assemble --shape sphere --count 10 --seed 1 --sigma -0.1" + out, "sigma must be a finite positive"},
      {"assemble --shape sphere --count 10 --seed 1 --rmin 3" + out, "r_max must be greater than r_min"},
      {"assemble --shape sphere --count 10 --seed 1 --distribution gamma" + out, "--distribution"},
      {"assemble --shape sphere --count 10 --seed 1 --distribution constant" + out, "needs --radius"},
      {"assemble --shape sphere --count 10 --seed 1 --radius 2" + out, "--radius does not apply"},
      {"assemble --shape sphere --count 10 --seed 1 --distribution list --values 1,x" + out, "'x' is not a number"},
      {"assemble --shape sphere --count 10 --seed 1 --histogram h.png" + out, "must end in .svg"},
      {"assemble --shape 1,1,1,1,1,0 --count 10 --seed 1" + out, "semi-axis a3-"},
      {"assemble --count 10 --seed 1" + out, "--shape"},
  };
  for (const auto& [args, needle] : cases) {
    const CliRun r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(needle)) << args;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "packing.csv"));
}

TEST(CliAssemble, Help) {
  const CliRun r = run("assemble --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--distribution"));
  EXPECT_THAT(r.output, HasSubstr("--histogram"));
}
