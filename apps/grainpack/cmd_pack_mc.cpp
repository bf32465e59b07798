// grainpack pack mc: the extended Monte Carlo packer (spec §2.1) on a scene's assembly.
#include "commands.hpp"

#include "grainpack/geometry/json_config.hpp"
#include "grainpack/geometry/mesh_io.hpp"
#include "grainpack/geometry/packing_io.hpp"
#include "grainpack/packing/mc.hpp"
#include "grainpack/packing/mc_scene.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace grainpack::cli {
namespace {

struct PackMcArgs {
  std::string scene;
  std::string output;
  std::string shape;
  std::string assembly;
  long long count = -1;
  long long seed = -1;
  int threads = 0;
  double tolerance = -1.0;
  long long max_sweeps = -1;
  bool no_vtp = false;
  bool quiet = false;
};

void run_pack_mc(const PackMcArgs& a, const std::string& command_line) {
  McScene scene = a.scene.empty() ? default_mc_scene() : read_mc_scene(a.scene);
  if (!a.shape.empty()) {
    try {
      scene.assembly.shape_ratios = parse_shape_ratios(a.shape);
      scene.assembly.shape_name = a.shape.find(',') == std::string::npos ? shape_preset(a.shape).name : "custom";
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--shape: ") + e.what());
    }
    scene.assembly_file.reset();
  }
  if (a.count >= 0) {
    if (a.count < 1) throw UsageError("--count: must be >= 1");
    scene.assembly.count = static_cast<std::size_t>(a.count);
    scene.assembly_file.reset();
  }
  if (a.seed >= 0) {
    scene.assembly.seed = static_cast<std::uint64_t>(a.seed);
    scene.options.seed = static_cast<std::uint64_t>(a.seed);
  }
  if (!a.assembly.empty()) scene.assembly_file = std::filesystem::path(a.assembly);
  if (a.threads > 0) scene.options.threads = a.threads;
  if (a.tolerance >= 0.0) {
    if (!(a.tolerance > 0.0 && a.tolerance <= 0.5)) throw UsageError("--tolerance: expected a number in (0, 0.5]");
    scene.options.tolerance = a.tolerance;
  }
  if (a.max_sweeps >= 0) scene.options.max_sweeps = a.max_sweeps;
  if (!scene.assembly_file) {
    try {
      scene.assembly.validate();
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
#ifdef _OPENMP
  if (scene.options.threads > 0) omp_set_num_threads(scene.options.threads);
#endif
  McOptions& o = scene.options;
  if (!a.quiet) {
    o.progress = [](const McProgress& p) {
      std::fprintf(stderr, "mc: sweep %8lld  mean overlap %.3e  max %.3e  phi %.4f  growths %lld  %7.1f s\n",
                   static_cast<long long>(p.sweep), p.mean_overlap, p.max_overlap, p.phi,
                   static_cast<long long>(p.growths), p.elapsed);
    };
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Packing assembly = load_mc_assembly(scene);
  Packing out;
  const McResult r = pack_mc(assembly, o, out);
  const std::filesystem::path dir(a.output);
  std::filesystem::create_directories(dir);

  nlohmann::json meta;
  meta["method"] = "mc";
  meta["command"] = command_line;
  meta["seed"] = o.seed;
  meta["scene"] = mc_scene_to_json(scene);
  meta["particles"] = out.size();
  meta["converged"] = r.converged;
  meta["stop_reason"] = r.stop_reason;
  meta["sweeps"] = r.sweeps;
  meta["growths"] = r.growths;
  meta["broad_phase_rebuilds"] = r.rebuilds;
  meta["initial_length"] = r.initial_length;
  meta["phi_initial"] = r.phi_initial;
  meta["phi"] = r.phi;
  meta["overlap"] = {{"definition", "penetration / (R_i + R_j), R = volume-equivalent radius; mean over overlapping "
                                    "pairs (walls: penetration / R_i)"},
                     {"mean", r.mean_overlap},
                     {"max", r.max_overlap},
                     {"overlapping_pairs", r.overlapping_pairs},
                     {"wall_contacts", r.wall_contacts}};
  meta["timings_s"] = {{"total", r.seconds_total},
                       {"broad_phase", r.seconds_broad},
                       {"narrow_phase", r.seconds_narrow},
                       {"update", r.seconds_update},
                       {"wall_including_io",
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  meta["narrow_phase"] = {{"queries", r.contact_counters.queries},
                          {"fallbacks", r.contact_counters.fallbacks},
                          {"not_converged", r.contact_counters.not_converged},
                          {"failures", r.contact_counters.failures},
                          {"iterations", r.contact_counters.iterations},
                          {"queries_apart", r.solver_separated},
                          {"rejected_by_last_normal", r.rejected_previous_normal},
                          {"rejected_by_centre_line", r.rejected_centre_line}};
  int threads = 1;
#ifdef _OPENMP
  threads = o.threads > 0 ? o.threads : omp_get_max_threads();
#endif
  meta["threads"] = threads;
  write_packing(dir, out, meta);
  if (!a.no_vtp) {
    PackingExportOptions vtp;
    vtp.comments = {command_line};
    write_packing_mesh(dir / "packing.vtp", out, MeshFormat::vtp, vtp);
  }
  std::fprintf(stderr, "mc: %zu particles, %s after %lld sweeps (%lld growths), phi = %.4f, mean overlap %.3e, max %.3e, "
               "%.1f s -> %s\n",
               out.size(), r.converged ? "converged" : "NOT converged", static_cast<long long>(r.sweeps),
               static_cast<long long>(r.growths), r.phi, r.mean_overlap, r.max_overlap, r.seconds_total,
               dir.string().c_str());
  if (!r.converged)
    throw std::runtime_error("mc did not converge (" + r.stop_reason + "; mean overlap " +
                             std::to_string(r.mean_overlap) + " > tolerance " + std::to_string(o.tolerance) +
                             "); the partial state was written to " + dir.string());
}

}  // namespace

void register_pack_mc_command(CLI::App& pack) {
  auto args = std::make_shared<PackMcArgs>();
  CLI::App* cmd = pack.add_subcommand(
      "mc", "Extended Monte Carlo packing (He et al. 1999 with rotations): relax overlaps from Phi0 = 0.86, growing "
            "the domain, until the mean relative overlap is below the tolerance");
  cmd->add_option("--scene", args->scene, "Scene file (JSON, docs/scenes-mc.md); default: 500 log-normal spheres")
      ->check(CLI::ExistingFile);
  cmd->add_option("--output,-o", args->output, "Output directory (packing.csv, meta.json, packing.vtp)")->required();
  cmd->add_option("--shape", args->shape, "Preset (sphere, prolate, oblate, carrot, half-dome) or six ratios");
  cmd->add_option("--count", args->count, "Number of particles");
  cmd->add_option("--seed", args->seed, "Seed of the sizes and of the initial positions/orientations");
  cmd->add_option("--threads", args->threads, "OpenMP threads")->check(CLI::Range(1, 256));
  cmd->add_option("--tolerance", args->tolerance, "Stop when the mean relative overlap is below this (default 1e-4)");
  cmd->add_option("--max-sweeps", args->max_sweeps, "Sweep cap (the partial state is written, exit code 1)");
  cmd->add_option("--assembly", args->assembly, "Assembly (packing.csv or its directory) instead of the scene's")
      ->check(CLI::ExistingPath);
  cmd->add_flag("--no-vtp", args->no_vtp, "Do not write DIR/packing.vtp");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress lines");
  cmd->callback([args] {
    std::string line = "grainpack pack mc";
    if (!args->scene.empty()) line += " --scene " + args->scene;
    if (!args->shape.empty()) line += " --shape " + args->shape;
    if (args->count >= 0) line += " --count " + std::to_string(args->count);
    if (args->seed >= 0) line += " --seed " + std::to_string(args->seed);
    if (args->threads > 0) line += " --threads " + std::to_string(args->threads);
    if (args->tolerance >= 0) line += " --tolerance " + std::to_string(args->tolerance);
    line += " --output " + args->output;
    try {
      run_pack_mc(*args, line);
    } catch (const ConfigError& e) {
      throw UsageError(e.what());
    } catch (const PackingFileError& e) {
      throw UsageError(e.what());
    }
  });
}

}  // namespace grainpack::cli
