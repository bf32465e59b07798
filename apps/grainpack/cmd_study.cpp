// grainpack study: the spec's comparison of the two generators, shape by shape.
#include "cli_util.hpp"
#include "commands.hpp"
#include "study.hpp"

#include "grainpack/geometry/json_config.hpp"

#include <cstdio>
#include <memory>
#include <sstream>

namespace grainpack::cli {

namespace {

struct StudyArgs {
  std::string scene;
  std::string output;
  std::string shapes;
  long long count = -1;
  long long seed = -1;
  int threads = -1;
  double dem_max_time = -1.0;
  bool no_render = false;
  bool reanalyze = false;
};

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ';')) items.push_back(item);
  return items;
}

void run(const StudyArgs& a) {
  study::StudyConfig config;
  if (!a.scene.empty()) {
    try {
      config = study::read_study_config(a.scene);
    } catch (const ConfigError& e) {
      throw UsageError(e.what());
    }
  }
  if (!a.shapes.empty()) {
    config.shapes = split_list(a.shapes);
    for (const auto& s : config.shapes) (void)parse_shape_selection(s, "--shapes");
  }
  if (a.count >= 0) {
    if (a.count < 2) throw UsageError("--count: expected at least 2 particles, got " + std::to_string(a.count));
    config.count = static_cast<std::size_t>(a.count);
  }
  if (a.seed >= 0) config.seed = static_cast<std::uint64_t>(a.seed);
  if (a.threads >= 0) config.threads = a.threads;
  if (a.dem_max_time >= 0.0) {
    if (!(a.dem_max_time > 0.0)) throw UsageError("--dem-max-time: expected a time > 0 s");
    config.dem_max_time = a.dem_max_time;
  }
  if (a.no_render) config.render = false;
  const auto results = a.reanalyze ? study::reanalyze_study(config, a.output) : study::run_study(config, a.output);
  std::printf("study: %zu shapes written to %s (report.html, metrics.json, summary.csv)\n", results.size(),
              a.output.c_str());
}

}  // namespace

void register_study_command(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "study",
      "Pack one assembly per shape with the Monte Carlo model and with DEM deposition, compute every metric on "
      "both, and write DIR/report.html, DIR/metrics.json and DIR/summary.csv");
  cmd->add_option("--scene", args->scene, "Study scene (JSON, docs/study.md); default: the built-in small study")
      ->check(CLI::ExistingFile);
  cmd->add_option("--output,-o", args->output, "Output directory")->required();
  cmd->add_option("--shapes", args->shapes,
                  "Shapes separated by ';' (presets or six ratios a1+,a1-,a2+,a2-,a3+,a3-); overrides the scene");
  cmd->add_option("--count", args->count, "Particles per shape; overrides the scene");
  cmd->add_option("--seed", args->seed, "Seed of sizes, positions and orientations; overrides the scene");
  cmd->add_option("--threads", args->threads, "OpenMP threads (0 = all); overrides the scene");
  cmd->add_option("--dem-max-time", args->dem_max_time,
                  "Cap on the simulated time of each DEM deposition, s; overrides the scene's dem.max_time");
  cmd->add_flag("--no-render", args->no_render, "Skip the PNG images of the packings");
  cmd->add_flag("--reanalyze", args->reanalyze,
                "Do not pack: recompute the metrics and the report from the packings an earlier study (same scene) "
                "left in the output directory; generator times are the recorded ones");
  cmd->callback([args] { run(*args); });
}

}  // namespace grainpack::cli
