// grainpack pack dem: gravitational deposition by DEM (spec §2.2) into DIR/packing.csv,
// DIR/meta.json, DIR/contacts.csv and optional DIR/frames/frame_NNNNN.vtp + DIR/settled.vtp.
#include "cli_util.hpp"
#include "commands.hpp"

#include "grainpack/dem/contacts_io.hpp"
#include "grainpack/dem/rest.hpp"
#include "grainpack/dem/simulation.hpp"
#include "grainpack/geometry/json_config.hpp"
#include "grainpack/geometry/mesh_io.hpp"
#include "grainpack/geometry/packing_io.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace grainpack::cli {
namespace {

struct PackDemArgs {
  std::string scene;
  std::string output;
  std::string shape;
  long long count = -1;
  long long seed = -1;
  int threads = 0;
  std::string assembly;
  double frame_interval = -1.0;
  bool vtp = false;
  bool quiet = false;
};


nlohmann::json boundary_json(const DemBoundary& b) {
  nlohmann::json j;
  j["planes"] = nlohmann::json::array();
  for (const auto& p : b.planes)
    j["planes"].push_back({{"normal", {p.normal.x(), p.normal.y(), p.normal.z()}}, {"offset", p.offset}});
  if (b.cylinder)
    j["cylinder"] = {{"centre", {b.cylinder->centre_x, b.cylinder->centre_y}}, {"radius", b.cylinder->radius}};
  j["open_top"] = true;
  return j;
}

void run_pack_dem(const PackDemArgs& a, const std::string& command_line) {
  DemScene scene = a.scene.empty() ? default_dem_scene() : read_dem_scene(a.scene);
  if (!a.shape.empty()) {
    const ShapeSelection shape = parse_shape_selection(a.shape, "--shape");
    scene.assembly.shape_ratios = shape.ratios;
    scene.assembly.shape_name = shape.name;
    scene.assembly_file.reset();
  }
  if (a.count >= 0) {
    if (a.count < 1) throw UsageError("--count: must be >= 1");
    scene.assembly.count = std::size_t(a.count);
    scene.assembly_file.reset();
  }
  if (a.seed >= 0) scene.assembly.seed = std::uint64_t(a.seed);
  if (a.threads > 0) scene.threads = a.threads;
  if (!a.assembly.empty()) scene.assembly_file = std::filesystem::path(a.assembly);
  if (a.frame_interval >= 0.0) scene.output.frame_interval = a.frame_interval;
  if (a.quiet) scene.output.progress_interval = 0.0;
  try {
    scene.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const std::filesystem::path dir(a.output);
  std::filesystem::create_directories(dir);
  if (scene.output.frame_interval > 0.0) std::filesystem::create_directories(dir / "frames");

  PackingExportOptions vtp;
  vtp.mesh = MeshOptions{96, false, false};  // frames: coarse meshes, no exact convexity check
  vtp.comments = {command_line};
  auto progress = [](const DemProgress& p) {
    std::fprintf(stderr, "dem: t = %8.3f s  step %10llu  %9.0f steps/s  KE = %.3e J  moving %zu / %zu\n", p.time,
                 static_cast<unsigned long long>(p.steps), p.steps_per_second, p.kinetic_energy, p.moving,
                 p.particles);
  };
  auto frame = [&](const DemSystem& sys, int k) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%05d.vtp", k);
    write_packing_mesh(dir / "frames" / name, sys.packing(), MeshFormat::vtp, vtp);
  };
  const auto t0 = std::chrono::steady_clock::now();
  DepositionObserver observer;
  observer.progress = progress;
  if (scene.output.frame_interval > 0.0) observer.frame = frame;
  RestOutcome rest;
  const DepositionResult r = run_deposition(scene, observer, rest);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json meta;
  meta["method"] = "dem";
  meta["command"] = command_line;
  meta["seed"] = scene.assembly.seed;
  meta["scene"] = dem_scene_to_json(scene);
  meta["container"] = boundary_json(r.boundary);
  meta["composition"] = r.composition;
  meta["time_step"] = r.time_step;
  meta["rayleigh_time"] = r.rayleigh_time;
  meta["safety_factor_effective"] = r.time_step / r.rayleigh_time;
  meta["steps"] = r.steps;
  meta["simulated_time"] = r.simulated_time;
  meta["settled"] = r.settled;
  meta["rest_time"] = r.settled ? nlohmann::json(r.rest_time) : nlohmann::json(nullptr);
  meta["rest_state"] = {{"mean_kinetic_ratio", r.mean_kinetic_ratio}, {"max_speed", r.max_speed}};
  meta["rest"] = rest_outcome_to_json(rest);  // which criterion ended the run, the grains still moving
  meta["initial_column_top"] = r.placement_height;
  meta["overlap"] = {{"mean_over_mean_diameter", r.mean_overlap_ratio}, {"max_over_mean_diameter", r.max_overlap_ratio}};
  std::size_t pp = 0, pw = 0;
  for (const auto& c : r.contacts) (c.wall < 0 ? pp : pw)++;
  meta["contacts"] = {{"particle_particle", pp}, {"particle_wall", pw}};
  const EnergyBudget& e = r.energy;
  meta["energy_budget_J"] = {{"initial_mechanical", e.initial_total},
                             {"kinetic_translational", e.kinetic_translational},
                             {"kinetic_rotational", e.kinetic_rotational},
                             {"potential", e.potential},
                             {"elastic", e.elastic},
                             {"dissipated_damping", e.dissipated_damping},
                             {"dissipated_friction", e.dissipated_friction},
                             {"dissipated_rolling", e.dissipated_rolling},
                             {"balance_error", e.balance_error()}};
  meta["timings_s"] = {{"total_wall", wall},
                       {"time_loop", r.timings.total},
                       {"forces", r.timings.forces},
                       {"neighbour", r.timings.neighbour},
                       {"integrate", r.timings.integrate},
                       {"neighbour_builds", r.timings.neighbour_builds},
                       {"particle_steps_per_second",
                        r.timings.total > 0.0 ? double(r.steps) * double(r.packing.size()) / r.timings.total : 0.0}};
  meta["narrow_phase"] = {{"queries", r.contact_counters.queries},
                          {"fallbacks", r.contact_counters.fallbacks},
                          {"not_converged", r.contact_counters.not_converged},
                          {"failures", r.contact_counters.failures}};
  meta["threads"] = scene.threads;
  write_packing(dir, r.packing, meta);
  write_file_atomically(dir / "contacts.csv", format_contacts_csv(r.contacts));
  if (a.vtp) write_packing_mesh(dir / "settled.vtp", r.packing, MeshFormat::vtp, PackingExportOptions{});
  std::fprintf(stderr,
               "dem: %zu particles, %s after %.3f s (%llu steps, dt = %.4g s = %.3g T_R), %zu contacts, mean overlap "
               "%.3g %% of d, %.1f s wall -> %s\n",
               r.packing.size(), r.settled ? "settled" : "NOT settled (max_time reached)", r.simulated_time,
               static_cast<unsigned long long>(r.steps), r.time_step, r.time_step / r.rayleigh_time, pp,
               100.0 * r.mean_overlap_ratio, wall, dir.string().c_str());
}

}  // namespace

void register_pack_dem_command(CLI::App& pack) {
  auto args = std::make_shared<PackDemArgs>();
  CLI::App* cmd = pack.add_subcommand(
      "dem", "Gravitational deposition by DEM (Hertz-Mindlin + Coulomb): drop the assembly into an open-top "
             "container until at rest");
  cmd->add_option("--scene", args->scene, "Scene file (JSON, docs/scenes-dem.md); default: the built-in scene")
      ->check(CLI::ExistingFile);
  cmd->add_option("--output,-o", args->output, "Output directory (packing.csv, meta.json, contacts.csv)")->required();
  cmd->add_option("--shape", args->shape, "Preset (sphere, prolate, oblate, carrot, half-dome) or six ratios");
  cmd->add_option("--count", args->count, "Number of particles");
  cmd->add_option("--seed", args->seed, "Seed of the sizes and the placement");
  cmd->add_option("--threads", args->threads, "OpenMP threads")->check(CLI::Range(1, 256));
  cmd->add_option("--assembly", args->assembly, "Assembly packing.csv (from grainpack assemble) instead of the scene's")
      ->check(CLI::ExistingPath);
  cmd->add_option("--frames", args->frame_interval, "Write DIR/frames/frame_NNNNN.vtp every this many simulated s");
  cmd->add_flag("--vtp", args->vtp, "Also write DIR/settled.vtp (ParaView)");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress lines");
  cmd->callback([args, cmd] {
    std::string line = "grainpack pack dem";
    for (const auto& s : cmd->remaining()) line += " " + s;
    if (!args->scene.empty()) line += " --scene " + args->scene;
    if (!args->shape.empty()) line += " --shape " + args->shape;
    if (args->count >= 0) line += " --count " + std::to_string(args->count);
    if (args->seed >= 0) line += " --seed " + std::to_string(args->seed);
    if (args->threads > 0) line += " --threads " + std::to_string(args->threads);
    line += " --output " + args->output;
    try {
      run_pack_dem(*args, line);
    } catch (const ConfigError& e) {
      throw UsageError(e.what());
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  });
}

}  // namespace grainpack::cli
