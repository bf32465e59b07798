// The packing file (packing.csv + meta.json): exact round trips, hard cases in one file, every
// malformed-input error with its file:line:column, and atomic writes.
#include "grainpack/geometry/packing_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;
using grainpack::Domain;
using grainpack::Packing;
using grainpack::PackingFileError;
using grainpack::PolyEllipsoid;
using grainpack::Pose;
using testing::HasSubstr;

namespace {

// A fresh, empty directory per test under the system temp dir.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "grainpack-io-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    for (const auto& e : fs::recursive_directory_iterator(path_, ec))
      fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Random doubles spanning many binades, so that the 17-digit claim is tested where it matters
// (values like 0.1 that have no short exact decimal, tiny and huge exponents, negative zero).
Packing random_packing(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing p;
  for (std::size_t i = 0; i < n; ++i) {
    grainpack::SemiAxes a;
    for (double& v : a) v = std::ldexp(0.5 + u(rng), static_cast<int>(u(rng) * 20) - 10);
    const Eigen::Vector3d x(std::ldexp(u(rng) - 0.5, static_cast<int>(u(rng) * 60) - 30), u(rng) * 1e3 - 500,
                            i == 0 ? -0.0 : 0.1 * static_cast<double>(i));
    const Eigen::Quaterniond q = grainpack::uniform_quaternion(u(rng), u(rng), u(rng));
    p.add(static_cast<std::int64_t>(i * 7) - 3, i % 2 ? "custom" : "carrot", PolyEllipsoid(a), Pose(x, q));
  }
  return p;
}

const std::string header = "id,shape,a1_pos,a1_neg,a2_pos,a2_neg,a3_pos,a3_neg,x,y,z,qw,qx,qy,qz\n";
const std::string good_row = "0,sphere,1,1,1,1,1,1,0,0,0,1,0,0,0\n";

// Writes `text` to a file and expects read_packing_csv to throw with `needle` in the message.
std::string read_error(const fs::path& dir, const std::string& text) {
  const fs::path f = dir / "bad.csv";
  write_text(f, text);
  try {
    (void)grainpack::read_packing_csv(f);
  } catch (const PackingFileError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(PackingCsv, RoundTripIsBitExact) {
  TempDir dir;
  const Packing p = random_packing(500, 42);
  const fs::path f = dir.path() / "packing.csv";
  grainpack::write_packing_csv(f, p, {"a free comment", "another one"});
  const Packing r = grainpack::read_packing_csv(f);
  ASSERT_EQ(r.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(r.ids[i], p.ids[i]);
    EXPECT_EQ(r.shape_names[i], p.shape_names[i]);
    // Bitwise equality (operator== on the arrays): 17 significant digits round-trip binary64 exactly.
    EXPECT_EQ(r.shapes[i].semi_axes(), p.shapes[i].semi_axes()) << "particle " << i;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.poses[i].position[k], p.poses[i].position[k]);
    // The reader renormalises only when the norm is not exactly 1 in floating point; a written
    // unit quaternion comes back with the same coefficients.
    EXPECT_EQ(r.poses[i].orientation.coeffs(), p.poses[i].orientation.coeffs()) << "particle " << i;
  }
  EXPECT_TRUE(std::signbit(r.poses[0].position.z()));  // -0 survives
  // Writing what was read gives the same bytes.
  const fs::path g = dir.path() / "again.csv";
  grainpack::write_packing_csv(g, r, {"a free comment", "another one"});
  EXPECT_EQ(read_text(f), read_text(g));
}

TEST(PackingCsv, HardCasesInOneFile) {
  // Aspect ratio 10 and the extreme sizes of the spec's distribution (r = 0.2 m and 2.5 m).
  TempDir dir;
  Packing p;
  p.add(10, "custom", PolyEllipsoid({1.0, 0.1, 0.1, 0.1, 0.1, 0.1}), Pose());
  p.add(11, "sphere", PolyEllipsoid::sphere(0.2), Pose({0.1, 0.2, 0.3}, Eigen::Quaterniond::Identity()));
  p.add(12, "prolate", grainpack::make_preset_shape("prolate", 2.5),
        Pose({-1e-300, 1e300, 3.0}, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()))));
  p.add(13, "half-dome", grainpack::make_preset_shape("half-dome", 0.2), Pose());
  const fs::path f = dir.path() / "packing.csv";
  grainpack::write_packing_csv(f, p);
  const Packing r = grainpack::read_packing_csv(f);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r.shapes[0].semi_axes(), p.shapes[0].semi_axes());
  EXPECT_EQ(r.shapes[0].max_semi_axis() / r.shapes[0].min_semi_axis(), 10.0);
  EXPECT_EQ(r.shapes[1].semi_axes()[0], 0.2);
  EXPECT_EQ(r.shapes[2].semi_axes()[0], 2.5);
  EXPECT_EQ(r.poses[2].position, p.poses[2].position);
  EXPECT_EQ(r.poses[2].orientation.coeffs(), p.poses[2].orientation.coeffs());
  EXPECT_EQ(r.shape_names[3], "half-dome");
  EXPECT_EQ(r.ids[3], 13);
}

TEST(PackingCsv, ColumnsInAnyOrderExtraColumnsIgnored) {
  TempDir dir;
  const fs::path f = dir.path() / "p.csv";
  write_text(f,
             "# grainpack-packing 1\n# units: m\n# hand-written\n"
             "qz , qy,qx,qw,z,y,x,velocity,a3_neg,a3_pos,a2_neg,a2_pos,a1_neg,a1_pos,shape,id\r\n"
             "0,0,0,1,3,2,1,99.5,0.5,0.6,0.7,0.8,0.9,1.0,custom,+7\r\n"
             "\n"
             "0, 0, 1, 0, -1, -2, -3, junk, 1, 1, 1, 1, 1, 1, sphere, 8\n");
  const Packing r = grainpack::read_packing_csv(f);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.ids[0], 7);
  EXPECT_EQ(r.shapes[0].semi_axes(), (grainpack::SemiAxes{1.0, 0.9, 0.8, 0.7, 0.6, 0.5}));
  EXPECT_EQ(r.poses[0].position, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(r.poses[1].orientation.coeffs(), Eigen::Vector4d(1, 0, 0, 0));  // (x,y,z,w) storage order
  EXPECT_EQ(r.shape_names[1], "sphere");
}

TEST(PackingCsv, NearlyUnitQuaternionIsNormalised) {
  TempDir dir;
  const fs::path f = dir.path() / "p.csv";
  // Norm 1 + 5e-7: inside the 1e-6 tolerance (single-precision producers).
  write_text(f, header + "0,sphere,1,1,1,1,1,1,0,0,0,1.0000005,0,0,0\n");
  const Packing r = grainpack::read_packing_csv(f);
  EXPECT_NEAR(r.poses[0].orientation.norm(), 1.0, 1e-15);
  EXPECT_EQ(r.poses[0].orientation.w(), 1.0);
}

TEST(PackingCsv, EmptyPackingWithHeaderOnly) {
  TempDir dir;
  const fs::path f = dir.path() / "p.csv";
  grainpack::write_packing_csv(f, Packing{});
  EXPECT_EQ(grainpack::read_packing_csv(f).size(), 0u);
}

TEST(PackingCsv, MalformedInputNamesFileLineColumn) {
  TempDir dir;
  const std::string f = (dir.path() / "bad.csv").string();
  const std::string pre = "# grainpack-packing 1\n" + header;  // header on line 2, first row on line 3

  EXPECT_EQ(read_error(dir.path(), ""), f + ":1:1: expected a header line 'id,shape,a1_pos,a1_neg,...,qz', got "
                                            "'end of file (the file is empty)'");
  EXPECT_THAT(read_error(dir.path(), "# only comments\n# here\n"), HasSubstr(f + ":3:1: expected a header line"));
  // Missing header: the first non-comment line is data.
  EXPECT_THAT(read_error(dir.path(), "# grainpack-packing 1\n" + good_row),
              HasSubstr(f + ":2:1: expected a header line starting 'id,shape,a1_pos,...', got '0,sphere"));
  // Missing required column, named.
  EXPECT_THAT(read_error(dir.path(), "id,shape,a1_pos,a1_neg,a2_pos,a2_neg,a3_pos,a3_neg,x,y,z,qw,qx,qy\n"),
              HasSubstr(f + ":1:1: expected a header with column 'qz'"));
  EXPECT_THAT(read_error(dir.path(), "id,shape,a1_pos,a1_neg,a2_pos,a2_neg,a3_pos,a3_neg,x,y,z,qw,qx,qy,qz,x\n"),
              HasSubstr(f + ":1:70: expected unique column names, got 'x'"));
  // Bad number: column of the field ("0,sphere,1,1,1,1,1,1,0,abc": 'abc' starts at column 24).
  EXPECT_EQ(read_error(dir.path(), pre + "0,sphere,1,1,1,1,1,1,0,abc,0,1,0,0,0\n"),
            f + ":3:24: expected a finite number for y, got 'abc'");
  EXPECT_THAT(read_error(dir.path(), pre + "0,sphere,1,1,1,1,1,1,0,1.5e,0,1,0,0,0\n"),
              HasSubstr(f + ":3:24: expected a finite number for y, got '1.5e'"));
  EXPECT_THAT(read_error(dir.path(), pre + "0,sphere,1,1,1,1,1,1,0,nan,0,1,0,0,0\n"),
              HasSubstr(f + ":3:24: expected a finite number for y, got 'nan'"));
  EXPECT_THAT(read_error(dir.path(), pre + "0,sphere,1,1,1,1,1,1,0,0,,1,0,0,0\n"),
              HasSubstr(f + ":3:26: expected a finite number for z, got ''"));
  // Wrong field count: too few (column just past the end) and too many (column of the first extra).
  EXPECT_THAT(read_error(dir.path(), pre + good_row + "1,sphere,1,1,1,1,1,1,0,0,0,1,0,0\n"),
              HasSubstr(f + ":4:33: expected 15 comma-separated fields as in the header, got '14 fields: "));
  EXPECT_THAT(read_error(dir.path(), pre + "1,sphere,1,1,1,1,1,1,0,0,0,1,0,0,0,9\n"),
              HasSubstr(f + ":3:36: expected 15 comma-separated fields as in the header, got '16 fields"));
  // Non-unit quaternion beyond 1e-6 (norm 1.00001).
  EXPECT_THAT(read_error(dir.path(), pre + "0,sphere,1,1,1,1,1,1,0,0,0,1.00001,0,0,0\n"),
              HasSubstr(f + ":3:28: expected a unit quaternion qw,qx,qy,qz (norm within 1e-6 of 1; this one has "
                            "norm 1.00001"));
  EXPECT_THAT(read_error(dir.path(), pre + "0,sphere,1,1,1,1,1,1,0,0,0,0,0,0,0\n"),
              HasSubstr(f + ":3:28: expected a unit quaternion"));
  // Duplicate id names the first use.
  EXPECT_EQ(read_error(dir.path(), pre + good_row + "1,sphere,1,1,1,1,1,1,0,0,0,1,0,0,0\n" + good_row),
            f + ":5:1: expected a unique id (first used on line 3), got '0'");
  EXPECT_THAT(read_error(dir.path(), pre + "1.5,sphere,1,1,1,1,1,1,0,0,0,1,0,0,0\n"),
              HasSubstr(f + ":3:1: expected an integer id, got '1.5'"));
  // Invalid semi-axes name the axis.
  EXPECT_EQ(read_error(dir.path(), pre + "0,custom,1,1,1,-0.5,1,1,0,0,0,1,0,0,0\n"),
            f + ":3:16: expected a positive semi-axis a2- (column a2_neg), got '-0.5'");
  EXPECT_THAT(read_error(dir.path(), pre + "0,custom,1,1,1,1,1,0,0,0,0,1,0,0,0\n"),
              HasSubstr(f + ":3:20: expected a positive semi-axis a3- (column a3_neg), got '0'"));
  EXPECT_THAT(read_error(dir.path(), pre + "0,custom,inf,1,1,1,1,1,0,0,0,1,0,0,0\n"),
              HasSubstr(f + ":3:10: expected a finite number for a1_pos, got 'inf'"));
  EXPECT_THAT(read_error(dir.path(), pre + "0,,1,1,1,1,1,1,0,0,0,1,0,0,0\n"),
              HasSubstr(f + ":3:3: expected a shape name (a preset name or 'custom'), got ''"));
  // Format version and units.
  EXPECT_THAT(read_error(dir.path(), "# grainpack-packing 2\n" + header),
              HasSubstr(f + ":1:1: expected format version '# grainpack-packing 1', got '# grainpack-packing 2'"));
  EXPECT_THAT(read_error(dir.path(), "# units: mm\n" + header),
              HasSubstr(f + ":1:1: expected length units 'm' (SI metres), got 'mm'"));
  // A truncated file: the writer's '# particles: N' line no longer matches the rows.
  EXPECT_EQ(read_error(dir.path(), "# particles: 3\n" + header + good_row + "1,sphere,1,1,1,1,1,1,0,0,0,1,0,0,0\n"),
            f + ":5:1: expected 3 data rows (as declared on line 1; the file may be truncated), got 'end of file "
                "after 2 rows'");
  EXPECT_THAT(read_error(dir.path(), "# particles: many\n" + header),
              HasSubstr(f + ":1:1: expected a particle count '# particles: N'"));
  EXPECT_THAT(read_error(dir.path(), pre + good_row + "# late comment\n"),
              HasSubstr(f + ":4:1: expected a data row (comments belong before the header)"));
}

TEST(PackingCsv, MissingFileIsAClearError) {
  TempDir dir;
  EXPECT_THROW((void)grainpack::read_packing_csv(dir.path() / "nope.csv"), PackingFileError);
  try {
    (void)grainpack::read_packing(dir.path());
    FAIL();
  } catch (const PackingFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("packing.csv: no such file"));
  }
}

TEST(PackingCsv, WriterRejectsUnwritableShapeNames) {
  TempDir dir;
  Packing p;
  p.add(0, "my shape", PolyEllipsoid::sphere(1), Pose());
  EXPECT_THROW(grainpack::write_packing_csv(dir.path() / "p.csv", p), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir.path() / "p.csv"));
}

TEST(AtomicWrite, ReplacesWholeFileAndLeavesNoTemporary) {
  TempDir dir;
  const fs::path f = dir.path() / "out.txt";
  grainpack::write_file_atomically(f, "first\n");
  grainpack::write_file_atomically(f, "second\n");
  EXPECT_EQ(read_text(f), "second\n");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1u);  // no stray temporary
  const auto perms = fs::status(f).permissions();
  EXPECT_NE(perms & fs::perms::others_read, fs::perms::none);
}

TEST(AtomicWrite, UnwritableDirectoryLeavesNoPartialFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  TempDir dir;
  const fs::path locked = dir.path() / "locked";
  fs::create_directory(locked);
  const Packing p = random_packing(10, 1);
  grainpack::write_packing(locked, p, {{"method", "test"}});
  const std::string before = read_text(locked / "packing.csv");
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);  // r-x: no new files
  EXPECT_THROW(grainpack::write_packing(locked, random_packing(20, 2), {{"method", "test"}}), std::runtime_error);
  EXPECT_THROW(grainpack::write_file_atomically(locked / "x.txt", "data"), std::runtime_error);
  fs::permissions(locked, fs::perms::owner_all);
  // The old file is untouched and nothing else appeared.
  EXPECT_EQ(read_text(locked / "packing.csv"), before);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(locked)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"meta.json", "packing.csv"}));
}

TEST(AtomicWrite, FailedRenameRemovesTheTemporary) {
  // Works as root too (permission bits do not stop root): renaming a file onto an existing
  // non-empty directory fails after the temporary was fully written.
  TempDir dir;
  const fs::path target = dir.path() / "packing.csv";
  fs::create_directory(target);
  write_text(target / "keep.txt", "keep");
  EXPECT_THROW(grainpack::write_file_atomically(target, "data"), std::runtime_error);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"packing.csv"}));
  EXPECT_EQ(read_text(target / "keep.txt"), "keep");
}

TEST(AtomicWrite, DirectoryThatRefusesNewFiles) {
  // /proc/self accepts no new files, for root as well.
  EXPECT_THROW(grainpack::write_file_atomically("/proc/self/grainpack-test.txt", "x"), std::runtime_error);
  EXPECT_FALSE(fs::exists("/proc/self/grainpack-test.txt"));
}

TEST(AtomicWrite, MissingDirectoryIsAnError) {
  TempDir dir;
  EXPECT_THROW(grainpack::write_file_atomically(dir.path() / "no" / "such" / "f.txt", "x"), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir.path() / "no"));
}

TEST(DomainJson, EveryKindRoundTrips) {
  std::vector<Domain> domains(5);
  domains[0].kind = Domain::Kind::unbounded;
  domains[1] = Domain::periodic({1.5, 2.0, 0.1 + 0.2});
  domains[2].kind = Domain::Kind::box_container;
  domains[2].lower = {-1, -2, 0};
  domains[2].upper = {1, 2, 30};
  domains[3] = domains[2];
  domains[3].periodic_sides = true;
  domains[4].kind = Domain::Kind::cylinder_container;
  domains[4].lower = {-3, -3, 0};
  domains[4].upper = {3, 3, 10};
  domains[4].cylinder_radius = 2.9999999999999996;
  for (const Domain& d : domains) {
    const nlohmann::json j = nlohmann::json::parse(grainpack::domain_to_json(d).dump());  // via text
    const Domain r = grainpack::domain_from_json(j, "meta.json: domain");
    EXPECT_EQ(r.kind, d.kind);
    if (d.kind == Domain::Kind::unbounded) continue;
    EXPECT_EQ(r.lower, d.lower);
    EXPECT_EQ(r.upper, d.upper);
    EXPECT_EQ(r.periodic_sides, d.periodic_sides);
    EXPECT_EQ(r.cylinder_radius, d.cylinder_radius);
  }
}

TEST(DomainJson, BadInputNamesTheKey) {
  auto error = [](const std::string& text) {
    try {
      (void)grainpack::domain_from_json(nlohmann::json::parse(text), "scene: domain");
    } catch (const PackingFileError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(error(R"({"kind": "sphere"})"), HasSubstr("scene: domain.kind: expected one of unbounded"));
  EXPECT_THAT(error(R"({"lower": [0,0,0]})"), HasSubstr("scene: domain: expected key \"kind\""));
  EXPECT_THAT(error(R"({"kind": "periodic_box", "lower": [0,0,0]})"), HasSubstr("expected key \"upper\""));
  EXPECT_THAT(error(R"({"kind": "periodic_box", "lower": [0,0,0], "upper": [1,1,1], "radius": 2})"),
              HasSubstr("scene: domain.radius: unknown key"));
  EXPECT_THAT(error(R"({"kind": "periodic_box", "lower": [0,0], "upper": [1,1,1]})"),
              HasSubstr("scene: domain.lower: expected an array of three numbers"));
  EXPECT_THAT(error(R"({"kind": "periodic_box", "lower": [0,0,0], "upper": [1,0,1]})"),
              HasSubstr("scene: domain.upper: expected upper > lower"));
  EXPECT_THAT(error(R"({"kind": "box_container", "lower": [0,0,0], "upper": [1,1,1], "periodic_sides": 1})"),
              HasSubstr("scene: domain.periodic_sides: expected true or false"));
  EXPECT_THAT(error(R"({"kind": "cylinder_container", "lower": [0,0,0], "upper": [1,1,1], "cylinder_radius": -1})"),
              HasSubstr("scene: domain.cylinder_radius: expected a positive number"));
}

TEST(PackingDirectory, MetaCarriesDomainAndFormat) {
  TempDir dir;
  Packing p = random_packing(3, 9);
  p.domain = Domain::periodic({10, 11, 12});
  grainpack::write_packing(dir.path() / "out", p, {{"method", "mc"}, {"seed", 17}});
  nlohmann::json meta;
  const Packing r = grainpack::read_packing(dir.path() / "out", &meta);
  EXPECT_EQ(r.domain.kind, Domain::Kind::periodic_box);
  EXPECT_EQ(r.domain.upper, Eigen::Vector3d(10, 11, 12));
  EXPECT_EQ(meta["method"], "mc");
  EXPECT_EQ(meta["seed"], 17);
  EXPECT_EQ(meta["format"], "grainpack-packing 1");
  EXPECT_EQ(meta["particle_count"], 3);
  // The csv path works as well as the directory.
  EXPECT_EQ(grainpack::read_packing(dir.path() / "out" / "packing.csv").domain.upper, Eigen::Vector3d(10, 11, 12));
  // A broken meta.json is an error naming the file.
  write_text(dir.path() / "out" / "meta.json", "{\"domain\": {\"kind\": \"box\"}}");
  EXPECT_THROW((void)grainpack::read_packing(dir.path() / "out"), PackingFileError);
}
