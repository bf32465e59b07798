#pragma once
// The MC-vs-DEM study of the spec (§1, last paragraphs): one assembly per shape, packed by the
// extended Monte Carlo model and by DEM gravitational deposition, every metric computed on both,
// and a report a researcher can read without opening code.

#include "grainpack/dem/scene.hpp"
#include "grainpack/geometry/assembly.hpp"
#include "grainpack/geometry/size_distribution.hpp"
#include "grainpack/metrics/force_chains.hpp"
#include "grainpack/metrics/metrics.hpp"
#include "grainpack/packing/mc.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace grainpack::study {

/// The study's Monte Carlo options: docs/mc.md's recommended formula choices (centre-of-mass mass
/// split, normalised rotations; data/scenes/mc-recommended.json). With the spec's Eq. 3 as written,
/// log-normal spheres end near 0.62, below even the monodisperse RCP (docs/mc.md, "Formula
/// choices"), so a study with that default would compare DEM against a mis-packed MC bed. A scene
/// file can still select the spec's choices (`mc.mass_split = "spec"`, `mc.rotation = "as-written"`).
McOptions default_study_mc();

struct StudyConfig {
  std::vector<std::string> shapes = {"sphere", "prolate", "oblate", "carrot", "half-dome"};
  std::size_t count = 200;
  std::uint64_t seed = 1;
  SizeDistribution sizes;  ///< spec §2.3 defaults
  int threads = 0;         ///< 0 = OpenMP default
  McOptions mc = default_study_mc();  ///< seed and threads are overwritten from the study's
  std::optional<std::filesystem::path> dem_scene_file;  ///< default: the built-in DEM scene
  std::optional<double> dem_max_time;                   ///< overrides the scene's rest.max_time, s
  MetricsOptions metrics;
  bool render = true;
  int image_width = 640;
  int image_height = 480;
  std::string source = "built-in default study";  ///< for the report
};

/// Reads a study scene (strict: unknown keys are errors naming the key path).
StudyConfig read_study_config(const std::filesystem::path& file);
nlohmann::json study_config_to_json(const StudyConfig& config);

/// One generator's packing of one shape, with its metrics.
struct GeneratorRun {
  std::string generator;  ///< "mc" or "dem"
  Packing packing;
  PackingMetrics metrics;
  nlohmann::json metrics_json;
  nlohmann::json run;  ///< generator facts: sweeps or steps, converged/settled, overlaps, seconds
  double seconds = 0.0;          ///< wall time of the generator alone
  double metrics_seconds = 0.0;  ///< wall time of compute_metrics
  std::vector<ContactForceRecord> forces;  ///< DEM only
};

struct ShapeStudy {
  std::string shape;
  Packing assembly;
  GeneratorRun mc;
  GeneratorRun dem;
};

/// Runs everything and writes DIR/<shape>/{assembly,mc,dem}/, DIR/metrics.json, DIR/summary.csv,
/// DIR/figures/*.svg, DIR/images/*.png and DIR/report.html. Progress lines go to stderr.
std::vector<ShapeStudy> run_study(const StudyConfig& config, const std::filesystem::path& output);

/// Recomputes every metric and the report from the packings an earlier run_study left in `output`
/// (DIR/<shape>/{assembly,mc,dem}/packing.csv + meta.json, DIR/<shape>/dem/contacts.csv), with the
/// current metrics code and `config`'s metrics options; the generator facts and times are those the
/// run recorded in meta.json. For re-analysing a long study without re-packing it. Throws
/// std::runtime_error naming the missing file.
std::vector<ShapeStudy> reanalyze_study(const StudyConfig& config, const std::filesystem::path& output);

/// The report (HTML + figures + tables) from finished runs.
void write_report(const StudyConfig& config, const std::vector<ShapeStudy>& shapes, const std::filesystem::path& output,
                  double total_seconds);

}  // namespace grainpack::study
